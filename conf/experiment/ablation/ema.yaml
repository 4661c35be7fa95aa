# @package _global_
# Ablation, not adopted: validation and checkpoints play an exponential moving average of the
# online weights, to steady the greedy policy between rounds. Measured in docs/results.md
# ("The ablations that shaped the defaults", stage cone_ema).
agent:
  ema_decay: 0.999          # weight of the average per optimizer step
