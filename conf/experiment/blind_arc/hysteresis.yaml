# @package _global_
# Candidate, not yet adopted: greedy play keeps its last turn when the best action turns the other
# way and the kept turn's Q is within 0.2 of the best's. After their scored rounds the default's runs failed validation by
# immobile episodes (the robot dithering TR/TL in front of an obstacle), not collisions
# (docs/results.md, session 14). 0.2: session 7's margin, which removed most immobile episodes of
# saved single-ray networks (0.4 scored within 0.005 of it).
agent:
  turn_hysteresis: 0.2      # Q units (rewards × agent.reward_scale)
