"""One writer per run: a pipeline job holds a lock file for its config while it runs, so a second
pipeline process never takes over a run whose process is alive.

The file, ``<dir>/<command>-<config hash>.json`` (beside a SQLite store, ``fbcl-writers/``), holds
the writer's pid, host and a heartbeat time the job rewrites every HEARTBEAT_S seconds; the job
holds an exclusive ``flock`` on it while it runs and removes it when it ends, however it ends short
of ``kill -9`` or a power loss. A writer is alive when, on this host, its lock is still held (the
kernel drops it with the process, whatever its pid becomes), or, on another host, its heartbeat is
younger than STALE_S. A RUNNING run whose writer is dead is resumed, as before.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from fbcl.errors import ConfigError

log = logging.getLogger(__name__)

WRITERS_DIR = "fbcl-writers"  # beside a SQLite store; else outputs/pipelines/.writers under the working dir
HEARTBEAT_S = 20.0
STALE_S = 90.0  # a heartbeat older than this, from another host, is a writer that died
_ACQUIRE_TRIES = 5  # a reader probing the lock holds it for an instant: try again a few times


class WriterBusy(ConfigError):
    """The run a job would write is being written by another live process."""


@dataclass(frozen=True)
class Writer:
    pid: int
    host: str
    heartbeat: float  # time.time() of its last heartbeat
    job: str = ""

    def __str__(self) -> str:
        return f"{self.pid}@{self.host}"


def writers_dir(tracking_uri: str, workdir: Path) -> Path:
    """Where the lock files of the jobs writing into ``tracking_uri`` live: beside a SQLite file,
    else under the working directory (every pipeline over a server from here shares it)."""
    if tracking_uri.startswith("sqlite:///"):
        return Path(tracking_uri[len("sqlite:///") :]).parent / WRITERS_DIR
    return workdir / "outputs" / "pipelines" / ".writers"


def lock_path(directory: Path, command: str, config_hash: str) -> Path:
    return directory / f"{command}-{config_hash}.json"


def _host() -> str:
    return socket.gethostname()


def _read(path: Path) -> Writer | None:
    try:
        data = json.loads(path.read_text() or "{}")
        return Writer(int(data["pid"]), str(data["host"]), float(data["heartbeat"]), str(data.get("job", "")))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _flock_free(path: Path) -> bool | None:
    """Whether nobody holds the lock on ``path`` (None: cannot tell, no fcntl or no file)."""
    fcntl = _fcntl()
    if fcntl is None:
        return None
    try:
        handle = open(path, "a")  # noqa: SIM115 - closed below
    except OSError:
        return None
    with handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return False
        fcntl.flock(handle, fcntl.LOCK_UN)
        return True


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    try:  # a zombie (dead, not yet reaped) is not a writer
        stat = Path(f"/proc/{pid}/stat").read_text()
        return stat.rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def alive(writer: Writer, path: Path | None = None, now: float | None = None) -> bool:
    """A writer on this host is alive while its lock on ``path`` is held (or, where locks cannot be
    probed, while its pid runs); one on another host while its heartbeat is fresh."""
    if writer.host == _host():
        free = _flock_free(path) if path is not None else None
        return _pid_alive(writer.pid) if free is None else not free
    return (time.time() if now is None else now) - writer.heartbeat < STALE_S


def live_writer(directory: Path, command: str, config_hash: str) -> Writer | None:
    """The live process writing the run of this config, or None (no lock file, or its writer died)."""
    path = lock_path(directory, command, config_hash)
    if not path.is_file():
        return None
    writer = _read(path)
    if writer is None:  # being written this instant: the lock says whether someone holds it
        return Writer(0, _host(), time.time(), "") if _flock_free(path) is False else None
    return writer if alive(writer, path) else None


def _write(handle: TextIO, payload: dict[str, Any]) -> None:
    handle.seek(0)
    handle.truncate()
    handle.write(json.dumps(payload))
    handle.flush()


def _fcntl() -> Any:
    """The fcntl module, or None where the platform has none (then the pid and heartbeat alone)."""
    try:
        import fcntl
    except ImportError:
        return None
    return fcntl


def _take(path: Path, config_hash: str, job: str) -> TextIO:
    """The lock file opened and locked; WriterBusy when another process holds it."""
    fcntl = _fcntl()
    for attempt in range(_ACQUIRE_TRIES):
        handle = open(path, "a+")  # noqa: SIM115 - held for the job, closed by the caller
        if fcntl is not None:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                handle.close()
                if attempt + 1 < _ACQUIRE_TRIES:
                    time.sleep(0.2)
                    continue
                raise WriterBusy(
                    f"{job}: the run of config {config_hash} is being written by process "
                    f"{_read(path) or 'unknown'} (lock file {path})"
                ) from None
        # the file may have been removed (its writer ended) between open and lock: lock the new one
        try:
            same = os.fstat(handle.fileno()).st_ino == os.stat(path).st_ino
        except OSError:
            same = False
        if same:
            held = _read(path)
            if fcntl is None and held is not None and str(held) != f"{os.getpid()}@{_host()}" and alive(held):
                handle.close()
                raise WriterBusy(
                    f"{job}: the run of config {config_hash} is being written by process {held} (lock file {path})"
                )
            return handle
        handle.close()
    raise WriterBusy(f"{job}: could not take the lock file {path}")


@contextlib.contextmanager
def writing(directory: Path, command: str, config_hash: str, job: str) -> Iterator[Writer]:
    """Hold the lock file of this config while the block runs (the job's process is its one
    writer); refused with WriterBusy, naming the other process, when a live one holds it."""
    directory.mkdir(parents=True, exist_ok=True)
    path = lock_path(directory, command, config_hash)
    handle = _take(path, config_hash, job)
    me = Writer(os.getpid(), _host(), time.time(), job)
    payload = {"pid": me.pid, "host": me.host, "heartbeat": me.heartbeat, "job": job, "command": command}
    payload["config_hash"] = config_hash
    _write(handle, payload)
    stop = threading.Event()

    def beat() -> None:
        while not stop.wait(HEARTBEAT_S):
            try:
                _write(handle, {**payload, "heartbeat": time.time()})
            except (OSError, ValueError):
                return

    thread = threading.Thread(target=beat, name=f"fbcl-heartbeat-{config_hash}", daemon=True)
    thread.start()
    try:
        yield me
    finally:
        stop.set()
        thread.join(timeout=5)
        with contextlib.suppress(OSError):
            path.unlink()
        handle.close()  # drops the lock
