# The e-puck (paper V-A, VI-A; docs/architecture.md "The world"). Every robot constant lives here.
name: epuck
diameter: 0.07          # m, body disc
axle_length: 0.052      # m, wheel separation
# IR proximity sensors ps0..ps7 in the e-puck's order (clockwise from front-right);
# angles from the heading in rad, counter-clockwise positive.
sensor_angles: [-0.30, -0.80, -1.57, -2.64, 2.64, 1.57, 0.80, 0.30]
sensor_range: 0.04      # m, each ray runs this far outward from the body surface
# Each sensor's cone: sensor_rays rays (count) at even angles across sensor_aperture (rad, full
# angle, in [0, π); > 0 needs sensor_rays >= 2); a reading is the cone's nearest hit.
sensor_rays: 1          # rays per sensor; 1 = one ray along the sensor's direction, the model trained so far
sensor_aperture: 0.0    # rad, cone's full angle; 0 until a cone is chosen by measurement (benchmarks/cone_replay.py)
# The sensor the training worlds simulate, when it is not the robot's own (an option,
# experiment=blind_arc/train_ray): null keeps sensor_rays / sensor_aperture. Validation and the
# final pass always read the robot's own sensor above.
train_sensor_rays: null      # rays per sensor in training; null = sensor_rays
train_sensor_aperture: null  # rad, the training cone's full angle; null = sensor_aperture
sensor_height: 0.02     # m above the floor
body_height: 0.05       # m (Bullet body only; the robot is a kinematic disc)
# The six actions of the paper's Table 1, in index order. Either body velocities
# (linear m/s, angular rad/s, CCW +) or wheel rim speeds (m/s).
actions:
  - {name: FF, linear: 0.157, angular: 0.0}     # fast forward
  - {name: SF, linear: 0.035, angular: 0.0}     # slow forward
  - {name: TR, linear: 0.0, angular: -0.66}     # turn right in place
  - {name: TL, linear: 0.0, angular: 0.66}      # turn left in place
  - {name: OR, left_wheel: 0.0, right_wheel: 0.035}   # one wheel: right wheel turns
  - {name: OL, left_wheel: 0.035, right_wheel: 0.0}   # one wheel: left wheel turns
