# Which IR sensor model should be the default (docs/results.md, "the blind arc"): the paper's single
# ray per sensor against cones of 3 rays over 0.77 rad and 5 rays over 1.0 rad, 3 seeds each, the
# feedback curriculum on its defaults otherwise. The single-ray jobs are the same configs as
# paper_table4's "proposed" stage: with `reuse=config` a finished one is found and not run again.
#   fbcl pipeline run pipelines/sensor_cone.yaml reuse=config
name: sensor_cone
description: "Sensor cones (rays per IR sensor x aperture) on the feedback curriculum, 3 seeds each"

seeds: [0, 1, 2]
launcher: basic      # one job at a time: a wall budget trains fewer frames when jobs share 2 cores

stages:
  one_ray:
    command: train
    sweep: {seed: "${seeds}"}
  cone3:
    command: train
    overrides: [robot.sensor_rays=3, robot.sensor_aperture=0.77]   # rays per sensor; full cone angle, rad
    sweep: {seed: "${seeds}"}
  cone5:
    command: train
    overrides: [robot.sensor_rays=5, robot.sensor_aperture=1.0]
    sweep: {seed: "${seeds}"}
  table:
    command: report
    needs: [one_ray, cone3, cone5]
    overrides: [report=sweep, "report.by=[robot.sensor_rays,robot.sensor_aperture]"]
