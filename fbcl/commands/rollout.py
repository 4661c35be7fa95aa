"""``fbcl rollout``: drive robots from given starts by a scripted list of actions or by a policy.

    fbcl rollout 'rollout.start=[0.5,1.0,0.0]' 'rollout.actions=[FF,FF,TL]' out=steps.json
    fbcl rollout policy=apf obstacles=v3 'rollout.start=[[0.1,0.1,0.0],[1.9,1.9,3.14]]' out=paths.png
    fbcl rollout policy=checkpoint policy.path=final.pt 'rollout.start=[0.2,1.0,0.0]' out=run.json

Scripted when ``rollout.actions`` is set (each action played once, in order, by every robot; a
robot whose episode ends stops), else driven by the configured ``policy`` until every episode ends
(goal, collision, timeout after ``rollout.max_steps`` or ``world.max_steps``, immobile). ``out`` is
a JSON file ``{"layout", "steps": [{"x", "y", "heading", "sensors": [8], "reward", "done",
"reason"}], ...}`` (step 0 is the start state; ``reason`` null or goal/collision/timeout/
immobile; with several starts, ``robots`` holds each one's steps) or a PNG of the trajectories over
the layout.
"""

from __future__ import annotations

import dataclasses
import logging
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from fbcl.commands.common import make_world, output_path, write_json
from fbcl.commands.overrides import Reads, Why, policy_reads
from fbcl.console import format_table, show
from fbcl.errors import ConfigError
from fbcl.world.arena import World
from fbcl.world.robot import OUTCOMES, RobotSpec, specs_from_config

if TYPE_CHECKING:
    from matplotlib.figure import Figure

SUMMARY = "drive robots by scripted actions (rollout.actions) or a policy (policy=apf|checkpoint); JSON or PNG out"
log = logging.getLogger(__name__)


OUT = (".json", ".png")


def reads(cfg: DictConfig, verb: str | None = None) -> Reads:
    """What ``fbcl rollout`` reads: the layout, robot and world, ``rollout.start``, and either the
    scripted ``rollout.actions`` or (when they are null) the policy and ``rollout.max_steps``."""
    keys: set[str] = {"obstacles", "robot", "world", "rollout.start", "rollout.actions"}
    why: dict[str, Why] = {}
    if cfg.rollout.actions is not None:
        scripted = (
            "{job} with rollout.actions plays those actions and never reads {key}; drop "
            "rollout.actions (or set rollout.actions=null) to drive the robots by the policy"
        )
        why.update({"policy": scripted, "rollout.max_steps": scripted})
    else:
        policy_keys, why = policy_reads(str(cfg.policy.kind))
        keys |= policy_keys | {"rollout.max_steps"}
    why.update(
        {
            "validation": "{job} starts from rollout.start in obstacles and never reads validation; set "
            "'rollout.start=[x,y,heading]' and obstacles=NAME, or play the suite with fbcl validate",
            "agent": "{job} never trains and never reads agent (fbcl train's DQN); roll out a trained network with "
            "policy=checkpoint policy.path=PATH",
            "curriculum": "{job} never trains and never reads curriculum (fbcl train's); use fbcl train",
            "mutation": "{job} never mutates a layout and never reads mutation; use fbcl layouts mutate",
            "bench": "{job} never reads bench (fbcl bench env's settings); use fbcl bench env",
            "resume": "{job} records no MLflow run and never reads resume; drop it",
        }
    )
    return Reads(frozenset(keys), why)


def _starts(cfg: DictConfig) -> np.ndarray:
    start = cfg.rollout.start
    if start is None:
        raise ConfigError(
            "rollout.start: give a start pose [x, y, heading] (m, m, rad), e.g. 'rollout.start=[0.5,1.0,0.0]'"
        )
    raw = OmegaConf.to_container(start, resolve=True) if not isinstance(start, list) else start
    try:
        arr = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"rollout.start: {raw!r} must be [x, y, heading] or a list of them") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ConfigError(f"rollout.start: {raw!r} must be [x, y, heading] or a list of them")
    return arr


def _step_record(world: World, i: int | np.integer, reward: float, done: bool, outcome: int) -> dict[str, Any]:
    return {
        "x": float(world.x[i]),
        "y": float(world.y[i]),
        "heading": float(world.heading[i]),
        "sensors": [float(v) for v in world.sensors[i]],
        "reward": float(reward),
        "done": bool(done),
        "reason": None if outcome == 0 else OUTCOMES[outcome],
    }


