# @package _global_
# Tiny budgets so any command runs end to end quickly (tests, first looks).
# Not a result: the network is small and trains 512 frames per round, 3 rounds at most.
defaults:
  - override /test: smoke   # a tiny test pass (conf/test/smoke.yaml), so tests see one
agent:
  hidden: [32, 32]
  batch_size: 64
  replay_size: 5000
  num_robots: 8
  frames_per_batch: 64
  updates_per_batch: 4
  warmup_frames: 128
  frames_per_round: 512
  eps_anneal_frames: 1000
  target_update_interval: 50
world:
  max_steps: 150           # short episodes: validation and training stay fast
validation:
  max_starts: 8            # the first 8 of the 400 starts of each layout
  envs: [v1, v4]           # two layouts of the paper's suite
curriculum:
  max_rounds: 3
