# @package _global_
# Measured, not adopted: a reward lost per step when the body comes nearer an obstacle or a wall
# than the margin, from the exact geometry, so corners between the IR rays pay too
# (docs/results.md, stage cone_clearance). Untuned: 2 is a quarter of a fast-forward step's
# progress reward (500 × 0.0157), 1.5 cm is under half the IR range.
world:
  reward:
    clearance_penalty: 2.0  # reward per step at contact, falling linearly to 0 at the margin
    clearance_margin: 0.015 # m of free space from the body
