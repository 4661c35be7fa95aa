"""Reading the finished MLflow runs a report names (``report.runs``), checked before anything is written.

Each run becomes a :class:`RunRecord`: its params, latest metrics, and per validation layout the
success rate, the number of starts and of successes of the suite pass the run's command logs
(docs/tracking.md): ``fbcl train``'s final pass (``final/<ENV>/...``, ``validation/final.json``)
or ``fbcl validate``'s one pass (``val/<ENV>/...``, ``validation/validation.json``). Every
problem (an unknown id, a run not FINISHED, another command, a missing metric) is a ConfigError
naming ``report.runs.<stage>`` and the id, so a pipeline's last stage fails before it writes.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import re
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fbcl.errors import ConfigError
from fbcl.layouts.geometry import CONTACT_KINDS
from fbcl.tracking import TAG_COMMAND, resolve_tracking_uri
from fbcl.tracking.store import client_for

if TYPE_CHECKING:
    from mlflow import MlflowClient

log = logging.getLogger(__name__)

# The metric prefix of the full suite pass each command logs (fbcl.evaluation.results.outcome_metrics):
# train scores its final network (final/<ENV>/success_rate), validate its one policy (val/...).
PASS_PREFIX = {"train": "final", "validate": "val"}
# The JSON of that pass (SuiteResult.to_dict): each layout's episodes (= starts) and successes.
PASS_ARTIFACT = {"train": "validation/final.json", "validate": "validation/validation.json"}
BY_STAGE = "stage"  # report.by's name for the report.runs key (the pipeline stage) a run came under
DECISIONS_ARTIFACT = "curriculum/decisions.jsonl"  # fbcl train's curriculum decisions, one per round
OUTCOMES = ("success", "collision", "timeout", "immobile")  # the outcome rates a pass logs per layout
# A pass's failed episodes per layout, as a report counts them from its JSON: each failed outcome,
# the collisions also split by what the body touched (fbcl.layouts.geometry.CONTACT_KINDS).
FAILURE_COUNTS = ("collision", *(f"hit.{k}" for k in CONTACT_KINDS), "timeout", "immobile")
SIDES = 4  # validation starts lie on the 4 sides of a square (validation.starts.per_side each)


def natural_key(name: str) -> list[Any]:
    """Sort key putting V2 before V10 (layout names are a letter and a number)."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", name)]


@dataclass
class RunRecord:
    """One finished run as a report reads it."""

    run_id: str
    stage: str  # the key of report.runs it was given under
    command: str  # its fbcl.command tag: train | validate
    name: str  # MLflow's run name
    params: dict[str, str]  # the flattened config as logged (strings: "0.99", "T2", "null")
    metrics: dict[str, float]  # each metric's latest value
    wall_s: float  # s from MLflow's start to end time of the run
    starts: dict[str, int] = field(default_factory=dict)  # validation starts (episodes) per layout
    successes: dict[str, int] = field(default_factory=dict)  # successful episodes per layout
    decisions: list[dict[str, Any]] | None = None  # train: curriculum/decisions.jsonl, when read
    # Per layout, the pass JSON's FAILURE_COUNTS (fbcl.evaluation.results), e.g.
    # {"collision": 3, "hit.circle": 1, "hit.rectangle_corner": 2, ..., "timeout": 0, "immobile": 1}
    failures: dict[str, dict[str, int]] = field(default_factory=dict)

    @property
    def prefix(self) -> str:
        return PASS_PREFIX[self.command]

    @property
    def where(self) -> str:
        """How error messages name the run."""
        return f"report.runs.{self.stage}: run {self.run_id} ({self.name})"

    def layouts(self) -> list[str]:
        """The layouts of the run's suite pass, in natural order."""
        pattern = re.compile(rf"^{self.prefix}/([^/]+)/success_rate$")
        names = [m.group(1) for key in self.metrics if (m := pattern.match(key))]
        return sorted(names, key=natural_key)

    def metric(self, key: str) -> float:
        """A metric the report needs; its absence is the run's error."""
        if key not in self.metrics:
            raise ConfigError(
                f"{self.where} has no metric {key!r}, which report needs (its {self.command} run logged "
                f"{len(self.metrics)} metrics{_sample(self.metrics)})"
            )
        return float(self.metrics[key])

    def rate(self, layout: str, outcome: str = "success") -> float:
        """The fraction of ``layout``'s starts ending in ``outcome`` in the run's suite pass."""
        key = f"{self.prefix}/{layout}/{outcome}_rate"
        if key not in self.metrics and outcome == "success":
            raise ConfigError(
                f"{self.where} has no metric {key!r}: it was not validated on {layout} (its layouts: "
                f"{self.layouts() or 'none'}); list the layouts it has in report.layouts, or give a run "
                f"validated on {layout}"
            )
        return float(self.metrics.get(key, float("nan")))

    def count(self, layout: str) -> tuple[int, int]:
        """(successes, starts) on ``layout``: the pass's JSON counts, else the rate times the starts."""
        if layout in self.starts:
            return self.successes[layout], self.starts[layout]
        starts = self.param_starts()
        return round(self.rate(layout) * starts), starts

    def param_starts(self) -> int:
        """Starts per layout from the params (4 × validation.starts.per_side, cut at validation.max_starts)."""
        per_side = self.params.get("validation.starts.per_side")
        if per_side is None:
            raise ConfigError(
                f"{self.where} has neither {PASS_ARTIFACT[self.command]} nor the param "
                f"validation.starts.per_side: the number of starts per layout is unknown"
            )
        starts = SIDES * int(per_side)
        cap = self.params.get("validation.max_starts", "null")
        return starts if cap in ("null", "None", "") else min(starts, int(cap))

    def param(self, key: str, what: str) -> str:
        """A run param the report groups by (``what`` names the config key that asks for it)."""
        if key not in self.params:
            close = sorted(k for k in self.params if k.split(".")[0] == key.split(".")[0])[:8]
            raise ConfigError(f"{what}: {self.where} has no param {key!r}" + (f" (it has {close})" if close else ""))
        return self.params[key]


