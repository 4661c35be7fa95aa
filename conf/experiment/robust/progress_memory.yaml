# @package _global_
# Not measured on 10 seeds, so not a default: the network also reads how long it has gone without
# progress to the goal and how far it lies behind its closest approach (fbcl.envs.memory), a
# memory that lasts the whole immobile window (15 s) instead of the stack's 0.2 s, at the cost of two
# more inputs (docs/results.md, "What is left").
agent:
  progress_memory: true     # two values beside the stack: steps without progress / window, m behind the best / diagonal
