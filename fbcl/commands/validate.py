"""``fbcl validate``: play a policy from every validation start of every suite layout; a table, JSON,
failure maps.

    fbcl validate policy=apf validation=paper
    fbcl validate policy=checkpoint policy.path=outputs/.../final.pt out=results/val.json
    fbcl validate policy=apf 'validation.envs=[v1,/data/my.yaml]' out=results/apf/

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
from fbcl.commands.common import format_table, show, write_json
from fbcl.errors import ConfigError
from fbcl.evaluation.figures import write_figures
from fbcl.evaluation.results import SuiteResult
from fbcl.evaluation.runner import evaluate_suite, validation_max_steps
from fbcl.world.robot import RobotSpec

SUMMARY = "validate a policy (policy=apf | policy=checkpoint policy.path=PATH) on the suite; out=FILE.json or DIR/"
log = logging.getLogger(__name__)

RESULT_FILE = "validation.json"  # the results' name inside an out=DIR/


def output_target(cfg: DictConfig) -> tuple[Path | None, Path | None]:
    """(JSON file, figure directory) named by ``out``, checked before any work is done."""
    raw = cfg.get("out")
    if raw in (None, ""):
        return None, None
    text = str(raw)
    path = Path(text)
    if text.endswith(("/", "\\")) or path.is_dir():
        return path / RESULT_FILE, path
    if path.suffix.lower() == ".json":
        return path, None
    raise ConfigError(f"out: {text!r} must end in .json (results) or / (a directory for results, "
                      f"failure maps and trajectories)")


def prepare(cfg: DictConfig) -> None:
    """Every check that can run before a layout is loaded or a robot moves."""
    output_target(cfg)
    check_policy_config(policy_config(cfg))
    validation_max_steps(cfg)
    if not cfg.validation.envs:
        raise ConfigError("validation.envs: the suite is empty; give layout names or files, e.g. "
                          "'validation.envs=[v1,v2]'")


def run_validation(cfg: DictConfig, policy: Policy | None = None) -> SuiteResult:
    """Load the suite and the policy (after the config checks), then play every layout in order."""
    prepare(cfg)
    from fbcl.layouts.resolve import arena_params
    from fbcl.layouts.suite import load_suite

    # Bad layout names or files fail here, before the policy (maybe a checkpoint) loads.
    layouts = load_suite(cfg.validation, **arena_params(cfg))
    if policy is None:
        policy = policy_from_config(cfg, RobotSpec.from_config(cfg.robot))
    return evaluate_suite(cfg, policy, layouts)


def table(result: SuiteResult) -> str:
    rows = []
    for r in result.layouts:
        c = r.counts()
        rows.append((r.name, r.episodes, c["success"], c["collision"], c["timeout"], c["immobile"],
                     r.success_rate, r.wall_s))
    if len(result.layouts) > 1:
        tot = {k: sum(r.counts()[k] for r in result.layouts) for k in ("success", "collision", "timeout",
                                                                        "immobile")}
        mean = sum(r.success_rate for r in result.layouts) / len(result.layouts)
        rows.append(("mean", result.episodes, tot["success"], tot["collision"], tot["timeout"],
                     tot["immobile"], mean, result.wall_s))
    return format_table(rows, ["env", "episodes", "success", "collision", "timeout", "immobile",
                               "success_rate", "wall_s"])


def collision_table(result: SuiteResult) -> str | None:
    """Per layout with collisions: what was hit, where on the body, the last action; None if none."""
    from fbcl.world.geometry import CONTACT_KINDS

    rows = []
    for r in result.layouts:
        detail = r.collisions()
        if detail is None or not r.counts()["collision"]:
            continue
        actions = ", ".join(f"{name} {count}" for name, count in
                            sorted(detail["last_action"].items(), key=lambda item: -item[1]))
        rows.append((r.name, r.counts()["collision"], *(detail["hit"][k] for k in CONTACT_KINDS),
                     detail["body"]["front"], detail["body"]["side"], detail["body"]["rear"], actions))
    if not rows:
        return None
    return format_table(rows, ["env", "collision", *CONTACT_KINDS, "front", "side", "rear", "last action"])


def track(cfg: DictConfig, result: SuiteResult, payload: dict[str, Any]) -> str | None:
    """One MLflow run for this job: val/<ENV>/... metrics (step 0), the JSON and the figures."""
    import tempfile

    from fbcl.tracking import Tracker

    with Tracker(cfg, command="validate", tags={"fbcl.policy": result.policy}) as tracker:
        metrics: dict[str, float] = {}
        for r in result.layouts:
            metrics[f"val/{r.name}/success_rate"] = r.success_rate
            for key in ("collision", "timeout", "immobile"):
                metrics[f"val/{r.name}/{key}_rate"] = r.rate(key)
        metrics["val/mean_success_rate"] = sum(r.success_rate for r in result.layouts) / len(result.layouts)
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
    ui = track(cfg, result, payload)
    show(f"policy {result.policy} on {result.suite or 'suite'}: {len(result.layouts)} layouts, "
         f"{result.episodes} episodes, {result.robot_steps} robot-steps in {result.wall_s:.1f} s")
    show(table(result))
    collisions = collision_table(result)
    if collisions is not None:
        show("collisions: the nearest solid feature at the end pose, its bearing on the body (front "
             "±45°, rear beyond ±135°), the action of the colliding step")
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
