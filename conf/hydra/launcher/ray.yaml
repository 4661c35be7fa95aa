# Parallel jobs with Ray on this machine: hydra-ray-launcher's `ray` launcher runs each job of a -m
# sweep as a task of a Ray instance of its own, which it starts for the sweep and stops afterwards.
# Install it with `pip install -e ".[ray]"` (or ".[launchers]"; Ray's wheel is about 80 MB).
#   fbcl train -m seed=0,1 hydra/launcher=ray torch_threads=1
# Over a SQLite store, the jobs write through one local `mlflow server` the CLI starts for the sweep
# (docs/tracking.md). For a Ray cluster (`ray start`, RAY_ADDRESS) use hydra/launcher=ray_cluster:
# this preset's settings make an instance of its own, which ray.init refuses when it connects to a
# cluster, so with RAY_ADDRESS set the sweep is refused before any job (unset it, or pass
# hydra.launcher.ray.init.address=local).
#
# This file takes the plugin's own hydra/launcher/ray's place (conf/ comes before the plugins'
# configs on Hydra's search path) and is checked against its schema (with a deprecation warning).
_target_: hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher
ray:
  init:  # keyword arguments of ray.init
    # local: a new instance even where `ray start` ran on this machine. $RAY_ADDRESS, where set, is
    # read here so that a sweep meant for a cluster is refused rather than run on this machine.
    address: ${oc.env:RAY_ADDRESS,local}
    # 2 CPUs (this machine's cores) so 2 jobs run at once, each a 1-CPU task (its torch_threads
    # still decide its threads: add torch_threads=1 for a fair split); no dashboard (a web server
    # and several processes nobody looks at in a sweep); a small object store, since jobs pass only
    # their return values through it.
    num_cpus: 2
    include_dashboard: false
    object_store_memory: 78643200   # 75 MiB, the plugin's own default (Ray's minimum)
  remote:  # options of ray.remote for each job, e.g. num_cpus: 2 to give each job 2 of the CPUs
    num_cpus: 1
