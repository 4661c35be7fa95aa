# @package _global_
# Ablation, not adopted: every round a quarter of the robots trains in rectangle layouts beside
# the curriculum's one, so rectangles reach training before V8 fails. Measured in docs/results.md
# ("The ablations: options measured and not adopted", curriculum.extra_layouts).
curriculum:
  extra_layouts: [mixed_example, warehouse_vertical]  # conf/obstacles/ names or layout files; never a validation layout
  extra_fraction: 0.25      # share of agent.num_robots in them, split evenly, in [0, 1)
