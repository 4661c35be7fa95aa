# @package _global_
# The paper's sensor, measured against the default cone: one ray per sensor along its direction, in
# training and at validation alike (Webots' e-puck casts one ray per sensor). Every key at the
# schema's value, so these runs share the config hash of the single-ray runs in the store
# (docs/results.md, stage one_ray).
robot:
  sensor_rays: 1               # rays per sensor: the sensor's own direction
  sensor_aperture: 0.0         # rad: one ray has no spread
  train_sensor_rays: null      # training reads the robot's own single ray
  train_sensor_aperture: null
