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
TEST_PREFIX = "test"  # fbcl train's held-out test pass, after its final pass: test/<ENV>/success_rate
ROUND_PREFIX = "val"  # fbcl train's validation of each curriculum round: val/<ENV>/success_rate, step = round
# Where a run's P_success is, first found first: the threshold its passes were judged by
P_SUCCESS_PARAMS = {
    "train": ("curriculum.p_success", "validation.p_success"),
    "validate": ("validation.p_success", "curriculum.p_success"),
}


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
    # train: per layout, val/<ENV>/success_rate of each curriculum round that played it, as
    # (round, rate) in round order (read with read_runs(..., curves=True)); empty otherwise
    history: dict[str, list[tuple[int, float]]] = field(default_factory=dict)
    # The config key the run was named under, for messages: report.runs.<stage>, or the
    # report.compare entry that found it (then ``stage`` is that entry's label)
    key: str = ""
    source: str = ""  # "" for report.runs; the label of the report.compare entry that found it

    @property
    def prefix(self) -> str:
        return PASS_PREFIX[self.command]

    @property
    def where(self) -> str:
        """How error messages name the run."""
        return f"{self.key or 'report.runs.' + self.stage}: run {self.run_id} ({self.name})"

    def p_success(self) -> float:
        """The run's P_success: the threshold its own passes were judged by. A train run's
        ``curriculum.p_success`` (which defaults to ``validation.p_success`` and is what a P_success
        sweep sets), a validate run's ``validation.p_success``; the other param when that is absent."""
        order = P_SUCCESS_PARAMS[self.command]
        for key in order:
            value = self.params.get(key)
            if value not in (None, "", "null", "None"):
                try:
                    return float(value)
                except ValueError:
                    raise ConfigError(f"{self.where} has the param {key}={value!r}, not a number") from None
        raise ConfigError(
            f"{self.where} has neither param {' nor '.join(order)}: its P_success (the pass threshold of "
            f"the report's pass rate) is unknown"
        )

    def passes_all(self, layouts: Sequence[str]) -> bool:
        """Every one of ``layouts`` at success rate >= the run's P_success in its suite pass."""
        from fbcl.curriculum import passes

        p = self.p_success()
        return all(passes(self.rate(name), p) for name in layouts)

    def test_entries(self) -> list[str]:
        """The held-out test suite's entries the run logged (``test/<ENV>/success_rate``), in natural order."""
        pattern = re.compile(rf"^{TEST_PREFIX}/([^/]+)/success_rate$")
        return sorted((m.group(1) for key in self.metrics if (m := pattern.match(key))), key=natural_key)

    def test_rate(self, entry: str) -> float | None:
        """``test/<entry>/success_rate``, or None when the run has no such test entry."""
        value = self.metrics.get(f"{TEST_PREFIX}/{entry}/success_rate")
        return None if value is None else float(value)

    def test_mean(self) -> float | None:
        """``test/mean_success_rate`` (else the mean of the entries), or None without a test pass."""
        if f"{TEST_PREFIX}/mean_success_rate" in self.metrics:
            return float(self.metrics[f"{TEST_PREFIX}/mean_success_rate"])
        rates = [r for e in self.test_entries() if (r := self.test_rate(e)) is not None]
        return sum(rates) / len(rates) if rates else None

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


@dataclass(frozen=True)
class RunSource:
    """Run ids a report reads under one name: a ``report.runs`` stage, or the runs a
    ``report.compare`` entry found in another pipeline."""

    stage: str  # the records' stage: the report.runs key, or the compare entry's label
    key: str  # the config key that names them, for messages (report.runs.train, report.compare[0])
    ids: tuple[str, ...]
    source: str = ""  # "" for report.runs; a report.compare entry's label (its runs group apart)


def sources_of(runs: Mapping[str, Sequence[str]]) -> list[RunSource]:
    """``report.runs`` (stage -> ids) as sources."""
    return [RunSource(str(stage), f"report.runs.{stage}", tuple(ids)) for stage, ids in runs.items()]


