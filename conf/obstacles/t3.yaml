# T3: the third training layout (paper Fig. 3c, phase 3): T2 plus four circles of radius 4.5 cm;
# "the distance between these obstacles is at least 13 cm".
# Reconstruction choices:
# - T2's four circles kept as they are (listed first), the four new ones drawn at random
#   (scattered generator with base t2, seed 3) in the same central square [0.3, 1.7]^2;
# - read "these obstacles" as all eight: every pair keeps >= 13 cm (T2's own pairs keep >= 35 cm);
# - obstacle edges keep 15 cm from the goal.
name: T3
obstacles:
- {type: circle, x: 0.7139, y: 0.7209, radius: 0.1}
- {type: circle, x: 1.5136, y: 1.0261, radius: 0.074}
- {type: circle, x: 0.8877, y: 1.6369, radius: 0.05}
- {type: circle, x: 1.3576, y: 0.5605, radius: 0.045}
- {type: circle, x: 0.4572, y: 0.5907, radius: 0.045}
- {type: circle, x: 1.6292, y: 1.2763, radius: 0.045}
- {type: circle, x: 0.6295, y: 0.37, radius: 0.045}
- {type: circle, x: 1.2528, y: 1.0625, radius: 0.045}
min_gap: 0.13
source:
  generator:
    kind: scattered
    seed: 3
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.13
    wall_gap: 0.0
    region: [0.3, 0.3, 1.7, 1.7]
    max_attempts: 20000
    radii: [0.045, 0.045, 0.045, 0.045]
    base: t2
  attempts: 4
