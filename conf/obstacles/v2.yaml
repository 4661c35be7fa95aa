# V2: validation layout (paper Fig. 4b): 29 circles of radius 2.5 cm, at least
# 12 cm apart (edge to edge). V1-V3 vary the number of obstacles.
# Reconstruction choices:
# - positions drawn at random (scattered generator, seed 2) over the whole arena;
# - obstacle edges keep 15 cm from the walls, so the 400 validation starts (robot discs on the
#   square 10 cm from the walls, with 5 mm clearance) are never blocked and a robot can always pass
#   between an obstacle and a wall;
# - obstacle edges keep 15 cm from the goal.
# Frozen: the yardstick of the curriculum, not a knob (regenerated from `source` only by the test).
name: V2
obstacles:
- {type: circle, x: 0.6067, y: 0.6162, radius: 0.025}
- {type: circle, x: 1.6769, y: 1.0344, radius: 0.025}
- {type: circle, x: 0.8574, y: 1.8084, radius: 0.025}
- {type: circle, x: 0.6604, y: 1.5182, radius: 0.025}
- {type: circle, x: 1.2651, y: 0.8815, radius: 0.025}
- {type: circle, x: 0.3329, y: 1.7147, radius: 0.025}
- {type: circle, x: 1.416, y: 0.5725, radius: 0.025}
- {type: circle, x: 1.1444, y: 0.2572, radius: 0.025}
- {type: circle, x: 1.6577, y: 1.6321, radius: 0.025}
- {type: circle, x: 0.3052, y: 1.2673, radius: 0.025}
- {type: circle, x: 0.433, y: 0.5987, radius: 0.025}
- {type: circle, x: 0.8935, y: 0.8253, radius: 0.025}
- {type: circle, x: 1.4438, y: 1.1027, radius: 0.025}
- {type: circle, x: 0.7004, y: 0.3905, radius: 0.025}
- {type: circle, x: 0.6596, y: 1.231, radius: 0.025}
- {type: circle, x: 1.7747, y: 0.8723, radius: 0.025}
- {type: circle, x: 0.8084, y: 0.6187, radius: 0.025}
- {type: circle, x: 1.6862, y: 1.4346, radius: 0.025}
- {type: circle, x: 1.3624, y: 1.7556, radius: 0.025}
- {type: circle, x: 1.275, y: 1.2274, radius: 0.025}
- {type: circle, x: 0.5552, y: 0.2029, radius: 0.025}
- {type: circle, x: 1.3942, y: 0.2229, radius: 0.025}
- {type: circle, x: 0.6769, y: 1.0005, radius: 0.025}
- {type: circle, x: 1.2232, y: 1.5402, radius: 0.025}
- {type: circle, x: 1.1364, y: 1.3688, radius: 0.025}
- {type: circle, x: 1.0827, y: 1.7065, radius: 0.025}
- {type: circle, x: 0.2097, y: 0.52, radius: 0.025}
- {type: circle, x: 0.2392, y: 0.2259, radius: 0.025}
- {type: circle, x: 1.0368, y: 0.5635, radius: 0.025}
min_gap: 0.12
source:
  generator:
    kind: scattered
    seed: 2
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.12
    wall_gap: 0.15
    max_attempts: 20000
    count: 29
    radius: [0.025, 0.025]
  attempts: 56
