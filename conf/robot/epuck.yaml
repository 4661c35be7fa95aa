# The e-puck (paper V-A, VI-A; docs/architecture.md "The world"). Every robot constant lives here.
name: epuck
diameter: 0.07          # m, body disc
axle_length: 0.052      # m, wheel separation
# IR proximity sensors ps0..ps7 in the e-puck's order (clockwise from front-right);
# angles from the heading in rad, counter-clockwise positive.
sensor_angles: [-0.30, -0.80, -1.57, -2.64, 2.64, 1.57, 0.80, 0.30]
sensor_range: 0.04      # m, each ray runs this far outward from the body surface
# Each sensor's cone: sensor_rays rays (count) at even angles across sensor_aperture (rad, full
# angle, in [0, π); unused with one ray); a reading is the cone's nearest hit. The default, chosen
# by measurement (docs/results.md, "The ablations"): the robot senses 3-ray cones over the 0.77 rad
# gap between the rays at ±0.80 and ±1.57 rad, and training simulates each cone's middle ray.
# robot.sensor_rays=1 is the paper's single ray everywhere (Webots' e-puck casts one ray per sensor).
sensor_rays: 3          # rays per sensor, as validation and the final pass read them (1 = the sensor's own direction)
sensor_aperture: 0.77   # rad, the cone's full angle: the arc between neighbouring rays, where corners were missed
# The sensor the training worlds simulate, when it is not the robot's own (null keeps
# sensor_rays / sensor_aperture). A cone's nearest hit is never farther than its middle ray's, so
# the robot sees all that the network learned from no later than in training, and the corners
# between the rays besides; it measured better than training with the whole cone (docs/results.md).
train_sensor_rays: 1        # rays per sensor in training; null = sensor_rays
train_sensor_aperture: 0.0  # rad, the training cone's full angle; null = sensor_aperture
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
