"""``fbcl validate``: play a policy from every validation start of every suite layout; a table, JSON,
failure maps.

    fbcl validate policy=apf validation=paper
    fbcl validate policy=checkpoint policy.path=outputs/.../final.pt out=results/val.json
    fbcl validate policy=apf 'validation.envs=[v1,/data/my.yaml]' out=results/apf/
    fbcl validate policy=checkpoint policy.path=runs:/RUN_ID/model/final.pt suite=test   # held-out suite

``out=FILE.json`` writes the results (fbcl.evaluation.results); ``out=DIR/`` (a trailing slash, or
an existing directory) writes ``DIR/validation.json`` plus a failure map per layout
(``failure_<NAME>.png``) and a Fig. 7-like ``trajectories.png``.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

from fbcl.agents.policy import Policy, check_policy_config, policy_config, policy_from_config
from fbcl.commands.common import is_directory, output_path, write_json
from fbcl.commands.overrides import Reads, policy_reads
from fbcl.config.validation import suite_envs
from fbcl.console import format_table, show
from fbcl.errors import ConfigError
from fbcl.evaluation.figures import write_figures
from fbcl.evaluation.held_out import evaluate_test_suite, load_test_suite
from fbcl.evaluation.results import SuiteResult
from fbcl.evaluation.runner import evaluate_suite, validation_max_steps
from fbcl.world.robot import RobotSpec

SUMMARY = "validate a policy (policy=apf | policy=checkpoint policy.path=PATH) on the suite; out=FILE.json or DIR/"
log = logging.getLogger(__name__)

RESULT_FILE = "validation.json"  # the results' name inside an out=DIR/
SUITES = ("validation", "test")  # what `suite=` picks: validation.envs, or the held-out test suite (cfg.test)


def reads(cfg: DictConfig, verb: str | None = None) -> Reads:
    """What ``fbcl validate`` reads: the policy (its kind's keys), the suite, the robot and world."""
    keys, why = policy_reads(str(cfg.policy.kind))
    keys |= {"validation", "robot", "world", "resume", "suite"}
    if cfg.suite == "test":
        keys |= {"test"}
    else:
        why["test"] = "{job} plays the validation suite and never reads test; add suite=test to play the test suite"
    why.update(
        {
            "obstacles": "{job} plays the suite in validation.envs and never reads obstacles; set "
            "'validation.envs=[{ref}]' (or add it to the list)",
            "agent": "{job} plays a policy and never reads agent (fbcl train's DQN; a checkpoint holds its own); "
            "for a trained network use policy=checkpoint policy.path=PATH",
            "curriculum": "{job} scores one policy and never reads curriculum (fbcl train's); the pass "
            "threshold is validation.p_success",
            "mutation": "{job} never mutates a layout and never reads mutation; use fbcl layouts mutate",
            "rollout": "{job} plays from the suite's start protocol (validation.starts, validation.max_starts) "
            "and never reads rollout; for chosen starts use fbcl rollout",
            "bench": "{job} never reads bench (fbcl bench env's settings); use fbcl bench env",
        }
    )
    return Reads(frozenset(keys), why)


OUT = (".json",)


def output_target(cfg: DictConfig) -> tuple[Path | None, Path | None]:
    """(JSON file, figure directory) named by ``out``, checked before any work is done."""
    path = output_path(cfg, OUT, what="results", directory="results, failure maps and trajectories")
    if path is None:
        return None, None
    if is_directory(path, OUT):
        return path / RESULT_FILE, path
    return path, None


def prepare(cfg: DictConfig) -> None:
    """Every check that can run before a layout is loaded or a robot moves."""
    output_target(cfg)
    check_policy_config(policy_config(cfg))
    if cfg.suite not in SUITES:
        raise ConfigError(f"suite: {cfg.suite!r} is not a suite fbcl validate plays; allowed: {list(SUITES)}")
    if cfg.suite == "test":
        if not cfg.test.parts:
            raise ConfigError(f"test: test={cfg.test.name} has no parts to play; pick a test suite, e.g. test=heldout")
        return
    validation_max_steps(cfg)
    suite_envs(cfg.validation)


def run_validation(cfg: DictConfig, policy: Policy | None = None) -> SuiteResult:
    """Load the suite and the policy (after the config checks), then play every layout in order."""
    prepare(cfg)
    from fbcl.layouts.resolve import arena_params
    from fbcl.layouts.suite import load_suite

    # Bad layout names or files fail here, before the policy (maybe a checkpoint) loads.
    if cfg.suite == "test":
        parts = load_test_suite(cfg)
        policy = policy if policy is not None else policy_from_config(cfg, RobotSpec.from_config(cfg.robot))
        return evaluate_test_suite(parts, policy, keep_trajectories=True)
    layouts = load_suite(cfg.validation, **arena_params(cfg))
    if policy is None:
        policy = policy_from_config(cfg, RobotSpec.from_config(cfg.robot))
    return evaluate_suite(cfg, policy, layouts)


def table(result: SuiteResult) -> str:
    rows = []
    for r in result.layouts:
        c = r.counts()
        rows.append(
            (r.name, r.episodes, c["success"], c["collision"], c["timeout"], c["immobile"], r.success_rate, r.wall_s)
        )
    if len(result.layouts) > 1:
        tot = {k: sum(r.counts()[k] for r in result.layouts) for k in ("success", "collision", "timeout", "immobile")}
        mean = sum(r.success_rate for r in result.layouts) / len(result.layouts)
        rows.append(
            (
                "mean",
                result.episodes,
                tot["success"],
                tot["collision"],
                tot["timeout"],
                tot["immobile"],
                mean,
                result.wall_s,
            )
        )
    return format_table(
        rows, ["env", "episodes", "success", "collision", "timeout", "immobile", "success_rate", "wall_s"]
    )


def collision_table(result: SuiteResult) -> str | None:
    """Per layout with collisions: what was hit, where on the body, the last action; None if none."""
    from fbcl.layouts.geometry import CONTACT_KINDS

    rows = []
    for r in result.layouts:
        detail = r.collisions()
        if detail is None or not r.counts()["collision"]:
            continue
        actions = ", ".join(
            f"{name} {count}" for name, count in sorted(detail["last_action"].items(), key=lambda item: -item[1])
        )
        rows.append(
            (
                r.name,
                r.counts()["collision"],
                *(detail["hit"][k] for k in CONTACT_KINDS),
                detail["body"]["front"],
                detail["body"]["side"],
                detail["body"]["rear"],
                actions,
            )
        )
    if not rows:
        return None
    return format_table(rows, ["env", "collision", *CONTACT_KINDS, "front", "side", "rear", "last action"])


def track(cfg: DictConfig, result: SuiteResult, payload: dict[str, Any]) -> str | None:
    """One MLflow run for this job: val/<ENV>/... metrics (step 0), the JSON and the figures."""
    import tempfile

    from fbcl.evaluation.results import outcome_metrics
    from fbcl.tracking import Tracker

    with Tracker(cfg, command="validate", tags={"fbcl.policy": result.policy}) as tracker:
        prefix = "test" if cfg.suite == "test" else "val"  # the keys fbcl train logs for the same suite
        metrics = outcome_metrics(prefix, ((r.name, r.rates()) for r in result.layouts), mean=True)
        tracker.log_metrics(metrics, step=0)
        tracker.log_dict(payload, f"validation/{RESULT_FILE}")
        with tempfile.TemporaryDirectory() as tmp:
            write_figures(result, tmp)
            tracker.log_artifact(tmp, "validation")
    return tracker.ui_command


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    json_path, figure_dir = output_target(cfg)
    t0 = time.perf_counter()
    result = run_validation(cfg)
    payload = result.to_dict()
    from fbcl.tracking import rates_summary, run_description

    rates = result.success_rates()
    summary = (
        f"{result.policy} on {result.suite or 'suite'}: "
        f"{rates_summary(rates, sum(rates.values()) / len(rates) if rates else None)}; "
        f"{result.episodes} episodes, {result.wall_s:.0f} s"
    )
    with run_description(summary):  # the description of the run track() records
        ui = track(cfg, result, payload)
    show(
        f"policy {result.policy} on {result.suite or 'suite'}: {len(result.layouts)} layouts, "
        f"{result.episodes} episodes, {result.robot_steps} robot-steps in {result.wall_s:.1f} s"
    )
    show(table(result))
    collisions = collision_table(result)
    if collisions is not None:
        show(
            "collisions: the nearest solid feature at the end pose, its bearing on the body (front "
            "±45°, rear beyond ±135°), the action of the colliding step"
        )
        show(collisions)
    if json_path is not None:
        write_json(json_path, payload)
        show(f"wrote {json_path}")
    if figure_dir is not None:
        written = write_figures(result, figure_dir)
        show(f"wrote {len(written)} figures to {figure_dir}")
    if ui:
        show(ui)
    log.debug("validate finished in %.2f s", time.perf_counter() - t0)
    return payload
