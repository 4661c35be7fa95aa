"""Around a ``-m`` sweep of the console script: the store its jobs may use, and one local ``mlflow
server`` for jobs that run in parallel on this machine.

The sweep's first job is composed as Hydra will compose it, for its launcher and its store. Before
any job runs, :func:`parallel_tracking` refuses (ConfigError) a SQLite store for a launcher whose
jobs run on other machines (fbcl.tracking.server.check_store_for_launcher) and Ray settings that
``ray.init`` would refuse when it connects to a cluster (:func:`check_ray_init`). Then, when the
launcher runs jobs in parallel on this machine and the store is SQLite, it runs
fbcl.tracking.server's single writer over the store for the sweep and hands the jobs its URI on
their command line (fbcl.tracking.server says why one writer); jobs on other machines get the
store ``$MLFLOW_TRACKING_URI`` names on their command line instead, as their own environment is
not this process's.

    with parallel_tracking(["-m", "seed=0,1", "hydra/launcher=joblib"]) as argv:
        ...  # argv ends with logger.tracking_uri=http://127.0.0.1:PORT
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from fbcl.commands.hydra_internals import basic_sweep, parse_args
from fbcl.errors import ConfigError
from fbcl.tracking.server import (
    check_store_for_launcher,
    launcher_name,
    needs_single_writer,
    ray_address,
    runs_elsewhere,
    serve_store,
)
from fbcl.tracking.store import artifact_location, client_for, ensure_experiment, logger_config, resolve_tracking_uri

__all__ = ["check_ray_init", "check_store_for_launcher", "parallel_tracking"]

log = logging.getLogger(__name__)

# The extra that installs each launcher's plugin (pyproject.toml), for the error when it is missing.
_EXTRAS = {
    "joblib": "joblib",
    "ray": "ray",
    "ray_aws": "ray",
    "submitit_slurm": "submitit",
    "submitit_local": "submitit",
}
# ray.init's arguments that make a Ray instance of its own, which it refuses when it connects to a cluster
_RAY_INSTANCE_ONLY = ("num_cpus", "num_gpus", "resources", "labels", "object_store_memory")


@dataclass
class _Plan:
    """Where a sweep's jobs write: the launcher (its ``hydra/launcher`` choice), the store, the
    experiment and, for a SQLite store, its artifact root; whether the jobs may run on other
    machines (then no local server can serve them), and whether the store must go on the jobs'
    command line (it came from this process's ``$MLFLOW_TRACKING_URI``, which they may not have)."""

    launcher: str
    store_uri: str
    artifacts: str | None
    experiment: str
    remote: bool
    pin: bool = False


def check_ray_init(launcher_cfg: Mapping[str, Any], *, name: str | None = None) -> None:
    """Refuse (ConfigError) a Ray launcher that connects to a cluster with settings of a Ray instance
    of its own (``num_cpus``, ``object_store_memory``, ...): ``ray.init`` would refuse them only after
    the sweep began. ``object_store_memory`` must be there as null: hydra-ray-launcher adds 75 MiB
    where it is missing. ``launcher_cfg``: the composed ``hydra.launcher`` node; other launchers pass.
    """
    address = ray_address(launcher_cfg)
    if address is None:
        return
    init = launcher_cfg.get("ray", {}).get("init", {}) or {}
    given = [f"{key}={init[key]}" for key in _RAY_INSTANCE_ONLY if init.get(key) is not None]
    if "object_store_memory" not in init:
        given.append("object_store_memory missing (the plugin then sets 75 MiB)")
    if given:
        shown = name or "ray"
        raise ConfigError(
            f"hydra/launcher={shown}: ray.init connects to the Ray cluster at {address} (hydra.launcher.ray.init"
            f".address, else $RAY_ADDRESS), which refuses hydra.launcher.ray.init.{', '.join(given)}: settings of "
            f"a Ray instance of its own. For a cluster use hydra/launcher=ray_cluster (RAY_ADDRESS=HOST:6379); "
            f"for an instance of its own on this machine unset RAY_ADDRESS or pass "
            f"hydra.launcher.ray.init.address=local"
        )


def _first_job(overrides: Sequence[str]) -> list[str]:
    """The overrides of the sweep's first job, as Hydra's basic sweeper expands them; sweeps it
    cannot expand (another sweeper's syntax) are left out."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    parsed = OverridesParser.create().parse_overrides(list(overrides))
    try:
        batches = basic_sweep(parsed)
    except HydraException:
        return [str(o.input_line) for o in parsed if not o.is_sweep_override()]
    return list(batches[0][0]) if batches and batches[0] else []


def _tracking_override(overrides: Sequence[str]) -> tuple[int | None, bool]:
    """(index in ``overrides`` of the last ``logger.tracking_uri=`` override or None, whether it is a sweep)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    found: tuple[int | None, bool] = (None, False)
    for i, o in enumerate(OverridesParser.create().parse_overrides(list(overrides))):
        if o.key_or_group == "logger.tracking_uri":
            found = (i, o.is_sweep_override())  # the last one wins, as in Hydra
    return found


def _swept_values(overrides: Sequence[str], index: int) -> list[str]:
    """The values of the sweep override at ``index`` (``logger.tracking_uri=a.db,b.db``)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    return [str(v) for v in OverridesParser.create().parse_overrides(list(overrides))[index].sweep_iterator()]


def _plan(overrides: Sequence[str]) -> _Plan | None:
    """Where a sweep's jobs would write, when that needs something of the launching process (a
    single writer in front of a SQLite store, the store on the jobs' command line); None when not.
    Raises ConfigError for a store or Ray settings the launcher cannot use (see the module)."""
    import importlib.util

    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from fbcl.config.loader import conf_dir
    from fbcl.config.schema import register_configs

    try:
        register_configs()
        # the config the first job composes: its launcher and its logger, experiment presets included
        with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
            cfg = compose("config", overrides=_first_job(overrides), return_hydra_config=True)
        target = str(OmegaConf.select(cfg, "hydra.launcher._target_", default="") or "")
        name = launcher_name(target)
        choice = str(OmegaConf.select(cfg, "hydra.runtime.choices.hydra/launcher", default=None) or name)
        launcher_cfg = cfg.hydra.launcher  # read lazily: its other keys may name what a job sets
        settings = logger_config(cfg)
        if not settings.enabled:
            return None
        index, swept = _tracking_override(overrides)
        if swept and index is not None:
            stores = [
                resolve_tracking_uri(dataclasses.replace(settings, tracking_uri=v))
                for v in _swept_values(overrides, index)
            ]
        else:
            stores = [resolve_tracking_uri(settings)]
    except (HydraException, OmegaConfBaseException, ConfigError) as exc:
        log.debug("sweep %s: nothing to set up (%s); the jobs report it when they run", list(overrides), exc)
        return None
    # refused here, before any job: what the launcher cannot use
    check_ray_init(launcher_cfg, name=choice)
    for store in stores:
        check_store_for_launcher(store, launcher_cfg, name=choice)
    if swept:
        log.warning("logger.tracking_uri is swept: each job writes to its store directly, with no server")
        return None
    uri = stores[0]
    if name != "basic":
        try:
            installed = importlib.util.find_spec(target.rsplit(".", 1)[0]) is not None
        except ModuleNotFoundError:
            installed = False
        if not installed:
            log.error(
                "hydra/launcher=%s needs its Hydra plugin: pip install -e '.[%s]'",
                choice,
                _EXTRAS.get(name, "launchers"),
            )
            return None
    if runs_elsewhere(launcher_cfg):
        return _Plan(choice, uri, None, settings.experiment, remote=True, pin=not settings.tracking_uri)
    if not needs_single_writer(name, uri):
        return None
    artifacts = artifact_location(uri, settings)
    try:
        # created here, once: parallel jobs would race creating the tables (and the server must not)
        ensure_experiment(client_for(uri), settings.experiment, artifacts)
    except ConfigError as exc:  # a deleted experiment: each job refuses it
        log.debug("sweep %s: no server (%s); the jobs report it when they run", list(overrides), exc)
        return None
    assert artifacts is not None  # a SQLite store always has one
    return _Plan(choice, uri, artifacts, settings.experiment, remote=False)


def _with_tracking_uri(argv: list[str], overrides: list[str], uri: str) -> list[str]:
    """``argv`` with its ``logger.tracking_uri`` override replaced by ``uri``, or ``uri`` added right
    after its last override (Hydra's argument parser takes the overrides as one run of words)."""
    # where each override stands in argv: matched from the end, past any flag values among them
    places: list[int] = []
    at = len(argv) - 1
    for text in reversed(overrides):
        while argv[at] != text:
            at -= 1
        places.insert(0, at)
        at -= 1
    new = list(argv)
    index, _ = _tracking_override(overrides)
    if index is not None:
        word = argv[places[index]]
        prefix = word[: len(word) - len(word.lstrip("+"))]
        new[places[index]] = f"{prefix}logger.tracking_uri={uri}"
    else:
        new.insert(places[-1] + 1 if places else len(new), f"logger.tracking_uri={uri}")
    return new


@contextlib.contextmanager
def parallel_tracking(overrides: Sequence[str]) -> Iterator[list[str]]:
    """Around a ``-m`` sweep: check the store and the launcher, then, when the launcher runs jobs in
    parallel on this machine and they would write to a SQLite store, run fbcl.tracking.server's
    ``serve_store`` over that store for the sweep and yield ``overrides`` with
    ``logger.tracking_uri=http://127.0.0.1:PORT`` (replacing one given); else yield ``overrides``
    unchanged (but see below) and start nothing.

    ``overrides`` is the command line after the command (``["-m", "seed=0,1", "hydra/launcher=joblib"]``;
    flags are allowed). The launcher and the store are those the sweep's first job composes:
    ``hydra/launcher=`` (default basic) and ``logger.tracking_uri=``, else ``$MLFLOW_TRACKING_URI``,
    else ``sqlite:///<cwd>/outputs/mlflow.db``. Launchers whose jobs may run on other machines
    (submitit's Slurm, Ray connected to a cluster: fbcl.tracking.server.runs_elsewhere) are refused
    a SQLite store with a ConfigError before any job runs; a server store they get from
    ``$MLFLOW_TRACKING_URI`` is put on their command line as ``logger.tracking_uri=``, since a job
    on another node reads its own environment. Ray settings ``ray.init`` would refuse when it
    connects to a cluster are refused too (:func:`check_ray_init`).
    """
    argv = list(overrides)
    args = parse_args(argv)
    words = None if args is None else list(args.overrides)
    plan = _plan(words) if words is not None else None
    if plan is None or words is None:
        yield argv
        return
    if plan.remote:
        if plan.pin:
            log.info("hydra/launcher=%s: the jobs write to %s (logger.tracking_uri)", plan.launcher, plan.store_uri)
            yield _with_tracking_uri(argv, words, plan.store_uri)
        else:
            yield argv
        return
    assert plan.artifacts is not None  # a local server's store is SQLite
    with serve_store(plan.store_uri, plan.artifacts, plan.experiment) as url:
        if url is None:
            yield argv
            return
        log.info(
            "hydra/launcher=%s runs jobs in parallel: they write to %s through %s", plan.launcher, plan.store_uri, url
        )
        yield _with_tracking_uri(argv, words, url)
