# T4: the fourth training layout (paper Fig. 3d, phase 4): 20 circles of radius 2.5 cm "placed at
# 9 cm intervals" (edge to edge: a 7 cm robot passes with 1 cm each side).
# Reconstruction choices:
# - a 5 x 5 square lattice (pitch 14 cm) centred on the goal, minus the five circles that would
#   block the goal region (the centre and its four direct neighbours): 25 - 5 = 20 circles, so the
#   robot must pass a 9 cm gap of the outer ring from any direction to reach the goal;
# - the lattice fills region [0.695, 1.305]^2 (exactly 5 pitches wide).
name: T4
obstacles:
- {type: circle, x: 0.72, y: 0.72, radius: 0.025}
- {type: circle, x: 0.86, y: 0.72, radius: 0.025}
- {type: circle, x: 1.0, y: 0.72, radius: 0.025}
- {type: circle, x: 1.14, y: 0.72, radius: 0.025}
- {type: circle, x: 1.28, y: 0.72, radius: 0.025}
- {type: circle, x: 0.72, y: 0.86, radius: 0.025}
- {type: circle, x: 0.86, y: 0.86, radius: 0.025}
- {type: circle, x: 1.14, y: 0.86, radius: 0.025}
- {type: circle, x: 1.28, y: 0.86, radius: 0.025}
- {type: circle, x: 0.72, y: 1.0, radius: 0.025}
- {type: circle, x: 1.28, y: 1.0, radius: 0.025}
- {type: circle, x: 0.72, y: 1.14, radius: 0.025}
- {type: circle, x: 0.86, y: 1.14, radius: 0.025}
- {type: circle, x: 1.14, y: 1.14, radius: 0.025}
- {type: circle, x: 1.28, y: 1.14, radius: 0.025}
- {type: circle, x: 0.72, y: 1.28, radius: 0.025}
- {type: circle, x: 0.86, y: 1.28, radius: 0.025}
- {type: circle, x: 1.0, y: 1.28, radius: 0.025}
- {type: circle, x: 1.14, y: 1.28, radius: 0.025}
- {type: circle, x: 1.28, y: 1.28, radius: 0.025}
min_gap: 0.09
source:
  generator:
    kind: grid
    seed: 0
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    radius: 0.025
    gap: 0.09
    region: [0.695, 0.695, 1.305, 1.305]
    stagger: false
    exclude: []
  rows: 5
  cols: 5
  removed_near_goal_or_starts: 5
  removed_excluded: 0