def _scripted(
    cfg: DictConfig, robot: RobotSpec, starts: np.ndarray
) -> tuple[dict[str, Any], list[list[dict[str, Any]]], World]:
    actions = robot.action_index(list(cfg.rollout.actions), key="rollout.actions")
    with make_world(cfg, num_robots=len(starts)) as world:
        world.check_poses(starts, key="rollout.start")
        world.reset(poses=starts)
        trajectories = [[_step_record(world, i, 0.0, False, 0)] for i in range(len(starts))]
        active = np.arange(len(starts))
        for action in actions:
            if active.size == 0:
                break
            result = world.step(np.full(active.size, action), active)
            done = result.terminated | result.truncated
            for k, i in enumerate(active):
                trajectories[i].append(_step_record(world, i, result.reward[k], done[k], result.outcome[k]))
            active = active[~done]
        payload: dict[str, Any] = {
            "layout": world.layout.name,
            "actions": [robot.action_names[a] for a in actions],
            "steps": trajectories[0],
        }
    return payload, trajectories, world


def _policy_driven(
    cfg: DictConfig, robot: RobotSpec, starts: np.ndarray
) -> tuple[dict[str, Any], list[list[dict[str, Any]]], World]:
    from fbcl.agents.policy import check_policy_config, policy_config, policy_from_config
    from fbcl.evaluation.runner import play
    from fbcl.layouts.resolve import arena_params, layout_from_config

    check_policy_config(policy_config(cfg))  # before the layout or a checkpoint loads
    limit = cfg.rollout.max_steps
    if limit is not None and (isinstance(limit, bool) or int(limit) < 1):
        raise ConfigError(f"rollout.max_steps: {limit!r} must be an integer >= 1 (steps) or null")
    layout = layout_from_config(cfg.obstacles, **arena_params(cfg))
    _, spec = specs_from_config(cfg, layout)
    if limit is not None:
        spec = dataclasses.replace(spec, max_steps=int(limit))  # the episodes' timeout
    policy = policy_from_config(cfg, robot)
    n = len(starts)
    trajectories: list[list[dict[str, Any]]] = [[] for _ in range(n)]
    with World(robot, spec, layout, n, seed=cfg.seed) as world:
        world.check_poses(starts, key="rollout.start")
        for _, active, actions, result, done in play(world, starts, policy):
            if result is None:  # the start state
                for i in active:
                    trajectories[i].append({**_step_record(world, i, 0.0, False, 0), "action": None})
                continue
            assert actions is not None and done is not None  # given with every step's result
            for k, i in enumerate(active):  # a handful of robots: per-robot records are fine here
                trajectories[i].append(
                    {
                        **_step_record(world, i, result.reward[k], done[k], result.outcome[k]),
                        "action": robot.action_names[actions[k]],
                    }
                )
        payload = {"layout": world.layout.name, "policy": policy.name, "steps": trajectories[0]}
    return payload, trajectories, world


def _figure(
    path: Path, world: World, starts: np.ndarray, trajectories: list[list[dict[str, Any]]], title: str
) -> Figure:
    from fbcl.evaluation.figures import rollout_figure

    paths = [np.array([[s["x"], s["y"]] for s in steps]) for steps in trajectories]
    reasons = [steps[-1]["reason"] for steps in trajectories]
    return rollout_figure(
        world.layout,
        starts,
        paths,
        reasons,
        path,
        size=world.spec.size,
        goal=tuple(world.goal),
        goal_radius=world.spec.goal_radius,
        title=title,
    )


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    out = output_path(cfg, OUT)
    robot = RobotSpec.from_config(cfg.robot)
    scripted = cfg.rollout.actions is not None
    if not scripted and cfg.policy is None:
        raise ConfigError(
            "rollout.actions: give the scripted actions, e.g. 'rollout.actions=[FF,FF,TL]' "
            f"(allowed: {list(robot.action_names)}), or drive by a policy (policy=apf)"
        )
    starts = _starts(cfg)
    payload, trajectories, world = (_scripted if scripted else _policy_driven)(cfg, robot, starts)
    if len(starts) > 1:
        payload["robots"] = [{"start": s.tolist(), "steps": t} for s, t in zip(starts, trajectories)]
    if scripted:
        rows = [
            (k, s["x"], s["y"], s["heading"], min(s["sensors"]), s["reward"], s["reason"])
            for k, s in enumerate(trajectories[0])
        ]
        show(format_table(rows, ["step", "x", "y", "heading", "min_sensor", "reward", "reason"]))
    else:
        rows = [
            (
                i,
                *np.round(s, 3).tolist(),
                len(t) - 1,
                t[-1]["x"],
                t[-1]["y"],
                t[-1]["reason"],
                sum(step["reward"] for step in t),
            )
            for i, (s, t) in enumerate(zip(starts, trajectories))
        ]
        show(f"policy {payload['policy']} in {payload['layout']}")
        show(format_table(rows, ["robot", "x0", "y0", "heading0", "steps", "x", "y", "reason", "return"]))
    if out is not None and out.suffix.lower() == ".json":
        write_json(out, payload)
    elif out is not None:
        label = payload.get("policy") or "scripted"
        _figure(out, world, starts, trajectories, f"{payload['layout']}: {label}")
        show(f"wrote {out}")
    return payload
