# V3: validation layout (paper Fig. 4c): 40 circles of radius 2.5 cm, at least
# 12 cm apart (edge to edge). V1-V3 vary the number of obstacles.
# Reconstruction choices:
# - positions drawn at random (scattered generator, seed 3) over the whole arena;
# - obstacle edges keep 15 cm from the walls, so the 400 validation starts (robot discs on the
#   square 10 cm from the walls, with 5 mm clearance) are never blocked and a robot can always pass
#   between an obstacle and a wall;
# - obstacle edges keep 15 cm from the goal.
# Frozen: the yardstick of the curriculum, not a knob (regenerated from `source` only by the test).
name: V3
obstacles:
- {type: circle, x: 0.3163, y: 0.4845, radius: 0.025}
- {type: circle, x: 1.7926, y: 1.348, radius: 0.025}
- {type: circle, x: 0.5333, y: 0.2065, radius: 0.025}
- {type: circle, x: 1.3184, y: 1.0788, radius: 0.025}
- {type: circle, x: 1.5668, y: 0.2868, radius: 0.025}
- {type: circle, x: 0.9142, y: 0.1911, radius: 0.025}
- {type: circle, x: 0.5844, y: 1.1904, radius: 0.025}
- {type: circle, x: 1.5666, y: 0.4931, radius: 0.025}
- {type: circle, x: 1.4223, y: 0.1764, radius: 0.025}
- {type: circle, x: 0.1777, y: 0.9517, radius: 0.025}
- {type: circle, x: 1.3326, y: 0.6861, radius: 0.025}
- {type: circle, x: 0.1953, y: 1.79, radius: 0.025}
- {type: circle, x: 0.5492, y: 0.8927, radius: 0.025}
- {type: circle, x: 1.7264, y: 0.9059, radius: 0.025}
- {type: circle, x: 0.7931, y: 1.6707, radius: 0.025}
- {type: circle, x: 1.5526, y: 1.642, radius: 0.025}
- {type: circle, x: 0.5342, y: 1.6954, radius: 0.025}
- {type: circle, x: 0.7275, y: 0.9288, radius: 0.025}
- {type: circle, x: 1.3513, y: 1.2575, radius: 0.025}
- {type: circle, x: 1.0591, y: 0.3886, radius: 0.025}
- {type: circle, x: 1.6671, y: 0.6731, radius: 0.025}
- {type: circle, x: 0.8119, y: 1.4162, radius: 0.025}
- {type: circle, x: 0.3129, y: 1.2159, radius: 0.025}
- {type: circle, x: 1.2058, y: 1.3819, radius: 0.025}
- {type: circle, x: 0.9036, y: 0.8167, radius: 0.025}
- {type: circle, x: 0.4603, y: 0.3788, radius: 0.025}
- {type: circle, x: 1.3748, y: 1.7661, radius: 0.025}
- {type: circle, x: 1.1189, y: 0.6817, radius: 0.025}
- {type: circle, x: 0.5957, y: 0.4816, radius: 0.025}
- {type: circle, x: 1.5584, y: 1.3877, radius: 0.025}
- {type: circle, x: 1.2514, y: 1.55, radius: 0.025}
- {type: circle, x: 0.4437, y: 1.4979, radius: 0.025}
- {type: circle, x: 0.3255, y: 0.8226, radius: 0.025}
- {type: circle, x: 1.3872, y: 0.8623, radius: 0.025}
- {type: circle, x: 0.2745, y: 0.233, radius: 0.025}
- {type: circle, x: 1.2249, y: 0.3504, radius: 0.025}
- {type: circle, x: 1.8111, y: 1.5347, radius: 0.025}
- {type: circle, x: 0.8769, y: 0.4239, radius: 0.025}
- {type: circle, x: 0.6276, y: 0.7397, radius: 0.025}
- {type: circle, x: 0.9781, y: 1.6142, radius: 0.025}
min_gap: 0.12
source:
  generator:
    kind: scattered
    seed: 3
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.12
    wall_gap: 0.15
    max_attempts: 20000
    count: 40
    radius: [0.025, 0.025]
  attempts: 101
