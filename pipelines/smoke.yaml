# The whole pipeline mechanism on tiny budgets (the test suite runs it): APF, a fan-out of
# "w/o curriculum" jobs, one job per job of that fan-out playing its model (foreach), the
# curriculum, a stage that plays another stage's model, and a report.
#   fbcl pipeline run pipelines/smoke.yaml
name: smoke
description: "Every pipeline mechanism on tiny budgets; not a result"

overrides: [experiment=smoke, "validation.envs=[v1,v4]", validation.max_starts=2]

stages:
  apf:
    command: validate
    overrides: [policy=apf]
  single:
    command: train
    overrides: [curriculum=single, curriculum.max_rounds=1]
    sweep: {obstacles: [t1, t2]}
  each:
    command: validate
    foreach: single
    overrides: [policy=checkpoint, "policy.path=${job.outputs.model}"]
  proposed:
    command: train
    overrides: [curriculum.max_rounds=1]
  replay:
    command: validate
    needs: [proposed]
    overrides: [policy=checkpoint, "policy.path=${stages.proposed.outputs.model}"]
  table:
    command: report
    needs: [apf, single, proposed]
    overrides: [report=table4]
