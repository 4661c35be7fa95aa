# The defaults as a study: `fbcl train` on its defaults over ten seeds, one job at a time, and the
# sweep report: final success per layout, rounds, frames and wall per seed, mean ± std over seeds.
#   fbcl pipeline run pipelines/defaults_study.yaml
#   fbcl pipeline run pipelines/defaults_study.yaml 'seeds=[0,1,2]'     (fewer seeds)
# The results table of docs/results.md ("The defaults") is this pipeline's report
# (outputs/pipelines/defaults_study/sweep.md). reuse=config: a stored `fbcl train seed=N` of the
# same config counts as done whichever stage or sweep recorded it.
name: defaults_study
description: "The feedback curriculum on fbcl's defaults, ten seeds"

seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
launcher: basic      # one job at a time: jobs sharing the cores would train fewer frames in a wall budget
reuse: config

stages:
  train:
    command: train
    sweep: {seed: "${seeds}"}
  table:
    command: report
    needs: [train]
    overrides: [report=sweep]   # one group: every seed of the defaults
