# @package _global_
# Ablation, not adopted: every round half of the robots trains in rectangle layouts beside the
# curriculum's one, so rectangles reach training before V8 fails. Measured in docs/results.md
# (sessions 8, 13 and 15; session 8's quarter is curriculum.extra_fraction=0.25).
curriculum:
  extra_layouts: [mixed_example, warehouse_vertical]  # conf/obstacles/ names or layout files; never a validation layout
  extra_fraction: 0.5       # share of agent.num_robots in them, split evenly, in [0, 1)
