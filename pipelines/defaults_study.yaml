# The defaults as a study: `fbcl train` on its defaults over ten seeds, one job at a time; each
# stored model then replayed on the held-out test suite by `fbcl validate`; and the sweep report:
# final success per layout, the test suite, rounds, frames and wall per seed, each mean with its
# 95 % interval over seeds and the pass rate k/n with its Wilson interval.
#   fbcl pipeline run pipelines/defaults_study.yaml
#   fbcl pipeline run pipelines/defaults_study.yaml 'seeds=[0,1,2]'     (fewer seeds)
#   fbcl pipeline status pipelines/defaults_study.yaml                  (what is done, what would run)
# The results table of docs/results.md ("The defaults") is this pipeline's report
# (outputs/pipelines/defaults_study/sweep.md, sweep.json). reuse=config: a stored `fbcl train
# seed=N` of the same config and code version counts as done whichever stage or sweep recorded it.
name: defaults_study
description: "The feedback curriculum on fbcl's defaults, ten seeds, judged on the held-out test suite"

seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
launcher: basic      # one job at a time: jobs sharing the cores would train fewer frames in a wall budget
reuse: config

stages:
  train:
    command: train   # ends with the final pass on V1..V9 and the test pass (test=heldout)
    sweep: {seed: "${seeds}"}
  heldout:
    # The model each train job stored, played again on the test suite in a process of its own: the
    # network the run logged is the network that was scored (its test/... must equal the train run's).
    command: validate
    foreach: train
    overrides: [suite=test, policy=checkpoint, "policy.path=${job.outputs.model}", "seed=${job.seed}"]
  table:
    command: report
    needs: [train]
    overrides: [report=sweep]   # one group: every seed of the defaults
