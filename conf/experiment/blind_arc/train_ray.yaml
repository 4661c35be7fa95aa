# @package _global_
# Candidate, not yet adopted: the robot senses 3-ray cones over 0.77 rad (validation and the final
# pass read them) while the training worlds simulate only each cone's middle ray, the paper's
# single ray. A cone's reading is never farther than its middle ray's, so the robot sees every
# obstacle the network learned from no later than in training, and the corners between the rays
# besides. Read through this cone at validation only, the defaults' three single-ray networks
# scored V8 0.995-1.000 and V9 0.92-0.99 (docs/results.md, session 11).
robot:
  sensor_rays: 3              # rays per sensor: the robot's cone, as validation reads it
  sensor_aperture: 0.77       # rad, its full angle: the gap between the rays at ±0.80 and ±1.57 rad
  train_sensor_rays: 1        # training simulates each cone's middle ray only
  train_sensor_aperture: 0.0  # rad: one ray has no spread
