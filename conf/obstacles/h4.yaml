# H4: held-out test layout: a warehouse of vertical shelves 25 x 6 cm, 6 rows of 4 with 12 cm
#   aisles and cross-aisles (V9: horizontal 40 x 10 cm shelves, 10 cm aisles), from the warehouse
#   generator; shelves within 15 cm of the goal are left out.
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H4
obstacles:
- {type: rectangle, x: 0.55, y: 0.445, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.55, y: 0.815, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.55, y: 1.185, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.55, y: 1.555, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.73, y: 0.445, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.73, y: 0.815, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.73, y: 1.185, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.73, y: 1.555, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.91, y: 0.445, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 0.91, y: 1.555, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.09, y: 0.445, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.09, y: 1.555, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.27, y: 0.445, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.27, y: 0.815, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.27, y: 1.185, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.27, y: 1.555, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.45, y: 0.445, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.45, y: 0.815, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.45, y: 1.185, width: 0.06, height: 0.25, yaw: 0.0}
- {type: rectangle, x: 1.45, y: 1.555, width: 0.06, height: 0.25, yaw: 0.0}
min_gap: 0.12
source:
  generator:
    kind: warehouse
    seed: 0
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    shelf: [0.25, 0.06]
    rows: 6
    cols: 4
    aisle: 0.12
    cross_aisle: 0.12
    center: [1.0, 1.0]
    orientation: vertical
  removed_near_goal_or_starts: 4
