"""The reports' claims: intervals over seeds, pass rates, the held-out test suite, figures, stages of
other stored pipelines (report.compare) and failed jobs (report.failed).

Every report here reads a real MLflow SQLite store in tmp_path, with runs logged through
``Tracker`` as their commands record them (params from the composed config; ``final/``, ``val/``
per round, ``test/`` metrics), pipeline parents and stage jobs tagged as the pipeline runner tags
them.
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np
import pytest

from fbcl.commands import report
from fbcl.config.loader import load_config
from fbcl.config.report import CompareConfig
from fbcl.errors import ConfigError
from fbcl.reports.stats import bootstrap_ci, wilson_interval
from fbcl.tracking import Tracker

PNG = b"\x89PNG\r\n\x1a\n"
NEW_ENV = {"action": "new_env", "round": 1}


# ------------------------------------------------------------------------------ the statistics
@pytest.mark.parametrize(
    "k, n, lo, hi",
    [
        (7, 7, 0.6457, 1.0),
        (9, 10, 0.5958, 0.9821),
        (1, 2, 0.0945, 0.9055),
        (0, 10, 0.0, 0.2775),
        (5, 10, 0.2366, 0.7634),
        (0, 1, 0.0, 0.7935),
    ],
)
def test_wilson_interval_known_values(k, n, lo, hi):
    got = wilson_interval(k, n)
    assert got == pytest.approx((lo, hi), abs=5e-5)


def test_wilson_interval_edges_and_level():
    assert wilson_interval(0, 7)[0] == 0.0 and wilson_interval(7, 7)[1] == 1.0  # exact, not float noise
    lo90, hi90 = wilson_interval(9, 10, level=0.9)
    lo95, hi95 = wilson_interval(9, 10)
    assert lo95 < lo90 < 0.9 < hi90 < hi95  # a lower level, a narrower interval, around k/n
    for k, n in [(0, 1), (3, 4), (10, 10), (1, 1000)]:
        lo, hi = wilson_interval(k, n)
        assert 0.0 <= lo <= k / n <= hi <= 1.0


@pytest.mark.parametrize(
    "args, message",
    [
        ((1, 0), r"n=0; a pass rate needs at least one run"),
        ((3, 2), r"k=3 must lie in \[0, n=2\]"),
        ((-1, 2), r"k=-1 must lie"),
        ((1.5, 2), r"whole numbers"),
        ((1, 2, 1.0), r"level: 1.0 must lie in \(0, 1\)"),
    ],
)
def test_wilson_interval_refuses_bad_input(args, message):
    with pytest.raises(ValueError, match=message):
        wilson_interval(*args)


def test_bootstrap_ci_is_the_seeded_percentile_bootstrap_of_the_mean():
    values = [0.2, 0.9, 0.5, 0.75, 1.0]
    rng = np.random.default_rng(0)  # the documented recipe, by hand
    means = np.asarray(values)[rng.integers(0, len(values), size=(10_000, len(values)))].mean(axis=1)
    expected = tuple(np.quantile(means, [0.025, 0.975]))
    assert bootstrap_ci(values) == pytest.approx(expected, abs=1e-12)
    assert bootstrap_ci(values) == bootstrap_ci(list(values))  # reproducible
    lo, hi = bootstrap_ci(values)
    assert min(values) <= lo < float(np.mean(values)) < hi <= max(values)
    assert bootstrap_ci(values, seed=1) != bootstrap_ci(values)  # the seed is the only randomness
    narrow = bootstrap_ci(values, level=0.5)
    assert lo < narrow[0] < narrow[1] < hi
    assert bootstrap_ci([0.5, 1.0]) == (0.5, 1.0)  # two runs: the means are 0.5, 0.75, 1.0


def test_bootstrap_ci_of_one_run_or_equal_runs_is_the_value():
    assert bootstrap_ci([0.93]) == (0.93, 0.93)
    assert bootstrap_ci([1.0, 1.0, 1.0]) == (1.0, 1.0)


@pytest.mark.parametrize(
    "values, kwargs, message",
    [
        ([], {}, r"no values"),
        ([0.5, math.nan], {}, r"finite numbers"),
        ([0.5, 0.6], {"level": 0.0}, r"level: 0.0 must lie in \(0, 1\)"),
        ([0.5, 0.6], {"resamples": 0}, r"resamples: 0 must be at least 1"),
    ],
)
def test_bootstrap_ci_refuses_bad_input(values, kwargs, message):
    with pytest.raises(ValueError, match=message):
        bootstrap_ci(values, **kwargs)


# ------------------------------------------------------------------------------ runs, as the commands log them
def log_train(
    uri: str,
    overrides: list[str],
    final: dict[str, float],
    *,
    rounds: dict[int, dict[str, float]] | None = None,
    test: dict[str, float] | None = None,
    fail: bool = False,
    frames: int = 1024,
    decisions: tuple[dict, ...] = (NEW_ENV,),
) -> str:
    """A ``fbcl train`` run: per round ``val/<ENV>/success_rate`` (step = round), the final pass
    ``final/<ENV>/success_rate`` and, with ``test``, the held-out suite's ``test/<ENV>/success_rate``
    and ``test/mean_success_rate``; ``fail`` ends it FAILED after its first round."""
    cfg = load_config([f"logger.tracking_uri={uri}", *overrides])
    tracker = Tracker(cfg, command="train")
    rounds = rounds or {}
    last = max(rounds, default=1)
    try:
        with tracker:
            for rnd, rates in sorted(rounds.items()):
                metrics = {f"val/{env}/success_rate": rate for env, rate in rates.items()}
                tracker.log_metrics({**metrics, "curriculum/round": rnd}, step=rnd)
                if fail:
                    raise RuntimeError("the job failed on purpose")
            metrics = {f"final/{env}/success_rate": rate for env, rate in final.items()}
            metrics.update({"curriculum/round": last, "curriculum/frames": frames})
            if test is not None:
                metrics.update({f"test/{env}/success_rate": rate for env, rate in test.items()})
                metrics["test/mean_success_rate"] = sum(test.values()) / len(test)
            tracker.log_metrics(metrics, step=last)
            tracker.log_text("".join(json.dumps(d) + "\n" for d in decisions), "curriculum/decisions.jsonl")
            if fail:
                raise RuntimeError("the job failed on purpose")
    except RuntimeError:
        pass
    assert tracker.run_id is not None
    return tracker.run_id


def log_validate(uri: str, overrides: list[str], rates: dict[str, float]) -> str:
    cfg = load_config([f"logger.tracking_uri={uri}", *overrides])
    with Tracker(cfg, command="validate") as tracker:
        tracker.log_metrics({f"val/{env}/success_rate": rate for env, rate in rates.items()}, step=0)
    assert tracker.run_id is not None
    return tracker.run_id


def pipeline_parent(uri: str, name: str) -> str:
    """A pipeline's parent run, tagged as fbcl.pipeline.runner tags it."""
    from mlflow import MlflowClient

    from fbcl.tracking.store import ensure_experiment

    client = MlflowClient(tracking_uri=uri)
    exp = ensure_experiment(client, "fbcl", None)
    run = client.create_run(
        exp,
        tags={"fbcl.role": "pipeline", "fbcl.pipeline": name, "fbcl.command": "pipeline"},
        run_name=f"pipeline {name}",
    )
    client.set_terminated(run.info.run_id, "FINISHED")
    return run.info.run_id


