"""``fbcl report``: tables and figures from finished MLflow runs, read from a real SQLite store.

The input runs are made by the commands themselves on smoke budgets (fbcl validate policy=apf,
fbcl train curriculum=single and feedback, once per module), plus small synthetic runs logged
through ``Tracker`` where the numbers must be chosen (means, spreads, sweep groups, noise levels).
"""

from __future__ import annotations

import csv
import io
import json

import pytest
from conftest import smoke_cfg
from hydra.errors import HydraException

from fbcl.commands import report, train, validate
from fbcl.commands.overrides import check_overrides
from fbcl.config.loader import load_config
from fbcl.config.schema import schema_defaults
from fbcl.errors import ConfigError
from fbcl.reports.paper import PAPER_TABLE4, PAPER_TABLE4_MISPRINTS
from fbcl.tracking import Tracker
from fbcl.tracking.params import hash_of, resolved_container

PNG = b"\x89PNG\r\n\x1a\n"


def _client(uri: str):
    from mlflow import MlflowClient

    return MlflowClient(tracking_uri=uri)


def _runs_override(runs: dict[str, list[str]], quote: bool = True) -> str:
    """``report.runs={stage:[ID,...]}``; quoted ids stay strings even when all digits."""
    q = "'" if quote else ""
    return (
        "report.runs={" + ",".join(f"{stage}:[{','.join(q + i + q for i in ids)}]" for stage, ids in runs.items()) + "}"
    )


def _report_cfg(uri: str, kind: str, runs: dict[str, list[str]], *extra: str):
    return load_config([f"logger.tracking_uri={uri}", f"report={kind}", _runs_override(runs), *extra])


def _csv(path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(path.read_text())))


def _report_runs(uri: str) -> list:
    client = _client(uri)
    exp = client.get_experiment_by_name("fbcl")
    return [] if exp is None else client.search_runs([exp.experiment_id], "tags.`fbcl.command` = 'report'")


def synthetic_run(
    uri: str,
    command: str,
    overrides: list[str],
    metrics: dict[str, float],
    *,
    decisions: list[dict] | None = None,
    final_pass: dict | None = None,
    step: int = 0,
    fail: bool = False,
) -> str:
    """A run as ``command`` records it, with chosen metrics (and curriculum decisions); ``fail``
    ends it FAILED. Its params are the composed config's, as for a real run."""
    cfg = load_config([f"logger.tracking_uri={uri}", *overrides])
    tracker = Tracker(cfg, command=command)
    try:
        with tracker:
            tracker.log_metrics(metrics, step=step)
            if decisions is not None:
                text = "".join(json.dumps(d) + "\n" for d in decisions)
                tracker.log_text(text, "curriculum/decisions.jsonl")
            if final_pass is not None:
                tracker.log_dict(final_pass, "validation/final.json")
            if fail:
                raise RuntimeError("interrupted on purpose")
    except RuntimeError:
        pass
    assert tracker.run_id is not None
    return tracker.run_id


