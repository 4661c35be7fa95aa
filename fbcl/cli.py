"""``fbcl <command> [verb] [hydra overrides]``: one console script, each command a Hydra app over conf/.

Each command module exposes ``run(cfg, verb) -> dict`` (the plain function tests call), a one-line
``SUMMARY``, and, where it has sub-commands, ``VERBS`` (verb -> one-line description).
"""

from __future__ import annotations

import importlib
import logging
import os
import sys
from types import ModuleType

COMMANDS = {
    "train": "fbcl.commands.train",
    "validate": "fbcl.commands.validate",
    "rollout": "fbcl.commands.rollout",
    "layouts": "fbcl.commands.layouts",
    "bench": "fbcl.commands.bench",
}

log = logging.getLogger("fbcl")


def _usage() -> str:
    lines = ["usage: fbcl <command> [verb] [key=value ...] [--help] [--cfg job] [-m]", "", "commands:"]
    for name, module_name in COMMANDS.items():
        try:
            module = importlib.import_module(module_name)
            summary = getattr(module, "SUMMARY", "")
            verbs = getattr(module, "VERBS", None)
        except ImportError as exc:  # a command whose module is not built yet says so
            summary, verbs = f"(unavailable: {exc})", None
        lines.append(f"  {name:<10} {summary}")
        for verb, text in (verbs or {}).items():
            lines.append(f"    {verb:<12} {text}")
    lines += ["", "Overrides are Hydra's: `fbcl train curriculum.p_success=0.95 seed=3`, "
              "`fbcl train -m seed=0,1,2`.", "`fbcl <command> --help` lists the config groups."]
    return "\n".join(lines)


def _run_hydra(command: str, module: ModuleType, verb: str | None, argv: list[str]) -> None:
    import hydra
    from omegaconf import DictConfig

    from fbcl.config.loader import conf_dir
    from fbcl.config.schema import register_configs
    from fbcl.errors import ConfigError

    register_configs()
    job = f"{command}-{verb}" if verb else command

    @hydra.main(config_path=str(conf_dir()), config_name="config", version_base="1.3")
    def app(cfg: DictConfig) -> object:
        try:
            return module.run(cfg, verb)
        except ConfigError as exc:
            log.error("%s", exc)
            sys.stderr.write(f"fbcl {job}: error: {exc}\n")
            raise SystemExit(2) from None

    # TorchRL logs every storage it creates at INFO on stdout; it reads its level at import.
    os.environ.setdefault("RL_LOGGING_LEVEL", "WARNING")
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    sys.argv = [f"fbcl-{job}", *argv]
    app()


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        sys.stdout.write(_usage() + "\n")
        return
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        sys.stderr.write(f"fbcl: unknown command {command!r}; commands: {', '.join(COMMANDS)}\n")
        raise SystemExit(2)
    module = importlib.import_module(COMMANDS[command])
    verbs = getattr(module, "VERBS", None)
    verb = None
    if verbs:
        if rest and rest[0] in verbs:
            verb = rest.pop(0)
        elif not rest or not rest[0].startswith("-"):
            given = rest[0] if rest else None
            sys.stderr.write(f"fbcl {command}: {'unknown verb ' + repr(given) if given else 'a verb is needed'}; "
                             f"verbs: {', '.join(verbs)}\n")
            raise SystemExit(2)
    _run_hydra(command, module, verb, rest)


if __name__ == "__main__":
    main()