def open_store(cfg: Any) -> tuple[str, MlflowClient]:
    """The store ``cfg`` names (its URI and a client), refused when a SQLite file is not there:
    a report only reads, and never creates an empty store."""
    uri = resolve_tracking_uri(cfg)
    if uri.startswith("sqlite:///") and not Path(uri[len("sqlite:///") :]).is_file():
        raise ConfigError(
            f"logger.tracking_uri: no MLflow store at {uri} to read report.runs from; name the store the "
            f"runs were recorded in (logger.tracking_uri=sqlite:///PATH/mlflow.db or $MLFLOW_TRACKING_URI)"
        )
    return uri, client_for(uri)


def read_runs(
    cfg: Any,
    runs: Mapping[str, Sequence[str]] | Sequence[RunSource],
    commands: Iterable[str],
    *,
    decisions: bool = False,
    curves: bool = False,
) -> list[RunRecord]:
    """Every run of ``runs`` (stage -> ids, or sources) from the store ``cfg`` names, checked: it
    exists, is FINISHED and was made by one of ``commands``. ``decisions``: also read train runs'
    curriculum/decisions.jsonl (refused when absent); ``curves``: also train runs' per round
    validation (``val/<ENV>/success_rate`` histories, for the learning curves)."""
    allowed = tuple(commands)
    sources = sources_of(runs) if isinstance(runs, Mapping) else list(runs)
    uri, client = open_store(cfg)
    records = []
    for source in sources:
        for run_id in source.ids:
            record = _read_run(client, uri, source, run_id, allowed)
            if decisions and record.command == "train":
                record.decisions = _read_decisions(client, record)
            if curves and record.command == "train":
                record.history = _read_history(client, record)
            records.append(record)
    log.info("read %d runs from %s", len(records), uri)
    return records


def fetch_run(client: MlflowClient, uri: str, run_id: str, where: str) -> Any:
    """Run ``run_id`` of the store, refused (naming ``where``) when the store lacks it or it is deleted."""
    from mlflow.exceptions import MlflowException

    try:
        run = client.get_run(run_id)
    except MlflowException as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"{where} is not in the MLflow store {uri} ({first})") from None
    if run.info.lifecycle_stage == "deleted":
        raise ConfigError(f"{where} is deleted in the MLflow store {uri}; restore it (mlflow runs restore) or drop it")
    return run


