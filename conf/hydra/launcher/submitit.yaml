# Slurm: hydra-submitit-launcher's `submitit_slurm` launcher submits each job of a -m sweep as a
# Slurm job (a job array) and waits for them all. Install it with `pip install -e ".[submitit]"`
# (or ".[launchers]"); run from a machine where `sbatch` works (a cluster's login node):
#   fbcl train -m seed=0,1,2 hydra/launcher=submitit hydra.launcher.partition=gpu
# Jobs run on other nodes, which cannot reach a server on 127.0.0.1, so no local MLflow server is
# started for them (the CLI only creates the store and experiment first). For many jobs, run one
# MLflow server the nodes can reach and pass logger.tracking_uri=http://HOST:PORT; a SQLite file on
# a network file system locks badly.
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
