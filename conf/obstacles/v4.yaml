# V4: validation layout (paper Fig. 4d): circles of radius 2.5 cm on a square grid, 15 cm between
# neighbouring edges "equally spaced in all directions". V4-V6 vary the gap (15, 12, 9 cm).
# Reconstruction choices:
# - the grid fills the central 1.5 m square [0.25, 1.75]^2 (as many columns and rows as fit,
#   centred), so it stands between every validation start (the square 10 cm from the walls) and
#   the goal: a robot driving straight from a start to the goal would hit a circle from most starts
#   (tests/test_layout_paper.py measures it);
# - the circles that would block the goal region (edges closer than 15 cm to the goal) are left
#   out; the robot has to thread the gaps to the clearing at the centre.
name: V4
obstacles:
- {type: circle, x: 0.3, y: 0.3, radius: 0.025}
- {type: circle, x: 0.5, y: 0.3, radius: 0.025}
- {type: circle, x: 0.7, y: 0.3, radius: 0.025}
- {type: circle, x: 0.9, y: 0.3, radius: 0.025}
- {type: circle, x: 1.1, y: 0.3, radius: 0.025}
- {type: circle, x: 1.3, y: 0.3, radius: 0.025}
- {type: circle, x: 1.5, y: 0.3, radius: 0.025}
- {type: circle, x: 1.7, y: 0.3, radius: 0.025}
- {type: circle, x: 0.3, y: 0.5, radius: 0.025}
- {type: circle, x: 0.5, y: 0.5, radius: 0.025}
- {type: circle, x: 0.7, y: 0.5, radius: 0.025}
- {type: circle, x: 0.9, y: 0.5, radius: 0.025}
- {type: circle, x: 1.1, y: 0.5, radius: 0.025}
- {type: circle, x: 1.3, y: 0.5, radius: 0.025}
- {type: circle, x: 1.5, y: 0.5, radius: 0.025}
- {type: circle, x: 1.7, y: 0.5, radius: 0.025}
- {type: circle, x: 0.3, y: 0.7, radius: 0.025}
- {type: circle, x: 0.5, y: 0.7, radius: 0.025}
- {type: circle, x: 0.7, y: 0.7, radius: 0.025}
- {type: circle, x: 0.9, y: 0.7, radius: 0.025}
- {type: circle, x: 1.1, y: 0.7, radius: 0.025}
- {type: circle, x: 1.3, y: 0.7, radius: 0.025}
- {type: circle, x: 1.5, y: 0.7, radius: 0.025}
- {type: circle, x: 1.7, y: 0.7, radius: 0.025}
- {type: circle, x: 0.3, y: 0.9, radius: 0.025}
- {type: circle, x: 0.5, y: 0.9, radius: 0.025}
- {type: circle, x: 0.7, y: 0.9, radius: 0.025}
- {type: circle, x: 1.3, y: 0.9, radius: 0.025}
- {type: circle, x: 1.5, y: 0.9, radius: 0.025}
- {type: circle, x: 1.7, y: 0.9, radius: 0.025}
- {type: circle, x: 0.3, y: 1.1, radius: 0.025}
- {type: circle, x: 0.5, y: 1.1, radius: 0.025}
- {type: circle, x: 0.7, y: 1.1, radius: 0.025}
- {type: circle, x: 1.3, y: 1.1, radius: 0.025}
- {type: circle, x: 1.5, y: 1.1, radius: 0.025}
- {type: circle, x: 1.7, y: 1.1, radius: 0.025}
- {type: circle, x: 0.3, y: 1.3, radius: 0.025}
- {type: circle, x: 0.5, y: 1.3, radius: 0.025}
- {type: circle, x: 0.7, y: 1.3, radius: 0.025}
- {type: circle, x: 0.9, y: 1.3, radius: 0.025}
- {type: circle, x: 1.1, y: 1.3, radius: 0.025}
- {type: circle, x: 1.3, y: 1.3, radius: 0.025}
- {type: circle, x: 1.5, y: 1.3, radius: 0.025}
- {type: circle, x: 1.7, y: 1.3, radius: 0.025}
- {type: circle, x: 0.3, y: 1.5, radius: 0.025}
- {type: circle, x: 0.5, y: 1.5, radius: 0.025}
- {type: circle, x: 0.7, y: 1.5, radius: 0.025}
- {type: circle, x: 0.9, y: 1.5, radius: 0.025}
- {type: circle, x: 1.1, y: 1.5, radius: 0.025}
- {type: circle, x: 1.3, y: 1.5, radius: 0.025}
- {type: circle, x: 1.5, y: 1.5, radius: 0.025}
- {type: circle, x: 1.7, y: 1.5, radius: 0.025}
- {type: circle, x: 0.3, y: 1.7, radius: 0.025}
- {type: circle, x: 0.5, y: 1.7, radius: 0.025}
- {type: circle, x: 0.7, y: 1.7, radius: 0.025}
- {type: circle, x: 0.9, y: 1.7, radius: 0.025}
- {type: circle, x: 1.1, y: 1.7, radius: 0.025}
- {type: circle, x: 1.3, y: 1.7, radius: 0.025}
- {type: circle, x: 1.5, y: 1.7, radius: 0.025}
- {type: circle, x: 1.7, y: 1.7, radius: 0.025}
min_gap: 0.15
source:
  generator:
    kind: grid
    seed: 0
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    radius: 0.025
    gap: 0.15
    region: [0.25, 0.25, 1.75, 1.75]
    stagger: false
    exclude: []
  rows: 8
  cols: 8
  removed_near_goal_or_starts: 4
  removed_excluded: 0
