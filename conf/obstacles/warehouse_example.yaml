# Example: warehouse shelves made by the `warehouse` generator when loaded.
# All lengths in metres.
name: WAREHOUSE_EXAMPLE
generator:
  kind: warehouse
  shelf: [0.5, 0.12]          # m, [length, depth] of one shelf
  rows: 4                     # shelf rows
  cols: 2                     # shelves per row
  aisle: 0.2                  # m, gap between neighbouring rows
  cross_aisle: 0.15           # m, gap between the shelves of a row
  center: [1.0, 1.0]          # m, centre of the block (null = the goal)
  orientation: vertical       # shelves' length along y, rows side by side in x
  goal_clearance: 0.15        # m, shelves closer to the goal are left out
