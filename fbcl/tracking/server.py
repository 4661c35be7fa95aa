"""One writer for parallel jobs: a local ``mlflow server`` in front of a SQLite store.

Hydra's basic launcher runs a sweep's jobs one after another in one process. joblib, Ray and
submitit run them in parallel processes, and parallel processes that all open a SQLite store race:
on a store that does not exist yet, all but one of them die creating its tables (measured: 3 of 4
processes). On an existing store SQLite's busy timeout (MLflow sets 20 s) queues their writes,
and nothing was lost in the same test, but every job still holds the file for each write.
:func:`parallel_tracking`, which the CLI wraps around every ``-m`` sweep, puts one
``mlflow server`` (the only process that opens the file) in front of the store the jobs would use
and hands the jobs its URI. Artifacts never pass through it: the experiment's artifact root is a
local folder (``outputs/mlartifacts``) that every job writes to directly, as without a server.

    with parallel_tracking(["-m", "seed=0,1", "hydra/launcher=joblib"]) as argv:
        ...  # argv ends with logger.tracking_uri=http://127.0.0.1:PORT

MLflow is imported by the functions that need it, never at import (see fbcl.tracking.store).
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import logging
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

from fbcl.tracking.store import (
    artifact_location,
    client_for,
    ensure_experiment,
    logger_config,
    resolve_tracking_uri,
    ui_command,
)

log = logging.getLogger(__name__)

HOST = "127.0.0.1"
START_TIMEOUT_S = 120.0  # it answers after about 6 s on 2 busy cores (15 s with MLflow's job runner)
STOP_TIMEOUT_S = 15.0  # SIGTERM, then SIGKILL to the server's whole process group
SERVER_LOG = "mlflow-server.log"  # beside the SQLite file (appended: two sweeps may share a store)
# Set for a sweep's jobs to "URL STORE": the local server they write through and the store behind it.
ENV_SERVED = "FBCL_MLFLOW_SERVED"

# The launcher's short name for each of Hydra's launcher classes (hydra.launcher._target_).
_TARGET_NAMES = {
    "BasicLauncher": "basic",
    "JoblibLauncher": "joblib",
    "RayLauncher": "ray",
    "RayAWSLauncher": "ray_aws",
    "SlurmLauncher": "submitit_slurm",
    "LocalLauncher": "submitit_local",
}
SEQUENTIAL_LAUNCHERS = frozenset({"basic"})  # every other launcher is taken to run jobs in parallel
# Their jobs may run on other machines, which cannot reach a server on this machine's 127.0.0.1.
REMOTE_LAUNCHERS = frozenset({"submitit", "submitit_slurm", "ray_aws"})
# The extra that installs each launcher's plugin (pyproject.toml), for the error when it is missing.
_EXTRAS = {
    "joblib": "joblib",
    "ray": "ray",
    "ray_aws": "ray",
    "submitit_slurm": "submitit",
    "submitit_local": "submitit",
}


def launcher_name(launcher: str | None) -> str:
    """``joblib`` for ``joblib``, ``hydra/launcher=joblib`` or the launcher's ``_target_`` class path
    (``hydra_plugins....JoblibLauncher``); ``basic`` for None or ""."""
    if not launcher:
        return "basic"
    name = launcher.rsplit("=", 1)[-1].strip()
    return _TARGET_NAMES.get(name.rsplit(".", 1)[-1], name)


def is_sqlite(tracking_uri: str) -> bool:
    """A SQLite store: ``sqlite:///...`` or a bare path ending in ``.db`` (as resolve_tracking_uri reads it)."""
    scheme = urlparse(tracking_uri).scheme
    return scheme == "sqlite" or (scheme == "" and tracking_uri.endswith(".db"))


def served_store(tracking_uri: str | None) -> str | None:
    """The SQLite store behind ``tracking_uri`` when that is the local server of the sweep this
    process is a job of (:func:`parallel_tracking`), else None. The server stops with the sweep, so
    a "where to look at the run" line should name the store (``mlflow ui --backend-store-uri ...``)."""
    url, _, store = os.environ.get(ENV_SERVED, "").partition(" ")
    return store if tracking_uri and store and tracking_uri.rstrip("/") == url else None


