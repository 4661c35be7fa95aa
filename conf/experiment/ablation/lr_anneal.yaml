# @package _global_
# Ablation, not adopted: the learning rate falls linearly from agent.lr to lr_final. Measured in
# docs/results.md ("The ablations that shaped the defaults", agent.lr_final).
agent:
  lr_final: 1.0e-4          # Adam learning rate after lr_anneal_frames
  lr_anneal_frames: 3000000 # env frames of the fall
