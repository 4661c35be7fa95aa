"""``fbcl pipeline run|status|dag FILE [key=value ...]``: a declarative pipeline (docs/pipelines.md).

    fbcl pipeline run pipelines/paper_table4.yaml
    fbcl pipeline run pipelines/paper_table4.yaml --dry-run
    fbcl pipeline run pipelines/paper_table4.yaml 'stages.proposed.sweep.seed=[0]'
    fbcl pipeline run pipelines/paper_table4.yaml --force proposed --downstream
    fbcl pipeline run pipelines/paper_table4.yaml --only table
    fbcl pipeline run pipelines/paper_table4.yaml --keep-going
    fbcl pipeline status pipelines/paper_table4.yaml --json status.json
    fbcl pipeline dag pipelines/paper_table4.yaml

The overrides are of the pipeline file's own keys (OmegaConf dot keys), not of a command's config:
a stage's command overrides live in the file (``stages.<stage>.overrides``).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

SUMMARY = "run a declarative pipeline file (stages of fbcl commands; finished jobs are skipped)"
VERBS = {
    "run": "fbcl pipeline run FILE [--dry-run] [--force STAGE]... [--downstream] [--only STAGE]... [--keep-going] "
    "[key=value ...]",
    "status": "fbcl pipeline status FILE [--json PATH] [key=value ...]",
    "dag": "fbcl pipeline dag FILE [key=value ...]",
}
_HELP = {
    "run": "run (or continue) the pipeline: every job not done, in DAG order",
    "status": "per stage, jobs done / running / failed / new, and why each new job would run",
    "dag": "the stages' dependencies, one 'A -> B' line each (needs and foreach)",
}


def _verb_parser(verb: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=f"fbcl pipeline {verb}",
        usage=VERBS[verb].replace("fbcl pipeline", "%(prog)s", 1).replace(f"%(prog)s {verb}", "%(prog)s"),
        description=_HELP[verb],
    )
    parser.add_argument("file", help="the pipeline file, e.g. pipelines/paper_table4.yaml")
    parser.add_argument("overrides", nargs="*", help="key=value overrides of the pipeline file's keys")
    if verb == "run":
        parser.add_argument(
            "--dry-run", action="store_true", help="print the plan (jobs, overrides, what is done) and run nothing"
        )
        parser.add_argument(
            "--force", action="append", default=[], metavar="STAGE", help="rerun this stage's jobs as new runs"
        )
        parser.add_argument("--downstream", action="store_true", help="with --force: rerun what depends on it too")
        parser.add_argument(
            "--only",
            action="append",
            default=[],
            metavar="STAGE",
            help="run only this stage (refused unless what it needs is done)",
        )
        parser.add_argument(
            "--keep-going",
            action="store_true",
            help="a failed job stops only what depends on it; exit non-zero at the end, naming it",
        )
    if verb == "status":
        parser.add_argument("--json", metavar="PATH", help="also write the status as JSON to PATH")
    return parser


def _usage() -> str:
    lines = [f"usage: fbcl pipeline {{{','.join(VERBS)}}} FILE ...", "", SUMMARY, ""]
    lines += [f"  {VERBS[v]}\n      {_HELP[v]}" for v in VERBS]
    return "\n".join(lines) + "\n\n" + (__doc__ or "").replace("``", "")


def run(
    file: str,
    overrides: list[str] | None = None,
    dry_run: bool = False,
    *,
    force: list[str] | None = None,
    downstream: bool = False,
    only: list[str] | None = None,
    keep_going: bool = False,
) -> dict[str, Any]:
    """Load, check and run a pipeline; the plain function tests call."""
    from fbcl.pipeline import load_pipeline
    from fbcl.pipeline.runner import run_pipeline

    spec = load_pipeline(file, overrides or [])
    result = run_pipeline(
        spec, dry_run=dry_run, force=force or [], downstream=downstream, only=only or [], keep_going=keep_going
    )
    return result.to_dict()


def status(file: str, overrides: list[str] | None = None, json_path: str | None = None) -> dict[str, Any]:
    """The pipeline's status (fbcl.pipeline.status), printed; also written to ``json_path``."""
    from fbcl.console import show
    from fbcl.pipeline import load_pipeline
    from fbcl.pipeline.status import pipeline_status, status_text

    result = pipeline_status(load_pipeline(file, overrides or []))
    show(status_text(result))
    if json_path:
        path = Path(json_path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(result, indent=2) + "\n")
    return result


def dag(file: str, overrides: list[str] | None = None) -> list[str]:
    """The pipeline's edges, ``A -> B``, printed one a line."""
    from fbcl.console import show
    from fbcl.pipeline import load_pipeline
    from fbcl.pipeline.status import dag_lines

    spec = load_pipeline(file, overrides or [])
    lines = dag_lines(spec)
    sys.stderr.write(f"pipeline {spec.name}: {len(spec.stages)} stages, {len(lines)} edges\n")
    for line in lines:
        show(line)
    return lines


def main(argv: list[str]) -> None:
    from fbcl.errors import ConfigError
    from fbcl.pipeline import StageFailed

    if argv and argv[0] in ("-h", "--help", "help"):
        sys.stdout.write(_usage())
        return
    if not argv:
        sys.stderr.write(f"fbcl pipeline: a verb is needed; verbs: {', '.join(VERBS)}\n")
        raise SystemExit(2)
    verb = argv[0]
    if verb not in VERBS:
        sys.stderr.write(f"fbcl pipeline: unknown verb {verb!r}; verbs: {', '.join(VERBS)}\n")
        raise SystemExit(2)
    args = _verb_parser(verb).parse_intermixed_args(argv[1:])
    if not logging.getLogger().handlers:
        logging.basicConfig(level=logging.INFO, format="[%(asctime)s][%(name)s][%(levelname)s] - %(message)s")
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    try:
        if verb == "run":
            run(
                args.file,
                args.overrides,
                dry_run=args.dry_run,
                force=args.force,
                downstream=args.downstream,
                only=args.only,
                keep_going=args.keep_going,
            )
        elif verb == "status":
            status(args.file, args.overrides, args.json)
        else:
            dag(args.file, args.overrides)
    except ConfigError as exc:  # the file, an override or a flag: nothing ran
        sys.stderr.write(f"fbcl pipeline {verb}: error: {exc}\n")
        raise SystemExit(2) from None
    except StageFailed as exc:  # a job failed; the finished ones stay done
        sys.stderr.write(f"fbcl pipeline {verb}: {exc}\n")
        raise SystemExit(1) from None