def train_metrics(rates: dict[str, float], rounds: int = 3, frames: int = 1536) -> dict[str, float]:
    metrics = {f"final/{env}/success_rate": rate for env, rate in rates.items()}
    metrics.update({"curriculum/round": rounds, "curriculum/frames": frames})
    return metrics


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """Real runs made by the commands on smoke budgets (validation suite V1, V4, 4 starts each):
    the APF, and single-layout training in T1 for one round (a feedback run records the same
    final pass; tests/test_train.py covers it). Made in the store's own directory (the trainer
    keeps its state under outputs/ of the working directory)."""
    root = tmp_path_factory.mktemp("report_store")
    uri = f"sqlite:///{root}/mlflow.db"  # smoke_cfg's store
    base = ["validation.max_starts=4", "agent.frames_per_round=256"]
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(root)
        validate.run(smoke_cfg(root, *base, "policy=apf"))
        client = _client(uri)
        (apf,) = client.search_runs(
            [client.get_experiment_by_name("fbcl").experiment_id], "tags.`fbcl.command` = 'validate'"
        )
        single = train.run(smoke_cfg(root, *base, "curriculum=single", "obstacles=t1", "curriculum.max_rounds=1"))
    return {"uri": uri, "apf": apf.info.run_id, "single": single["run_id"]}


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """Synthetic runs on V1, V4 (as their commands record them) for the checks: an APF validate
    run, a single-layout T1 run and a feedback run, plus runs a report must refuse: one FAILED,
    one still RUNNING, one validated on V1 only."""
    root = tmp_path_factory.mktemp("report_synthetic")
    uri = f"sqlite:///{root}/m.db"
    envs = ["validation.envs=[v1,v4]", "validation.max_starts=4"]
    runs = {
        "apf": synthetic_run(uri, "validate", envs, {"val/V1/success_rate": 1.0, "val/V4/success_rate": 0.5}),
        "single": synthetic_run(
            uri, "train", [*envs, "curriculum=single", "obstacles=t1"], train_metrics({"V1": 0.5, "V4": 0.25})
        ),
        "proposed": synthetic_run(uri, "train", envs, train_metrics({"V1": 1.0, "V4": 0.75}), decisions=[]),
        "failed": synthetic_run(uri, "train", ["validation.envs=[v1]"], train_metrics({"V1": 1.0}), fail=True),
        "v1_only": synthetic_run(uri, "train", ["validation.envs=[v1]", "seed=7"], train_metrics({"V1": 1.0})),
    }
    client = _client(uri)
    running = client.create_run(client.get_experiment_by_name("fbcl").experiment_id, tags={"fbcl.command": "train"})
    return {"uri": uri, **runs, "running": running.info.run_id}


def _table4_runs(store) -> dict[str, list[str]]:
    return {"apf": [store["apf"]], "single": [store["single"]]}


# ------------------------------------------------------------------------------ table4
def test_table4_from_runs_the_commands_made(store, tmp_path):
    out_dir = tmp_path / "pipelines" / "paper"
    result = report.run(_report_cfg(store["uri"], "table4", _table4_runs(store), f"report.out_dir={out_dir}"))
    assert result["kind"] == "table4"
    names = ("table4.md", "table4.csv", "table4.png", "table4_curves.png")
    assert result["files"] == [str(out_dir / name) for name in names]
    assert (out_dir / "table4.png").read_bytes()[:8] == PNG
    assert (out_dir / "table4_curves.png").read_bytes()[:8] == PNG  # the train run's rounds

    client = _client(store["uri"])
    # the cells are what the runs logged: final/<ENV>/success_rate (train), val/<ENV>/... (validate)
    columns = result["table"]["columns"]
    apf = client.get_run(store["apf"]).data.metrics
    assert columns["APF"]["cells"]["V1"]["mean_pct"] == pytest.approx(100 * apf["val/V1/success_rate"])
    assert columns["APF"]["cells"]["V1"]["starts"] == 4  # read from the run, not assumed to be 400
    t1 = client.get_run(store["single"]).data.metrics["final/V4/success_rate"]
    cell = columns["T1"]["cells"]["V4"]  # the final pass's metric and its JSON's 4 episodes
    assert cell["runs"] == 1 and cell["starts"] == 4 and cell["mean_pct"] == pytest.approx(100 * t1)
    assert cell["n"] == round(4 * t1)
    assert columns["T2"]["runs"] == [] and columns["T2"]["cells"] == {}  # a column without runs stays empty
    assert columns["Proposed"]["runs"] == [] and "| V1 | 98.5% (394/400) |" in (out_dir / "table4.md").read_text()

    md = (out_dir / "table4.md").read_text()
    assert "| layout | APF | T1 | T2 | T3 | T4 | Proposed |" in md
    assert "## The paper's Table 4" in md and "| V4 | 95.0% (380/400) | 92.3% (369/400) |" in md
    rows = _csv(out_dir / "table4.csv")
    assert [r["layout"] for r in rows] == ["V1", "V4", "mean"]
    assert rows[0]["APF_starts"] == "4.0" and rows[0]["T1_runs"] == "1" and rows[0]["T2_mean_pct"] == ""
    assert float(rows[1]["T1_mean_pct"]) == pytest.approx(100 * t1)

    run = client.get_run(result["run_id"])  # the report is itself one tracked run
    assert run.info.status == "FINISHED" and run.data.tags["fbcl.command"] == "report"
    assert run.data.tags["fbcl.report"] == "table4"
    assert {a.path for a in client.list_artifacts(result["run_id"], "report")} == {
        "report/table4.md",
        "report/table4.csv",
        "report/table4.png",
        "report/table4_curves.png",
    }


