# H7: held-out test layout, an arrangement V1..V9 lack: long bars. Six bars 0.9 m x 4 cm,
#   staggered left and right at y = 0.30, 0.55, 0.80, 1.20, 1.45, 1.70 m (a serpentine), so the
#   robot must run along a bar away from the goal to get round it. Written by hand.
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H7
obstacles:
- {type: rectangle, x: 0.650, y: 0.300, width: 0.900, height: 0.040, yaw: 0.0}
- {type: rectangle, x: 1.350, y: 0.550, width: 0.900, height: 0.040, yaw: 0.0}
- {type: rectangle, x: 0.650, y: 0.800, width: 0.900, height: 0.040, yaw: 0.0}
- {type: rectangle, x: 1.350, y: 1.200, width: 0.900, height: 0.040, yaw: 0.0}
- {type: rectangle, x: 0.650, y: 1.450, width: 0.900, height: 0.040, yaw: 0.0}
- {type: rectangle, x: 1.350, y: 1.700, width: 0.900, height: 0.040, yaw: 0.0}
