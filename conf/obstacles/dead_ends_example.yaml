# Dead ends for curriculum.extra_layouts (conf/experiment/robust/dead_ends.yaml): six U-shaped
# pockets whose mouths face away from the goal and four long bars, so a robot heading for the goal
# must turn away from it for a while to get out. Made by the `dead_ends` generator when loaded;
# metres. Never the held-out test suite's H5 (written by hand) nor any V.
name: DEAD_ENDS_EXAMPLE
generator:
  kind: dead_ends
  seed: 3
  pockets: 6                  # U-shaped pockets
  width: [0.14, 0.30]         # m, inner width of a pocket's mouth, [min, max]
  depth: [0.12, 0.28]         # m, inner length of its side walls, [min, max]
  wall: 0.04                  # m, wall thickness
  facing: away                # mouths face away from the goal
  bars: 4                     # long bars
  bar_length: [0.40, 0.70]    # m, [min, max]
  bar_width: 0.04             # m
  min_gap: 0.10               # m, edge to edge between pockets and bars (the robot is 0.07 m wide)
  wall_gap: 0.10              # m from the arena walls
  goal_clearance: 0.15        # m
