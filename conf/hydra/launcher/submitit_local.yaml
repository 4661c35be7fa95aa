# Jobs through submitit's local executor: hydra-submitit-launcher's `submitit_local` runs each job of
# a -m sweep as a process of this machine that submitit starts and watches, as its Slurm executor
# would on a cluster node (pickled job, timeout, log files under .submitit/), and waits for them all.
# Install it with `pip install -e ".[submitit]"` (or ".[launchers]").
#   fbcl train -m seed=0,1 hydra/launcher=submitit_local torch_threads=1
# For trying a Slurm sweep on one machine: the same pickling, folders and results as
# hydra/launcher=submitit, without sbatch. Every job starts at once (no queue, no
# array_parallelism): keep the jobs times torch_threads at or under the cores. Over a SQLite store
# the CLI puts one local `mlflow server` in front of it for the sweep (docs/tracking.md).
#
# This file takes the plugin's own hydra/launcher/submitit_local's place (conf/ comes before the
# plugins' configs on Hydra's search path); Hydra 1.3 still checks it against the plugin's schema of
# that name, with a deprecation warning, so every key here is one of the plugin's.
_target_: hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher
submitit_folder: ${hydra.sweep.dir}/.submitit/%j   # each job's pickles and logs (%j: its process id)
timeout_min: 240          # a job still running then is stopped (resume=true continues it)
cpus_per_task: null       # not enforced by the local executor
gpus_per_node: null       # fbcl trains on CPU (device=cpu); with device=cuda: sets CUDA_VISIBLE_DEVICES
tasks_per_node: 1         # one job is one process
mem_gb: null              # not enforced by the local executor
nodes: 1                  # the local executor runs on this machine only
name: ${hydra.job.name}
stderr_to_stdout: false
