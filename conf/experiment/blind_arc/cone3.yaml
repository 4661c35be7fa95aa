# @package _global_
# Candidate, not yet adopted: each IR sensor a cone of 3 rays over 0.77 rad, the gap between the
# rays at ±0.80 and ±1.57 rad. The replay of the single-ray network's V6/V8/V9 collisions saw the
# touched spot in 84 of V9's 91 collisions with it, against 50 (docs/results.md, "the blind arc").
robot:
  sensor_rays: 3            # rays per sensor, evenly spaced over the cone, both ends included
  sensor_aperture: 0.77     # rad, the cone's full angle
