# One model validated under noise (`fbcl validate policy=checkpoint policy.path=... -m
# world.noise.sensor_std=0,0.002,0.005`): success per layout for each noise level, mean ± std over
# the level's runs (e.g. validation seeds), each mean with its 95 % bootstrap interval and the pass
# rate over the runs (every layout >= validation.p_success) with its Wilson interval; robustness.png.
# Every stage in report.runs is pooled.
kind: robustness
runs: null                # stage -> [MLflow run ids of fbcl validate]
out_dir: null             # null: outputs/reports/robustness/
layouts: null             # null: every layout the runs validated (val/<ENV>/success_rate)
by: [world.noise.sensor_std, world.noise.wheel_std]  # the noise keys (conf/world/arena.yaml) of a level
# Stages of other stored pipelines to add as groups of their own: [{pipeline: NAME, stage: STAGE,
# label: null}] (conf/report/sweep.yaml says how they are found).
compare: []
failed: null              # stage -> [MLflow run ids of failed jobs]: listed; a level without a finished run is "missing"
