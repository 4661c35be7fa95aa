# @package _global_
# Not measured yet, so not a default: dead ends and long bars from fbcl's own generator beside the
# rectangle layouts from round 1, so backing out of a pocket reaches training (docs/results.md,
# "What is left"). The robots of curriculum.extra_fraction split evenly over the three layouts.
curriculum:
  extra_layouts: [mixed_example, warehouse_vertical, dead_ends_example]
