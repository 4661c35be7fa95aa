# Example: a hexagonal (staggered) grid made by the `grid` generator when loaded.
# All lengths in metres.
name: GRID_EXAMPLE
generator:
  kind: grid
  radius: 0.03                     # m, circle radius
  gap: 0.11                        # m, edge-to-edge gap between neighbouring circles
  region: [0.3, 0.3, 1.7, 1.7]     # m, [x_min, y_min, x_max, y_max]; the lattice is centred in it
  stagger: true                    # every other row shifted half a pitch: all neighbours `gap` apart
  exclude: [[0.0, 0.9, 0.8, 1.1]]  # m, boxes no circle touches: here a corridor from the left wall
  goal_clearance: 0.15             # m, circles whose edge is closer to the goal are left out
