"""The commands behind ``fbcl <command>``: each a plain ``run(cfg, verb) -> dict``, named in
``registry``; beside them what the entry points share: ``common`` (the world from config, ``out=``,
result files), ``overrides`` (what a command reads), ``hydra_internals`` (every use of Hydra's
private API) and ``parallel_sweep`` (one MLflow writer for a ``-m`` sweep's parallel jobs)."""
