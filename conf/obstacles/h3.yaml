# H3: held-out test layout: 12 circles r in [3, 15] cm and 8 rectangles with sides in [5, 25] cm,
#   gaps >= 10 cm, from the mixed generator with seed 103 (V7, V8 use 7 and 8).
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H3
obstacles:
- {type: circle, x: 0.4673, y: 0.4818, radius: 0.1332}
- {type: circle, x: 1.2889, y: 1.5034, radius: 0.1329}
- {type: circle, x: 1.0725, y: 0.3499, radius: 0.1188}
- {type: rectangle, x: 0.7596, y: 1.514, width: 0.2344, height: 0.1798, yaw: 1.0364}
- {type: circle, x: 0.4526, y: 1.6374, radius: 0.1142}
- {type: circle, x: 0.7902, y: 0.6764, radius: 0.1094}
- {type: rectangle, x: 0.3802, y: 1.117, width: 0.1378, height: 0.242, yaw: 0.0685}
- {type: rectangle, x: 1.2998, y: 0.7255, width: 0.2194, height: 0.1242, yaw: 1.4431}
- {type: circle, x: 1.7225, y: 1.5962, radius: 0.0878}
- {type: circle, x: 1.6495, y: 0.9086, radius: 0.0826}
- {type: circle, x: 1.3755, y: 0.3562, radius: 0.0675}
- {type: circle, x: 1.7073, y: 1.1604, radius: 0.0647}
- {type: rectangle, x: 1.3095, y: 1.1225, width: 0.0919, height: 0.1313, yaw: 1.9807}
- {type: circle, x: 1.6202, y: 0.3933, radius: 0.0569}
- {type: circle, x: 0.8591, y: 1.1452, radius: 0.0518}
- {type: rectangle, x: 0.6175, y: 1.0645, width: 0.1119, height: 0.0724, yaw: 0.0268}
- {type: rectangle, x: 1.5632, y: 0.5954, width: 0.1006, height: 0.0612, yaw: 1.9419}
- {type: circle, x: 1.3112, y: 1.7855, radius: 0.0424}
- {type: rectangle, x: 0.984, y: 1.4226, width: 0.0826, height: 0.0643, yaw: 0.7593}
- {type: rectangle, x: 0.5775, y: 0.2163, width: 0.0893, height: 0.0574, yaw: 0.8063}
min_gap: 0.1
source:
  generator:
    kind: mixed
    seed: 103
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.1
    wall_gap: 0.15
    max_attempts: 20000
    circles: 12
    radius: [0.03, 0.15]
    rectangles: 8
    side: [0.05, 0.25]
    yaw: [0.0, 3.141592653589793]
  attempts: 129