@contextlib.contextmanager
def _environ(values: dict[str, str]) -> Iterator[None]:
    """``values`` in os.environ (inherited by the jobs' processes) for the block, then as before."""
    old = {key: os.environ.get(key) for key in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for key, value in old.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def needs_single_writer(launcher: str, tracking_uri: str) -> bool:
    """Whether jobs of ``launcher`` (a name such as ``joblib`` or a ``_target_``) writing to
    ``tracking_uri`` need one process in front of the store: they run in parallel and it is SQLite."""
    return launcher_name(launcher) not in SEQUENTIAL_LAUNCHERS and is_sqlite(tracking_uri)


# -- the server ---------------------------------------------------------------------------------


def _free_port(host: str) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


def _die_with_parent() -> Callable[[], None] | None:
    """A preexec_fn asking Linux to SIGTERM the server when this process dies (even by SIGKILL),
    which ``mlflow server`` passes on to its uvicorn worker; None where prctl is not available.
    Linux sends it when the *thread* that started the server ends: start it from the thread that
    keeps the ``with`` block (the CLI's main thread)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl  # looked up before the fork, called after it
    except (OSError, AttributeError):
        return None
    pr_set_pdeathsig = 1

    def preexec() -> None:
        prctl(pr_set_pdeathsig, int(signal.SIGTERM), 0, 0, 0)

    return preexec


def _healthy(url: str) -> bool:
    try:
        # never through $http_proxy: the server is on this machine's loopback
        with urllib.request.build_opener(urllib.request.ProxyHandler({})).open(url + "/health", timeout=2) as response:
            return bool(response.status == 200)
    except (urllib.error.URLError, OSError):
        return False


def _tail(path: Path, offset: int, lines: int = 15) -> str:
    try:
        with open(path, "rb") as fh:
            fh.seek(offset)
            text = fh.read().decode("utf-8", "replace")
    except OSError:
        return ""
    return "\n".join(text.splitlines()[-lines:])


def _stop(proc: subprocess.Popen[bytes], timeout_s: float) -> None:
    """SIGTERM the server's process group (the CLI and its uvicorn worker), SIGKILL it after ``timeout_s``."""
    for sig, wait_s in ((signal.SIGTERM, timeout_s), (signal.SIGKILL, timeout_s)):
        if proc.poll() is not None:
            break
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            if sig == signal.SIGTERM:
                log.warning("MLflow server (pid %d) ignored SIGTERM for %.0f s: killing it", proc.pid, timeout_s)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)  # anything of its group still left (a worker whose parent died first)


@contextlib.contextmanager
def local_server(
    backend_store_uri: str,
    artifacts_dir: str | Path,
    *,
    experiments: Iterable[str] = (),
    host: str = HOST,
    start_timeout_s: float = START_TIMEOUT_S,
    stop_timeout_s: float = STOP_TIMEOUT_S,
) -> Iterator[str]:
    """Run ``mlflow server`` over ``backend_store_uri`` on ``host`` and a free port; yield its
    ``http://`` URI once it answers ``GET /health``; stop it when the block ends, however it ends.

    The store's tables and the ``experiments`` (artifact root ``artifacts_dir``) are created first,
    here: the server never creates the store, and runs made through it in those experiments keep
    their artifacts in ``artifacts_dir`` (clients write there directly: ``--no-serve-artifacts``),
    just as runs written to the SQLite file itself do, so ``mlflow ui`` on the file shows them later.
    An experiment the server creates itself gets a folder under ``artifacts_dir`` too.

    The server runs in its own process group, so a Ctrl-C meant for the jobs does not stop it
    before they record their runs as KILLED; on Linux it also dies with this process. Its output
    goes to ``mlflow-server.log`` beside a SQLite file (else in the temporary folder).
    """
    artifacts = str(artifacts_dir)
    if urlparse(artifacts).scheme == "":
        artifacts = str(Path(artifacts).expanduser().resolve())
        Path(artifacts).mkdir(parents=True, exist_ok=True)
    client = client_for(backend_store_uri)
    client.search_experiments(max_results=1)  # creates (or migrates) the tables, once, in this process
    for name in experiments:
        ensure_experiment(client, name, artifacts)

    sqlite = backend_store_uri.startswith("sqlite:///")
    log_dir = Path(backend_store_uri[len("sqlite:///") :]).parent if sqlite else Path(tempfile.gettempdir())
    log_path = log_dir / SERVER_LOG
    env = dict(os.environ)
    # MLflow's job runner (9 huey processes) serves GenAI jobs fbcl never submits: it doubles start-up.
    env["MLFLOW_SERVER_ENABLE_JOB_EXECUTION"] = "false"
    env.pop("MLFLOW_TRACKING_URI", None)

    started = time.monotonic()
    proc: subprocess.Popen[bytes] | None = None
    url = ""
    ready: float | None = None
    try:
        for attempt in range(3):  # the port is free when picked; another process may take it first
            port = _free_port(host)
            url = f"http://{host}:{port}"
            cmd = [
                sys.executable,
                "-m",
                "mlflow",
                "server",
                "--backend-store-uri",
                backend_store_uri,
                "--default-artifact-root",
                artifacts,
                "--no-serve-artifacts",
                "--host",
                host,
                "--port",
                str(port),
                "--workers",
                "1",  # one process opens the SQLite file: the point of the server
                "--uvicorn-opts",
                "--no-access-log",  # one line per request would fill the log in a long sweep
            ]
            with open(log_path, "ab") as out:
                offset = out.tell()
                proc = subprocess.Popen(
                    cmd,
                    stdin=subprocess.DEVNULL,
                    stdout=out,
                    stderr=subprocess.STDOUT,
                    env=env,
                    start_new_session=True,
                    preexec_fn=_die_with_parent(),
                )
            while proc.poll() is None and not _healthy(url):
                if time.monotonic() - started > start_timeout_s:
                    raise RuntimeError(
                        f"MLflow server at {url} did not answer within {start_timeout_s:.0f} s "
                        f"(its log: {log_path}):\n{_tail(log_path, offset)}"
                    )
                time.sleep(0.2)
            if proc.poll() is None:
                break
            tail = _tail(log_path, offset)
            if "address already in use" not in tail.lower() or attempt == 2:
                raise RuntimeError(
                    f"MLflow server over {backend_store_uri} exited with status {proc.returncode} "
                    f"before answering (its log: {log_path}):\n{tail}"
                )
        assert proc is not None
        log.info(
            "MLflow server %s started in %.1f s over %s (pid %d, log %s)",
            url,
            time.monotonic() - started,
            backend_store_uri,
            proc.pid,
            log_path,
        )
        ready = time.monotonic()
        yield url
    finally:
        if proc is not None:
            _stop(proc, stop_timeout_s)
            # said again here: the start line comes before Hydra sets up logging, so a CLI does not show it
            log.info(
                "MLflow server %s stopped (status %s; it took %.1f s to start)",
                url,
                proc.returncode,
                (ready or time.monotonic()) - started,
            )


