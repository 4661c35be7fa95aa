"""What fbcl reads of the Hydra job a run belongs to (``HydraConfig``, when a Hydra app runs): run or
multirun, its output and sweep folders, the job's overrides and where its ``.hydra/`` folder is."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

log = logging.getLogger(__name__)


@dataclass
class HydraJob:
    """What fbcl needs from HydraConfig, when a Hydra app is running."""

    multirun: bool
    output_dir: str | None
    sweep_dir: str | None
    overrides: list[str] = field(default_factory=list)
    hydra_subdir: str | None = None


def hydra_job() -> HydraJob | None:
    """The Hydra job this code runs in, or None outside a Hydra app."""
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        if not HydraConfig.initialized():
            return None
        hc = HydraConfig.get()
        multirun = hc.mode == RunMode.MULTIRUN
        cwd = Path(hc.runtime.cwd) if hc.runtime.cwd else Path.cwd()
        # the sweep dir is relative to where the sweep was launched (not a job's cwd if chdir=true)
        sweep_dir = str((cwd / str(hc.sweep.dir)).resolve()) if multirun else None
        return HydraJob(
            multirun=multirun,
            output_dir=hc.runtime.output_dir,
            sweep_dir=sweep_dir,
            overrides=list(hc.overrides.task or []),
            hydra_subdir=hc.output_subdir,
        )
    except Exception as exc:  # a half-set HydraConfig (compose API): run as outside Hydra
        log.debug("HydraConfig unusable for tracking: %s", exc)
        return None
