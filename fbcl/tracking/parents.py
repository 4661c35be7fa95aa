"""Parent runs: the one run that holds the jobs of a multirun sweep or of a pipeline, found by its
tags or created once under a file lock, and a sweep parent's status summed up from its jobs.

Jobs may run one after another in one process (Hydra's basic launcher) or in parallel processes
(joblib, submitit), so nothing is kept in memory and a parent is never the active run. The look-up
and the creation run under a file lock: without it, two jobs that both find no parent each create
one, and neither can tell which came first (a run's start time is the creating process's clock, not
the store's commit order). Where a file system has no working locks, the oldest parent is kept.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING

from fbcl.tracking.provenance import code_version, git_commit
from fbcl.tracking.store import (
    TAG_CODE_VERSION,
    TAG_COMMAND,
    TAG_GIT_COMMIT,
    TAG_OUTPUT_DIR,
    TAG_PARENT,
    TAG_ROLE,
    TAG_RUN_NAME,
    TAG_SWEEP_DIR,
    search,
)

if TYPE_CHECKING:
    from mlflow import MlflowClient

log = logging.getLogger(__name__)

SWEEP_ROLE = "sweep"  # fbcl.role of a multirun's parent run
SWEEP_LOCK = ".fbcl_sweep_parent.lock"  # in the sweep folder


@contextlib.contextmanager
def parent_lock(lock_file: Path) -> Iterator[None]:
    """An exclusive lock shared by the processes that look for one parent (``fcntl.flock`` on
    ``lock_file``, made with its folder if missing); a no-op where the platform has no ``fcntl``."""
    try:
        import fcntl
    except ImportError:  # not POSIX: the oldest-parent rule alone settles a race
        yield
        return
    lock_file.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_file, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def sweep_lock(sweep_dir: str | Path) -> contextlib.AbstractContextManager[None]:
    """The lock the jobs of the sweep in ``sweep_dir`` share."""
    return parent_lock(Path(sweep_dir) / SWEEP_LOCK)


def find_or_create_parent(
    client: MlflowClient,
    experiment_id: str,
    tags: Mapping[str, str],
    *,
    run_name: str,
    more_tags: Mapping[str, str],
    lock_file: Path,
) -> tuple[str, bool]:
    """(run id, created): the oldest run with ``tags``, else one created with ``tags``, ``more_tags``
    and ``run_name`` (RUNNING, never the active run: whoever holds its jobs ends it)."""
    with parent_lock(lock_file):
        found = search(client, experiment_id, tags, max_results=10, oldest_first=True)
        if found:
            return found[0].info.run_id, False
        mine = client.create_run(
            experiment_id, run_name=run_name, tags={**tags, **more_tags, TAG_RUN_NAME: run_name}
        ).info.run_id
        # a process on a file system without working locks may still have made one: keep the oldest
        found = search(client, experiment_id, tags, max_results=10, oldest_first=True)
        keep = found[0].info.run_id if found else mine
        if keep != mine:
            client.delete_run(mine)
            return keep, False
        return mine, True


def sweep_parent(client: MlflowClient, experiment_id: str, sweep_dir: str, command: str) -> str:
    """The parent run of the ``command`` sweep in ``sweep_dir``, found by its tags or created once."""
    tags = {TAG_ROLE: SWEEP_ROLE, TAG_SWEEP_DIR: sweep_dir, TAG_COMMAND: command}
    run_id, created = find_or_create_parent(
        client,
        experiment_id,
        tags,
        run_name=f"{command} sweep {Path(sweep_dir).parent.name}/{Path(sweep_dir).name}",
        more_tags={TAG_GIT_COMMIT: git_commit(), TAG_CODE_VERSION: code_version(), TAG_OUTPUT_DIR: sweep_dir},
        lock_file=Path(sweep_dir) / SWEEP_LOCK,
    )
    if created:
        log.info("MLflow sweep parent run %s for %s", run_id, sweep_dir)
    return run_id


def update_sweep_parent(client: MlflowClient, experiment_id: str, parent: str) -> str | None:
    """The parent's status sums its jobs up: RUNNING while any runs, then FAILED if any failed,
    KILLED if any was killed, else FINISHED. Returns the status it ended with, None while running."""
    statuses = {r.info.status for r in search(client, experiment_id, {TAG_PARENT: parent}, max_results=5000)}
    if statuses & {"RUNNING", "SCHEDULED"}:
        return None
    status = next((s for s in ("FAILED", "KILLED") if s in statuses), "FINISHED")
    client.set_terminated(parent, status)
    return status
