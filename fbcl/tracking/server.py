"""One writer for parallel jobs: a local ``mlflow server`` in front of a SQLite store.

Hydra's basic launcher runs a sweep's jobs one after another in one process. joblib, Ray and
submitit run them in parallel processes, and parallel processes that all open a SQLite store race:
on a store that does not exist yet, all but one of them die creating its tables (measured: 3 of 4
processes). On an existing store SQLite's busy timeout (MLflow sets 20 s) queues their writes,
and nothing was lost in the same test, but every job still holds the file for each write.
:func:`serve_store` puts one ``mlflow server`` (the only process that opens the file) in front of
the store the jobs would use, for the jobs to write through. Artifacts never pass through it: the
experiment's artifact root is a local folder (``outputs/mlartifacts``) that every job writes to
directly, as without a server. This module owns the server, which launchers need one
(:func:`needs_single_writer`), which launchers run jobs on other machines and the store they
cannot use (:func:`runs_elsewhere`, :func:`check_store_for_launcher`), and how a job tells that it
writes through one (:func:`served_store`); the console script decides for a ``-m`` sweep
(fbcl.commands.parallel_sweep), the pipeline runner for its stages.

    with serve_store("sqlite:////data/mlflow.db", "/data/mlartifacts", "fbcl") as url:
        ...  # jobs started here write through url (http://127.0.0.1:PORT)

MLflow is imported by the functions that need it, never at import (see fbcl.tracking.store).
"""

from __future__ import annotations

import contextlib
import ctypes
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
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

