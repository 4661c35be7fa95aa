# @package _global_
# The defaults of sessions 15 and 16, before rectangles in training and restarts became the
# defaults (docs/results.md, session 17): for the pipeline stages measured on them, which pick it
# beside their own preset, e.g. "experiment=[blind_arc/cone3,blind_arc/session16]". Its values are
# the schema's, so those stages keep the config hashes of their stored runs.
curriculum:
  restart_after: null       # never start over
  extra_layouts: []         # no rectangle layouts beside the curriculum's
  extra_fraction: 0.0
