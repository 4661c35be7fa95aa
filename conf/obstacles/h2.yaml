# H2: held-out test layout: a staggered (hexagonal) grid of r = 3 cm circles with 10 cm gaps
#   (V4-V6 are square grids of 2.5 cm circles), from the grid generator.
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H2
obstacles:
- {type: circle, x: 0.32, y: 0.307, radius: 0.03}
- {type: circle, x: 0.48, y: 0.307, radius: 0.03}
- {type: circle, x: 0.64, y: 0.307, radius: 0.03}
- {type: circle, x: 0.8, y: 0.307, radius: 0.03}
- {type: circle, x: 0.96, y: 0.307, radius: 0.03}
- {type: circle, x: 1.12, y: 0.307, radius: 0.03}
- {type: circle, x: 1.28, y: 0.307, radius: 0.03}
- {type: circle, x: 1.44, y: 0.307, radius: 0.03}
- {type: circle, x: 1.6, y: 0.307, radius: 0.03}
- {type: circle, x: 0.4, y: 0.4456, radius: 0.03}
- {type: circle, x: 0.56, y: 0.4456, radius: 0.03}
- {type: circle, x: 0.72, y: 0.4456, radius: 0.03}
- {type: circle, x: 0.88, y: 0.4456, radius: 0.03}
- {type: circle, x: 1.04, y: 0.4456, radius: 0.03}
- {type: circle, x: 1.2, y: 0.4456, radius: 0.03}
- {type: circle, x: 1.36, y: 0.4456, radius: 0.03}
- {type: circle, x: 1.52, y: 0.4456, radius: 0.03}
- {type: circle, x: 1.68, y: 0.4456, radius: 0.03}
- {type: circle, x: 0.32, y: 0.5842, radius: 0.03}
- {type: circle, x: 0.48, y: 0.5842, radius: 0.03}
- {type: circle, x: 0.64, y: 0.5842, radius: 0.03}
- {type: circle, x: 0.8, y: 0.5842, radius: 0.03}
- {type: circle, x: 0.96, y: 0.5842, radius: 0.03}
- {type: circle, x: 1.12, y: 0.5842, radius: 0.03}
- {type: circle, x: 1.28, y: 0.5842, radius: 0.03}
- {type: circle, x: 1.44, y: 0.5842, radius: 0.03}
- {type: circle, x: 1.6, y: 0.5842, radius: 0.03}
- {type: circle, x: 0.4, y: 0.7228, radius: 0.03}
- {type: circle, x: 0.56, y: 0.7228, radius: 0.03}
- {type: circle, x: 0.72, y: 0.7228, radius: 0.03}
- {type: circle, x: 0.88, y: 0.7228, radius: 0.03}
- {type: circle, x: 1.04, y: 0.7228, radius: 0.03}
- {type: circle, x: 1.2, y: 0.7228, radius: 0.03}
- {type: circle, x: 1.36, y: 0.7228, radius: 0.03}
- {type: circle, x: 1.52, y: 0.7228, radius: 0.03}
- {type: circle, x: 1.68, y: 0.7228, radius: 0.03}
- {type: circle, x: 0.32, y: 0.8614, radius: 0.03}
- {type: circle, x: 0.48, y: 0.8614, radius: 0.03}
- {type: circle, x: 0.64, y: 0.8614, radius: 0.03}
- {type: circle, x: 0.8, y: 0.8614, radius: 0.03}
- {type: circle, x: 1.12, y: 0.8614, radius: 0.03}
- {type: circle, x: 1.28, y: 0.8614, radius: 0.03}
- {type: circle, x: 1.44, y: 0.8614, radius: 0.03}
- {type: circle, x: 1.6, y: 0.8614, radius: 0.03}
- {type: circle, x: 0.4, y: 1.0, radius: 0.03}
- {type: circle, x: 0.56, y: 1.0, radius: 0.03}
- {type: circle, x: 0.72, y: 1.0, radius: 0.03}
- {type: circle, x: 1.2, y: 1.0, radius: 0.03}
- {type: circle, x: 1.36, y: 1.0, radius: 0.03}
- {type: circle, x: 1.52, y: 1.0, radius: 0.03}
- {type: circle, x: 1.68, y: 1.0, radius: 0.03}
- {type: circle, x: 0.32, y: 1.1386, radius: 0.03}
- {type: circle, x: 0.48, y: 1.1386, radius: 0.03}
- {type: circle, x: 0.64, y: 1.1386, radius: 0.03}
- {type: circle, x: 0.8, y: 1.1386, radius: 0.03}
- {type: circle, x: 1.12, y: 1.1386, radius: 0.03}
- {type: circle, x: 1.28, y: 1.1386, radius: 0.03}
- {type: circle, x: 1.44, y: 1.1386, radius: 0.03}
- {type: circle, x: 1.6, y: 1.1386, radius: 0.03}
- {type: circle, x: 0.4, y: 1.2772, radius: 0.03}
- {type: circle, x: 0.56, y: 1.2772, radius: 0.03}
- {type: circle, x: 0.72, y: 1.2772, radius: 0.03}
- {type: circle, x: 0.88, y: 1.2772, radius: 0.03}
- {type: circle, x: 1.04, y: 1.2772, radius: 0.03}
- {type: circle, x: 1.2, y: 1.2772, radius: 0.03}
- {type: circle, x: 1.36, y: 1.2772, radius: 0.03}
- {type: circle, x: 1.52, y: 1.2772, radius: 0.03}
- {type: circle, x: 1.68, y: 1.2772, radius: 0.03}
- {type: circle, x: 0.32, y: 1.4158, radius: 0.03}
- {type: circle, x: 0.48, y: 1.4158, radius: 0.03}
- {type: circle, x: 0.64, y: 1.4158, radius: 0.03}
- {type: circle, x: 0.8, y: 1.4158, radius: 0.03}
- {type: circle, x: 0.96, y: 1.4158, radius: 0.03}
- {type: circle, x: 1.12, y: 1.4158, radius: 0.03}
- {type: circle, x: 1.28, y: 1.4158, radius: 0.03}
- {type: circle, x: 1.44, y: 1.4158, radius: 0.03}
- {type: circle, x: 1.6, y: 1.4158, radius: 0.03}
- {type: circle, x: 0.4, y: 1.5544, radius: 0.03}
- {type: circle, x: 0.56, y: 1.5544, radius: 0.03}
- {type: circle, x: 0.72, y: 1.5544, radius: 0.03}
- {type: circle, x: 0.88, y: 1.5544, radius: 0.03}
- {type: circle, x: 1.04, y: 1.5544, radius: 0.03}
- {type: circle, x: 1.2, y: 1.5544, radius: 0.03}
- {type: circle, x: 1.36, y: 1.5544, radius: 0.03}
- {type: circle, x: 1.52, y: 1.5544, radius: 0.03}
- {type: circle, x: 1.68, y: 1.5544, radius: 0.03}
- {type: circle, x: 0.32, y: 1.693, radius: 0.03}
- {type: circle, x: 0.48, y: 1.693, radius: 0.03}
- {type: circle, x: 0.64, y: 1.693, radius: 0.03}
- {type: circle, x: 0.8, y: 1.693, radius: 0.03}
- {type: circle, x: 0.96, y: 1.693, radius: 0.03}
- {type: circle, x: 1.12, y: 1.693, radius: 0.03}
- {type: circle, x: 1.28, y: 1.693, radius: 0.03}
- {type: circle, x: 1.44, y: 1.693, radius: 0.03}
- {type: circle, x: 1.6, y: 1.693, radius: 0.03}
min_gap: 0.1
source:
  generator:
    kind: grid
    seed: 102
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    radius: 0.03
    gap: 0.1
    region: [0.25, 0.25, 1.75, 1.75]
    stagger: true
    exclude: []
  rows: 11
  cols: 9
  removed_near_goal_or_starts: 4
  removed_excluded: 0
