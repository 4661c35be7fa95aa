# V7: validation layout (paper Fig. 4g): circles of radius 5 to 20 cm, at least 9 cm apart.
# Reconstruction choices:
# - 14 circles (the text gives no count), radii uniform in [5, 20] cm, placed largest first at
#   random positions (scattered generator, seed 7);
# - obstacle edges keep 15 cm from the walls (no validation start is blocked) and from the goal.
name: V7
obstacles:
- {type: circle, x: 1.0712, y: 0.5837, radius: 0.1846}
- {type: circle, x: 0.6028, y: 0.5072, radius: 0.181}
- {type: circle, x: 1.6212, y: 0.5108, radius: 0.1732}
- {type: circle, x: 0.9168, y: 1.5503, radius: 0.1696}
- {type: circle, x: 0.4354, y: 1.4391, radius: 0.1664}
- {type: circle, x: 1.5952, y: 0.9172, radius: 0.1438}
- {type: circle, x: 1.3667, y: 1.6773, radius: 0.1202}
- {type: circle, x: 0.7117, y: 1.0749, radius: 0.1168}
- {type: circle, x: 0.4323, y: 0.8626, radius: 0.0955}
- {type: circle, x: 1.4194, y: 1.3083, radius: 0.095}
- {type: circle, x: 1.757, y: 1.6615, radius: 0.0918}
- {type: circle, x: 1.7279, y: 1.3322, radius: 0.0882}
- {type: circle, x: 1.1114, y: 1.2365, radius: 0.0838}
- {type: circle, x: 1.2706, y: 0.2728, radius: 0.0508}
min_gap: 0.09
source:
  generator:
    kind: scattered
    seed: 7
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.09
    wall_gap: 0.15
    max_attempts: 20000
    count: 14
    radius: [0.05, 0.2]
  attempts: 163
