# Parallel jobs with Ray: hydra-ray-launcher's `ray` launcher runs each job of a -m sweep as a Ray
# task. Install it with `pip install -e ".[ray]"` (or ".[launchers]"; Ray's wheel is about 80 MB).
#   fbcl train -m seed=0,1 hydra/launcher=ray                          # a Ray instance of its own
#   RAY_ADDRESS=auto fbcl train -m seed=0,1 hydra/launcher=ray         # the cluster `ray start` began here
#   RAY_ADDRESS=ray://head:10001 fbcl train -m ... hydra/launcher=ray  # an existing remote cluster
# With RAY_ADDRESS unset, ray.init starts a local instance for the sweep and stops it afterwards.
# Over a SQLite store, local jobs write through one `mlflow server` the CLI starts for the sweep; jobs
# on a remote cluster cannot reach it: give them a shared server (logger.tracking_uri=http://HOST:PORT).
#
# This file takes the plugin's own hydra/launcher/ray's place (conf/ comes before the plugins'
# configs on Hydra's search path) and is checked against its schema (with a deprecation warning).
_target_: hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher
ray:
  init:  # keyword arguments of ray.init (a local instance ignores none of them)
    address: ${oc.env:RAY_ADDRESS,null}   # null: start a local instance
    # A local instance: 2 CPUs (this machine's cores) so 2 jobs run at once, each a 1-CPU task
    # (its torch_threads still decide its threads: add torch_threads=1 for a fair split); no
    # dashboard (a web server and several processes nobody looks at in a sweep); a small object
    # store, since jobs pass only their return values through it. Set these to null to connect
    # to an existing cluster that has its own resources (ray.init refuses them then).
    num_cpus: 2
    include_dashboard: false
    object_store_memory: 78643200   # 75 MiB, the plugin's own default (Ray's minimum)
  remote:  # options of ray.remote for each job, e.g. num_cpus: 2 to give each job 2 of the CPUs
    num_cpus: 1