def test_table4_cells_are_mean_and_std_over_seeds(tmp_path):
    """Synthetic runs with chosen rates; without the pass's JSON the starts come from the params
    (4 × validation.starts.per_side, cut at validation.max_starts)."""
    uri = f"sqlite:///{tmp_path}/m.db"
    envs = "validation.envs=[v1,v2]"
    seeds = [
        synthetic_run(uri, "train", [envs, "curriculum=single", "obstacles=t2", f"seed={s}"], train_metrics(rates))
        for s, rates in enumerate([{"V1": 0.5, "V2": 1.0}, {"V1": 0.75, "V2": 1.0}])
    ]
    apf = synthetic_run(
        uri,
        "validate",
        [envs, "validation.max_starts=40"],
        {"val/V1/success_rate": 0.95, "val/V2/success_rate": 0.2},
    )
    result = report.run(
        _report_cfg(uri, "table4", {"apf": [apf], "single": seeds}, "report.layouts=[V1,V2]", "report.paper=false")
    )
    md = (tmp_path / "outputs" / "reports" / "table4" / "table4.md").read_text()  # the default out_dir
    assert "| V1 | 95.0% (38/40) | – | 62.5 ± 17.7% (250/400) | – | – | – |" in md
    assert "| V2 | 20.0% (8/40) | – | 100.0 ± 0.0% (400/400) | – | – | – |" in md
    assert "| mean | 57.5% (46/80) | – | 81.2 ± 8.8% (650/800) | – | – | – |" in md
    assert "The paper's Table 4" not in md
    assert result["table"]["paper"] == {}


def test_paper_table4_is_the_papers_table():
    """Six columns of V1..V9, 400 trials each, every printed percentage the printed counts
    rounded to 0.1 % except the one misprint kept as printed."""
    assert list(PAPER_TABLE4) == ["APF", "T1", "T2", "T3", "T4", "Proposed"]
    for column, cells in PAPER_TABLE4.items():
        assert list(cells) == [f"V{i}" for i in range(1, 10)]
        for layout, cell in cells.items():
            assert cell.trials == 400
            agrees = abs(100 * cell.successes / cell.trials - cell.percent) <= 0.05 + 1e-9
            assert agrees != ((column, layout) in PAPER_TABLE4_MISPRINTS), (column, layout, cell)
    assert PAPER_TABLE4["APF"]["V6"].percent == 4.3 and PAPER_TABLE4["T4"]["V9"].successes == 329


