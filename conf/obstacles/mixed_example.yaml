# Example: circles mixed with rectangles, made by the `mixed` generator when loaded.
# All lengths in metres, angles in radians.
name: MIXED_EXAMPLE
generator:
  kind: mixed
  seed: 5
  circles: 8                  # number of circles
  radius: [0.03, 0.12]        # m, circle radius or [min, max]
  rectangles: 12              # number of rectangles
  side: [0.05, 0.30]          # m, each side drawn independently from [min, max]
  yaw: [0.0, 3.141592653589793]  # rad, yaw or [min, max]
  min_gap: 0.09               # m, edge-to-edge gap between any two obstacles (exact for rectangles)
  wall_gap: 0.15              # m
  goal_clearance: 0.15        # m
