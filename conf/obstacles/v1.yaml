# V1: validation layout (paper Fig. 4a): 17 circles of radius 2.5 cm, at least
# 12 cm apart (edge to edge). V1-V3 vary the number of obstacles.
# Reconstruction choices:
# - positions drawn at random (scattered generator, seed 1) over the whole arena;
# - obstacle edges keep 15 cm from the walls, so the 400 validation starts (robot discs on the
#   square 10 cm from the walls, with 5 mm clearance) are never blocked and a robot can always pass
#   between an obstacle and a wall;
# - obstacle edges keep 15 cm from the goal.
# Frozen: the yardstick of the curriculum, not a knob (regenerated from `source` only by the test).
name: V1
obstacles:
- {type: circle, x: 1.0195, y: 0.2077, radius: 0.025}
- {type: circle, x: 1.3581, y: 0.4173, radius: 0.025}
- {type: circle, x: 1.4157, y: 0.7557, radius: 0.025}
- {type: circle, x: 0.9055, y: 0.4538, radius: 0.025}
- {type: circle, x: 0.8551, y: 1.7464, radius: 0.025}
- {type: circle, x: 0.3279, y: 1.0406, radius: 0.025}
- {type: circle, x: 0.476, y: 1.214, radius: 0.025}
- {type: circle, x: 0.502, y: 1.5684, radius: 0.025}
- {type: circle, x: 1.3066, y: 1.5177, radius: 0.025}
- {type: circle, x: 0.6116, y: 0.3589, radius: 0.025}
- {type: circle, x: 1.2404, y: 1.7866, radius: 0.025}
- {type: circle, x: 0.9872, y: 1.546, radius: 0.025}
- {type: circle, x: 1.2005, y: 0.3, radius: 0.025}
- {type: circle, x: 1.1269, y: 0.6408, radius: 0.025}
- {type: circle, x: 0.2677, y: 1.3979, radius: 0.025}
- {type: circle, x: 1.7339, y: 0.8521, radius: 0.025}
- {type: circle, x: 1.7436, y: 1.5936, radius: 0.025}
min_gap: 0.12
source:
  generator:
    kind: scattered
    seed: 1
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.12
    wall_gap: 0.15
    max_attempts: 20000
    count: 17
    radius: [0.025, 0.025]
  attempts: 21
