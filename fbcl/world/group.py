"""Several worlds stepped as one batch of robots, so one TorchRL env can train in several layouts.

Robots ``[0, n_0)`` live in ``worlds[0]``, the next ``n_1`` in ``worlds[1]`` and so on. Each world
keeps its own PyBullet client, layout, goal and random stream; the group only splits the robot
indices and concatenates the results, so a robot behaves exactly as it would in its world alone.
Used by ``curriculum.extra_layouts`` (a share of the training robots in fixed extra layouts).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from fbcl.errors import ConfigError
from fbcl.world.arena import StepResult, World, check_step_actions
from fbcl.world.robot import RobotSpec

_STEP_FIELDS = tuple(f.name for f in dataclasses.fields(StepResult))


def _same_robot(a: RobotSpec, b: RobotSpec) -> bool:
    return a is b or all(np.array_equal(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))


class WorldGroup:
    """The :class:`World` interface the env uses (reset, step, observation, seed, close) over worlds.

    ``seed`` (optional) re-seeds every world at once, each from its own child of the seed, so no
    two worlds share a random stream whatever seeds they were built with.
    """

    def __init__(self, worlds: Sequence[World], seed: int | None = None) -> None:
        self.worlds = list(worlds)
        if not self.worlds:
            raise ConfigError("WorldGroup: needs at least one world")
        first = self.worlds[0]
        for w in self.worlds[1:]:
            # One observation spec for the whole batch: the same robot, arena size and sensors.
            if not _same_robot(w.robot, first.robot) or w.spec.size != first.spec.size:
                raise ConfigError(
                    f"WorldGroup: layout {w.layout.name} has another robot or arena size "
                    f"than {first.layout.name}; every world must share them"
                )
        self.robot = first.robot
        # The env reads only the arena-wide bounds (size, max_goal_distance) from here; goals,
        # rewards and limits are each world's own.
        self.spec = first.spec
        counts = [w.num_robots for w in self.worlds]
        self.num_robots = int(sum(counts))
        self.offsets = np.concatenate([[0], np.cumsum(counts)])
        self._world_of = np.repeat(np.arange(len(self.worlds)), counts)
        # Every step of the env moves all robots: split "all" once, not per step.
        self._all = self._split_indices(np.arange(self.num_robots))
        if seed is not None:
            self.seed(seed)

    @property
    def layout_names(self) -> list[str]:
        return [w.layout.name for w in self.worlds]

    def _split(
        self, idx: Sequence[int] | np.ndarray | None
    ) -> tuple[np.ndarray, list[tuple[int, np.ndarray, np.ndarray]]]:
        """(group indices, [(world, positions within them, the world's own indices)])."""
        if idx is None:
            return self._all
        idx = np.asarray(idx, dtype=np.int64).reshape(-1)
        if idx.size and (idx.min() < 0 or idx.max() >= self.num_robots):
            raise IndexError(f"robot indices must lie in [0, {self.num_robots}), got {idx.tolist()}")
        return self._split_indices(idx)

    def _split_indices(self, idx: np.ndarray) -> tuple[np.ndarray, list[tuple[int, np.ndarray, np.ndarray]]]:
        owner = self._world_of[idx]
        parts = []
        for k in np.unique(owner):
            where = np.flatnonzero(owner == k)
            parts.append((int(k), where, idx[where] - self.offsets[k]))
        return idx, parts

    def seed(self, seed: int | None) -> None:
        children: list[int | None]
        if seed is None:
            children = [None] * len(self.worlds)
        else:
            children = [int(c.generate_state(1)[0]) for c in np.random.SeedSequence(seed).spawn(len(self.worlds))]
        for w, child in zip(self.worlds, children):
            w.seed(child)

    def observation(self, idx: Sequence[int] | np.ndarray | None = None) -> np.ndarray:
        idx, parts = self._split(idx)
        out = np.empty((idx.size, 2 + self.robot.n_sensors))
        for k, where, local in parts:
            out[where] = self.worlds[k].observation(local)
        return out

    def reset(
        self, idx: Sequence[int] | np.ndarray | None = None, poses: np.ndarray | Sequence[Sequence[float]] | None = None
    ) -> np.ndarray:
        idx, parts = self._split(idx)
        if poses is not None:
            poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
            if len(poses) != idx.size:
                raise ConfigError(f"reset: {len(poses)} poses for {idx.size} robots")
        out = np.empty((idx.size, 2 + self.robot.n_sensors))
        for k, where, local in parts:
            out[where] = self.worlds[k].reset(local, None if poses is None else poses[where])
        return out

    def step(self, actions: Sequence[int] | np.ndarray, idx: Sequence[int] | np.ndarray | None = None) -> StepResult:
        """One step for robots ``idx``; all or nothing: bad input moves no world."""
        idx, parts = self._split(idx)
        actions = check_step_actions(actions, idx.shape[0], self.robot.n_actions)
        finished = [int(idx[where[i]]) for k, where, local in parts for i in np.flatnonzero(self.worlds[k].done[local])]
        if finished:
            raise RuntimeError(f"step: robots {sorted(finished)} finished their episode; reset them first")
        n = idx.size
        out = StepResult(
            observation=np.empty((n, 2 + self.robot.n_sensors)),
            reward=np.empty(n),
            terminated=np.empty(n, dtype=bool),
            truncated=np.empty(n, dtype=bool),
            outcome=np.empty(n, dtype=np.int64),
        )
        for k, where, local in parts:
            part = self.worlds[k].step(actions[where], local)
            for name in _STEP_FIELDS:
                getattr(out, name)[where] = getattr(part, name)
        return out

    def close(self) -> None:
        for w in self.worlds:
            w.close()

    def __enter__(self) -> WorldGroup:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
