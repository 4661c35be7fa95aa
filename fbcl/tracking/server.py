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
(:func:`needs_single_writer`) and how a job tells that it writes through one (:func:`served_store`);
the console script decides for a ``-m`` sweep (fbcl.commands.parallel_sweep), the pipeline runner
for its stages.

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
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from urllib.parse import urlparse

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
# Their jobs may run on other machines, which cannot reach a server on this machine's 127.0.0.1.
REMOTE_LAUNCHERS = frozenset({"submitit", "submitit_slurm", "ray_aws"})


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