def _sample(metrics: Mapping[str, float]) -> str:
    keys = sorted(metrics)
    return f", e.g. {keys[:6]}" if keys else ""


def read_runs(
    cfg: Any, runs: Mapping[str, Sequence[str]], commands: Iterable[str], *, decisions: bool = False
) -> list[RunRecord]:
    """Every run of ``runs`` (stage -> ids) from the store ``cfg`` names, checked: it exists, is
    FINISHED and was made by one of ``commands``. ``decisions``: also read train runs'
    curriculum/decisions.jsonl (refused when absent)."""
    allowed = tuple(commands)
    uri = resolve_tracking_uri(cfg)
    if uri.startswith("sqlite:///") and not Path(uri[len("sqlite:///") :]).is_file():
        raise ConfigError(
            f"logger.tracking_uri: no MLflow store at {uri} to read report.runs from; name the store the "
            f"runs were recorded in (logger.tracking_uri=sqlite:///PATH/mlflow.db or $MLFLOW_TRACKING_URI)"
        )
    client = client_for(uri)
    records = []
    for stage, ids in runs.items():
        for run_id in ids:
            record = _read_run(client, uri, stage, run_id, allowed)
            if decisions and record.command == "train":
                record.decisions = _read_decisions(client, record)
            records.append(record)
    log.info("read %d runs from %s", len(records), uri)
    return records


def _read_run(client: MlflowClient, uri: str, stage: str, run_id: str, allowed: Sequence[str]) -> RunRecord:
    from mlflow.exceptions import MlflowException

    where = f"report.runs.{stage}: run {run_id!r}"
    try:
        run = client.get_run(run_id)
    except MlflowException as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"{where} is not in the MLflow store {uri} ({first})") from None
    if run.info.lifecycle_stage == "deleted":
        raise ConfigError(f"{where} is deleted in the MLflow store {uri}; restore it (mlflow runs restore) or drop it")
    if run.info.status != "FINISHED":
        raise ConfigError(
            f"{where} is {run.info.status}, not FINISHED: a report reads finished runs only "
            f"(finish it, e.g. its command with resume=true, or drop it from report.runs.{stage})"
        )
    command = run.data.tags.get(TAG_COMMAND, "")
    if command not in allowed:
        raise ConfigError(
            f"{where} is a run of fbcl {command or '(no fbcl.command tag)'}; this report reads runs of "
            f"{' or '.join('fbcl ' + c for c in allowed)}"
        )
    end = run.info.end_time if run.info.end_time is not None else run.info.start_time
    record = RunRecord(
        run_id=run.info.run_id,
        stage=stage,
        command=command,
        name=run.info.run_name or run.data.tags.get("mlflow.runName", ""),
        params=dict(run.data.params),
        metrics={k: float(v) for k, v in run.data.metrics.items()},
        wall_s=max(0.0, (end - run.info.start_time) / 1000.0),
    )
    result = _read_json(client, record.run_id, PASS_ARTIFACT[command])
    if result is not None:
        for env in result.get("envs", []):
            record.starts[str(env["name"])] = int(env["episodes"])
            record.successes[str(env["name"])] = int(env["success"])
            hits = (env.get("collisions") or {}).get("hit", {})
            counts = {k: int(env.get(k, 0)) for k in OUTCOMES[1:]}
            counts.update({f"hit.{k}": int(hits.get(k, 0)) for k in CONTACT_KINDS})
            record.failures[str(env["name"])] = counts
    return record


