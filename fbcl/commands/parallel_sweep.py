"""Around a ``-m`` sweep of the console script: one local ``mlflow server`` for jobs that run in parallel.

The sweep's first job is composed as Hydra will compose it, for its launcher and its store; when
the launcher runs jobs in parallel and the store is SQLite, :func:`parallel_tracking` runs
fbcl.tracking.server's single writer over the store for the sweep and hands the jobs its URI on
their command line (fbcl.tracking.server says why one writer).

    with parallel_tracking(["-m", "seed=0,1", "hydra/launcher=joblib"]) as argv:
        ...  # argv ends with logger.tracking_uri=http://127.0.0.1:PORT
"""

from __future__ import annotations

import contextlib
import logging
import socket
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlparse

from fbcl.commands.hydra_internals import basic_sweep, parse_args
from fbcl.tracking.server import REMOTE_LAUNCHERS, launcher_name, needs_single_writer, serve_store
from fbcl.tracking.store import artifact_location, client_for, ensure_experiment, logger_config, resolve_tracking_uri

log = logging.getLogger(__name__)

# The extra that installs each launcher's plugin (pyproject.toml), for the error when it is missing.
_EXTRAS = {
    "joblib": "joblib",
    "ray": "ray",
    "ray_aws": "ray",
    "submitit_slurm": "submitit",
    "submitit_local": "submitit",
}


@dataclass
class _Plan:
    """A parallel sweep over a SQLite store: its launcher, the store, the experiment and its artifact
    root, and whether the jobs may run on other machines (then no local server can serve them)."""

    launcher: str
    store_uri: str
    artifacts: str
    experiment: str
    remote: bool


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


def _ray_is_remote(launcher_cfg: Any) -> bool:
    """Whether ``hydra.launcher.ray.init.address`` names a Ray cluster on another machine."""
    address = launcher_cfg.get("ray", {}).get("init", {}).get("address")
    if address in (None, "", "auto", "local"):
        return False
    text = str(address)
    host = urlparse(text if "://" in text else f"ray://{text}").hostname or ""
    return host not in ("127.0.0.1", "localhost", "::1", socket.gethostname(), socket.getfqdn())


def _plan(overrides: Sequence[str]) -> _Plan | None:
    """The store a sweep's jobs would write to, when they need a single writer in front of it."""
    import importlib.util

    from hydra import compose, initialize_config_dir
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    from fbcl.config.loader import conf_dir
    from fbcl.config.schema import register_configs
    from fbcl.errors import ConfigError

    try:
        if _tracking_override(overrides)[1]:
            log.warning("logger.tracking_uri is swept: each job writes to its store directly, with no server")
            return None
        register_configs()
        # the config the first job composes: its launcher and its logger, experiment presets included
        with initialize_config_dir(config_dir=str(conf_dir()), version_base="1.3"):
            cfg = compose("config", overrides=_first_job(overrides), return_hydra_config=True)
        target = str(OmegaConf.select(cfg, "hydra.launcher._target_", default="") or "")
        name = launcher_name(target)
        settings = logger_config(cfg)
        uri = resolve_tracking_uri(settings)
        if not settings.enabled or not needs_single_writer(name, uri):
            return None
        remote = name in REMOTE_LAUNCHERS or (name == "ray" and _ray_is_remote(cfg.hydra.launcher))
        artifacts = artifact_location(uri, settings)
        # created here, once: parallel jobs would race creating the tables (and the server must not)
        ensure_experiment(client_for(uri), settings.experiment, artifacts)
    except (HydraException, OmegaConfBaseException, ConfigError) as exc:
        log.debug("sweep %s: no server (%s); the jobs report it when they run", list(overrides), exc)
        return None
    try:
        installed = importlib.util.find_spec(target.rsplit(".", 1)[0]) is not None
    except ModuleNotFoundError:
        installed = False
    if not installed:
        log.error(
            "hydra/launcher=%s needs its Hydra plugin: pip install -e '.[%s]'", name, _EXTRAS.get(name, "launchers")
        )
        return None
    assert artifacts is not None  # a SQLite store always has one
    return _Plan(name, uri, artifacts, settings.experiment, remote)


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
    """Around a ``-m`` sweep: when its launcher runs jobs in parallel and the jobs would write to a
    SQLite store, run fbcl.tracking.server's ``serve_store`` over that store for the sweep and yield
    ``overrides`` with ``logger.tracking_uri=http://127.0.0.1:PORT`` (replacing one given); else
    yield ``overrides`` unchanged and start nothing.

    ``overrides`` is the command line after the command (``["-m", "seed=0,1", "hydra/launcher=joblib"]``;
    flags are allowed). The launcher and the store are those the sweep's first job composes:
    ``hydra/launcher=`` (default basic) and ``logger.tracking_uri=``, else ``$MLFLOW_TRACKING_URI``,
    else ``sqlite:///<cwd>/outputs/mlflow.db``. Launchers whose jobs may run on other machines
    (submitit's Slurm, Ray on a remote cluster) cannot reach a server on 127.0.0.1: for them the
    store and experiment are only created up front (so the jobs do not race creating them) and a
    warning says to use a shared server.
    """
    argv = list(overrides)
    args = parse_args(argv)
    words = None if args is None else list(args.overrides)
    plan = _plan(words) if words is not None else None
    if plan is None or words is None:
        yield argv
        return
    if plan.remote:
        log.warning(
            "hydra/launcher=%s may run jobs on other machines, which cannot reach a local MLflow server: "
            "they write to %s directly (SQLite over a network file system may lose writes); on a "
            "cluster, run a shared server and pass logger.tracking_uri=http://HOST:PORT",
            plan.launcher,
            plan.store_uri,
        )
        yield argv
        return
    with serve_store(plan.store_uri, plan.artifacts, plan.experiment) as url:
        if url is None:
            yield argv
            return
        log.info(
            "hydra/launcher=%s runs jobs in parallel: they write to %s through %s", plan.launcher, plan.store_uri, url
        )
        yield _with_tracking_uri(argv, words, url)
