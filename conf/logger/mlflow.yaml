# MLflow tracking (docs/tracking.md). Every key here is left out of the config hash, so changing
# where runs are recorded never breaks `resume=true`.
enabled: true             # false: record nothing (quick local runs); commands still work
tracking_uri: null        # null: $MLFLOW_TRACKING_URI, else sqlite:///<cwd>/outputs/mlflow.db
experiment: fbcl
artifact_location: null   # null: mlartifacts/ beside a SQLite store (outputs/mlartifacts by default)
run_name: null            # null: what ran plus the other overrides, e.g. "train feedback seed=3 p=0.99"
parent_run_id: null       # nest the run under this one (the pipeline runner sets it for its stages)
train_metrics_every: 8    # collector batches per write of train/... (their means); each write costs time (docs/benchmarks.md)
max_param_list: 32        # longer lists are not logged as params (they are in config/resolved.yaml)
handle_sigterm: true      # `kill` ends the run KILLED rather than leaving it RUNNING
stage: null               # the pipeline stage this run belongs to (tag fbcl.stage); the pipeline runner sets it
job: null                 # the job's sweep values within its stage, e.g. "obstacles=t1 seed=0" (tag fbcl.job)
log_model: true           # fbcl train logs its final network as an MLflow model; false: only model/final.pt
