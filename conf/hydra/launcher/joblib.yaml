# Parallel jobs on this machine: hydra-joblib-launcher runs each job of a -m sweep in a worker
# process (joblib's loky backend). Install it with `pip install -e ".[joblib]"` (or ".[launchers]").
#   fbcl train -m seed=0,1 hydra/launcher=joblib
# For a few independent jobs (seeds, ablations) on one machine. Over a SQLite store the CLI puts one
# local `mlflow server` in front of it for the sweep (fbcl.tracking.server, docs/tracking.md).
#
# This file takes the plugin's own hydra/launcher/joblib's place (conf/ comes before the plugins'
# configs on Hydra's search path); Hydra 1.3 still checks it against the plugin's schema of that
# name, with a deprecation warning, so every key here is one of the plugin's.
_target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
# Jobs at once. 2: for a 2-core machine, where every job sets torch_threads (2) torch threads, so
# 2 jobs already give each core 2 torch threads during network updates; more jobs only queue for
# the same cores and add memory (each job has its own PyBullet worlds and replay buffer). Much of a
# job is single-threaded (PyBullet stepping, Python, MLflow writes), which is where 2 jobs win over
# 1. Add torch_threads=1 to the sweep so 2 jobs use 2 threads in all. On a bigger machine:
# n_jobs = cores // torch_threads (hydra.launcher.n_jobs=8). -1 would be one job per core.
n_jobs: 2
backend: null          # the plugin always uses loky (Hydra's jobs cannot run in threads)
prefer: processes
require: null
verbose: 0             # > 0: joblib prints its progress
timeout: null          # seconds per job; null: no limit
pre_dispatch: 2*n_jobs
batch_size: auto
temp_folder: null
max_nbytes: null
mmap_mode: r