@contextlib.contextmanager
def _no_progress_bar() -> Iterator[None]:
    """MLflow draws a progress bar on stderr per download; a report reads dozens of small files."""
    key = "MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR"
    old = os.environ.get(key)
    os.environ[key] = "false"
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = old


def _artifact_text(client: MlflowClient, run_id: str, path: str) -> str | None:
    """An artifact's text, or None when the run has no such file."""
    parent = str(Path(path).parent)
    if not any(f.path == path and not f.is_dir for f in client.list_artifacts(run_id, parent)):
        return None
    with tempfile.TemporaryDirectory() as tmp, _no_progress_bar():
        local = client.download_artifacts(run_id, path, tmp)
        return Path(local).read_text(encoding="utf-8")


def _read_json(client: MlflowClient, run_id: str, path: str) -> dict[str, Any] | None:
    text = _artifact_text(client, run_id, path)
    return None if text is None else json.loads(text)


def _read_decisions(client: MlflowClient, record: RunRecord) -> list[dict[str, Any]]:
    text = _artifact_text(client, record.run_id, DECISIONS_ARTIFACT)
    if text is None:
        raise ConfigError(f"{record.where} has no {DECISIONS_ARTIFACT} artifact (the layouts it made are unknown)")
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def report_layouts(declared: Sequence[str] | None, records: Sequence[RunRecord]) -> list[str]:
    """The layouts a report shows: ``report.layouts`` as declared, else every layout any run was
    validated on, in natural order (a run lacking one is refused when its cell is read)."""
    if declared:
        return [str(name) for name in declared]
    found = {name for r in records for name in r.layouts()}
    if not found:
        raise ConfigError(
            "report.layouts: the runs in report.runs logged no validation layout "
            "(no <pass>/<ENV>/success_rate metric); give runs with a suite pass"
        )
    return sorted(found, key=natural_key)


def _order(value: str) -> tuple[int, float, str]:
    """Numbers in numeric order before anything else in text order (0.9 < 0.95 < 0.99 < null)."""
    try:
        return 0, float(value), value
    except ValueError:
        return 1, 0.0, value


def group_runs(records: Sequence[RunRecord], by: Sequence[str]) -> list[tuple[tuple[str, ...], list[RunRecord]]]:
    """The runs grouped by their values of the ``by`` params (as logged), groups in numeric order,
    runs in each by seed; a run without one of the params is refused. ``stage`` (BY_STAGE) groups by
    the key of report.runs a run was given under, in report.runs' order (a pipeline's stages)."""
    groups: dict[tuple[str, ...], list[RunRecord]] = {}
    stage_order = {stage: i for i, stage in enumerate(dict.fromkeys(r.stage for r in records))}
    for record in records:
        key = tuple(record.stage if k == BY_STAGE else record.param(k, "report.by") for k in by)
        groups.setdefault(key, []).append(record)

    def order(key: tuple[str, ...]) -> list[tuple[int, float, str]]:
        return [(0, stage_order[v], v) if k == BY_STAGE else _order(v) for k, v in zip(by, key)]

    out = []
    for key in sorted(groups, key=order):
        runs = sorted(groups[key], key=lambda r: (_order(r.params.get("seed", "")), r.run_id))
        seeds = [r.params.get("seed") for r in runs]
        if len(set(seeds)) < len(seeds):
            log.warning("report.by %s: several runs share a seed (%s): each counts once", dict(zip(by, key)), seeds)
        out.append((key, runs))
    return out