def job(parent: str, stage: str, label: str) -> list[str]:
    """The overrides the pipeline runner gives a stage's job."""
    return [f"logger.parent_run_id={parent}", f"logger.stage={stage}", *([f"logger.job='{label}'"] if label else [])]


def _ids(ids: list[str]) -> str:
    return "[" + ",".join(f"'{i}'" for i in ids) + "]"


def _runs(runs: dict[str, list[str]], key: str = "runs") -> str:
    return f"report.{key}={{" + ",".join(f"{stage}:{_ids(ids)}" for stage, ids in runs.items()) + "}"


def _report(uri: str, kind: str, *overrides: str) -> dict:
    return report.run(load_config([f"logger.tracking_uri={uri}", f"report={kind}", *overrides]))


def _csv(path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(path.read_text())))


def _report_runs(uri: str) -> int:
    from mlflow import MlflowClient

    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("fbcl")
    return 0 if exp is None else len(client.search_runs([exp.experiment_id], "tags.`fbcl.command` = 'report'"))


ENVS = "validation.envs=[v1,v2]"


@pytest.fixture(scope="module")
def sweep_store(tmp_path_factory):
    """A P_success sweep (0.9: three seeds, 0.99: two seeds) on V1, V2 with per round validation and
    the held-out test suite, one failed job at 0.99 and one at 0.95 (no finished run there), and a
    pipeline ``defaults_study`` whose stage ``train`` holds two finished jobs (one of them run
    twice: the newer counts), one failed job, and a report job of its own stage."""
    root = tmp_path_factory.mktemp("intervals")
    uri = f"sqlite:///{root}/m.db"
    p90 = [ENVS, "curriculum.p_success=0.9"]
    p99 = [ENVS, "curriculum.p_success=0.99"]
    curve = {1: {"V1": 0.5}, 2: {"V1": 1.0, "V2": 0.25}, 3: {"V1": 1.0, "V2": 0.75}}
    runs = {
        "p90": [
            log_train(uri, [*p90, "seed=0"], {"V1": 1.0, "V2": 0.9}, rounds=curve, test={"V1_FRESH": 0.8, "T9": 0.5}),
            log_train(uri, [*p90, "seed=1"], {"V1": 1.0, "V2": 0.95}, rounds=curve, test={"V1_FRESH": 0.9, "T9": 0.6}),
            log_train(uri, [*p90, "seed=2"], {"V1": 0.8, "V2": 0.85}, rounds=curve, test={"V1_FRESH": 0.7, "T9": 0.4}),
        ],
        "p99": [
            log_train(uri, [*p99, "seed=0"], {"V1": 1.0, "V2": 0.99}, rounds=curve, test={"V1_FRESH": 1.0, "T9": 0.9}),
            log_train(uri, [*p99, "seed=1"], {"V1": 1.0, "V2": 0.5}, rounds=curve, test={"V1_FRESH": 0.6, "T9": 0.3}),
        ],
    }
    failed = {
        "p99": log_train(uri, [*p99, "seed=2"], {}, rounds={1: {"V1": 0.0}}, fail=True),
        "p95": log_train(uri, [ENVS, "curriculum.p_success=0.95", "seed=0"], {}, rounds={1: {"V1": 0.0}}, fail=True),
    }
    parent = pipeline_parent(uri, "defaults_study")
    older = log_train(uri, [ENVS, "seed=0", *job(parent, "train", "seed=0")], {"V1": 0.0, "V2": 0.0})
    study = [
        log_train(uri, [ENVS, "seed=0", *job(parent, "train", "seed=0")], {"V1": 1.0, "V2": 1.0}, rounds=curve),
        log_train(uri, [ENVS, "seed=1", *job(parent, "train", "seed=1")], {"V1": 1.0, "V2": 0.98}, rounds=curve),
    ]
    study_failed = log_train(uri, [ENVS, "seed=2", *job(parent, "train", "seed=2")], {}, fail=True)
    cfg = load_config([f"logger.tracking_uri={uri}", *job(parent, "table", "")])
    with Tracker(cfg, command="report"):
        pass
    return {
        "root": root,
        "uri": uri,
        "runs": runs,
        "failed": failed,
        "parent": parent,
        "study": study,
        "study_older": older,
        "study_failed": study_failed,
    }


