# H8: held-out test layout, an arrangement V1..V9 lack: dense mixed clutter. 30 circles r in
#   [2, 5] cm and 30 rectangles with sides in [3, 8] cm, gaps >= 9 cm, from the mixed generator
#   with seed 108.
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H8
obstacles:
- {type: circle, x: 1.7422, y: 0.3801, radius: 0.05}
- {type: circle, x: 1.561, y: 0.1919, radius: 0.0471}
- {type: circle, x: 1.223, y: 1.1096, radius: 0.0468}
- {type: circle, x: 0.8455, y: 1.4982, radius: 0.0467}
- {type: circle, x: 1.6813, y: 0.7055, radius: 0.0457}
- {type: circle, x: 1.6407, y: 1.694, radius: 0.0455}
- {type: rectangle, x: 0.4494, y: 1.196, width: 0.0769, height: 0.0797, yaw: 1.8163}
- {type: rectangle, x: 1.2798, y: 0.4824, width: 0.0767, height: 0.0768, yaw: 2.2784}
- {type: circle, x: 1.0528, y: 1.7293, radius: 0.0426}
- {type: circle, x: 1.0086, y: 1.2267, radius: 0.0412}
- {type: circle, x: 0.7691, y: 0.5996, radius: 0.0392}
- {type: circle, x: 0.5259, y: 1.5891, radius: 0.039}
- {type: rectangle, x: 1.2164, y: 0.9315, width: 0.0764, height: 0.0625, yaw: 1.4027}
- {type: circle, x: 0.343, y: 0.8166, radius: 0.0385}
- {type: circle, x: 0.1788, y: 0.4349, radius: 0.038}
- {type: circle, x: 0.482, y: 0.9998, radius: 0.0366}
- {type: circle, x: 0.8284, y: 0.7641, radius: 0.036}
- {type: circle, x: 1.1757, y: 0.3037, radius: 0.0359}
- {type: rectangle, x: 0.7218, y: 0.8735, width: 0.0764, height: 0.0514, yaw: 0.8096}
- {type: rectangle, x: 1.6, y: 1.4074, width: 0.0637, height: 0.0608, yaw: 0.8694}
- {type: circle, x: 0.8439, y: 1.6842, radius: 0.0343}
- {type: rectangle, x: 1.4484, y: 1.1056, width: 0.0617, height: 0.0581, yaw: 2.0783}
- {type: rectangle, x: 0.6493, y: 1.7725, width: 0.049, height: 0.0711, yaw: 2.0081}
- {type: rectangle, x: 0.4824, y: 0.7092, width: 0.0453, height: 0.0765, yaw: 1.4069}
- {type: circle, x: 1.8395, y: 1.2429, radius: 0.0332}
- {type: rectangle, x: 0.5708, y: 0.3188, width: 0.0709, height: 0.0476, yaw: 1.991}
- {type: circle, x: 0.2185, y: 1.3455, radius: 0.0323}
- {type: rectangle, x: 1.2605, y: 1.7924, width: 0.0522, height: 0.0596, yaw: 1.7957}
- {type: circle, x: 0.527, y: 0.5002, radius: 0.0311}
- {type: circle, x: 1.3918, y: 1.3298, radius: 0.0305}
- {type: circle, x: 1.7704, y: 0.8457, radius: 0.0304}
- {type: rectangle, x: 1.8155, y: 1.7743, width: 0.0635, height: 0.0444, yaw: 2.2443}
- {type: rectangle, x: 1.8215, y: 1.457, width: 0.0363, height: 0.0769, yaw: 2.7832}
- {type: rectangle, x: 1.1538, y: 1.5822, width: 0.0759, height: 0.036, yaw: 2.3515}
- {type: circle, x: 1.5042, y: 0.4538, radius: 0.0289}
- {type: rectangle, x: 0.7463, y: 1.0754, width: 0.0429, height: 0.0611, yaw: 1.2775}
- {type: rectangle, x: 0.9005, y: 0.1872, width: 0.0348, height: 0.0712, yaw: 1.6686}
- {type: circle, x: 1.1019, y: 1.3708, radius: 0.0272}
- {type: rectangle, x: 0.3773, y: 1.6633, width: 0.0359, height: 0.0643, yaw: 2.4087}
- {type: rectangle, x: 0.6991, y: 0.1898, width: 0.0542, height: 0.0422, yaw: 1.7425}
- {type: circle, x: 1.4839, y: 0.708, radius: 0.0267}
- {type: rectangle, x: 0.3165, y: 1.8114, width: 0.0356, height: 0.0604, yaw: 1.3419}
- {type: rectangle, x: 0.3308, y: 0.2792, width: 0.0455, height: 0.0454, yaw: 2.6585}
- {type: circle, x: 1.0616, y: 0.4328, radius: 0.0256}
- {type: rectangle, x: 0.6962, y: 0.4533, width: 0.0473, height: 0.0432, yaw: 0.5885}
- {type: rectangle, x: 0.2255, y: 0.6587, width: 0.0414, height: 0.0479, yaw: 1.6518}
- {type: rectangle, x: 1.4022, y: 1.544, width: 0.0333, height: 0.0586, yaw: 2.009}
- {type: rectangle, x: 1.7401, y: 1.0978, width: 0.0561, height: 0.0339, yaw: 0.5221}
- {type: rectangle, x: 1.6099, y: 1.2079, width: 0.0333, height: 0.057, yaw: 1.6883}
- {type: rectangle, x: 1.196, y: 0.6556, width: 0.0483, height: 0.0373, yaw: 1.7355}
- {type: rectangle, x: 0.7826, y: 1.2961, width: 0.0348, height: 0.0514, yaw: 1.5749}
- {type: circle, x: 1.0076, y: 0.6264, radius: 0.0237}
- {type: rectangle, x: 0.1688, y: 1.5405, width: 0.0459, height: 0.0383, yaw: 2.3491}
- {type: circle, x: 0.1702, y: 0.9507, radius: 0.0235}
- {type: rectangle, x: 1.5364, y: 0.8653, width: 0.0479, height: 0.0356, yaw: 0.6703}
- {type: rectangle, x: 1.8015, y: 0.5407, width: 0.0316, height: 0.0537, yaw: 0.142}
- {type: circle, x: 0.5168, y: 1.39, radius: 0.0231}
- {type: rectangle, x: 0.2918, y: 1.1162, width: 0.0343, height: 0.0485, yaw: 3.0236}
- {type: circle, x: 1.4053, y: 1.8133, radius: 0.0223}
- {type: circle, x: 0.4836, y: 1.8528, radius: 0.0221}
min_gap: 0.09
source:
  generator:
    kind: mixed
    seed: 108
    size: [2.0, 2.0]
    goal_clearance: 0.15
    start_clearance: 0.04
    decimals: 4
    min_gap: 0.09
    wall_gap: 0.12
    max_attempts: 20000
    circles: 30
    radius: [0.02, 0.05]
    rectangles: 30
    side: [0.03, 0.08]
    yaw: [0.0, 3.141592653589793]
  attempts: 212
