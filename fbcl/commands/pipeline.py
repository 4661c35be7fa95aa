"""``fbcl pipeline run FILE [--dry-run] [key=value ...]``: run a declarative pipeline (docs/pipelines.md).

    fbcl pipeline run pipelines/paper_table4.yaml
    fbcl pipeline run pipelines/paper_table4.yaml --dry-run
    fbcl pipeline run pipelines/paper_table4.yaml 'stages.proposed.sweep.seed=[0]'

The overrides are of the pipeline file's own keys (OmegaConf dot keys), not of a command's config:
a stage's command overrides live in the file (``stages.<stage>.overrides``).
"""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Any

SUMMARY = "run a declarative pipeline file (stages of fbcl commands; finished jobs are skipped)"
VERBS = {"run": "fbcl pipeline run FILE [--dry-run] [key=value ...]"}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fbcl pipeline", description=SUMMARY)
    sub = parser.add_subparsers(dest="verb", required=True, metavar="run")
    run_p = sub.add_parser(
        "run",
        help=VERBS["run"],
        description=(__doc__ or "").replace("``", ""),
        formatter_class=argparse.RawTextHelpFormatter,
    )
    run_p.add_argument("file", help="the pipeline file, e.g. pipelines/paper_table4.yaml")
    run_p.add_argument(
        "--dry-run", action="store_true", help="print the plan (jobs, overrides, cached) and run nothing"
    )
    run_p.add_argument("overrides", nargs="*", help="key=value overrides of the pipeline file's keys")
    return parser


def run(file: str, overrides: list[str] | None = None, dry_run: bool = False) -> dict[str, Any]:
    """Load, check and run a pipeline; the plain function tests call."""
    from fbcl.pipeline import load_pipeline
    from fbcl.pipeline.runner import run_pipeline

    return run_pipeline(load_pipeline(file, overrides or []), dry_run=dry_run).to_dict()


def main(argv: list[str]) -> None:
    from fbcl.errors import ConfigError
    from fbcl.pipeline import StageFailed

    args = _parser().parse_args(argv)
    if not logging.getLogger().handlers:
        logging.basicConfig(level=logging.INFO, format="[%(asctime)s][%(name)s][%(levelname)s] - %(message)s")
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    try:
        run(args.file, args.overrides, dry_run=args.dry_run)
    except ConfigError as exc:  # the file or an override: nothing ran
        sys.stderr.write(f"fbcl pipeline {args.verb}: error: {exc}\n")
        raise SystemExit(2) from None
    except StageFailed as exc:  # a job failed; the finished ones stay done
        sys.stderr.write(f"fbcl pipeline {args.verb}: {exc}\n")
        raise SystemExit(1) from None
