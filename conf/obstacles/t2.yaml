# T2: the second training layout (paper Fig. 3b, phase 2): four circles of radius 4.5, 5, 7.4 and
# 10 cm, at least 35 cm apart (edge to edge).
# Reconstruction choices (the figure is not in the text):
# - positions drawn at random (scattered generator, seed 2) inside the central 1.4 m square
#   [0.3, 1.7]^2, so the obstacles stand between random starts and the goal rather than in corners;
# - obstacle edges keep 15 cm from the goal (goal_radius 10 cm + robot radius 3.5 cm + 1.5 cm).
name: T2
obstacles:
- {type: circle, x: 0.7139, y: 0.7209, radius: 0.1}
- {type: circle, x: 1.5136, y: 1.0261, radius: 0.074}
- {type: circle, x: 0.8877, y: 1.6369, radius: 0.05}
- {type: circle, x: 1.3576, y: 0.5605, radius: 0.045}
min_gap: 0.35
source:
  generator:
    kind: scattered
    seed: 2
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.35
    wall_gap: 0.0
    region: [0.3, 0.3, 1.7, 1.7]
    max_attempts: 20000
    radii: [0.1, 0.074, 0.05, 0.045]
  attempts: 7
