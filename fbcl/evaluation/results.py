"""Validation results: per-layout outcomes and trajectories, a suite of them, and their JSON form.

The JSON contract (``fbcl validate out=FILE.json``, MLflow artifacts, the curriculum's feedback)::

    {"policy": "apf", "wall_s": 21.3,
     "envs": [{"name": "V1", "episodes": 400, "success": 394, "collision": 0, "timeout": 1,
               "immobile": 5, "success_rate": 0.985, ...,
               "collisions": {"hit": {"circle": 0, "rectangle_edge": 0, "rectangle_corner": 0,
                                      "wall": 0},
                              "body": {"front": 0, "side": 0, "rear": 0},
                              "last_action": {"FF": 3, ...}}}, ...], ...}

(``last_action`` lists only the actions that ended a collision.)

Extra keys may be added; these never change meaning.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fbcl.layouts.model import Layout
from fbcl.world.robot import OUTCOME_ID

# Outcome labels as they appear in results: the world's "goal" is a validation "success".
RESULT_OUTCOMES = ("success", "collision", "timeout", "immobile")
_WORLD_ID = {
    "success": OUTCOME_ID["goal"],
    "collision": OUTCOME_ID["collision"],
    "timeout": OUTCOME_ID["timeout"],
    "immobile": OUTCOME_ID["immobile"],
}


@dataclass
class LayoutResult:
    """All episodes of one layout: one per start, indexed like ``starts``."""

    name: str
    layout: Layout
    starts: np.ndarray  # (n, 3) [x m, y m, heading rad]
    outcome: np.ndarray  # (n,) world outcome ids (fbcl.world.robot.OUTCOMES)
    steps: np.ndarray  # (n,) steps each episode lasted
    wall_s: float  # s, building the world and playing every episode
    goal: tuple[float, float]  # m
    goal_radius: float  # m
    size: tuple[float, float]  # m, arena
    max_steps: int  # step limit the episodes ran under
    trajectories: list[np.ndarray] | None = None  # per start (steps+1, 2) float32 x, y; step 0 = start
    end_poses: np.ndarray | None = None  # (n, 3) [x m, y m, heading rad] where each episode ended
    last_actions: np.ndarray | None = None  # (n,) action index of each episode's last step
    action_names: tuple[str, ...] = ()  # names of the action indices

    @property
    def episodes(self) -> int:
        return int(self.outcome.shape[0])

    def mask(self, label: str) -> np.ndarray:
        """Boolean (n,) of the episodes that ended as ``label`` (one of RESULT_OUTCOMES)."""
        return self.outcome == _WORLD_ID[label]

    def counts(self) -> dict[str, int]:
        return {label: int(self.mask(label).sum()) for label in RESULT_OUTCOMES}

    def rate(self, label: str) -> float:
        return float(self.mask(label).mean()) if self.episodes else math.nan

    def rates(self) -> dict[str, float]:
        """``{"success_rate": ..., "collision_rate": ..., "timeout_rate": ..., "immobile_rate": ...}``."""
        return {f"{label}_rate": self.rate(label) for label in RESULT_OUTCOMES}

    @property
    def success_rate(self) -> float:
        return self.rate("success")

    @property
    def robot_steps(self) -> int:
        return int(self.steps.sum())

    def collisions(self) -> dict[str, dict[str, int]] | None:
        """What the collisions hit, where on the body, and after which action (counts).

        ``hit``: the nearest solid feature at the end pose (fbcl.layouts.geometry.CONTACT_KINDS);
        ``body``: the contact's bearing from the heading, ``front`` within ±45°, ``rear`` beyond
        ±135°, else ``side``; ``last_action``: the action of the colliding step. None without end
        poses (results built by hand).
        """
        if self.end_poses is None:
            return None
        from fbcl.layouts.geometry import CONTACT_KINDS, ObstacleArrays, nearest_contact

        hit = self.mask("collision")
        out: dict[str, dict[str, int]] = {
            "hit": {k: 0 for k in CONTACT_KINDS},
            "body": {"front": 0, "side": 0, "rear": 0},
            "last_action": {},
        }
        if not hit.any():
            return out
        poses = self.end_poses[hit]
        kind, xy = nearest_contact(poses[:, :2], ObstacleArrays.from_layout(self.layout), self.size)
        for k in kind:
            out["hit"][CONTACT_KINDS[k]] += 1
        bearing = np.arctan2(xy[:, 1] - poses[:, 1], xy[:, 0] - poses[:, 0]) - poses[:, 2]
        bearing = np.abs((bearing + np.pi) % (2 * np.pi) - np.pi)
        sectors = np.where(bearing <= np.pi / 4, "front", np.where(bearing > 3 * np.pi / 4, "rear", "side"))
        for sector in sectors:
            out["body"][str(sector)] += 1
        if self.last_actions is not None:
            for a in self.last_actions[hit]:
                name = self.action_names[a] if a < len(self.action_names) else str(int(a))
                out["last_action"][name] = out["last_action"].get(name, 0) + 1
        return out

    def to_dict(self) -> dict[str, Any]:
        counts = self.counts()
        out: dict[str, Any] = {
            "name": self.name,
            "episodes": self.episodes,
            **counts,
            "success_rate": self.success_rate,
        }
        for label in RESULT_OUTCOMES[1:]:
            out[f"{label}_rate"] = self.rate(label)
        success = self.mask("success")
        out["mean_steps_success"] = float(self.steps[success].mean()) if success.any() else None
        out["robot_steps"] = self.robot_steps
        out["wall_s"] = round(self.wall_s, 4)
        collisions = self.collisions()
        if collisions is not None:
            out["collisions"] = collisions
        return out


def outcome_metrics(
    prefix: str, layouts: Iterable[tuple[str, Mapping[str, float]]], *, mean: bool = False
) -> dict[str, float]:
    """The MLflow metrics of validated layouts, the one place their keys are built.

    ``layouts``: (name, rates) pairs, rates as :meth:`LayoutResult.rates` gives them. Returns
    ``{prefix}/{NAME}/{outcome}_rate`` for every outcome of RESULT_OUTCOMES, and with ``mean``
    ``{prefix}/mean_success_rate`` (prefixes: ``val`` per round, ``final``/``last`` for the final
    pass; docs/tracking.md).
    """
    metrics: dict[str, float] = {}
    successes = []
    for name, rates in layouts:
        for label in RESULT_OUTCOMES:
            metrics[f"{prefix}/{name}/{label}_rate"] = float(rates[f"{label}_rate"])
        successes.append(float(rates["success_rate"]))
    if mean:
        metrics[f"{prefix}/mean_success_rate"] = float(np.mean(successes))
    return metrics


@dataclass
class SuiteResult:
    """A validation suite played in order (possibly stopped at the first failure)."""

    policy: str
    layouts: list[LayoutResult]
    wall_s: float  # s, the whole suite
    p_success: float | None = None  # the pass threshold results are judged against
    suite: str | None = None  # validation.name
    stopped_early: bool = False  # stop_at_first_failure ended the pass before the last layout
    planned: list[str] = field(default_factory=list)  # every layout the suite would have played

    def __getitem__(self, name: str) -> LayoutResult:
        for result in self.layouts:
            if result.name == name:
                return result
        raise KeyError(f"no layout {name!r} in this result; have {[r.name for r in self.layouts]}")

    @property
    def names(self) -> list[str]:
        return [r.name for r in self.layouts]

    def success_rates(self) -> dict[str, float]:
        return {r.name: r.success_rate for r in self.layouts}

    def first_failure(self, p_success: float | None = None) -> str | None:
        """The first layout below ``p_success`` (default the suite's), or None if all passed."""
        p = self.p_success if p_success is None else p_success
        if p is None:
            raise ValueError("first_failure: no p_success given and none recorded")
        return next((r.name for r in self.layouts if r.success_rate < p), None)

    @property
    def episodes(self) -> int:
        return sum(r.episodes for r in self.layouts)

    @property
    def robot_steps(self) -> int:
        return sum(r.robot_steps for r in self.layouts)

    def to_dict(self) -> dict[str, Any]:
        rates = [r.success_rate for r in self.layouts]
        out: dict[str, Any] = {
            "policy": self.policy,
            "wall_s": round(self.wall_s, 4),
            "envs": [r.to_dict() for r in self.layouts],
        }
        out["suite"] = self.suite
        out["episodes"] = self.episodes
        out["robot_steps"] = self.robot_steps
        out["mean_success_rate"] = float(np.mean(rates)) if rates else None
        out["p_success"] = self.p_success
        if self.p_success is not None:
            out["first_failure"] = self.first_failure()
        out["stopped_early"] = self.stopped_early
        return out
