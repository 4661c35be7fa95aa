"""Would a wider IR cone have seen what a trained policy ran into? A static replay, before training.

    python benchmarks/cone_replay.py CHECKPOINT
    python benchmarks/cone_replay.py CHECKPOINT --layouts v8 v9 --cones 1:0 3:0.4 3:0.77 5:0.77 5:1.0
    python benchmarks/cone_replay.py CHECKPOINT --layouts v8 validation.max_starts=100   # Hydra overrides

Plays the checkpoint's greedy policy in each layout exactly as ``fbcl validate policy=checkpoint
policy.path=CHECKPOINT`` plays it (the suite's starts, the world, validation.max_steps and
validation.seed, through ``fbcl.evaluation.runner.play``; the robot as configured: the default
cone, or ``robot.sensor_rays=1`` for single-ray rollouts like docs/results.md's) and records every
pose. For every episode that ends in a collision it takes the robot's poses in the 3 steps before
contact (the poses whose readings the policy's last stack held) and, for each cone RAYS:APERTURE
(rays per sensor : full angle in rad), casts that cone's rays at those poses: a static query, the
rollout stays as played. A sensor reads its cone's nearest hit;
a collision counts as

- ``seen_hit``: some sensor's reading, within range, came from the obstacle (or wall) that was hit,
- ``seen_any``: some sensor read anything within range,
- ``seen_spot``: some sensor's reading was a point within ``--spot`` (default 1 cm) of the point
  the robot then touched (a rectangle's corner, for the side clips of V8 and V9),

in at least one of those steps. The single rays (1:0) are always measured, as the baseline.
``steps_seen_hit`` / ``steps_seen_any`` count the (collision, step) pairs instead: how early a cone
sees what is coming. Prints one JSON object (per layout: episodes, outcomes, collisions, what was
hit, and per cone rays_per_step and the counts), then a table. Layouts default to the validation suite
(``--layouts`` sets ``validation.envs``). Hydra overrides are the arguments containing ``=``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from typing import Any

import numpy as np

from fbcl.agents.policy import Policy, policy_from_config
from fbcl.commands.common import format_table
from fbcl.config.loader import load_config
from fbcl.config.robot import check_sensor_cone
from fbcl.errors import ConfigError
from fbcl.evaluation.runner import play, validation_max_steps
from fbcl.layouts.geometry import CONTACT_KINDS, ObstacleArrays, nearest_contact, point_distances, wall_gaps
from fbcl.layouts.model import Circle, Layout
from fbcl.layouts.resolve import arena_params
from fbcl.layouts.suite import load_suite, validation_starts
from fbcl.world.arena import World, ray_hits, sensor_rays
from fbcl.world.robot import OUTCOME_ID, OUTCOMES, RobotSpec, WorldSpec, specs_from_config

LOOKBACK = 3  # steps before contact whose poses are replayed
SPOT = 0.01  # m: a reading this close to the point later touched "saw the spot"
DEFAULT_CONES = ["1:0", "3:0.4", "3:0.77", "5:0.77", "5:1.0"]
BASELINE = (1, 0.0)


def parse_cone(text: str) -> tuple[int, float]:
    """``RAYS:APERTURE`` (e.g. 3:0.77) checked as robot.sensor_rays / robot.sensor_aperture are."""
    try:
        rays_s, aperture_s = text.split(":")
        rays, aperture = int(rays_s), float(aperture_s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"cone {text!r}: give RAYS:APERTURE, e.g. 3:0.77 (rays, rad)") from None
    try:
        return check_sensor_cone(rays, aperture)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(f"cone {text!r}: {exc}") from None


def cone_label(rays: int, aperture: float) -> str:
    return f"{rays}:{aperture:g}"


def contact_bodies(world: World, xy: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """The Bullet body (C,) each robot centred at ``xy`` (C, 2) touches (the nearest solid), and its kind."""
    obstacles = world.layout.obstacles
    gaps = point_distances(xy, obstacles) if obstacles else np.empty((len(xy), 0))
    walls = np.column_stack(wall_gaps(xy[:, 0], xy[:, 1], world.spec.size))  # left, bottom, right, top
    nearest = np.argmin(np.column_stack([gaps, walls]), axis=1)
    left, bottom, right, top = (world.wall_bodies[i] for i in (2, 0, 3, 1))  # built bottom, top, left, right
    bodies = np.asarray([*world.obstacle_bodies, left, bottom, right, top], dtype=np.int64)
    kinds = [
        "wall" if i >= len(obstacles) else "circle" if isinstance(obstacles[i], Circle) else "rectangle"
        for i in nearest
    ]
    return bodies[nearest], kinds


def play_poses(
    cfg: Any, layout: Layout, policy: Policy, robot: RobotSpec, spec: WorldSpec
) -> tuple[World, np.ndarray, np.ndarray, np.ndarray]:
    """(world, poses (steps + 1, n, 3), outcome (n,), last step (n,)) of the validation episodes of
    ``layout``, played as evaluate_layout plays them; the caller closes the world."""
    starts = validation_starts(cfg.validation, layout, robot.radius, size=spec.size)
    spec = dataclasses.replace(spec, sync_robot_bodies=False, max_steps=validation_max_steps(cfg))
    n = len(starts)
    world = World(robot, spec, layout, n, seed=int(cfg.validation.seed))
    try:
        world.check_poses(starts, key=f"{layout.name} starts")
        poses = np.full((spec.max_steps + 1, n, 3), np.nan)
        outcome = np.zeros(n, dtype=np.int64)
        last = np.zeros(n, dtype=np.int64)
        for t, active, _, result, done in play(world, starts, policy):
            poses[t, active] = np.column_stack([world.x[active], world.y[active], world.heading[active]])
            if result is not None and done is not None and done.any():
                outcome[active[done]] = result.outcome[done]
                last[active[done]] = t
    except BaseException:
        world.close()
        raise
    return world, poses, outcome, last


def replay_layout(
    cfg: Any,
    layout: Layout,
    policy: Policy,
    cones: list[tuple[int, float]],
    lookback: int = LOOKBACK,
    spot: float = SPOT,
) -> dict[str, Any]:
    robot, spec = specs_from_config(cfg, layout)
    t0 = time.perf_counter()
    world, poses, outcome, last = play_poses(cfg, layout, policy, robot, spec)
    try:
        n = len(outcome)
        collided = np.flatnonzero(outcome == OUTCOME_ID["collision"])
        target, kinds = contact_bodies(world, poses[last[collided], collided, :2])
        contact_kind, contact_xy = nearest_contact(
            poses[last[collided], collided, :2], ObstacleArrays.from_layout(layout), spec.size
        )
        # (collision, step) pairs: the poses at last-lookback .. last-1 that exist (>= the start).
        owner, step = [], []
        for c, j in enumerate(collided):
            for s in range(max(0, last[j] - lookback), last[j]):
                owner.append(c)
                step.append(s)
        owner_a = np.asarray(owner, dtype=np.int64)
        before = poses[np.asarray(step, dtype=np.int64), collided[owner_a]].reshape(-1, 3)
        out_cones: dict[str, Any] = {}
        for rays, aperture in cones:
            view = dataclasses.replace(robot, sensor_rays=rays, sensor_aperture=aperture)
            seen_hit = np.zeros(len(collided), dtype=bool)
            seen_any = np.zeros(len(collided), dtype=bool)
            seen_spot = np.zeros(len(collided), dtype=bool)
            steps_spot = 0
            if len(before):
                ray_from, ray_to = sensor_rays(view, before[:, 0], before[:, 1], before[:, 2])
                fractions, bodies = ray_hits(world.client, ray_from, ray_to)
                fractions = fractions.reshape(len(before), view.n_sensors, rays)
                bodies = bodies.reshape(len(before), view.n_sensors, rays)
                nearest = np.argmin(fractions, axis=2)[..., None]  # each sensor's reading: its nearest ray
                within = np.take_along_axis(fractions, nearest, axis=2)[..., 0] < 1.0
                read_body = np.take_along_axis(bodies, nearest, axis=2)[..., 0]
                any_step = within.any(axis=1)
                hit_step = (within & (read_body == target[owner_a, None])).any(axis=1)
                # where each sensor's reading lies: its nearest ray's hit point
                start = ray_from.reshape(len(before), view.n_sensors, rays, 3)
                end = ray_to.reshape(len(before), view.n_sensors, rays, 3)
                frac = np.take_along_axis(fractions, nearest, axis=2)  # (P, sensors, 1)
                point = np.take_along_axis(start, nearest[..., None], axis=2)[:, :, 0] + frac * (
                    np.take_along_axis(end, nearest[..., None], axis=2)[:, :, 0]
                    - np.take_along_axis(start, nearest[..., None], axis=2)[:, :, 0]
                )
                gap = np.linalg.norm(point[..., :2] - contact_xy[owner_a, None, :], axis=2)
                spot_step = (within & (gap <= spot)).any(axis=1)
                np.logical_or.at(seen_any, owner_a, any_step)
                np.logical_or.at(seen_hit, owner_a, hit_step)
                np.logical_or.at(seen_spot, owner_a, spot_step)
                steps_spot = int(spot_step.sum())
                steps_hit, steps_any = int(hit_step.sum()), int(any_step.sum())
            else:
                steps_hit = steps_any = 0
            out_cones[cone_label(rays, aperture)] = {
                "rays": rays,
                "aperture": aperture,
                "rays_per_step": n * view.rays_per_robot,  # this layout's world, all its robots running
                "seen_hit": int(seen_hit.sum()),
                "seen_any": int(seen_any.sum()),
                "seen_spot": int(seen_spot.sum()),
                "steps_seen_spot": steps_spot,
                "steps_seen_hit": steps_hit,  # of the (collision, step before contact) pairs
                "steps_seen_any": steps_any,
            }
    finally:
        world.close()
    counts = {name: int((outcome == i).sum()) for i, name in enumerate(OUTCOMES) if name != "none"}
    return {
        "episodes": n,
        "success_rate": counts["goal"] / n,
        "outcomes": counts,
        "collisions": len(collided),
        "steps_before_contact": len(before),  # (collision, step) pairs replayed: 3 each, fewer near a start
        "hit": {kind: kinds.count(kind) for kind in ("circle", "rectangle", "wall")},
        "contact": {k: int((contact_kind == i).sum()) for i, k in enumerate(CONTACT_KINDS)},
        "cones": out_cones,
        "wall_s": round(time.perf_counter() - t0, 2),
    }


def table(payload: dict[str, Any]) -> str:
    rows = []
    for name, lay in payload["layouts"].items():
        base = lay["cones"][cone_label(*BASELINE)]
        for label, c in lay["cones"].items():
            rows.append(
                (
                    name,
                    label,
                    c["rays_per_step"],
                    lay["collisions"],
                    c["seen_hit"],
                    c["seen_hit"] - base["seen_hit"],
                    c["seen_any"],
                    c["seen_any"] - base["seen_any"],
                    c["seen_spot"],
                    c["seen_spot"] - base["seen_spot"],
                    f"{c['steps_seen_hit']}/{lay['steps_before_contact']}",
                    f"{c['steps_seen_spot']}/{lay['steps_before_contact']}",
                )
            )
    headers = [
        "layout",
        "cone",
        "rays/step",
        "collisions",
        "seen_hit",
        "vs_1ray",
        "seen_any",
        "vs_1ray",
        "seen_spot",
        "vs_1ray",
        "steps_hit",
        "steps_spot",
    ]
    return format_table(rows, headers)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    argv = list(sys.argv[1:] if argv is None else argv)
    overrides = [a for a in argv if "=" in a and not a.startswith("-")]
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="a checkpoint file (agent.pt, best.pt) or runs:/RUN_ID/PATH")
    parser.add_argument("--layouts", nargs="+", help="layouts to replay (default: the validation suite)")
    parser.add_argument(
        "--cones", nargs="+", type=parse_cone, default=[parse_cone(c) for c in DEFAULT_CONES], help="RAYS:APERTURE"
    )
    parser.add_argument("--lookback", type=int, default=LOOKBACK, help="steps before contact (default 3)")
    parser.add_argument("--spot", type=float, default=SPOT, help="m: seen_spot's distance to the touched point")
    args = parser.parse_args([a for a in argv if a not in overrides])
    if args.lookback < 1:
        parser.error(f"--lookback: {args.lookback} must be >= 1")
    cones = [BASELINE] + [c for c in dict.fromkeys(args.cones) if c != BASELINE]
    compose = ["policy=checkpoint", f"policy.path={args.checkpoint}", *overrides]
    if args.layouts:
        compose.append(f"validation.envs=[{','.join(args.layouts)}]")
    cfg = load_config(compose)
    robot = RobotSpec.from_config(cfg.robot)  # the rollout's own sensors, checked before any work
    layouts = load_suite(cfg.validation, **arena_params(cfg))
    policy = policy_from_config(cfg, robot)
    t0 = time.perf_counter()
    payload: dict[str, Any] = {
        "checkpoint": args.checkpoint,
        "overrides": overrides,
        "rollout_sensor": {"rays": robot.sensor_rays, "aperture": robot.sensor_aperture},
        "lookback_steps": args.lookback,
        "spot_m": args.spot,
        "layouts": {},
    }
    for layout in layouts:
        payload["layouts"][layout.name] = replay_layout(cfg, layout, policy, cones, args.lookback, args.spot)
        print(f"cone_replay: {layout.name} done", file=sys.stderr, flush=True)
    payload["wall_s"] = round(time.perf_counter() - t0, 2)
    sys.stdout.write(json.dumps(payload, indent=2) + "\n")
    sys.stdout.write(table(payload) + "\n")
    return payload


if __name__ == "__main__":
    main()
