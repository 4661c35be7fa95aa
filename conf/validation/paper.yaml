# The paper's validation suite (Fig. 4, VI-A): V1..V9 in order, 400 starts each.
# Frozen before any tuning of the learner: it is the yardstick, not a knob.
# Your own suite: a file beside this one, or `validation.envs=[v1,/data/my_corridor.yaml]`.
name: paper
# Ordered layouts, easiest first: conf/obstacles/ names (case-insensitive) or layout file paths
# (an entry containing "/" or ending in .yaml/.yml is a path).
envs: [v1, v2, v3, v4, v5, v6, v7, v8, v9]
p_success: 0.99          # P_success (Table 3): a layout passes at a success rate >= this (fraction)
seed: 0                  # seeds the random start headings (numpy default_rng); never the run seed
max_steps: null          # steps per validation episode; null = world.max_steps (1000)
max_starts: null         # keep only the first N starts (smoke tests); null = all 400
starts:
  per_side: 100          # starts per side; first at the lower-left corner, up the left side, clockwise
  inset: 0.1             # m, the start square's distance from the walls
  # A start whose robot disc has less than `clearance` free space: nearest_free slides it along
  # the square (either way, 1 mm search, ties clockwise) to the nearest free point, heading kept;
  # error rejects the layout. See fbcl/layouts/suite.py and docs/layouts.md.
  blocked_rule: nearest_free
  clearance: 0.005       # m, free space a start keeps around the robot disc (obstacles and walls)
