# The paper's Table 4: success per validation layout (V1..V9, 400 starts each) of
#   APF, the DQN trained alone in each of T1..T4 ("w/o curriculum"), and the feedback curriculum.
#   fbcl pipeline run pipelines/paper_table4.yaml             (one job at a time, the basic launcher)
#   fbcl pipeline run pipelines/paper_table4.yaml --dry-run   (the plan: jobs and which are done)
#   fbcl pipeline run pipelines/paper_table4.yaml 'stages.proposed.sweep.seed=[0]'
# Every job reads the default robot: 3-ray IR cones at validation, the middle ray in training, and
# greedy play keeps a turn on a near tie (agent.turn_hysteresis). The paper's single ray per sensor
# and plain argmax, as the table of docs/results.md (reuse=config finds jobs a store already holds):
#   fbcl pipeline run pipelines/paper_table4.yaml 'overrides=[experiment=blind_arc/one_ray,agent.turn_hysteresis=0]' reuse=config
# Killed, the same command continues: finished jobs are skipped, an unfinished train resumes.
# The table lands in outputs/pipelines/paper_table4/ (table4.md, table4.csv, table4.png) and on
# the pipeline's MLflow run.
name: paper_table4
description: "The paper's Table 4: APF, DQN trained alone in T1..T4, and the feedback curriculum, on V1..V9"

seeds: [0, 1, 2, 3, 4]
# env frames of training per "w/o curriculum" job, the same for T1..T4 on every machine (a wall
# budget would train fewer frames on a slower or shared one); 2 M: what a curriculum job that
# passes in two or three attempts trains.
single_frames: 2000000
launcher: basic      # one job at a time: jobs sharing the cores would train fewer frames in a wall budget
# A finished job counts when its config matches, whatever code version ran it: the table takes about
# 5 hours of a 2-core machine, killed and continued, and the `proposed` jobs are `defaults_study`'s seeds 0-4.
reuse: config

stages:
  apf:
    command: validate
    overrides: [policy=apf, validation=paper]
  single:
    command: train
    overrides: [curriculum=single, "curriculum.max_frames=${single_frames}"]
    sweep: {obstacles: [t1, t2, t3, t4], seed: "${seeds}"}
  proposed:
    command: train   # the defaults: feedback curriculum, curriculum.max_wall_s=1620 (s)
    sweep: {seed: "${seeds}"}
  table:
    command: report
    needs: [apf, single, proposed]
    overrides: [report=table4]
