"""The one module that uses Hydra's private API (``hydra._internal``); everything else calls it.

Hydra has no public form of three things fbcl needs: its own command-line parser (to read a ``-m``
command line as Hydra will), the basic sweeper's expansion of a sweep into jobs (to check every job
before the first runs), and a Hydra instance over conf/ that composes jobs and hands them to the
configured launcher (the pipeline's stages, each a multirun). Each is wrapped here, imported where
it is used, so ``fbcl --help`` loads none of it.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import io
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hydra.core.override_parser.types import Override
    from hydra.core.utils import JobReturn
    from omegaconf import DictConfig

PIPELINE_TASK = "fbcl-pipeline"  # the task name of the Hydra instance the pipeline composes with


def parse_args(argv: Sequence[str]) -> argparse.Namespace | None:
    """``argv`` (the words after the command) as Hydra's own argument parser reads them, or None if
    Hydra would refuse them (Hydra then says why itself, when the command runs)."""
    from hydra._internal.utils import get_args_parser

    try:
        with contextlib.redirect_stderr(io.StringIO()):
            return get_args_parser().parse_args(list(argv))
    except SystemExit:
        return None


def basic_sweep(parsed: Sequence[Override]) -> list[list[list[str]]]:
    """The jobs Hydra's basic sweeper makes of parsed overrides: batches of jobs, each job a list of
    override strings. Raises HydraException for a sweep the basic sweeper refuses."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper

    return [[list(job) for job in batch] for batch in BasicSweeper.split_arguments(list(parsed), None)]


# -- one Hydra over conf/, for the pipeline ---------------------------------------------------------


@functools.lru_cache(maxsize=1)
def main_hydra() -> Any:
    """One Hydra over conf/ for this process (Hydra keeps one global instance)."""
    from hydra._internal.hydra import Hydra
    from hydra._internal.utils import create_config_search_path
    from hydra.core.global_hydra import GlobalHydra

    from fbcl.config.loader import conf_dir
    from fbcl.config.schema import register_configs

    register_configs()
    GlobalHydra.instance().clear()
    return Hydra.create_main_hydra2(
        task_name=PIPELINE_TASK, config_search_path=create_config_search_path(str(conf_dir()))
    )


def release_main_hydra() -> None:
    """Leave Hydra's global state as found: compose() and @hydra.main refuse an initialized one."""
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.hydra_config import HydraConfig

    if main_hydra.cache_info().currsize:
        main_hydra.cache_clear()
        GlobalHydra.instance().clear()
        HydraConfig.instance().cfg = None  # "not in a Hydra app" again


def compose_job(overrides: Sequence[str]) -> DictConfig:
    """A job's whole config (``hydra`` included) as its app would be given it, made the current
    HydraConfig so that ``${hydra:...}`` in the job's keys resolves as in the app."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    cfg = main_hydra().compose_config("config", overrides=list(overrides), run_mode=RunMode.RUN)
    HydraConfig.instance().set_config(cfg)
    return cfg


def launch_jobs(
    hydra_overrides: Sequence[str], task_function: Callable[[DictConfig], Any], jobs: Sequence[Sequence[str]]
) -> list[JobReturn]:
    """One Hydra multirun of ``jobs`` (each its overrides) through the launcher ``hydra_overrides``
    choose, each job's config handed to ``task_function`` as ``-m`` would run it."""
    from hydra._internal.callbacks import Callbacks
    from hydra.core.plugins import Plugins
    from hydra.types import HydraContext, RunMode

    from fbcl.config.schema import register_configs

    register_configs()
    hydra = main_hydra()
    master = hydra.compose_config(
        "config", overrides=list(hydra_overrides), run_mode=RunMode.MULTIRUN, with_log_configuration=False
    )
    launcher = Plugins.instance().instantiate_launcher(
        hydra_context=HydraContext(config_loader=hydra.config_loader, callbacks=Callbacks(master)),
        task_function=task_function,
        config=master,
    )
    return list(launcher.launch([list(j) for j in jobs], initial_job_idx=0))
