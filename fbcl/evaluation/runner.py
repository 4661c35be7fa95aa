"""Batched validation: every start of a layout plays at once in one world, finished robots leave.

One ``World`` holds one robot per start. Each step senses and moves only the robots still running
(``World.step(actions, idx)``), so a suite costs what its episodes cost: a layout the policy solves
in 60 steps is done in 60 batched steps, and the batch shrinks as robots reach the goal, collide or
get stuck. The hot path is numpy over the active batch: the policy's ``act`` on the stacked states,
one ``rayTestBatch`` inside ``World.step``, and array bookkeeping; nothing loops over robots in
Python. The world runs with ``sync_robot_bodies`` off: the robots' Bullet bodies are invisible to
the rays (collision masks) and collisions are exact analytic clearances, so moving the bodies would
only cost time (a per-robot pybullet call per step) without changing any outcome.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Iterator, Sequence

import numpy as np
from omegaconf import DictConfig

from fbcl.agents.policy import FrameStack, Policy, StatefulPolicy, policy_frames
from fbcl.config.validation import nonempty_suite
from fbcl.errors import ConfigError
from fbcl.evaluation.results import LayoutResult, SuiteResult
from fbcl.layouts.model import Layout
from fbcl.world.arena import StepResult, World
from fbcl.world.robot import RobotSpec, WorldSpec, specs_from_config

log = logging.getLogger(__name__)

Source = DictConfig | tuple[RobotSpec, WorldSpec] | World


def validation_max_steps(cfg: DictConfig) -> int:
    """``validation.max_steps``, else ``world.max_steps``; checked."""
    value = cfg.validation.max_steps
    steps = int(cfg.world.max_steps if value is None else value)
    if steps < 1:
        raise ConfigError(f"validation.max_steps: {value!r} must be an integer >= 1 (steps) or null")
    return steps


def play(
    world: World, starts: np.ndarray, policy: Policy
) -> Iterator[tuple[int, np.ndarray, np.ndarray | None, StepResult | None, np.ndarray | None]]:
    """Play one episode per start (robots ``0..n-1`` of ``world``) until every one has ended.

    Yields ``(t, active, actions, result, done)`` once for the start state (``t = 0``; actions,
    result and done are None) and after every batched step, where ``active`` are the robots that
    moved in that step (indexing ``actions``, ``result`` and ``done``). Robots that finish leave the
    batch; the policy sees frame stacks exactly as the training env's CatFrames builds them. The
    one episode loop of validation and policy rollouts.
    """
    n = len(starts)
    idx = np.arange(n)
    obs = world.reset(idx, starts)
    stack = FrameStack(n, obs.shape[1], policy_frames(policy))
    stack.reset(idx, obs)
    memory = policy if isinstance(policy, StatefulPolicy) and policy.stateful else None
    if memory is not None:  # one episode per robot: forget the last batch's
        memory.reset(n)
    yield 0, idx, None, None, None
    active, t, limit = idx, 0, world.spec.max_steps
    while active.size:
        stacks = stack.get(active)
        actions = np.asarray(policy.act(stacks) if memory is None else memory.act(stacks, active))
        if actions.shape != (active.size,):
            raise ValueError(
                f"policy {policy.name!r}: act() returned shape {actions.shape} for "
                f"{active.size} robots; expected ({active.size},) action indices"
            )
        result = world.step(actions, active)
        t += 1
        done = result.terminated | result.truncated
        yield t, active, actions, result, done
        keep = ~done
        active = active[keep]
        stack.push(active, result.observation[keep])
        if t > limit:  # the world's timeout makes this unreachable; guard against a silent hang
            raise RuntimeError(f"play: episodes ran past max_steps={limit}")


def evaluate_layout(
    source: Source,
    layout: Layout | None,
    starts: np.ndarray,
    policy: Policy,
    *,
    max_steps: int | None = None,
    keep_trajectories: bool = True,
    seed: int | None = 0,
) -> LayoutResult:
    """Play one episode from every start of ``layout`` at once with ``policy``.

    ``source`` is a config (robot and world taken from it), a ``(RobotSpec, WorldSpec)`` pair, or a
    ready ``World`` over ``layout`` with at least ``len(starts)`` robots (its first ones are used
    and its own ``max_steps`` applies). ``max_steps`` (default the world's) caps each episode; an
    episode ends at the goal, a collision, a timeout or when immobile (the world's rules).
    ``seed`` seeds the world's noise, if any.
    """
    t0 = time.perf_counter()
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 3)
    n = len(starts)
    if n == 0:
        raise ConfigError(f"layout {getattr(layout, 'name', '?')}: no start positions to validate from")
    own_world = not isinstance(source, World)
    if not isinstance(source, World):  # = own_world, spelled out for the type checker
        if layout is None:
            raise ValueError("evaluate_layout: a layout is needed unless a World is given")
        robot, spec = specs_from_config(source, layout) if isinstance(source, DictConfig) else source
        spec = dataclasses.replace(
            spec, sync_robot_bodies=False, max_steps=spec.max_steps if max_steps is None else int(max_steps)
        )
        world = World(robot, spec, layout, n, seed=seed)
    else:
        world = source
        if layout is not None and layout is not world.layout and layout != world.layout:
            raise ValueError(f"evaluate_layout: the World holds layout {world.layout.name}, not {layout.name}")
        if world.num_robots < n:
            raise ValueError(f"evaluate_layout: the World has {world.num_robots} robots for {n} starts")
        if max_steps is not None and int(max_steps) != world.spec.max_steps:
            raise ValueError(
                f"evaluate_layout: max_steps={max_steps} differs from the World's "
                f"{world.spec.max_steps}; build the World with it"
            )
        layout = world.layout
    try:
        limit = world.spec.max_steps
        world.check_poses(starts, key=f"{layout.name} starts")
        outcome = np.zeros(n, dtype=np.int64)
        steps = np.zeros(n, dtype=np.int64)
        end_poses = np.zeros((n, 3))
        last_actions = np.zeros(n, dtype=np.int64)
        if keep_trajectories:
            # Preallocated (step, robot) positions; each robot's rows run to its last step.
            path = np.full((limit + 1, n, 2), np.nan, dtype=np.float32)
        for t, active, actions, result, done in play(world, starts, policy):
            if keep_trajectories:
                path[t, active, 0] = world.x[active]
                path[t, active, 1] = world.y[active]
            if result is None:  # the start state
                continue
            assert actions is not None and done is not None  # given with every step's result
            if done.any():
                finished = active[done]
                outcome[finished] = result.outcome[done]
                steps[finished] = t
                end_poses[finished] = np.column_stack([world.x[finished], world.y[finished], world.heading[finished]])
                last_actions[finished] = actions[done]
        trajectories = None
        if keep_trajectories:
            trajectories = [np.ascontiguousarray(path[: steps[i] + 1, i]) for i in range(n)]
        goal = (float(world.goal[0]), float(world.goal[1]))
        result_out = LayoutResult(
            name=layout.name,
            layout=layout,
            starts=starts,
            outcome=outcome,
            steps=steps,
            wall_s=time.perf_counter() - t0,
            goal=goal,
            goal_radius=world.spec.goal_radius,
            size=(world.spec.size[0], world.spec.size[1]),
            max_steps=limit,
            trajectories=trajectories,
            end_poses=end_poses,
            last_actions=last_actions,
            action_names=tuple(world.robot.action_names),
        )
    finally:
        if own_world:
            world.close()
    assert not (outcome == 0).any(), "every episode must end with an outcome"
    return result_out


def _default_starts(cfg: DictConfig) -> Callable[[Layout], np.ndarray]:
    from fbcl.layouts.suite import validation_starts

    radius = float(cfg.robot.diameter) / 2
    size = tuple(float(v) for v in cfg.world.size)
    return lambda layout: validation_starts(cfg.validation, layout, radius, size=size)


def _threshold(cfg: DictConfig, stop_at_first_failure: bool | float | None) -> float | None:
    if stop_at_first_failure is None or stop_at_first_failure is False:
        return None
    value = float(cfg.validation.p_success) if stop_at_first_failure is True else float(stop_at_first_failure)
    if not 0.0 <= value <= 1.0:
        raise ConfigError(f"stop_at_first_failure: p_success {value} must lie in [0, 1]")
    return value


def evaluate_suite(
    cfg: DictConfig,
    policy: Policy,
    layouts: Sequence[Layout] | None = None,
    *,
    stop_at_first_failure: bool | float | None = None,
    keep_trajectories: bool = True,
    starts: Callable[[Layout], np.ndarray] | None = None,
) -> SuiteResult:
    """Validate ``policy`` on the configured suite (``validation.envs``, in order), or on ``layouts``.

    Starts come from ``fbcl.layouts.suite.validation_starts`` (the 400-start perimeter protocol,
    ``validation.max_starts`` honoured) unless ``starts(layout)`` is given. With
    ``stop_at_first_failure`` (True: ``validation.p_success``; a float: that threshold) the layouts
    play in order and the pass stops after the first one whose success rate is below it, as the
    curriculum (Algorithm 1) needs. One log line per layout reports its rate, wall time and ETA.
    """
    t0 = time.perf_counter()
    threshold = _threshold(cfg, stop_at_first_failure)
    if layouts is None:
        from fbcl.layouts.resolve import arena_params
        from fbcl.layouts.suite import load_suite

        layouts = load_suite(cfg.validation, **arena_params(cfg))
    layouts = nonempty_suite(layouts)
    starts_of = starts if starts is not None else _default_starts(cfg)
    max_steps = validation_max_steps(cfg)
    seed = int(cfg.validation.seed)
    results: list[LayoutResult] = []
    stopped = False
    for k, layout in enumerate(layouts):
        result = evaluate_layout(
            cfg, layout, starts_of(layout), policy, max_steps=max_steps, keep_trajectories=keep_trajectories, seed=seed
        )
        results.append(result)
        elapsed = time.perf_counter() - t0
        remaining = len(layouts) - k - 1
        counts = result.counts()
        log.info(
            "validate %s [%d/%d] %s: %d episodes, success %.3f (collision %d, timeout %d, "
            "immobile %d), %.2f s, ETA %.0f s",
            policy.name,
            k + 1,
            len(layouts),
            result.name,
            result.episodes,
            result.success_rate,
            counts["collision"],
            counts["timeout"],
            counts["immobile"],
            result.wall_s,
            elapsed / (k + 1) * remaining,
        )
        if threshold is not None and result.success_rate < threshold and remaining:
            log.info(
                "validate %s: %s below p_success %.3f, stopping before %s",
                policy.name,
                result.name,
                threshold,
                layouts[k + 1].name,
            )
            stopped = True
            break
    p = threshold if threshold is not None else float(cfg.validation.p_success)
    return SuiteResult(
        policy=policy.name,
        layouts=results,
        wall_s=time.perf_counter() - t0,
        p_success=p,
        suite=str(cfg.validation.name),
        stopped_early=stopped,
        planned=[layout.name for layout in layouts],
    )


__all__ = ["evaluate_layout", "evaluate_suite", "play", "validation_max_steps"]
