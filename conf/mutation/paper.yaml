# Algorithm 2 (paper V-C, Table 3): a new training layout from a failed validation layout.
# Table 3 prints variances (σ_n² = 64, σ_x² = σ_y² = 0.1 m², σ_r² = 0.01 m²); the position and size
# terms are read as standard deviations (docs/architecture.md "Reading the paper"; fbcl/config/mutation.py).
sigma_n: 8.0        # obstacles, std of the count change round(N(0, σ_n²)); sqrt(64)
sigma_x: 0.1        # m, std of each centre's x jitter
sigma_y: 0.1        # m, std of each centre's y jitter
sigma_r: 0.01       # m, std of each radius (each rectangle side) jitter
max_attempts: 200   # draws per offending obstacle before a clear error
min_gap: 0.0        # m, edge-to-edge gap kept between obstacles (0: they only must not overlap)
min_size: 0.0       # m, smallest radius / side accepted (0: only non-positive sizes are redrawn)
restarts: 10        # whole-algorithm reruns (new count too) when an obstacle exhausts max_attempts
