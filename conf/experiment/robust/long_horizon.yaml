# @package _global_
# Measured on 10 seeds and not adopted (docs/results.md, "The robustness levers"): 7 of 10 passed,
# as the defaults; test-suite mean 0.976 against 0.964, dead ends 0.615 against 0.530.
# A longer discount horizon, so that backing out of a dead end is worth more than being cut as
# immobile. With a reward of -1 per step and γ 0.99 the step costs alone sum to about -100 over a
# long episode, the same as the immobile cut (-100 after world.immobile.window = 150 steps without
# progress): a 200-step detour to the goal is worth -73 against -100 for staying stuck. With γ 0.995
# the same detour is worth -90 against -153, a gap the Q estimates can resolve.
agent:
  gamma: 0.995              # discount per 0.1 s step: an effective horizon of 200 steps (20 s)
