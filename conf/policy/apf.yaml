# The artificial potential field baseline (paper Table 4, APF column; fbcl/agents/apf.py).
# Attraction toward the goal along its bearing, Khatib repulsion from every IR sensor that sees
# something, the resultant's direction mapped to one of the six actions.
# Tuned a little on fbcl's own sparse/dense test layouts, never on V1..V9 (the yardstick).
kind: apf
name: apf
apf:
  attractive_gain: 1.0        # dimensionless: the pull toward the goal, constant magnitude
  repulsive_gain: 1.0e-5      # η, m³: per sensor η(1/ρ − 1/ρ0)/ρ²; equals the pull at ρ ≈ 18 mm
  influence_distance: 0.04    # ρ0, m: readings at or beyond this push nothing (sensor range 0.04)
  min_distance: 0.002         # m: readings are floored here so the push stays finite at contact
  turn_in_place: 1.3          # rad: |desired heading| ≥ this spins on the spot (TL / TR)
  turn_arc: 0.15              # rad: |desired heading| ≥ this arcs on one wheel (OR / OL)
  slow_distance: 0.04         # m: a front/side sensor (|angle| ≤ π/2) below this drives SF, not FF
                              # (0.04 = the sensor range: anything seen slows the robot)
  sensor_memory: 3            # states: each reading is its minimum over the newest 3 states
  keep_turning: true          # keep a spin's direction (read from the frame stack) while a spin is
                              # still wanted; false: memoryless APF, which dithers in place
