# H6: held-out test layout, an arrangement V1..V9 lack: narrow doorways. A square room of walls
#   4 cm thick (outer side 0.94 m) around the goal, each wall with one 13 cm doorway near a
#   different corner (left wall near the top, top wall near the right, right wall near the bottom,
#   bottom wall near the left), so most starts must follow a wall to find a door. Written by hand;
#   1 mm between the walls at the corners keeps them from overlapping.
# Frozen: part of the held-out test suite (conf/test/heldout.yaml); never train or validate on it.
name: H6
obstacles:
- {type: rectangle, x: 0.5500, y: 0.8500, width: 0.0400, height: 0.6400, yaw: 0.0}
- {type: rectangle, x: 0.5500, y: 1.3850, width: 0.0400, height: 0.1700, yaw: 0.0}
- {type: rectangle, x: 0.8705, y: 1.4500, width: 0.5990, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 1.3645, y: 1.4500, width: 0.1290, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 1.4500, y: 0.6150, width: 0.0400, height: 0.1700, yaw: 0.0}
- {type: rectangle, x: 1.4500, y: 1.1500, width: 0.0400, height: 0.6400, yaw: 0.0}
- {type: rectangle, x: 0.6355, y: 0.5500, width: 0.1290, height: 0.0400, yaw: 0.0}
- {type: rectangle, x: 1.1295, y: 0.5500, width: 0.5990, height: 0.0400, yaw: 0.0}
