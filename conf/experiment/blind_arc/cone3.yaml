# @package _global_
# Measured, not adopted: the default's cone (3 rays over 0.77 rad, the gap between the rays at
# ±0.80 and ±1.57 rad) simulated in training too, not only its middle ray. On 3 seeds it scored
# below the default (docs/results.md, "The ablations that shaped the defaults", stage cone3).
robot:
  sensor_rays: 3            # rays per sensor, evenly spaced over the cone, both ends included
  sensor_aperture: 0.77     # rad, the cone's full angle
  train_sensor_rays: null    # training reads the same cone (the default trains with its middle ray)
  train_sensor_aperture: null
