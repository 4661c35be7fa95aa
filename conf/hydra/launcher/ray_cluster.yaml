# Jobs on a Ray cluster: hydra-ray-launcher's RayLauncher connects to a running cluster and runs each
# job of a -m sweep as one of its tasks, on whichever node has the resources. Install it with
# `pip install -e ".[ray]"` on every node, with the same fbcl, torch and Python (the jobs import fbcl
# there; Ray ships only the composed config and the task).
#   RAY_ADDRESS=HEAD:6379 MLFLOW_TRACKING_URI=http://SERVER:5000 \
#     fbcl train -m seed=0,1,2,3 hydra/launcher=ray_cluster torch_threads=1
#   fbcl train -m ... hydra/launcher=ray_cluster hydra.launcher.ray.init.address=ray://HEAD:10001
# The jobs may run on any node, so their store must be one server every node reaches: a SQLite store
# (the default outputs/mlflow.db included) is refused before any job (docs/pipelines.md, "On a
# cluster"). A $MLFLOW_TRACKING_URI of the launching shell is passed to the jobs as
# logger.tracking_uri (a job reads its own node's environment, not this one's). The sweep folder
# (hydra.sweep.dir) must be one every node sees: the jobs write their outputs and the sweep's lock there.
#
# No plugin config has this name, so no schema checks this file: its keys are RayLauncher's own.
_target_: hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher
ray:
  init:  # keyword arguments of ray.init
    address: ${oc.env:RAY_ADDRESS,auto}   # auto: $RAY_ADDRESS, else the cluster `ray start` began here
    # The cluster has its own resources: ray.init refuses these when it connects. object_store_memory
    # is here as null because the plugin sets 75 MiB where the key is missing.
    num_cpus: null
    object_store_memory: null
  remote:  # options of ray.remote for each job: resources a node must have for it
    num_cpus: 1   # e.g. hydra.launcher.ray.remote.num_cpus=4 with torch_threads=4
    # +hydra.launcher.ray.remote.resources={gpu_node:1} places jobs on nodes started with
    # `ray start --resources='{"gpu_node": 1}'`
