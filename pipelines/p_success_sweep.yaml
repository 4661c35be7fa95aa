# P_success (the success rate at which a validation layout passes) swept over 0.9, 0.95, 0.99 x seeds:
# final success per layout, rounds, layouts made, frames and wall per value (outputs/pipelines/p_success_sweep/).
#   fbcl pipeline run pipelines/p_success_sweep.yaml 'seeds=[0]'
name: p_success_sweep
description: "The feedback curriculum at P_success 0.9, 0.95 and 0.99"

seeds: [0, 1, 2]
launcher: basic

stages:
  train:
    command: train
    sweep: {curriculum.p_success: [0.9, 0.95, 0.99], seed: "${seeds}"}
  table:
    command: report
    needs: [train]
    overrides: [report=sweep]
