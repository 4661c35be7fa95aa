# Slurm: hydra-submitit-launcher's `submitit_slurm` launcher submits each job of a -m sweep as a
# Slurm job (one job array) and waits for them all. Install it with `pip install -e ".[submitit]"`
# (or ".[launchers]"); run from a machine where `sbatch` works (a cluster's login node):
#   MLFLOW_TRACKING_URI=http://SERVER:5000 fbcl train -m seed=0,1,2 hydra/launcher=submitit hydra.launcher.partition=cpu
# The launching process stays until every job has ended: it blocks on the jobs' results, checking
# each job's result file in submitit_folder every second and asking Slurm (sacct) now and then;
# run it in tmux/screen or a job of its own. Killed, it leaves the Slurm jobs running.
# The jobs run on other nodes: their store must be one MLflow server every node reaches (over
# PostgreSQL); a SQLite store (the default outputs/mlflow.db included) is refused before any job
# (docs/pipelines.md, "On a cluster"). A $MLFLOW_TRACKING_URI of the launching shell is passed to the
# jobs as logger.tracking_uri. hydra.sweep.dir (and submitit_folder in it) must be on a file system
# every node shares: the jobs' pickles, results, logs and the sweep's lock are there.
# hydra/launcher=submitit_local runs the same jobs through submitit on this machine, without Slurm.
# Every key of the plugin's schema is still settable: hydra.launcher.KEY=VALUE (see its config.py).
defaults:
  - submitit_slurm   # the plugin's own config (schema and defaults); the values below change it
  - _self_

timeout_min: 240          # Slurm's time limit per job; a longer job is stopped (resume=true continues it)
cpus_per_task: 4          # torch_threads (2) plus PyBullet stepping and data collection; raise with torch_threads
gpus_per_node: null       # fbcl trains on CPU (device=cpu); set with device=cuda
tasks_per_node: 1         # one job is one process
mem_gb: 8                 # one job with the paper's replay buffer and validation worlds stays well under it
nodes: 1
partition: null           # null: the cluster's default partition
array_parallelism: 16     # at most this many of the sweep's jobs run at once
max_num_timeout: 0        # no automatic resubmission on timeout: resume with resume=true instead
submitit_folder: ${hydra.sweep.dir}/.submitit/%j   # Slurm's logs and submitit's pickles, per job
