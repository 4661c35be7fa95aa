# @package _global_
# Candidate, not yet trained: each IR sensor a cone of 5 rays over 1.0 rad (the replay: V9's
# touched spot seen in 88 of 91 collisions; docs/results.md, "the blind arc"). 5 rays cost about
# 3.7 times the single ray's casting (docs/benchmarks.md).
robot:
  sensor_rays: 5            # rays per sensor, evenly spaced over the cone, both ends included
  sensor_aperture: 1.0      # rad, the cone's full angle
  train_sensor_rays: null    # training reads the same cone (the default trains with its middle ray)
  train_sensor_aperture: null
