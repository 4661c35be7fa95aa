# @package _global_
# Measured, not adopted (docs/results.md, stage stack_rectangles): a network that sees 8 states
# (0.8 s) instead of the paper's 3, with half of the robots in rectangle layouts from round 1 (as
# the defaults). The rectangles alone left a seed failing V9 turning in place, 3-4 TR then 3-4 TL
# over and over: a cycle of 6-8 steps, which 3 states cannot tell from a single turn and 8 can.
# 8 states also hold a corner seen by a side ray 12 cm of fast forward before the body reaches it.
agent:
  frame_stack: 8            # states per network input, oldest first (0.1 s apart)
curriculum:
  extra_layouts: [mixed_example, warehouse_vertical]  # as conf/curriculum/feedback.yaml
  extra_fraction: 0.5       # share of agent.num_robots in them, split evenly