# -- around a sweep -----------------------------------------------------------------------------


@dataclass
class _Plan:
    """A parallel sweep over a SQLite store: its launcher, the store, the experiment and its artifact
    root, and whether the jobs may run on other machines (then no local server can serve them)."""

    launcher: str
    store_uri: str
    artifacts: str
    experiment: str
    remote: bool


def _split_argv(argv: Sequence[str]) -> list[str] | None:
    """The overrides of a Hydra command line (flags such as ``-m`` left out), or None if Hydra
    would refuse it (Hydra then says why itself)."""
    from hydra._internal.utils import get_args_parser

    try:
        with contextlib.redirect_stderr(io.StringIO()):
            args = get_args_parser().parse_args(list(argv))
    except SystemExit:
        return None
    return list(args.overrides)


def _first_job(overrides: Sequence[str]) -> list[str]:
    """The overrides of the sweep's first job, as Hydra's basic sweeper expands them; sweeps it
    cannot expand (another sweeper's syntax) are left out."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    parsed = OverridesParser.create().parse_overrides(list(overrides))
    try:
        batches = BasicSweeper.split_arguments(parsed, None)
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
    SQLite store, run :func:`local_server` over that store for the sweep and yield ``overrides``
    with ``logger.tracking_uri=http://127.0.0.1:PORT`` (replacing one given); else yield
    ``overrides`` unchanged and start nothing.

    ``overrides`` is the command line after the command (``["-m", "seed=0,1", "hydra/launcher=joblib"]``;
    flags are allowed). The launcher and the store are those the sweep's first job composes:
    ``hydra/launcher=`` (default basic) and ``logger.tracking_uri=``, else ``$MLFLOW_TRACKING_URI``,
    else ``sqlite:///<cwd>/outputs/mlflow.db``. Launchers whose jobs may run on other machines
    (submitit's Slurm, Ray on a remote cluster) cannot reach a server on 127.0.0.1: for them the
    store and experiment are only created up front (so the jobs do not race creating them) and a
    warning says to use a shared server.
    """
    argv = list(overrides)
    words = _split_argv(argv)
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


@contextlib.contextmanager
def serve_store(store_uri: str, artifacts: str | Path, experiment: str) -> Iterator[str | None]:
    """For parallel jobs of this machine: :func:`local_server` over the SQLite ``store_uri`` as their
    one writer, with the environment their runs read (:data:`ENV_SERVED`), for the block. Yields the
    server's URI, or None when no server could start; the store and ``experiment`` exist by then,
    so the jobs can write to it directly. The sweep's CLI and the pipeline runner both use this."""
    with contextlib.ExitStack() as stack:
        try:
            url = stack.enter_context(local_server(store_uri, artifacts, experiments=[experiment]))
        except RuntimeError as exc:  # e.g. mlflow-skinny has no server: the store exists, so jobs can share it
            log.warning("no MLflow server (%s): the jobs write to %s directly", exc, store_uri)
            yield None
            return
        # MLflow prints each run's URL on this server, which stops with the jobs: the store's line instead
        served = {ENV_SERVED: f"{url} {store_uri}", "MLFLOW_SUPPRESS_PRINTING_URL_TO_STDOUT": "true"}
        # the jobs' MLflow clients (requests) would send a loopback URL to $http_proxy too
        loopback = f"{os.environ.get('no_proxy') or os.environ.get('NO_PROXY') or ''},{HOST},localhost".lstrip(",")
        served.update({"no_proxy": loopback, "NO_PROXY": loopback})
        try:
            with _environ(served):
                yield url
        finally:
            log.info("the runs: %s", ui_command(store_uri))
