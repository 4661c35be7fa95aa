# @package _global_
# The defaults without rectangles in training and without restarts: the curriculum's layouts alone,
# and a run never starts over. For the blind-arc stages measured that way, beside their own preset,
# e.g. "experiment=[blind_arc/cone3,blind_arc/before_rectangles_restarts]". These are the schema's
# values, so those stages keep the config hashes of their stored runs (docs/results.md).
curriculum:
  restart_after: null       # rounds per attempt before a fresh network; null: never start over
  extra_layouts: []         # no rectangle layouts beside the curriculum's
  extra_fraction: 0.0       # share of agent.num_robots in extra_layouts: none
