# V8: validation layout (paper Fig. 4h): circles of various sizes and rectangles (a shape no
# training layout has) with sides drawn between 4 and 10 cm, at least 9 cm apart.
# Reconstruction choices:
# - 10 circles with radii uniform in [2.5, 10] cm and 10 rectangles, each side uniform in
#   [4, 10] cm and yaw uniform in [0, pi) (the text gives no counts or orientations), placed at
#   random (mixed generator, seed 8);
# - obstacle edges keep 15 cm from the walls (no validation start is blocked) and from the goal.
name: V8
obstacles:
- {type: circle, x: 1.6851, y: 0.9779, radius: 0.099}
- {type: circle, x: 1.4102, y: 0.5903, radius: 0.0902}
- {type: circle, x: 1.0448, y: 0.2907, radius: 0.0841}
- {type: circle, x: 1.7716, y: 1.3692, radius: 0.0609}
- {type: circle, x: 0.6761, y: 0.465, radius: 0.0578}
- {type: circle, x: 0.217, y: 0.817, radius: 0.0543}
- {type: circle, x: 0.618, y: 1.2764, radius: 0.053}
- {type: circle, x: 1.5516, y: 1.1851, radius: 0.0495}
- {type: circle, x: 1.5259, y: 1.7654, radius: 0.0489}
- {type: rectangle, x: 0.3695, y: 0.5884, width: 0.0763, height: 0.0788, yaw: 0.3019}
- {type: rectangle, x: 0.6928, y: 0.8965, width: 0.0888, height: 0.0654, yaw: 0.4209}
- {type: rectangle, x: 1.1011, y: 1.4874, width: 0.077, height: 0.0671, yaw: 0.1628}
- {type: rectangle, x: 1.469, y: 0.2705, width: 0.0947, height: 0.049, yaw: 1.1493}
- {type: rectangle, x: 1.7714, y: 0.3319, width: 0.0554, height: 0.0755, yaw: 1.0345}
- {type: rectangle, x: 0.7597, y: 1.4708, width: 0.0637, height: 0.0636, yaw: 2.7238}
- {type: rectangle, x: 1.2928, y: 1.4678, width: 0.0623, height: 0.0571, yaw: 1.4457}
- {type: circle, x: 0.2208, y: 1.0575, radius: 0.033}
- {type: rectangle, x: 1.4365, y: 0.9737, width: 0.0545, height: 0.0554, yaw: 1.908}
- {type: rectangle, x: 0.7992, y: 1.2547, width: 0.0511, height: 0.0516, yaw: 0.7008}
- {type: rectangle, x: 0.803, y: 0.604, width: 0.041, height: 0.0509, yaw: 2.2588}
min_gap: 0.09
source:
  generator:
    kind: mixed
    seed: 8
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.09
    wall_gap: 0.15
    max_attempts: 20000
    circles: 10
    radius: [0.025, 0.1]
    rectangles: 10
    side: [0.04, 0.1]
    yaw: [0.0, 3.141592653589793]
  attempts: 29