# ------------------------------------------------------------------------------ report=sweep
def test_sweep_json_has_the_contracts_names_and_types(sweep_store, tmp_path):
    s = sweep_store
    ids = s["runs"]["p90"] + s["runs"]["p99"]
    out = tmp_path / "sweep"
    result = _report(s["uri"], "sweep", _runs({"train": ids}), f"report.out_dir={out}")
    assert sorted(p.name for p in out.iterdir()) == [
        "sweep.csv",
        "sweep.json",
        "sweep.md",
        "sweep.png",
        "sweep_curves.png",
    ]
    assert (out / "sweep.png").read_bytes()[:8] == PNG and (out / "sweep_curves.png").read_bytes()[:8] == PNG
    doc = json.loads((out / "sweep.json").read_text())
    assert doc == result["table"]  # the file is the report's data
    assert doc["failed"] == [] and doc["missing"] == []
    assert [g["group"] for g in doc["groups"]] == ["curriculum.p_success=0.9", "curriculum.p_success=0.99"]
    for g in doc["groups"]:
        assert isinstance(g["group"], str) and isinstance(g["runs"], int) and isinstance(g["pass"], int)
        assert isinstance(g["pass_rate"], float) and len(g["pass_ci"]) == 2
        assert all(isinstance(x, float) for x in g["pass_ci"])
        assert set(g["layouts"]) == {"V1", "V2"}
        for cell in [*g["layouts"].values(), *g["test"].values()]:
            assert set(cell) >= {"mean", "ci"} and isinstance(cell["mean"], float)
            assert len(cell["ci"]) == 2 and cell["ci"][0] <= cell["mean"] <= cell["ci"][1]

    p90, p99 = doc["groups"]
    # P_success is each run's curriculum.p_success: at 0.9, V1 1.0/V2 0.9 passes (>=), seed 2's V1 0.8 not
    assert (p90["runs"], p90["pass"], p90["p_success"]) == (3, 2, [0.9])
    assert p90["pass_rate"] == pytest.approx(2 / 3) and p90["pass_ci"] == pytest.approx(list(wilson_interval(2, 3)))
    assert (p99["runs"], p99["pass"]) == (2, 1)  # 0.99 >= 0.99 passes; V2 0.5 does not
    assert p90["layouts"]["V2"]["mean"] == pytest.approx(0.9)
    assert p90["layouts"]["V2"]["ci"] == pytest.approx([x / 100 for x in bootstrap_ci([90.0, 95.0, 85.0])])
    assert p90["layouts"]["V1"]["ci"] == pytest.approx([x / 100 for x in bootstrap_ci([100.0, 100.0, 80.0])])
    # the held-out test suite, per entry and its mean
    assert set(p90["test"]) == {"T9", "V1_FRESH"}
    assert p90["test"]["T9"]["mean"] == pytest.approx(0.5)
    assert p90["test"]["T9"]["ci"] == pytest.approx([x / 100 for x in bootstrap_ci([50.0, 60.0, 40.0])])
    assert p90["test_mean"]["mean"] == pytest.approx((0.65 + 0.75 + 0.55) / 3)
    assert doc["test_entries"] == ["T9", "V1_FRESH"]

    md = (out / "sweep.md").read_text()
    assert "## Means with 95 % intervals over seeds" in md
    lo, hi = (100 * x for x in wilson_interval(2, 3))
    assert f"| curriculum.p_success=0.9 | 3 | 0.9 | 2/3 (67% [{lo:.1f}, {hi:.1f}]) |" in md  # the JSON's group label
    v2 = bootstrap_ci([90.0, 95.0, 85.0])
    assert f"90.0 [{v2[0]:.1f}, {v2[1]:.1f}]" in md
    assert "## Held-out test suite" in md and "| group | runs | T9 % | V1_FRESH % | test mean % |" in md
    rows = _csv(out / "sweep.csv")
    assert rows[0]["group"] == "curriculum.p_success=0.9" and rows[0]["pass"] == "2" and rows[0]["pass_n"] == "3"
    assert float(rows[0]["V2_ci_lo_pct"]) == pytest.approx(v2[0]) and float(rows[0]["test_T9_mean_pct"]) == 50.0
    assert float(rows[1]["test_mean_pct"]) == pytest.approx(70.0)
    # per run: the lowest layout (the margin), the test mean, attempts; per group the median margin
    assert "| min % | test mean % | rounds | attempts | layouts made |" in md
    assert [v["min"] for v in p90["values"]] == [90.0, 95.0, 80.0] and p90["layout_min_median"] == pytest.approx(0.9)
    assert [v["test mean"] for v in p90["values"]] == pytest.approx([65.0, 75.0, 55.0])
    assert [v["attempts"] for v in p90["values"]] == [1.0, 1.0, 1.0]  # no restart decision
    assert float(rows[0]["min_mean_pct"]) == pytest.approx(265 / 3) and float(rows[0]["test_mean_mean_pct"]) == 65.0


