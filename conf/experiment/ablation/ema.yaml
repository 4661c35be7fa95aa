# @package _global_
# Ablation, not adopted: validation and checkpoints play an exponential moving average of the
# online weights, to steady the greedy policy between rounds. Measured in docs/results.md
# ("The ablations: options measured and not adopted", agent.ema_decay).
agent:
  ema_decay: 0.999          # per optimizer step