def _read_run(client: MlflowClient, uri: str, source: RunSource, run_id: str, allowed: Sequence[str]) -> RunRecord:
    where = f"{source.key}: run {run_id!r}"
    run = fetch_run(client, uri, run_id, where)
    if run.info.status != "FINISHED":
        raise ConfigError(
            f"{where} is {run.info.status}, not FINISHED: a report reads finished runs only "
            f"(finish it, e.g. its command with resume=true, or drop it from {source.key})"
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
        stage=source.stage,
        command=command,
        name=run.info.run_name or run.data.tags.get("mlflow.runName", ""),
        params=dict(run.data.params),
        metrics={k: float(v) for k, v in run.data.metrics.items()},
        wall_s=max(0.0, (end - run.info.start_time) / 1000.0),
        key=source.key,
        source=source.source,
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


def _read_history(client: MlflowClient, record: RunRecord) -> dict[str, list[tuple[int, float]]]:
    """Per layout, the rounds' ``val/<ENV>/success_rate`` (step = round), one value per round (the
    latest logged, should a round have been logged twice)."""
    pattern = re.compile(rf"^{ROUND_PREFIX}/([^/]+)/success_rate$")
    out: dict[str, list[tuple[int, float]]] = {}
    for key in sorted(record.metrics):
        m = pattern.match(key)
        if m is None:
            continue
        by_round: dict[int, tuple[int, float]] = {}
        for point in client.get_metric_history(record.run_id, key):
            step, stamp = int(point.step), int(point.timestamp)
            if step not in by_round or stamp >= by_round[step][0]:
                by_round[step] = (stamp, float(point.value))
        out[m.group(1)] = [(step, value) for step, (_, value) in sorted(by_round.items())]
    return out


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


@dataclass
class FailedRun:
    """A failed job's run (``report.failed``): listed by the report, never counted in a cell."""

    run_id: str
    stage: str  # the key of report.failed it was given under
    name: str  # MLflow's run name
    status: str  # FAILED, KILLED, or RUNNING (a job that died without ending its run)
    params: dict[str, str]  # as logged when it started: they place it in its column or group
    error: str = ""  # its fbcl.error tag (Type: message), when it has one

    @property
    def key(self) -> str:
        return f"report.failed.{self.stage}"


@dataclass
class Group:
    """One row group of a sweep or robustness report: the finished runs of one value of ``by``
    (from report.runs, or from one report.compare entry), and the failed runs that belonged there."""

    key: tuple[str, ...]  # the values of report.by, in its order
    source: str  # "" for report.runs; a report.compare entry's label
    runs: list[RunRecord]
    failed: list[FailedRun]
    label: str  # how tables, figures and JSON name it

    @property
    def missing(self) -> bool:
        """No finished run: every one of its jobs failed."""
        return not self.runs


UNKNOWN = "?"  # a failed run's value of a by param it never logged


def group_label(by: Sequence[str], key: Sequence[str], source: str = "") -> str:
    """A group's name: each by value (``curriculum.p_success=0.9``; a stage as itself), joined by
    ", "; a report.compare group's label in front unless it is already the stage."""
    parts = [v if k == BY_STAGE else f"{k}={v}" for k, v in zip(by, key)]
    if source and BY_STAGE not in by:
        parts.insert(0, source)
    return ", ".join(parts)


def group_runs(
    records: Sequence[RunRecord],
    by: Sequence[str],
    failed: Sequence[FailedRun] = (),
    *,
    stages: Sequence[str] = (),
    sources: Sequence[str] = (),
) -> list[Group]:
    """The runs grouped by their values of the ``by`` params (as logged), groups in numeric order,
    runs in each by seed; a run without one of the params is refused. ``stage`` (BY_STAGE) groups by
    the key of report.runs a run was given under, in the order of ``stages`` (report.runs' keys, a
    pipeline's stages), then of first appearance. Runs of a report.compare entry (``sources``: their
    labels, in order) form groups of their own after report.runs' groups. A failed run joins the
    group of its params (UNKNOWN for one it lacks); a group of failed runs only is ``missing``."""
    found: dict[tuple[str, tuple[str, ...]], Group] = {}
    order_of_stage = {s: i for i, s in enumerate(dict.fromkeys([*stages, *(r.stage for r in records)]))}
    for f in failed:
        order_of_stage.setdefault(f.stage, len(order_of_stage))
    source_order = {s: i for i, s in enumerate(dict.fromkeys([*sources, *(r.source for r in records if r.source)]))}

    def group(source: str, key: tuple[str, ...]) -> Group:
        if (source, key) not in found:
            found[(source, key)] = Group(key, source, [], [], group_label(by, key, source))
        return found[(source, key)]

    for record in records:
        key = tuple(record.stage if k == BY_STAGE else record.param(k, "report.by") for k in by)
        group(record.source, key).runs.append(record)
    for f in failed:
        key = tuple(f.stage if k == BY_STAGE else f.params.get(k, UNKNOWN) for k in by)
        group("", key).failed.append(f)

    def order(item: tuple[str, tuple[str, ...]]) -> tuple[int, list[tuple[int, float, str]]]:
        source, key = item
        values = [(0, order_of_stage.get(v, 0), v) if k == BY_STAGE else _order(v) for k, v in zip(by, key)]
        return (source_order[source] + 1 if source else 0), values

    out = []
    for item in sorted(found, key=order):
        g = found[item]
        g.runs.sort(key=lambda r: (_order(r.params.get("seed", "")), r.run_id))
        seeds = [r.params.get("seed") for r in g.runs]
        if len(set(seeds)) < len(seeds):
            log.warning("report.by %s: several runs share a seed (%s): each counts once", g.label, seeds)
        out.append(g)
    return out
