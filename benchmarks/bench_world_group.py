"""What training in several layouts at once costs in collection: one world against a WorldGroup.

    python benchmarks/bench_world_group.py                  # 128 robots: T4 alone vs T4 + 4 layouts
    python benchmarks/bench_world_group.py --frames 40000 -- torch_threads=1

``curriculum.extra_fraction=0.25`` over 4 extra layouts trains 96 robots in the curriculum's layout
and 8 in each of 4 others, each layout its own PyBullet world. This times collection alone
(agent.updates_per_batch=0, the policy still runs) for the same robots in one world and in such a
group, and prints one JSON object with frames/s and ms per collector batch.
"""

from __future__ import annotations

import argparse
import json
import platform

import torch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=40_000, help="env frames per timed part")
    parser.add_argument(
        "--layouts",
        nargs="+",
        default=["t4", "t1", "t2", "t3", "v1"],
        help="the curriculum's layout first, then the extra ones",
    )
    parser.add_argument("--fraction", type=float, default=0.25, help="share of the robots in the extra layouts")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides")
    args = parser.parse_args()

    from fbcl.benchmarks import bench_agent
    from fbcl.config.loader import load_config
    from fbcl.layouts.resolve import arena_params
    from fbcl.layouts.suite import resolve_layout_ref
    from fbcl.training.collect import train_round
    from fbcl.training.worlds import extra_robots
    from fbcl.world.arena import World
    from fbcl.world.group import WorldGroup

    cfg = load_config(args.overrides)
    layouts = [resolve_layout_ref(name, **arena_params(cfg)) for name in args.layouts]
    robot, spec, agent = bench_agent(cfg, layouts[0])
    agent.cfg.updates_per_batch = 0
    n = int(cfg.agent.num_robots)
    counts = extra_robots(n, args.fraction, len(layouts) - 1)
    shares = [(layouts[0], n - sum(counts)), *zip(layouts[1:], counts)]

    train_round(
        agent,
        World(robot, spec, layouts[0], n, seed=0),
        2 * int(cfg.agent.frames_per_batch),
        seed=0,
        label="warm-up",
        log_every_s=1e9,
    )
    one = train_round(
        agent, World(robot, spec, layouts[0], n, seed=0), args.frames, seed=1, label="one world", log_every_s=1e9
    )
    group = train_round(
        agent,
        WorldGroup([World(robot, spec, layout, c) for layout, c in shares], seed=0),
        args.frames,
        seed=1,
        label="world group",
        log_every_s=1e9,
    )
    per_batch = int(cfg.agent.frames_per_batch)
    print(
        json.dumps(
            {
                "machine": platform.processor() or platform.machine(),
                "torch_threads": torch.get_num_threads(),
                "robots": n,
                "group": {layout.name: c for layout, c in shares},
                "one_world_frames_per_s": round(one.frames_per_s),
                "group_frames_per_s": round(group.frames_per_s),
                "one_world_ms_per_batch": round(1000 * one.wall_s / (one.frames // per_batch), 2),
                "group_ms_per_batch": round(1000 * group.wall_s / (group.frames // per_batch), 2),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
