# H5: held-out test layout, an arrangement V1..V9 lack: dead ends. Four U-shaped pockets (walls
#   4 cm thick; back walls 40 cm long, 32 cm from the goal; sides 26 cm deep) open towards the four
#   sides of the start square, so a robot that drives straight at the goal from the middle of a side
#   enters a pocket and must turn away from the goal to back out. 14 cm gaps between the pockets
#   lead in. Written by hand; the 1 mm between touching walls keeps the walls from overlapping.
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H5
obstacles:
- {type: rectangle, x: 0.6800, y: 1.0000, width: 0.0400, height: 0.4000, yaw: 0.0}
- {type: rectangle, x: 0.5295, y: 0.8200, width: 0.2590, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 0.5295, y: 1.1800, width: 0.2590, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 1.0000, y: 0.6800, width: 0.4000, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 1.1800, y: 0.5295, width: 0.0400, height: 0.2590, yaw: 0.0}
- {type: rectangle, x: 0.8200, y: 0.5295, width: 0.0400, height: 0.2590, yaw: 0.0}
- {type: rectangle, x: 1.3200, y: 1.0000, width: 0.0400, height: 0.4000, yaw: 0.0}
- {type: rectangle, x: 1.4705, y: 1.1800, width: 0.2590, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 1.4705, y: 0.8200, width: 0.2590, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 1.0000, y: 1.3200, width: 0.4000, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 0.8200, y: 1.4705, width: 0.0400, height: 0.2590, yaw: 0.0}
- {type: rectangle, x: 1.1800, y: 1.4705, width: 0.0400, height: 0.2590, yaw: 0.0}
