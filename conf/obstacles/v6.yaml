# V6: validation layout (paper Fig. 4f): circles of radius 2.5 cm on a square grid, 9 cm between
# neighbouring edges "equally spaced in all directions". V4-V6 vary the gap (15, 12, 9 cm).
# Reconstruction choices:
# - the grid fills the central 1.5 m square [0.25, 1.75]^2 (as many columns and rows as fit,
#   centred), so it stands between every validation start (the square 10 cm from the walls) and
#   the goal: a robot driving straight from a start to the goal would hit a circle from most starts
#   (tests/test_layout_paper.py measures it);
# - the circles that would block the goal region (edges closer than 15 cm to the goal) are left
#   out; the robot has to thread the gaps to the clearing at the centre.
name: V6
obstacles:
- {type: circle, x: 0.3, y: 0.3, radius: 0.025}
- {type: circle, x: 0.44, y: 0.3, radius: 0.025}
- {type: circle, x: 0.58, y: 0.3, radius: 0.025}
- {type: circle, x: 0.72, y: 0.3, radius: 0.025}
- {type: circle, x: 0.86, y: 0.3, radius: 0.025}
- {type: circle, x: 1.0, y: 0.3, radius: 0.025}
- {type: circle, x: 1.14, y: 0.3, radius: 0.025}
- {type: circle, x: 1.28, y: 0.3, radius: 0.025}
- {type: circle, x: 1.42, y: 0.3, radius: 0.025}
- {type: circle, x: 1.56, y: 0.3, radius: 0.025}
- {type: circle, x: 1.7, y: 0.3, radius: 0.025}
- {type: circle, x: 0.3, y: 0.44, radius: 0.025}
- {type: circle, x: 0.44, y: 0.44, radius: 0.025}
- {type: circle, x: 0.58, y: 0.44, radius: 0.025}
- {type: circle, x: 0.72, y: 0.44, radius: 0.025}
- {type: circle, x: 0.86, y: 0.44, radius: 0.025}
- {type: circle, x: 1.0, y: 0.44, radius: 0.025}
- {type: circle, x: 1.14, y: 0.44, radius: 0.025}
- {type: circle, x: 1.28, y: 0.44, radius: 0.025}
- {type: circle, x: 1.42, y: 0.44, radius: 0.025}
- {type: circle, x: 1.56, y: 0.44, radius: 0.025}
- {type: circle, x: 1.7, y: 0.44, radius: 0.025}
- {type: circle, x: 0.3, y: 0.58, radius: 0.025}
- {type: circle, x: 0.44, y: 0.58, radius: 0.025}
- {type: circle, x: 0.58, y: 0.58, radius: 0.025}
- {type: circle, x: 0.72, y: 0.58, radius: 0.025}
- {type: circle, x: 0.86, y: 0.58, radius: 0.025}
- {type: circle, x: 1.0, y: 0.58, radius: 0.025}
- {type: circle, x: 1.14, y: 0.58, radius: 0.025}
- {type: circle, x: 1.28, y: 0.58, radius: 0.025}
- {type: circle, x: 1.42, y: 0.58, radius: 0.025}
- {type: circle, x: 1.56, y: 0.58, radius: 0.025}
- {type: circle, x: 1.7, y: 0.58, radius: 0.025}
- {type: circle, x: 0.3, y: 0.72, radius: 0.025}
- {type: circle, x: 0.44, y: 0.72, radius: 0.025}
- {type: circle, x: 0.58, y: 0.72, radius: 0.025}
- {type: circle, x: 0.72, y: 0.72, radius: 0.025}
- {type: circle, x: 0.86, y: 0.72, radius: 0.025}
- {type: circle, x: 1.0, y: 0.72, radius: 0.025}
- {type: circle, x: 1.14, y: 0.72, radius: 0.025}
- {type: circle, x: 1.28, y: 0.72, radius: 0.025}
- {type: circle, x: 1.42, y: 0.72, radius: 0.025}
- {type: circle, x: 1.56, y: 0.72, radius: 0.025}
- {type: circle, x: 1.7, y: 0.72, radius: 0.025}
- {type: circle, x: 0.3, y: 0.86, radius: 0.025}
- {type: circle, x: 0.44, y: 0.86, radius: 0.025}
- {type: circle, x: 0.58, y: 0.86, radius: 0.025}
- {type: circle, x: 0.72, y: 0.86, radius: 0.025}
- {type: circle, x: 0.86, y: 0.86, radius: 0.025}
- {type: circle, x: 1.14, y: 0.86, radius: 0.025}
- {type: circle, x: 1.28, y: 0.86, radius: 0.025}
- {type: circle, x: 1.42, y: 0.86, radius: 0.025}
- {type: circle, x: 1.56, y: 0.86, radius: 0.025}
- {type: circle, x: 1.7, y: 0.86, radius: 0.025}
- {type: circle, x: 0.3, y: 1.0, radius: 0.025}
- {type: circle, x: 0.44, y: 1.0, radius: 0.025}
- {type: circle, x: 0.58, y: 1.0, radius: 0.025}
- {type: circle, x: 0.72, y: 1.0, radius: 0.025}
- {type: circle, x: 1.28, y: 1.0, radius: 0.025}
- {type: circle, x: 1.42, y: 1.0, radius: 0.025}
- {type: circle, x: 1.56, y: 1.0, radius: 0.025}
- {type: circle, x: 1.7, y: 1.0, radius: 0.025}
- {type: circle, x: 0.3, y: 1.14, radius: 0.025}
- {type: circle, x: 0.44, y: 1.14, radius: 0.025}
- {type: circle, x: 0.58, y: 1.14, radius: 0.025}
- {type: circle, x: 0.72, y: 1.14, radius: 0.025}
- {type: circle, x: 0.86, y: 1.14, radius: 0.025}
- {type: circle, x: 1.14, y: 1.14, radius: 0.025}
- {type: circle, x: 1.28, y: 1.14, radius: 0.025}
- {type: circle, x: 1.42, y: 1.14, radius: 0.025}
- {type: circle, x: 1.56, y: 1.14, radius: 0.025}
- {type: circle, x: 1.7, y: 1.14, radius: 0.025}
- {type: circle, x: 0.3, y: 1.28, radius: 0.025}
- {type: circle, x: 0.44, y: 1.28, radius: 0.025}
- {type: circle, x: 0.58, y: 1.28, radius: 0.025}
- {type: circle, x: 0.72, y: 1.28, radius: 0.025}
- {type: circle, x: 0.86, y: 1.28, radius: 0.025}
- {type: circle, x: 1.0, y: 1.28, radius: 0.025}
- {type: circle, x: 1.14, y: 1.28, radius: 0.025}
- {type: circle, x: 1.28, y: 1.28, radius: 0.025}
- {type: circle, x: 1.42, y: 1.28, radius: 0.025}
- {type: circle, x: 1.56, y: 1.28, radius: 0.025}
- {type: circle, x: 1.7, y: 1.28, radius: 0.025}
- {type: circle, x: 0.3, y: 1.42, radius: 0.025}
- {type: circle, x: 0.44, y: 1.42, radius: 0.025}
- {type: circle, x: 0.58, y: 1.42, radius: 0.025}
- {type: circle, x: 0.72, y: 1.42, radius: 0.025}
- {type: circle, x: 0.86, y: 1.42, radius: 0.025}
- {type: circle, x: 1.0, y: 1.42, radius: 0.025}
- {type: circle, x: 1.14, y: 1.42, radius: 0.025}
- {type: circle, x: 1.28, y: 1.42, radius: 0.025}
- {type: circle, x: 1.42, y: 1.42, radius: 0.025}
- {type: circle, x: 1.56, y: 1.42, radius: 0.025}
- {type: circle, x: 1.7, y: 1.42, radius: 0.025}
- {type: circle, x: 0.3, y: 1.56, radius: 0.025}
- {type: circle, x: 0.44, y: 1.56, radius: 0.025}
- {type: circle, x: 0.58, y: 1.56, radius: 0.025}
- {type: circle, x: 0.72, y: 1.56, radius: 0.025}
- {type: circle, x: 0.86, y: 1.56, radius: 0.025}
- {type: circle, x: 1.0, y: 1.56, radius: 0.025}
- {type: circle, x: 1.14, y: 1.56, radius: 0.025}
- {type: circle, x: 1.28, y: 1.56, radius: 0.025}
- {type: circle, x: 1.42, y: 1.56, radius: 0.025}
- {type: circle, x: 1.56, y: 1.56, radius: 0.025}
- {type: circle, x: 1.7, y: 1.56, radius: 0.025}
- {type: circle, x: 0.3, y: 1.7, radius: 0.025}
- {type: circle, x: 0.44, y: 1.7, radius: 0.025}
- {type: circle, x: 0.58, y: 1.7, radius: 0.025}
- {type: circle, x: 0.72, y: 1.7, radius: 0.025}
- {type: circle, x: 0.86, y: 1.7, radius: 0.025}
- {type: circle, x: 1.0, y: 1.7, radius: 0.025}
- {type: circle, x: 1.14, y: 1.7, radius: 0.025}
- {type: circle, x: 1.28, y: 1.7, radius: 0.025}
- {type: circle, x: 1.42, y: 1.7, radius: 0.025}
- {type: circle, x: 1.56, y: 1.7, radius: 0.025}
- {type: circle, x: 1.7, y: 1.7, radius: 0.025}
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
    region: [0.25, 0.25, 1.75, 1.75]
    stagger: false
    exclude: []
  rows: 11
  cols: 11
  removed_near_goal_or_starts: 5
  removed_excluded: 0
