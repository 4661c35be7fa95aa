# Train once, then validate that network on the paper suite under sensor and wheel noise
# (world.noise.sensor_std in m per IR reading, world.noise.wheel_std in m/s per wheel per step).
#   fbcl pipeline run pipelines/robustness.yaml
name: robustness
description: "One trained network on V1..V9 under IR-sensor and wheel noise"

launcher: basic

stages:
  train:
    command: train
    overrides: [seed=0]
  noisy:
    command: validate
    needs: [train]
    overrides: [policy=checkpoint, "policy.path=${stages.train.outputs.model}", validation=paper]
    sweep:
      world.noise.sensor_std: [0.0, 0.005, 0.01]
      world.noise.wheel_std: [0.0, 0.005]
  table:
    command: report
    needs: [noisy]
    overrides: [report=robustness]
