"""``fbcl <command> [verb] [hydra overrides]``: one console script, each command a Hydra app over conf/.

Each command module (named in fbcl.commands.registry) exposes ``run(cfg, verb) -> dict`` (the plain
function tests call), a one-line ``SUMMARY``, ``reads(cfg, verb)`` (what it reads of the config:
fbcl.commands.overrides) and, where it has sub-commands, ``VERBS`` (verb -> one-line description).
A command-line override the command would not read is refused (exit status 2) before any work or
MLflow run starts; with ``-m``, every job of the sweep is checked before the first one runs.
"""

from __future__ import annotations

import contextlib
import gc
import importlib
import logging
import os
import sys
from types import ModuleType
from typing import NoReturn

from fbcl.commands.registry import COMMANDS

log = logging.getLogger("fbcl")


def _usage() -> str:
    lines = ["usage: fbcl <command> [verb] [key=value ...] [--help] [--cfg job] [-m]", "", "commands:"]
    for name, module_name in COMMANDS.items():
        try:
            module = importlib.import_module(module_name)
            summary = getattr(module, "SUMMARY", "")
            verbs = getattr(module, "VERBS", None)
        except Exception as exc:  # a command whose module is not built (or mid-edit) yet says so
            summary, verbs = f"(unavailable: {exc})", None
        lines.append(f"  {name:<10} {summary}")
        for verb, text in (verbs or {}).items():
            lines.append(f"    {verb:<12} {text}")
    lines += [
        "",
        ("Overrides are Hydra's: `fbcl train curriculum.p_success=0.95 seed=3`, `fbcl train -m seed=0,1,2`."),
        "`fbcl <command> --help` lists the config groups.",
    ]
    return "\n".join(lines)


def _run_hydra(command: str, module: ModuleType, verb: str | None, argv: list[str]) -> None:
    import hydra
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import DictConfig

    from fbcl.commands.overrides import check_overrides, check_sweep
    from fbcl.config.loader import conf_dir, note_hydra_job
    from fbcl.config.schema import register_configs
    from fbcl.errors import ConfigError

    register_configs()
    job = f"{command}-{verb}" if verb else command
    name = f"{command} {verb}" if verb else command

    def refuse(exc: ConfigError, logged: bool = True) -> NoReturn:
        if logged:  # into the job's log (Hydra configures logging for a job only)
            log.error("%s", exc)
        sys.stderr.write(f"fbcl {job}: error: {exc}\n")
        raise SystemExit(2) from None

    @hydra.main(config_path=str(conf_dir()), config_name="config", version_base="1.3")
    def app(cfg: DictConfig) -> object:
        try:
            note_hydra_job()
            check_overrides(list(HydraConfig.get().overrides.task), module.reads(cfg, verb), name)
            return module.run(cfg, verb)
        except ConfigError as exc:
            refuse(exc)

    sweep = _sweep_overrides(argv)
    if sweep is not None:  # -m: refuse an unread key before the first job runs
        try:
            check_sweep(sweep, lambda cfg: module.reads(cfg, verb), name)
        except ConfigError as exc:
            refuse(exc, logged=False)

    # TorchRL logs every storage it creates at INFO on stdout; it reads its level at import.
    os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    if sweep is None:
        sys.argv = [f"fbcl-{job}", *argv]
        app()
        return
    from fbcl.commands.parallel_sweep import parallel_tracking

    # a parallel launcher over a SQLite store: one local `mlflow server` writes for all the jobs
    with contextlib.ExitStack() as stack:
        try:  # a store the launcher's jobs cannot share is refused here, before any job
            job_argv = stack.enter_context(parallel_tracking(argv))
        except ConfigError as exc:
            refuse(exc, logged=False)
        sys.argv = [f"fbcl-{job}", *job_argv]
        app()


def _sweep_overrides(argv: list[str]) -> list[str] | None:
    """The overrides of a ``-m`` command line (as Hydra's own argument parser reads it), else None."""
    from fbcl.commands.hydra_internals import parse_args

    args = parse_args(argv)
    if args is None:  # Hydra reports a bad command line itself
        return None
    if not args.multirun or args.help or args.hydra_help or args.cfg or args.info or args.shell_completion:
        return None
    if args.config_name or args.config_path or args.config_dir:  # not conf/config.yaml: each job checks itself
        return None
    return list(args.overrides)


def main(argv: list[str] | None = None) -> None:
    """The console script (``argv`` None: ``sys.argv``), or one command line run in this process."""
    if argv is not None:
        _main(list(argv))
        return
    try:
        _main(sys.argv[1:])
    finally:
        # The process ends next: the interpreter's last garbage collections would walk every object
        # the imports made (MLflow, SQLAlchemy, torch), 0.3-1.6 s of a short command. Frozen objects
        # are skipped; atexit handlers (MLflow's, logging's) still run. Not for a caller's main(argv).
        gc.freeze()


def _main(argv: list[str]) -> None:
    if not argv or argv[0] in ("-h", "--help", "help"):
        sys.stdout.write(_usage() + "\n")
        return
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        sys.stderr.write(f"fbcl: unknown command {command!r}; commands: {', '.join(COMMANDS)}\n")
        raise SystemExit(2)
    module = importlib.import_module(COMMANDS[command])
    if hasattr(module, "main"):  # not a Hydra app over conf/ (fbcl pipeline FILE ...): it parses its own argv
        module.main(rest)
        return
    verbs = getattr(module, "VERBS", None)
    verb = None
    if verbs:
        if rest and rest[0] in verbs:
            verb = rest.pop(0)
        elif not rest or not rest[0].startswith("-"):
            given = rest[0] if rest else None
            sys.stderr.write(
                f"fbcl {command}: {'unknown verb ' + repr(given) if given else 'a verb is needed'}; "
                f"verbs: {', '.join(verbs)}\n"
            )
            raise SystemExit(2)
    _run_hydra(command, module, verb, rest)


if __name__ == "__main__":
    main()
