# V5: validation layout (paper Fig. 4e): circles of radius 2.5 cm on a square grid, 12 cm between
# neighbouring edges "equally spaced in all directions". V4-V6 vary the gap (15, 12, 9 cm).
# Reconstruction choices:
# - the grid fills the central 1.5 m square [0.25, 1.75]^2 (as many columns and rows as fit,
#   centred), so it stands between every validation start (the square 10 cm from the walls) and
#   the goal: a robot driving straight from a start to the goal would hit a circle from most starts
#   (tests/test_layout_paper.py measures it);
# - the circles that would block the goal region (edges closer than 15 cm to the goal) are left
#   out; the robot has to thread the gaps to the clearing at the centre.
name: V5
obstacles:
- {type: circle, x: 0.32, y: 0.32, radius: 0.025}
- {type: circle, x: 0.49, y: 0.32, radius: 0.025}
- {type: circle, x: 0.66, y: 0.32, radius: 0.025}
- {type: circle, x: 0.83, y: 0.32, radius: 0.025}
- {type: circle, x: 1.0, y: 0.32, radius: 0.025}
- {type: circle, x: 1.17, y: 0.32, radius: 0.025}
- {type: circle, x: 1.34, y: 0.32, radius: 0.025}
- {type: circle, x: 1.51, y: 0.32, radius: 0.025}
- {type: circle, x: 1.68, y: 0.32, radius: 0.025}
- {type: circle, x: 0.32, y: 0.49, radius: 0.025}
- {type: circle, x: 0.49, y: 0.49, radius: 0.025}
- {type: circle, x: 0.66, y: 0.49, radius: 0.025}
- {type: circle, x: 0.83, y: 0.49, radius: 0.025}
- {type: circle, x: 1.0, y: 0.49, radius: 0.025}
- {type: circle, x: 1.17, y: 0.49, radius: 0.025}
- {type: circle, x: 1.34, y: 0.49, radius: 0.025}
- {type: circle, x: 1.51, y: 0.49, radius: 0.025}
- {type: circle, x: 1.68, y: 0.49, radius: 0.025}
- {type: circle, x: 0.32, y: 0.66, radius: 0.025}
- {type: circle, x: 0.49, y: 0.66, radius: 0.025}
- {type: circle, x: 0.66, y: 0.66, radius: 0.025}
- {type: circle, x: 0.83, y: 0.66, radius: 0.025}
- {type: circle, x: 1.0, y: 0.66, radius: 0.025}
- {type: circle, x: 1.17, y: 0.66, radius: 0.025}
- {type: circle, x: 1.34, y: 0.66, radius: 0.025}
- {type: circle, x: 1.51, y: 0.66, radius: 0.025}
- {type: circle, x: 1.68, y: 0.66, radius: 0.025}
- {type: circle, x: 0.32, y: 0.83, radius: 0.025}
- {type: circle, x: 0.49, y: 0.83, radius: 0.025}
- {type: circle, x: 0.66, y: 0.83, radius: 0.025}
- {type: circle, x: 0.83, y: 0.83, radius: 0.025}
- {type: circle, x: 1.17, y: 0.83, radius: 0.025}
- {type: circle, x: 1.34, y: 0.83, radius: 0.025}
- {type: circle, x: 1.51, y: 0.83, radius: 0.025}
- {type: circle, x: 1.68, y: 0.83, radius: 0.025}
- {type: circle, x: 0.32, y: 1.0, radius: 0.025}
- {type: circle, x: 0.49, y: 1.0, radius: 0.025}
- {type: circle, x: 0.66, y: 1.0, radius: 0.025}
- {type: circle, x: 1.34, y: 1.0, radius: 0.025}
- {type: circle, x: 1.51, y: 1.0, radius: 0.025}
- {type: circle, x: 1.68, y: 1.0, radius: 0.025}
- {type: circle, x: 0.32, y: 1.17, radius: 0.025}
- {type: circle, x: 0.49, y: 1.17, radius: 0.025}
- {type: circle, x: 0.66, y: 1.17, radius: 0.025}
- {type: circle, x: 0.83, y: 1.17, radius: 0.025}
- {type: circle, x: 1.17, y: 1.17, radius: 0.025}
- {type: circle, x: 1.34, y: 1.17, radius: 0.025}
- {type: circle, x: 1.51, y: 1.17, radius: 0.025}
- {type: circle, x: 1.68, y: 1.17, radius: 0.025}
- {type: circle, x: 0.32, y: 1.34, radius: 0.025}
- {type: circle, x: 0.49, y: 1.34, radius: 0.025}
- {type: circle, x: 0.66, y: 1.34, radius: 0.025}
- {type: circle, x: 0.83, y: 1.34, radius: 0.025}
- {type: circle, x: 1.0, y: 1.34, radius: 0.025}
- {type: circle, x: 1.17, y: 1.34, radius: 0.025}
- {type: circle, x: 1.34, y: 1.34, radius: 0.025}
- {type: circle, x: 1.51, y: 1.34, radius: 0.025}
- {type: circle, x: 1.68, y: 1.34, radius: 0.025}
- {type: circle, x: 0.32, y: 1.51, radius: 0.025}
- {type: circle, x: 0.49, y: 1.51, radius: 0.025}
- {type: circle, x: 0.66, y: 1.51, radius: 0.025}
- {type: circle, x: 0.83, y: 1.51, radius: 0.025}
- {type: circle, x: 1.0, y: 1.51, radius: 0.025}
- {type: circle, x: 1.17, y: 1.51, radius: 0.025}
- {type: circle, x: 1.34, y: 1.51, radius: 0.025}
- {type: circle, x: 1.51, y: 1.51, radius: 0.025}
- {type: circle, x: 1.68, y: 1.51, radius: 0.025}
- {type: circle, x: 0.32, y: 1.68, radius: 0.025}
- {type: circle, x: 0.49, y: 1.68, radius: 0.025}
- {type: circle, x: 0.66, y: 1.68, radius: 0.025}
- {type: circle, x: 0.83, y: 1.68, radius: 0.025}
- {type: circle, x: 1.0, y: 1.68, radius: 0.025}
- {type: circle, x: 1.17, y: 1.68, radius: 0.025}
- {type: circle, x: 1.34, y: 1.68, radius: 0.025}
- {type: circle, x: 1.51, y: 1.68, radius: 0.025}
- {type: circle, x: 1.68, y: 1.68, radius: 0.025}
min_gap: 0.12
source:
  generator:
    kind: grid
    seed: 0
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    radius: 0.025
    gap: 0.12
    region: [0.25, 0.25, 1.75, 1.75]
    stagger: false
    exclude: []
  rows: 9
  cols: 9
  removed_near_goal_or_starts: 5
  removed_excluded: 0
