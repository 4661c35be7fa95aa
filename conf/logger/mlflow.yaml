# MLflow tracking (docs/tracking.md). Every key here is left out of the config hash, so changing
# where runs are recorded never breaks `resume=true`.
enabled: true             # false: record nothing (quick local runs); commands still work
tracking_uri: null        # null: $MLFLOW_TRACKING_URI, else sqlite:///<cwd>/outputs/mlflow.db
experiment: fbcl
artifact_location: null   # null: mlartifacts/ beside a SQLite store (outputs/mlartifacts by default)
run_name: null            # null: the command plus the job's overrides, e.g. "train seed=3"
parent_run_id: null       # nest the run under this one (the pipeline runner sets it for its stages)
train_metrics_every: 8    # collector batches per write of train/... (their means); each write costs time (docs/benchmarks.md)
max_param_list: 32        # longer lists are not logged as params (they are in config/resolved.yaml)
handle_sigterm: true      # `kill` ends the run KILLED rather than leaving it RUNNING