# ------------------------------------------------------------------------------ sweep, robustness
def test_sweep_groups_train_runs_by_a_param(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    new_env = {"action": "new_env", "round": 1}
    runs = []
    for p, seed, rate, rounds, made in [(0.9, 0, 0.5, 2, 1), (0.9, 1, 1.0, 4, 3), (0.99, 0, 0.25, 6, 2)]:
        runs.append(
            synthetic_run(
                uri,
                "train",
                ["validation.envs=[v1]", f"curriculum.p_success={p}", f"seed={seed}"],
                train_metrics({"V1": rate}, rounds=rounds, frames=512 * rounds),
                decisions=[new_env] * made + [{"action": "retrain", "round": rounds}],
                step=rounds,
            )
        )
    out_dir = tmp_path / "sweep"
    result = report.run(_report_cfg(uri, "sweep", {"train": runs}, f"report.out_dir={out_dir}"))
    rows = _csv(out_dir / "sweep.csv")
    assert [(r["curriculum.p_success"], r["runs"], r["seeds"]) for r in rows] == [
        ("0.9", "2", "0 1"),
        ("0.99", "1", "0"),
    ]
    assert float(rows[0]["V1_mean_pct"]) == 75.0 and float(rows[0]["V1_std_pct"]) == pytest.approx(35.355339)
    assert float(rows[0]["rounds_mean"]) == 3.0 and float(rows[0]["layouts_made_mean"]) == 2.0
    assert float(rows[0]["frames_mean"]) == 1536.0 and float(rows[0]["wall_s_mean"]) >= 0
    assert rows[1]["V1_std_pct"] == ""  # one run: no spread
    md = (out_dir / "sweep.md").read_text()
    assert "| 0.9 | 1 | `" in md and "| **0.9** | **mean ± std (2 runs)** |  | **75.0 ± 35.4** |" in md
    assert [g["by"] for g in result["table"]["groups"]] == [
        {"curriculum.p_success": "0.9"},
        {"curriculum.p_success": "0.99"},
    ]


def _final_pass(**envs: tuple[int, int, int, dict[str, int]]) -> dict:
    """A final pass JSON as fbcl train logs it: per layout (collisions, immobile, timeouts, hits) of 4 starts."""
    out = []
    for name, (collision, immobile, timeout, hit) in envs.items():
        counts = {"collision": collision, "immobile": immobile, "timeout": timeout}
        success = 4 - sum(counts.values())
        kinds = {"circle": 0, "rectangle_edge": 0, "rectangle_corner": 0, "wall": 0, **hit}
        out.append({"name": name, "episodes": 4, "success": success, **counts, "collisions": {"hit": kinds}})
    return {"policy": "dqn", "envs": out}


def test_sweep_by_stage_keeps_the_pipelines_order_and_tables_the_failures(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    new_env = [{"action": "new_env", "round": 1}]
    passes = {
        ("one_ray", 0): _final_pass(V1=(0, 0, 0, {}), V2=(2, 1, 0, {"rectangle_corner": 2})),
        ("one_ray", 1): _final_pass(V1=(0, 0, 0, {}), V2=(1, 0, 0, {"circle": 1})),
        ("cone", 0): _final_pass(V1=(0, 0, 1, {}), V2=(0, 0, 0, {})),
    }
    runs: dict[str, list[str]] = {"one_ray": [], "cone": []}
    for (stage, seed), final in passes.items():
        rates = {e["name"]: e["success"] / 4 for e in final["envs"]}
        cone = ["robot.sensor_rays=3", "robot.sensor_aperture=0.77"] if stage == "cone" else []
        runs[stage].append(
            synthetic_run(
                uri,
                "train",
                ["validation.envs=[v1,v2]", f"seed={seed}", *cone],
                train_metrics(rates),
                decisions=new_env,
                final_pass=final,
            )
        )
    out_dir = tmp_path / "sweep"
    result = report.run(_report_cfg(uri, "sweep", runs, "report.by=[stage]", f"report.out_dir={out_dir}"))
    assert [g["by"] for g in result["table"]["groups"]] == [{"stage": "one_ray"}, {"stage": "cone"}]
    assert sorted(p.name for p in out_dir.iterdir()) == [
        "sweep.csv",
        "sweep.json",
        "sweep.md",
        "sweep.png",
        "sweep_failures.csv",
    ]
    rows = _csv(out_dir / "sweep_failures.csv")
    assert [(r["stage"], r["layout"], r["runs"]) for r in rows] == [("one_ray", "V2", "2"), ("cone", "V1", "1")]
    assert float(rows[0]["collision_mean"]) == 1.5 and float(rows[0]["hit_rectangle_corner_mean"]) == 1.0
    assert float(rows[0]["hit_circle_mean"]) == 0.5 and float(rows[0]["immobile_mean"]) == 0.5
    assert float(rows[1]["timeout_mean"]) == 1.0 and float(rows[1]["collision_mean"]) == 0.0
    md = (out_dir / "sweep.md").read_text()
    assert "## Failures in the final pass" in md
    assert (
        "| one_ray | V2 | 2 | 1.5 (2, 1) | 0.5 (0, 1) | 0 (0, 0) | 1 (2, 0) | 0 (0, 0) | 0 (0, 0) | 0.5 (1, 0) |" in md
    )


def test_sweep_without_pass_json_writes_no_failure_table(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    run_id = synthetic_run(uri, "train", ["validation.envs=[v1]"], train_metrics({"V1": 0.5}), decisions=[])
    out_dir = tmp_path / "sweep"
    report.run(_report_cfg(uri, "sweep", {"train": [run_id]}, f"report.out_dir={out_dir}"))
    assert sorted(p.name for p in out_dir.iterdir()) == ["sweep.csv", "sweep.json", "sweep.md", "sweep.png"]
    assert "Failures" not in (out_dir / "sweep.md").read_text()


def test_sweep_whose_runs_never_failed_says_so(tmp_path):
    uri = f"sqlite:///{tmp_path}/m.db"
    final = _final_pass(V1=(0, 0, 0, {}))
    run_id = synthetic_run(
        uri, "train", ["validation.envs=[v1]"], train_metrics({"V1": 1.0}), decisions=[], final_pass=final
    )
    out_dir = tmp_path / "sweep"
    report.run(_report_cfg(uri, "sweep", {"train": [run_id]}, f"report.out_dir={out_dir}"))
    assert "No run failed an episode." in (out_dir / "sweep.md").read_text()
    assert _csv(out_dir / "sweep_failures.csv") == []


def test_robustness_groups_validate_runs_by_noise(synthetic, tmp_path):
    uri = synthetic["uri"]
    noisy = [
        synthetic_run(
            uri,
            "validate",
            [
                "validation.envs=[v1,v4]",
                "validation.max_starts=4",
                "world.noise.sensor_std=0.002",
                f"validation.seed={s}",
            ],
            {"val/V1/success_rate": rate, "val/V4/success_rate": 0.0, "val/V1/collision_rate": 1 - rate},
        )
        for s, rate in enumerate([0.5, 0.25])
    ]
    out_dir = tmp_path / "noise"
    result = report.run(
        _report_cfg(uri, "robustness", {"clean": [synthetic["apf"]], "noisy": noisy}, f"report.out_dir={out_dir}")
    )
    rows = _csv(out_dir / "robustness.csv")
    assert [(r["world.noise.sensor_std"], r["layout"]) for r in rows] == [
        ("0.0", "V1"),
        ("0.0", "V4"),
        ("0.0", "mean"),
        ("0.002", "V1"),
        ("0.002", "V4"),
        ("0.002", "mean"),
    ]
    assert rows[3]["runs"] == "2" and float(rows[3]["success_mean_pct"]) == 37.5 and rows[3]["starts"] == "4.0"
    assert float(rows[3]["collision_mean_pct"]) == 62.5 and rows[3]["timeout_mean_pct"] == ""
    md = (out_dir / "robustness.md").read_text()
    assert "## world.noise.sensor_std=0.002, world.noise.wheel_std=0.0" in md
    assert "| V1 | 37.5 ± 17.7% (1.5/4) | 62.5 ± 17.7 | – | – |" in md
    assert result["table"]["policies"] == ["apf"]


# ------------------------------------------------------------------------------ bad input
def _bad_cases(bad):
    single, proposed, apf = bad["single"], bad["proposed"], bad["apf"]
    return {
        "unknown id": (
            "table4",
            {"proposed": ["0123abcd0123abcd0123abcd0123abcd"]},
            [],
            r"report\.runs\.proposed: run '0123abcd0123abcd0123abcd0123abcd' is not in the MLflow store",
        ),
        "failed": (
            "table4",
            {"proposed": [bad["failed"]]},
            [],
            rf"report\.runs\.proposed: run '{bad['failed']}' is FAILED, not FINISHED",
        ),
        "running": (
            "table4",
            {"single": [bad["running"]]},
            [],
            rf"report\.runs\.single: run '{bad['running']}' is RUNNING",
        ),
        "missing metric": (
            "table4",
            {"proposed": [bad["v1_only"]]},
            ["report.layouts=[V1,V4]"],
            rf"report\.runs\.proposed: run {bad['v1_only']} .* has no metric 'final/V4/success_rate'",
        ),
        "layouts differ": (
            "table4",
            {"proposed": [proposed, bad["v1_only"]]},
            [],
            rf"run {bad['v1_only']} .* has no metric 'final/V4/success_rate': it was not validated on V4",
        ),
        "no column": (
            "table4",
            {"single": [single, proposed]},
            ["report.layouts=[V1]", "report.columns=[{label: T2, stage: single, param: obstacles.name, value: T2}]"],
            rf"report\.runs\.single: run {single} .* fills no column of stage 'single': it has obstacles\.name=T1",
        ),
        "stage typo": ("table4", {"singel": [single]}, [], r"report\.runs\.singel: stage 'singel' fills no column"),
        "wrong command": (
            "sweep",
            {"train": [apf]},
            [],
            rf"report\.runs\.train: run '{apf}' is a run of fbcl validate",
        ),
        "no by param": (
            "sweep",
            {"train": [proposed]},
            ["report.by=[no.such.key]"],
            r"report\.by: .* has no param 'no\.such\.key'",
        ),
        "no decisions": (
            "sweep",
            {"train": [single]},
            [],
            rf"report\.runs\.train: run {single} .* has no curriculum/decisions\.jsonl artifact",
        ),
        "empty by": (
            "robustness",
            {"x": [apf]},
            ["report.by=[]"],
            r"report\.by: report=robustness groups runs by params",
        ),
        "numeric id": (
            "table4",
            {"apf": ["12345"]},
            [],
            r"report\.runs\.apf: 12345 is not a run id string .* quote it: apf:\['12345'\]",
        ),
        "twice": ("table4", {"apf": [apf, apf]}, [], rf"report\.runs\.apf: run '{apf}' is given twice"),
        "in two stages": (
            "table4",
            {"apf": [apf], "single": [apf]},
            [],
            rf"report\.runs\.single: run '{apf}' is also given under 'apf'",
        ),
        "unknown kind": (
            "table4",
            {"apf": [apf]},
            ["report.kind=table5"],
            r"report\.kind: 'table5' is not a report kind; allowed: \['table4', 'sweep', 'robustness'\]",
        ),
        "bad paper column": (
            "table4",
            {"apf": [apf]},
            ["report.columns=[{label: A, stage: apf, paper: APF2}]"],
            r"report\.columns\[0\]\.paper: 'APF2' is not a column",
        ),
        "out": (
            "table4",
            {"apf": [apf]},
            ["out=table.json"],
            r"out: fbcl report writes several files .* report\.out_dir=table\.json",
        ),
    }


CASES = [
    "unknown id",
    "failed",
    "running",
    "missing metric",
    "layouts differ",
    "no column",
    "stage typo",
    "wrong command",
    "no by param",
    "no decisions",
    "empty by",
    "numeric id",
    "twice",
    "in two stages",
    "unknown kind",
    "bad paper column",
    "out",
]


@pytest.mark.parametrize("case", CASES)
def test_bad_input_fails_before_anything_is_written(synthetic, tmp_path, case):
    kind, runs, extra, message = _bad_cases(synthetic)[case]
    runs_text = _runs_override(runs, quote=case != "numeric id")
    out_dir = tmp_path / "report"
    cfg = load_config(
        [f"logger.tracking_uri={synthetic['uri']}", f"report={kind}", runs_text, f"report.out_dir={out_dir}", *extra]
    )
    before = len(_report_runs(synthetic["uri"]))
    with pytest.raises(ConfigError, match=message):
        report.run(cfg)
    assert not out_dir.exists()  # nothing written
    assert len(_report_runs(synthetic["uri"])) == before  # and no report run recorded


def test_no_kind_chosen_and_an_unknown_kind_file(tmp_path):
    with pytest.raises(
        ConfigError, match=r"report: no report kind chosen; pick one with report=KIND \(table4 \| sweep \| robustness\)"
    ):
        report.run(load_config([f"logger.tracking_uri=sqlite:///{tmp_path}/m.db"]))
    with pytest.raises(HydraException, match=r"(?s)Could not find 'report/table5'.*robustness.*sweep.*table4"):
        load_config(["report=table5"])
    with pytest.raises(ConfigError, match=r"report\.runs: no runs given"):
        report.run(load_config(["report=table4"]))
    assert not (tmp_path / "outputs").exists()


def test_a_missing_store_is_named_not_created(tmp_path):
    uri = f"sqlite:///{tmp_path}/none/m.db"
    with pytest.raises(ConfigError, match=r"logger\.tracking_uri: no MLflow store at sqlite:///.*/none/m\.db"):
        report.run(_report_cfg(uri, "table4", {"apf": ["abc"]}))
    assert not (tmp_path / "none").exists()


# ------------------------------------------------------------------------------ config and CLI contract
def test_reads_refuses_other_sections_and_other_kinds_fields():
    cfg = load_config(["report=table4"])
    reads = report.reads(cfg)
    check_overrides(
        ["report=table4", "report.runs={apf:[a]}", "report.out_dir=x", "logger.experiment=e"], reads, "report"
    )
    with pytest.raises(
        ConfigError,
        match=r"report\.by: fbcl report with report=table4 never reads report\.by \(a report=sweep/robustness",
    ):
        check_overrides(["report.by=[seed]"], reads, "report")
    with pytest.raises(
        ConfigError, match=r"agent\.lr: fbcl report reads finished MLflow runs \(report\.runs\) and never reads agent"
    ):
        check_overrides(["agent.lr=0.1"], reads, "report")
    with pytest.raises(
        ConfigError, match=r"report\.columns: fbcl report with report=sweep never reads report\.columns"
    ):
        check_overrides(["report.columns=[]"], report.reads(load_config(["report=sweep"])), "report")


def test_the_report_node_changes_no_other_commands_config_hash():
    """The root ``report`` node is None unless chosen: hashing with it equals hashing a config and
    schema that never had it (the hash a release before fbcl report computed)."""
    container = resolved_container(load_config(["seed=3", "curriculum.p_success=0.9"]))
    assert container["report"] is None
    defaults = schema_defaults()
    without = {k: v for k, v in container.items() if k != "report"}
    assert hash_of(container) == hash_of(without, defaults={k: v for k, v in defaults.items() if k != "report"})
    chosen = resolved_container(load_config(["report=table4"]))
    assert hash_of(chosen) != hash_of(container)


def test_the_pipeline_runners_override_composes(tmp_path):
    cfg = load_config(
        [
            "report=table4",
            "report.runs={apf:[ID1],single:[ID2,ID3],proposed:[ID4]}",
            "report.out_dir=outputs/pipelines/p/",
        ]
    )
    assert dict(cfg.report.runs) == {"apf": ["ID1"], "single": ["ID2", "ID3"], "proposed": ["ID4"]}
    rc, out_dir = report.prepare(cfg)
    assert (
        rc.runs == {"apf": ["ID1"], "single": ["ID2", "ID3"], "proposed": ["ID4"]}
        and str(out_dir) == "outputs/pipelines/p"
    )
    assert [c.label for c in rc.columns] == ["APF", "T1", "T2", "T3", "T4", "Proposed"]


def test_fbcl_report_on_the_command_line(store, tmp_path, fbcl_cli):
    """The console script (a subprocess, so slow): overrides as the pipeline runner passes them."""
    runs = _runs_override({"apf": [store["apf"]], "single": [store["single"]]})
    proc = fbcl_cli(
        "report",
        "report=table4",
        runs,
        f"logger.tracking_uri={store['uri']}",
        f"report.out_dir={tmp_path}/out/",
        f"hydra.run.dir={tmp_path}/hydra",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "| layout | APF | T1 | T2 | T3 | T4 | Proposed |" in proc.stdout
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "table4.csv",
        "table4.md",
        "table4.png",
        "table4_curves.png",
    ]
    proc = fbcl_cli(
        "report", "report=table4", runs, "robot.diameter=0.1", f"logger.tracking_uri={store['uri']}", cwd=tmp_path
    )
    assert proc.returncode == 2 and "robot.diameter: fbcl report reads finished MLflow runs" in proc.stderr
