# @package _global_
# Not measured: each IR sensor a wider cone, 5 rays over 1.0 rad, in training and at validation
# (docs/results.md lists the cones that were).
robot:
  sensor_rays: 5            # rays per sensor, evenly spaced over the cone, both ends included
  sensor_aperture: 1.0      # rad, the cone's full angle
  train_sensor_rays: null    # training reads the same cone (the default trains with its middle ray)
  train_sensor_aperture: null
