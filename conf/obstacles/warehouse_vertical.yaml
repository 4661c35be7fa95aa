# A warehouse unlike V9, for curriculum.extra_layouts (conf/curriculum/feedback.yaml): vertical shelves 30 x 8 cm,
# 4 rows of 3, 14 cm aisles and 12 cm cross-aisles, centred on the goal (V9: horizontal 40 x 10 cm
# shelves, 7 rows of 3, 10 cm aisles). Made by the `warehouse` generator when loaded; metres.
name: WAREHOUSE_VERTICAL
generator:
  kind: warehouse
  shelf: [0.3, 0.08]          # m, [length, depth] of one shelf
  rows: 4                     # shelf rows
  cols: 3                     # shelves per row
  aisle: 0.14                 # m, gap between neighbouring rows
  cross_aisle: 0.12           # m, gap between the shelves of a row
  center: [1.0, 1.0]          # m, centre of the block
  orientation: vertical       # shelves' length along y, rows side by side in x
  goal_clearance: 0.15        # m, shelves closer to the goal are left out
