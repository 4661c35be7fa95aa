# Algorithm 2 with a 1 cm centre jitter (not in the paper): the CPU profile's default.
# The paper's 0.1 m (conf/mutation/paper.yaml, experiment=paper) moves each centre of a 9 cm grid
# (V4-V6) by about its spacing, so a grid's child is a dense scatter and no training layout is
# ever a grid. At 1 cm a child keeps its parent's structure: the same grid, aisles or mix, with
# some obstacles dropped or resized (a duplicate cannot sit 1 cm from its source, so counts above
# the parent's mostly end in a restart with a new count; about half the draws).
# The price: a child is close to the validation layout it came from, so the training layouts say
# less about layouts the curriculum never failed in. Chosen by measurement over 3 seeds against
# the paper's σ (docs/results.md).
sigma_n: 8.0        # obstacles, std of the count change round(N(0, σ_n²)); as the paper
sigma_x: 0.01       # m, std of each centre's x jitter
sigma_y: 0.01       # m, std of each centre's y jitter
sigma_r: 0.01       # m, std of each radius (each rectangle side) jitter; as the paper
max_attempts: 200   # draws per offending obstacle before a clear error
min_gap: 0.0        # m, edge-to-edge gap kept between obstacles (0: they only must not overlap)
min_size: 0.0       # m, smallest radius / side accepted (0: only non-positive sizes are redrawn)
restarts: 30        # whole-algorithm reruns (new count too) when an obstacle exhausts max_attempts;
                    # each run fails with p ≈ 0.48 (a count above the parent), so 30 leave 1e-10
