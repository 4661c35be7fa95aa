# One model validated under noise (`fbcl validate policy=checkpoint policy.path=... -m
# world.noise.sensor_std=0,0.002,0.005`): success per layout for each noise level, mean ± std over
# the level's runs (e.g. validation seeds). Every stage in report.runs is pooled.
kind: robustness
runs: null                # stage -> [MLflow run ids of fbcl validate]
out_dir: null             # null: outputs/reports/robustness/
layouts: null             # null: every layout the runs validated (val/<ENV>/success_rate)
by: [world.noise.sensor_std, world.noise.wheel_std]  # the noise keys (conf/world/arena.yaml) of a level
