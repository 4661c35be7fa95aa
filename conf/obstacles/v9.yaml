# V9: validation layout (paper Fig. 4i): a warehouse of rectangular shelves, 10 cm between any two.
# Reconstruction choices (the text gives only the 10 cm spacing):
# - shelves 40 x 10 cm, 7 rows of 3, long sides along x, 10 cm aisles between rows and 10 cm
#   cross-aisles between the shelves of a row; the block (1.4 x 1.3 m) is centred on the goal;
# - the middle shelf of the middle row would cover the goal and is left out: the goal lies in that
#   slot, reached through the 10 cm aisles, so the shelves stand between every start and the goal.
name: V9
obstacles:
- {type: rectangle, x: 0.5, y: 0.4, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.0, y: 0.4, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.5, y: 0.4, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 0.5, y: 0.6, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.0, y: 0.6, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.5, y: 0.6, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 0.5, y: 0.8, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.0, y: 0.8, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.5, y: 0.8, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 0.5, y: 1.0, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.5, y: 1.0, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 0.5, y: 1.2, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.0, y: 1.2, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.5, y: 1.2, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 0.5, y: 1.4, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.0, y: 1.4, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.5, y: 1.4, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 0.5, y: 1.6, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.0, y: 1.6, width: 0.4, height: 0.1, yaw: 0.0}
- {type: rectangle, x: 1.5, y: 1.6, width: 0.4, height: 0.1, yaw: 0.0}
min_gap: 0.1
source:
  generator:
    kind: warehouse
    seed: 0
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    shelf: [0.4, 0.1]
    rows: 7
    cols: 3
    aisle: 0.1
    orientation: horizontal
  removed_near_goal_or_starts: 1
