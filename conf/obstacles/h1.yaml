# H1: held-out test layout: 34 circles r = 2.5 cm, gaps >= 12 cm (between V2's 29 and V3's 40),
#   from the scattered generator with seed 101, which no validation layout uses.
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H1
obstacles:
- {type: circle, x: 1.7318, y: 1.061, radius: 0.025}
- {type: circle, x: 0.7725, y: 1.3781, radius: 0.025}
- {type: circle, x: 0.7527, y: 1.7427, radius: 0.025}
- {type: circle, x: 1.155, y: 0.4526, radius: 0.025}
- {type: circle, x: 1.4351, y: 1.4221, radius: 0.025}
- {type: circle, x: 0.2137, y: 0.5151, radius: 0.025}
- {type: circle, x: 0.5122, y: 1.4981, radius: 0.025}
- {type: circle, x: 0.2372, y: 1.276, radius: 0.025}
- {type: circle, x: 1.3606, y: 0.871, radius: 0.025}
- {type: circle, x: 1.6828, y: 1.3947, radius: 0.025}
- {type: circle, x: 0.339, y: 0.8242, radius: 0.025}
- {type: circle, x: 0.8569, y: 0.7301, radius: 0.025}
- {type: circle, x: 0.935, y: 1.6064, radius: 0.025}
- {type: circle, x: 0.5094, y: 0.4494, radius: 0.025}
- {type: circle, x: 0.4786, y: 0.2705, radius: 0.025}
- {type: circle, x: 1.2469, y: 1.1686, radius: 0.025}
- {type: circle, x: 1.5378, y: 1.0387, radius: 0.025}
- {type: circle, x: 1.535, y: 1.2704, radius: 0.025}
- {type: circle, x: 0.9811, y: 1.1997, radius: 0.025}
- {type: circle, x: 1.7405, y: 0.4078, radius: 0.025}
- {type: circle, x: 1.1912, y: 0.7455, radius: 0.025}
- {type: circle, x: 0.8648, y: 0.2164, radius: 0.025}
- {type: circle, x: 0.4297, y: 1.0139, radius: 0.025}
- {type: circle, x: 1.1198, y: 1.4902, radius: 0.025}
- {type: circle, x: 1.2641, y: 1.7402, radius: 0.025}
- {type: circle, x: 0.6354, y: 1.11, radius: 0.025}
- {type: circle, x: 1.4955, y: 0.3126, radius: 0.025}
- {type: circle, x: 0.2984, y: 1.5575, radius: 0.025}
- {type: circle, x: 1.5007, y: 0.6556, radius: 0.025}
- {type: circle, x: 0.2441, y: 1.7916, radius: 0.025}
- {type: circle, x: 1.7311, y: 1.8152, radius: 0.025}
- {type: circle, x: 1.7004, y: 0.2234, radius: 0.025}
- {type: circle, x: 0.5416, y: 1.7853, radius: 0.025}
- {type: circle, x: 0.9703, y: 1.3885, radius: 0.025}
min_gap: 0.12
source:
  generator:
    kind: scattered
    seed: 101
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.12
    wall_gap: 0.15
    max_attempts: 20000
    count: 34
    radius: [0.025, 0.025]
  attempts: 73