def test_a_sweep_without_test_metrics_or_rounds_still_reports(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    ids = [log_train(uri, ["validation.envs=[v1]", f"seed={s}"], {"V1": r}) for s, r in enumerate([1.0, 0.5])]
    out = tmp_path / "sweep"
    _report(uri, "sweep", _runs({"train": ids}), f"report.out_dir={out}")
    assert sorted(p.name for p in out.iterdir()) == ["sweep.csv", "sweep.json", "sweep.md", "sweep.png"]
    (group,) = json.loads((out / "sweep.json").read_text())["groups"]
    assert group["test"] == {} and group["test_mean"] is None
    assert (group["runs"], group["pass"]) == (2, 1)  # P_success 0.99 (the default): 1.0 passes, 0.5 not
    md = (out / "sweep.md").read_text()
    assert "Held-out test suite" not in md and "No learning curves" in md
    assert "test_mean_pct" not in (out / "sweep.csv").read_text()


def test_a_runs_attempts_count_its_restarts(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    restart = {"action": "restart", "round": 5, "attempt": 2}
    ids = [
        log_train(uri, ["validation.envs=[v1]", "seed=0"], {"V1": 1.0}, decisions=(NEW_ENV, restart, restart)),
        log_train(uri, ["validation.envs=[v1]", "seed=1"], {"V1": 1.0}, decisions=()),
    ]
    result = _report(uri, "sweep", _runs({"train": ids}), f"report.out_dir={tmp_path}")
    (group,) = result["table"]["groups"]
    assert [v["attempts"] for v in group["values"]] == [3.0, 1.0]
    assert group["table"]["mean"]["attempts"] == 2.0 and "test mean" not in group["table"]["mean"]


def test_one_run_has_the_interval_of_its_value(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    run_id = log_train(uri, ["validation.envs=[v1]"], {"V1": 0.75}, test={"V1_FRESH": 0.5})
    out = tmp_path / "sweep"
    _report(uri, "sweep", _runs({"train": [run_id]}), f"report.out_dir={out}")
    (group,) = json.loads((out / "sweep.json").read_text())["groups"]
    assert group["layouts"]["V1"] == {"mean": 0.75, "ci": [0.75, 0.75]}
    assert group["test"]["V1_FRESH"] == {"mean": 0.5, "ci": [0.5, 0.5]}
    assert (group["pass"], group["pass_rate"]) == (0, 0.0) and group["pass_ci"][0] == 0.0


def test_failed_jobs_leave_their_group_missing_and_are_named(sweep_store, tmp_path):
    s = sweep_store
    ids = s["runs"]["p90"] + s["runs"]["p99"]
    failed = {"train": [s["failed"]["p99"], s["failed"]["p95"]]}
    out = tmp_path / "sweep"
    _report(s["uri"], "sweep", _runs({"train": ids}), _runs(failed, "failed"), f"report.out_dir={out}")
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["failed"] == [s["failed"]["p99"], s["failed"]["p95"]]
    # 0.95 has no finished run: missing, not a group of numbers; 0.99 keeps its two finished runs
    assert [g["group"] for g in doc["groups"]] == ["curriculum.p_success=0.9", "curriculum.p_success=0.99"]
    assert doc["missing"] == [
        {"group": "curriculum.p_success=0.95", "by": {"curriculum.p_success": "0.95"}, "failed": [s["failed"]["p95"]]}
    ]
    p99 = doc["groups"][1]
    assert p99["runs"] == 2 and p99["failed"] == [s["failed"]["p99"]]
    md = (out / "sweep.md").read_text()
    assert "| 0.95 | – | **missing** | missing |" in md
    assert "| curriculum.p_success=0.95 | 0 | – | missing | missing | missing | missing |" in md
    assert "**mean ± std (2 runs, 1 failed)**" in md
    assert (
        f"- `{s['failed']['p95']}` (stage `train`, " in md and "FAILED: RuntimeError: the job failed on purpose" in md
    )
    rows = _csv(out / "sweep.csv")
    assert [(r["curriculum.p_success"], r["missing"]) for r in rows] == [("0.9", "0"), ("0.95", "1"), ("0.99", "0")]
    assert rows[1]["failed"] == s["failed"]["p95"] and rows[1]["runs"] == "0"


def test_a_stage_of_failed_jobs_only_is_missing_by_stage(sweep_store, tmp_path):
    s = sweep_store
    out = tmp_path / "sweep"
    result = _report(
        s["uri"],
        "sweep",
        _runs({"p90": s["runs"]["p90"], "p95": []}),
        _runs({"p95": [s["failed"]["p95"]]}, "failed"),
        "report.by=[stage]",
        f"report.out_dir={out}",
    )
    assert [g["group"] for g in result["table"]["groups"]] == ["p90"]
    assert result["table"]["missing"][0]["group"] == "p95"
    assert "| p95 | – | **missing** |" in (out / "sweep.md").read_text()


# ------------------------------------------------------------------------------ report.compare
def test_compare_adds_a_stored_pipelines_stage_as_a_group(sweep_store, tmp_path):
    s = sweep_store
    out = tmp_path / "sweep"
    result = _report(
        s["uri"],
        "sweep",
        _runs({"train": s["runs"]["p90"]}),
        "report.by=[stage]",
        "report.compare=[{pipeline: defaults_study, stage: train}]",
        f"report.out_dir={out}",
    )
    groups = result["table"]["groups"]
    assert [g["group"] for g in groups] == ["train", "defaults_study/train"]
    study = groups[1]
    # the newest finished run of each job (seed=0 ran twice), never the failed job or the report job
    assert sorted(study["run_ids"]) == sorted(s["study"]) and s["study_older"] not in study["run_ids"]
    assert study["source"] == "defaults_study/train" and study["pass"] == 1  # 0.98 < 0.99
    assert study["layouts"]["V2"]["mean"] == pytest.approx(0.99)
    md = (out / "sweep.md").read_text()
    assert "| **defaults_study/train** | **mean ± std (2 runs)** |" in md
    assert "| defaults_study/train | 2 | 0.99 | 1/2 (50% [9.5, 90.5]) |" in md


def test_compare_only_with_params_says_where_each_group_is_from(sweep_store, tmp_path):
    s = sweep_store
    out = tmp_path / "sweep"
    result = _report(
        s["uri"],
        "sweep",
        _runs({"train": s["runs"]["p99"]}),
        "report.compare=[{pipeline: defaults_study, stage: train, label: defaults}]",
        f"report.out_dir={out}",
    )
    labels = [g["group"] for g in result["table"]["groups"]]
    assert labels == ["curriculum.p_success=0.99", "defaults, curriculum.p_success=0.99"]
    md = (out / "sweep.md").read_text()
    assert "| from | curriculum.p_success | seed | run |" in md and "| **defaults** | **0.99** |" in md
    # report.runs may be left out when compare names the runs
    alone = _report(
        s["uri"], "sweep", "report.compare=[{pipeline: defaults_study, stage: train}]", f"report.out_dir={tmp_path}/b"
    )
    assert [g["runs"] for g in alone["table"]["groups"]] == [2]


def test_table4_compare_adds_a_column_and_failed_leaves_a_column_missing(sweep_store, tmp_path):
    s = sweep_store
    uri = s["uri"]
    apf = log_validate(uri, [ENVS, "policy=apf"], {"V1": 1.0, "V2": 0.5})
    t1 = log_train(uri, [ENVS, "curriculum=single", "obstacles=t1"], {"V1": 0.5, "V2": 0.25}, rounds={1: {"V1": 0.5}})
    t2 = log_train(uri, [ENVS, "curriculum=single", "obstacles=t2"], {}, rounds={1: {"V1": 0.0}}, fail=True)
    out = tmp_path / "t4"
    result = _report(
        uri,
        "table4",
        _runs({"apf": [apf], "single": [t1]}),
        _runs({"single": [t2]}, "failed"),
        "report.compare=[{pipeline: defaults_study, stage: train, label: Defaults}]",
        "report.paper=false",
        f"report.out_dir={out}",
    )
    assert sorted(p.name for p in out.iterdir()) == ["table4.csv", "table4.md", "table4.png", "table4_curves.png"]
    columns = result["table"]["columns"]
    assert list(columns)[-1] == "Defaults" and sorted(columns["Defaults"]["runs"]) == sorted(s["study"])
    assert columns["T2"]["missing"] and columns["T2"]["failed"] == [t2] and not columns["T3"]["missing"]
    assert (columns["APF"]["pass"], columns["APF"]["pass_n"]) == (0, 1)  # V2 0.5 < validation.p_success 0.99
    assert columns["Defaults"]["pass_ci"] == pytest.approx(list(wilson_interval(1, 2)))
    assert columns["T1"]["cells"]["V1"]["ci_pct"] == [50.0, 50.0]
    assert result["table"]["failed"] == [t2]
    md = (out / "table4.md").read_text()
    assert "| layout | APF | T1 | T2 | T3 | T4 | Proposed | Defaults |" in md
    # 400 starts: 4 × validation.starts.per_side, from the params
    assert "| V1 | 100.0% (400/400) | 50.0% (200/400) | missing | – | – | – | 100.0 ± 0.0% (400/400) |" in md
    assert "## Means with 95 % intervals over seeds" in md
    assert "| pass (every layout ≥ P_success) | 0/1 (0% [0.0, 79.3]) | 0/1 (0% [0.0, 79.3]) | missing | – |" in md
    assert f"- `{t2}` (stage `single`, " in md
    assert "- Defaults (report.compare[0]: pipeline `defaults_study`, stage `train`): `" in md
    assert "- T2 (stage `single`, obstacles.name=T2): missing; failed: `" in md


def test_table4_gives_the_test_suite_as_a_second_table(tmp_path):
    """The train columns' test pass per entry with its interval; a validate column has none."""
    uri = f"sqlite:///{tmp_path}/m.db"
    apf = log_validate(uri, [ENVS, "policy=apf"], {"V1": 1.0, "V2": 0.5})
    proposed = [
        log_train(uri, [ENVS, f"seed={s}"], {"V1": 1.0, "V2": 1.0}, test={"H1": h1, "V1_FRESH": 1.0})
        for s, h1 in enumerate([0.5, 0.75])
    ]
    out = tmp_path / "t4"
    result = _report(
        uri, "table4", _runs({"apf": [apf], "proposed": proposed}), "report.paper=false", f"report.out_dir={out}"
    )
    test = result["table"]["test"]
    assert sorted(test) == ["APF", "Proposed"]  # the columns with runs; APF's runs have no test pass
    assert test["APF"]["test mean"] == {"mean": None, "ci": None, "runs": 0}
    assert test["Proposed"]["H1"]["mean"] == pytest.approx(0.625) and test["Proposed"]["H1"]["runs"] == 2
    assert test["Proposed"]["H1"]["ci"] == pytest.approx([x / 100 for x in bootstrap_ci([50.0, 75.0])])
    assert test["Proposed"]["test mean"]["mean"] == pytest.approx((0.75 + 0.875) / 2)
    md = (out / "table4.md").read_text()
    assert "## Held-out test suite" in md
    lo, hi = bootstrap_ci([50.0, 75.0])
    assert f"| H1 | – | – | – | – | – | 62.5 [{lo:.1f}, {hi:.1f}] |" in md
    assert "| V1_FRESH | – | – | – | – | – | 100.0 [100.0, 100.0] |" in md
    assert "| runs | 0 | 0 | 0 | 0 | 0 | 2 |" in md


def test_table4_without_test_runs_has_no_test_table(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    apf = log_validate(uri, [ENVS, "policy=apf"], {"V1": 1.0, "V2": 0.5})
    result = _report(uri, "table4", _runs({"apf": [apf]}), "report.paper=false", f"report.out_dir={tmp_path}")
    assert result["table"]["test"] == {} and "Held-out test suite" not in (tmp_path / "table4.md").read_text()


# ------------------------------------------------------------------------------ report=robustness
def test_robustness_intervals_pass_rate_and_figure(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    noisy = [
        log_validate(uri, [ENVS, "world.noise.sensor_std=0.002", f"validation.seed={i}"], {"V1": r, "V2": 1.0})
        for i, r in enumerate([1.0, 0.5, 0.75])
    ]
    clean = log_validate(uri, [ENVS, "validation.p_success=0.5"], {"V1": 0.5, "V2": 1.0})
    out = tmp_path / "noise"
    result = _report(uri, "robustness", _runs({"clean": [clean], "noisy": noisy}), f"report.out_dir={out}")
    assert sorted(p.name for p in out.iterdir()) == ["robustness.csv", "robustness.md", "robustness.png"]
    assert (out / "robustness.png").read_bytes()[:8] == PNG
    clean_group, noisy_group = result["table"]["groups"]
    assert (clean_group["pass"], clean_group["p_success"]) == (1, [0.5])  # validation.p_success, read from the run
    assert (noisy_group["pass"], noisy_group["p_success"]) == (1, [0.99])
    v1 = noisy_group["cells"]["V1"]
    assert v1["ci_pct"] == pytest.approx(list(bootstrap_ci([100.0, 50.0, 75.0])))
    md = (out / "robustness.md").read_text()
    assert "## Means with 95 % intervals" in md
    assert "| world.noise.sensor_std=0.002, world.noise.wheel_std=0.0 | 3 | 0.99 | 1/3 (33% [" in md
    rows = _csv(out / "robustness.csv")
    assert float(rows[3]["success_ci_lo_pct"]) == pytest.approx(bootstrap_ci([100.0, 50.0, 75.0])[0])


# ------------------------------------------------------------------------------ the figures
def test_learning_curves_one_panel_per_layout_one_line_per_group():
    from fbcl.reports.figures import learning_curves_figure

    seeds = [{"V1": [(1, 0.5), (2, 1.0)], "V2": [(2, 0.25)]}, {"V1": [(1, 0.0), (2, 0.5), (3, 1.0)]}]
    other = [{"V1": [(1, 1.0)]}]
    fig = learning_curves_figure("curves", ["V1", "V2", "V3"], [("a", seeds), ("missing", []), ("b", other)])
    assert fig is not None
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in panels] == ["V1", "V2"]  # V3 never validated: no panel
    v1 = panels[0]
    assert len(v1.get_lines()) == 2  # groups a and b
    x, y = v1.get_lines()[0].get_data()
    assert list(x) == [1, 2, 3] and list(y) == pytest.approx([25.0, 75.0, 100.0])  # the mean over seeds per round
    assert v1.get_lines()[1].get_color() != v1.get_lines()[0].get_color()
    assert learning_curves_figure("none", ["V1"], [("a", [{}])]) is None


# ------------------------------------------------------------------------------ config and bad input
def test_the_compare_and_failed_keys_compose():
    cfg = load_config(
        [
            "report=sweep",
            "report.runs={train:[A]}",
            "report.compare=[{pipeline: defaults_study, stage: train}, {pipeline: blind_arc, stage: cone3, label: c}]",
            "report.failed={train:[B]}",
        ]
    )
    rc, _ = report.prepare(cfg)
    assert rc.compare == [CompareConfig("defaults_study", "train", None), CompareConfig("blind_arc", "cone3", "c")]
    assert [c.name() for c in rc.compare] == ["defaults_study/train", "c"]
    assert rc.failed == {"train": ["B"]}
    rc, _ = report.prepare(load_config(["report=table4", "report.runs={apf:[A]}"]))
    assert rc.compare == [] and rc.failed == {}
    with pytest.raises(Exception, match=r"stag"):  # an unknown key of an entry: the schema refuses it
        load_config(["report=sweep", "report.compare=[{pipeline: x, stag: y}]"])


def test_the_pipeline_tags_are_the_runners():
    from fbcl.pipeline import runner
    from fbcl.reports import sources

    assert (sources.TAG_PIPELINE, sources.PIPELINE_ROLE) == (runner.TAG_PIPELINE, runner.PIPELINE_ROLE)


def _bad(s: dict) -> dict[str, tuple[str, list[str], str]]:
    p90, finished = s["runs"]["p90"], s["runs"]["p90"][0]
    runs = _runs({"train": p90})
    compare = "report.compare=[{pipeline: defaults_study, stage: train}]"
    return {
        "no such pipeline": (
            "sweep",
            [runs, "report.compare=[{pipeline: defaults_studdy, stage: train}]"],
            r"report\.compare\[0\]\.pipeline: no pipeline 'defaults_studdy' in the MLflow store .* its pipelines: "
            r"\['defaults_study'\]",
        ),
        "no such stage": (
            "sweep",
            [runs, "report.compare=[{pipeline: defaults_study, stage: trian}]"],
            r"report\.compare\[0\]\.stage: pipeline 'defaults_study' \(parent run \w+\) has no FINISHED run of stage "
            r"'trian'; its stages: train \(.*FINISHED.*FAILED.*\), table \(1 FINISHED\)",
        ),
        "wrong command": (
            "sweep",
            [runs, "report.compare=[{pipeline: defaults_study, stage: table}]"],
            r"report\.compare\[0\] \(defaults_study/table\): run '\w+' is a run of fbcl report; this report reads "
            r"runs of fbcl train",
        ),
        "no pipeline name": (
            "sweep",
            [runs, "report.compare=[{stage: train}]"],
            r"report\.compare\[0\]\.pipeline: ''; an entry names a stored pipeline and one of its stages",
        ),
        "compared twice": (
            "sweep",
            [runs, "report.compare=[{pipeline: p, stage: s}, {pipeline: p, stage: s, label: x}]"],
            r"report\.compare\[1\]: pipeline 'p' stage 's' is also report\.compare\[0\]",
        ),
        "label is a stage": (
            "sweep",
            [runs, "report.compare=[{pipeline: defaults_study, stage: train, label: train}]"],
            r"report\.compare\[0\]\.label: 'train' is already a stage of report\.runs",
        ),
        "label is a column": (
            "table4",
            [_runs({"proposed": p90}), "report.compare=[{pipeline: defaults_study, stage: train, label: APF}]"],
            r"report\.compare\[0\]\.label: 'APF' is already a column of report\.columns",
        ),
        "also in runs": (
            "sweep",
            [_runs({"train": [s["study"][0]]}), compare],
            rf"report\.compare\[0\] \(defaults_study/train\): run '{s['study'][0]}' is also in report\.runs\.train",
        ),
        "failed not in store": (
            "sweep",
            [runs, "report.failed={train:['0123abcd0123abcd0123abcd0123abcd']}"],
            r"report\.failed\.train: run '0123abcd0123abcd0123abcd0123abcd' is not in the MLflow store",
        ),
        "failed is finished": (
            "sweep",
            [_runs({"train": p90[1:]}), _runs({"train": [finished]}, "failed")],
            rf"report\.failed\.train: run '{finished}' is FINISHED: a finished run is reported, give it in "
            r"report\.runs\.train",
        ),
        "finished and failed": (
            "sweep",
            [runs, _runs({"train": [finished]}, "failed")],
            rf"report\.failed\.train: run '{finished}' is also in report\.runs\.train; a run is finished",
        ),
        "failed not a mapping": (
            "sweep",
            [runs, "report.failed=[abc]"],
            r"report\.failed: \['abc'\] is not a mapping of stages to run ids",
        ),
        "failed numeric id": (
            "sweep",
            [runs, "report.failed={train:[12345]}"],
            r"report\.failed\.train: 12345 is not a run id string .* quote it",
        ),
        "failed stage fills no column": (
            "table4",
            [_runs({"proposed": p90}), _runs({"singel": [s["failed"]["p95"]]}, "failed")],
            r"report\.failed\.singel: stage 'singel' fills no column of report\.columns",
        ),
        "nothing finished": (
            "sweep",
            ["report.runs={train:[]}", _runs({"train": [s["failed"]["p95"]]}, "failed")],
            r"report\.runs: every stage's list is empty .* no finished run to report",
        ),
    }


BAD = [
    "no such pipeline",
    "no such stage",
    "wrong command",
    "no pipeline name",
    "compared twice",
    "label is a stage",
    "label is a column",
    "also in runs",
    "failed not in store",
    "failed is finished",
    "finished and failed",
    "failed not a mapping",
    "failed numeric id",
    "failed stage fills no column",
    "nothing finished",
]


@pytest.mark.parametrize("case", BAD)
def test_bad_compare_or_failed_is_refused_before_anything_is_written(sweep_store, tmp_path, case):
    kind, overrides, message = _bad(sweep_store)[case]
    out = tmp_path / "report"
    before = _report_runs(sweep_store["uri"])
    with pytest.raises(ConfigError, match=message):
        _report(sweep_store["uri"], kind, *overrides, f"report.out_dir={out}")
    assert not out.exists()  # nothing written
    assert _report_runs(sweep_store["uri"]) == before  # and no report run recorded


def test_compare_in_a_store_without_pipelines_names_none(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    run_id = log_train(uri, ["validation.envs=[v1]"], {"V1": 1.0})
    with pytest.raises(ConfigError, match=r"report\.compare\[0\]\.pipeline: no pipeline 'x' .* its pipelines: none"):
        _report(uri, "sweep", _runs({"train": [run_id]}), "report.compare=[{pipeline: x, stage: train}]")
    assert not (tmp_path / "outputs" / "reports").exists()
