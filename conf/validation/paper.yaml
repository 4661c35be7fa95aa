# The paper's validation suite (Fig. 4, VI-A): V1..V9 in order, 400 starts each.
# Frozen before any tuning of the learner: it is the yardstick, not a knob.
name: paper
envs: [v1, v2, v3, v4, v5, v6, v7, v8, v9]
p_success: 0.99          # Table 3's P_success
seed: 0                  # random start headings
max_steps: null          # world.max_steps (1000)
max_starts: null
starts:
  per_side: 100          # 100 per side, clockwise from the lower-left corner up the left side
  inset: 0.1             # m from the walls
  blocked_rule: nearest_free
  clearance: 0.005       # m
