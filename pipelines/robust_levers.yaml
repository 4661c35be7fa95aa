# Levers against the dead ends and the V9 misses (docs/results.md, "What is left"): the defaults
# beside each candidate on the same ten seeds (each train run ends with its held-out test pass,
# test=heldout), and one sweep table grouped by stage (pass rate with its Wilson interval, every
# mean with its bootstrap interval). An option becomes a default only when it beats the defaults
# here on the pass rate and the test-suite mean. The `defaults` stage is `defaults_study`'s train
# stage: with reuse: config its stored runs count as done.
#   fbcl pipeline run pipelines/robust_levers.yaml
#   fbcl pipeline run pipelines/robust_levers.yaml --only long_horizon    (one lever's ten seeds)
#   fbcl pipeline status pipelines/robust_levers.yaml
# One job at a time, each alone on the machine (a wall budget trains fewer frames beside other
# work). Killed, the same command continues.
name: robust_levers
description: "The defaults beside each robustness lever, ten seeds, judged on the held-out test suite"

seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
launcher: basic      # one job at a time: jobs sharing the cores would train fewer frames in a wall budget
reuse: config

stages:
  defaults:
    command: train
    sweep: {seed: "${seeds}"}
  long_horizon:
    command: train   # agent.gamma 0.995 (experiment=robust/long_horizon)
    overrides: [experiment=robust/long_horizon]
    sweep: {seed: "${seeds}"}
  dead_ends:
    command: train   # pockets and long bars from the dead_ends generator in training (experiment=robust/dead_ends)
    overrides: [experiment=robust/dead_ends]
    sweep: {seed: "${seeds}"}
  progress_memory:
    command: train   # the network also reads its steps without progress and its distance behind its best (experiment=robust/progress_memory)
    overrides: [experiment=robust/progress_memory]
    sweep: {seed: "${seeds}"}
  table:
    command: report
    needs: [defaults, long_horizon, dead_ends, progress_memory]
    overrides: [report=sweep, "report.by=[stage]"]
