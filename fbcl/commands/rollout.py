"""``fbcl rollout``: drive robots from given starts by a scripted list of actions or by a policy."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from fbcl.commands.common import format_table, make_world, output_path, show, write_json
from fbcl.errors import ConfigError
from fbcl.world.robot import OUTCOMES, RobotSpec

SUMMARY = "drive robots by scripted actions (rollout.actions) or a policy; JSON or PNG out"
log = logging.getLogger(__name__)


def _starts(cfg: DictConfig) -> np.ndarray:
    start = cfg.rollout.start
    if start is None:
        raise ConfigError("rollout.start: give a start pose [x, y, heading] (m, m, rad), "
                          "e.g. 'rollout.start=[0.5,1.0,0.0]'")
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


def _step_record(world, i: int, reward: float, done: bool, outcome: int) -> dict[str, Any]:
    return {"x": float(world.x[i]), "y": float(world.y[i]), "heading": float(world.heading[i]),
            "sensors": [float(v) for v in world.sensors[i]], "reward": float(reward),
            "done": bool(done), "reason": None if outcome == 0 else OUTCOMES[outcome]}


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    out = output_path(cfg, (".json",))
    robot = RobotSpec.from_config(cfg.robot)
    if cfg.rollout.actions is None:
        raise ConfigError("rollout.actions: give the scripted actions, e.g. 'rollout.actions=[FF,FF,TL]' "
                          f"(allowed: {list(robot.action_names)})")
    actions = robot.action_index(list(cfg.rollout.actions), key="rollout.actions")
    starts = _starts(cfg)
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
        layout_name = world.layout.name
    payload: dict[str, Any] = {"layout": layout_name, "actions": [robot.action_names[a] for a in actions],
                               "steps": trajectories[0]}
    if len(starts) > 1:
        payload["robots"] = [{"start": s.tolist(), "steps": t} for s, t in zip(starts, trajectories)]
    rows = [(k, s["x"], s["y"], s["heading"], min(s["sensors"]), s["reward"], s["reason"])
            for k, s in enumerate(trajectories[0])]
    show(format_table(rows, ["step", "x", "y", "heading", "min_sensor", "reward", "reason"]))
    if out is not None:
        write_json(out, payload)
    return payload