from fbcl.errors import ConfigError
from fbcl.tracking.store import (
    client_for,
    ensure_experiment,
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
# Their jobs may run on other machines, which cannot reach a server on this machine's 127.0.0.1
# (fbcl's presets submitit and ray_cluster, the plugins' submitit_slurm and ray_aws). The `ray`
# launcher is among them when it connects to a cluster (runs_elsewhere).
REMOTE_LAUNCHERS = frozenset({"submitit", "submitit_slurm", "ray_aws", "ray_cluster"})
ENV_RAY_ADDRESS = "RAY_ADDRESS"  # what ray.init connects to when its address is null or "auto"
_LOOPBACK = frozenset({"127.0.0.1", "localhost", "::1"})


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
    process is a job of (:func:`serve_store`), else None. The server stops with the sweep, so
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


# -- launchers whose jobs run on other machines ------------------------------------------------


def _node(cfg: Any, *keys: str) -> Any:
    """``cfg[keys[0]][keys[1]]...`` of a mapping or DictConfig, None where a key is missing."""
    for key in keys:
        cfg = cfg.get(key) if hasattr(cfg, "get") else None
    return cfg


def _name_of(launcher_cfg: Mapping[str, Any] | str | None) -> str:
    if launcher_cfg is None or isinstance(launcher_cfg, str):
        return launcher_name(launcher_cfg)
    return launcher_name(str(_node(launcher_cfg, "_target_") or ""))


def ray_address(launcher_cfg: Mapping[str, Any] | str | None) -> str | None:
    """The Ray cluster a Ray launcher's ``ray.init`` connects to, or None when it starts an instance
    of its own. ``launcher_cfg`` is the composed ``hydra.launcher`` node (its ``ray.init.address``)
    or a launcher's name (fbcl's presets: ``ray`` reads ``$RAY_ADDRESS``, ``ray_cluster`` connects).

    As ray.init reads it: ``local`` starts an instance of its own; null (or "") takes ``$RAY_ADDRESS``
    when set; ``auto`` takes ``$RAY_ADDRESS``, else the cluster `ray start` began on this machine;
    anything else (``HOST:6379``, ``ray://HOST:10001``) is a cluster's address.
    """
    name = _name_of(launcher_cfg)
    if name not in ("ray", "ray_cluster"):
        return None
    if launcher_cfg is None or isinstance(launcher_cfg, str):
        address = "auto" if name == "ray_cluster" else None  # what the presets of those names say
    else:
        address = _node(launcher_cfg, "ray", "init", "address")
    text = "" if address is None else str(address).strip()
    if text not in ("", "auto"):
        return None if text == "local" else text
    env = os.environ.get(ENV_RAY_ADDRESS) or None
    if env is not None:  # ray.init takes it over a null or "auto" address
        return None if env == "local" else env
    return "auto" if text == "auto" else None


def runs_elsewhere(launcher_cfg: Mapping[str, Any] | str | None) -> bool:
    """Whether the jobs of this launcher may run on other machines: Slurm (submitit's
    ``SlurmLauncher``: fbcl's ``submitit`` preset, the plugin's ``submitit_slurm``), Ray on AWS, and
    Ray connected to a cluster (:func:`ray_address`; a cluster begun on this machine may still have
    nodes on others). Not basic, joblib, submitit's local executor, or a Ray instance of its own.

    ``launcher_cfg``: the composed ``hydra.launcher`` node (a mapping with ``_target_``), or a launcher
    name (``ray``, ``hydra/launcher=submitit``) or ``_target_`` class path, read as fbcl's preset of
    that name would be; None is the basic launcher.
    """
    name = _name_of(launcher_cfg)
    if name in ("ray", "ray_cluster"):
        return ray_address(launcher_cfg) is not None
    return name in REMOTE_LAUNCHERS


def check_store_for_launcher(
    tracking_uri: str, launcher_cfg: Mapping[str, Any] | str | None, *, name: str | None = None
) -> None:
    """Refuse (ConfigError) a SQLite store for jobs that may run on other machines (:func:`runs_elsewhere`):
    it is one file on this machine, a server on this machine's 127.0.0.1 is out of their reach, and
    SQLite over a network file system loses writes. Any store is fine for jobs of this machine.

    ``tracking_uri``: the store the jobs would write to, as fbcl.tracking.store.resolve_tracking_uri
    gives it (``logger.tracking_uri``, else ``$MLFLOW_TRACKING_URI``, else the default SQLite file).
    ``launcher_cfg``: as for :func:`runs_elsewhere`. ``name``: the launcher as the error shows it
    (the ``hydra/launcher`` choice), else the one ``launcher_cfg`` gives. A server on 127.0.0.1 only
    draws a warning: it serves a cluster whose nodes are all this machine.
    """
    if not runs_elsewhere(launcher_cfg):
        return
    shown = name or _name_of(launcher_cfg)
    address = ray_address(launcher_cfg)
    where = f"the Ray cluster at {address}" if address is not None else "other machines"
    if is_sqlite(tracking_uri):
        raise ConfigError(
            f"hydra/launcher={shown} runs jobs on {where}, which cannot share the SQLite store "
            f"{tracking_uri} (logger.tracking_uri, else $MLFLOW_TRACKING_URI, else outputs/mlflow.db): it is "
            f"a file on this machine, a local MLflow server on 127.0.0.1 is out of their reach, and SQLite "
            f"on a network file system loses writes. Run one MLflow server over PostgreSQL that every node "
            f"reaches (mlflow server --backend-store-uri postgresql+psycopg://USER:PASSWORD@DBHOST:5432/mlflow "
            f"--artifacts-destination /shared/mlartifacts --host 0.0.0.0 --port 5000) and give the sweep "
            f"logger.tracking_uri=http://SERVER:5000 (or MLFLOW_TRACKING_URI); docs/pipelines.md, "
            f"'On a cluster'"
        )
    host = urlparse(tracking_uri).hostname
    if host in _LOOPBACK:
        log.warning(
            "hydra/launcher=%s runs jobs on %s, which reach %s only where they run on this machine",
            shown,
            where,
            tracking_uri,
        )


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


def healthy(url: str) -> bool:
    """Whether the MLflow server at ``url`` answers its ``/health`` endpoint within 2 s."""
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
            while proc.poll() is None and not healthy(url):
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


@contextlib.contextmanager
def serve_store(store_uri: str, artifacts: str | Path, experiment: str) -> Iterator[str | None]:
    """For parallel jobs of this machine: :func:`local_server` over the SQLite ``store_uri`` as their
    one writer, with the environment their runs read (:data:`ENV_SERVED`), for the block. Yields the
    server's URI, or None when no server could start; the store and ``experiment`` exist by then,
    so the jobs can write to it directly. When the block ends, the line of how to open the
    experiment's runs table on the store is logged."""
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
        made = client_for(store_uri).get_experiment_by_name(experiment)  # by local_server, before it started
        runs = ui_command(store_uri, made.experiment_id if made is not None else None)
        try:
            with _environ(served):
                yield url
        finally:
            log.info("the runs: %s", runs)
