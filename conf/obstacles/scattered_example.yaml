# Example: a layout made by the `scattered` generator each time it is loaded (not stored).
# Use it as `obstacles=scattered_example`, or copy the generator block into your own file.
# `fbcl layouts export obstacles=scattered_example out=my.yaml` writes the explicit list.
# All lengths in metres.
name: SCATTERED_EXAMPLE
generator:
  kind: scattered
  seed: 11                 # the layout's own seed (never the run seed): same seed, same layout
  count: 25                # circles
  radius: [0.025, 0.06]    # m, one value or [min, max] drawn uniformly (placed largest first)
  min_gap: 0.10            # m, edge-to-edge gap kept between any two circles
  wall_gap: 0.15           # m, gap kept to the walls (0.15 keeps the validation start square free)
  region: null             # m, [x_min, y_min, x_max, y_max] the circles lie in; null = whole arena
  goal_clearance: 0.15     # m, obstacle edges keep this far from the goal (>= 0.1 + 0.035)
  max_attempts: 20000      # random positions tried per circle before a clear error
