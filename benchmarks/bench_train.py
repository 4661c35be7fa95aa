"""Where a training round's time goes: collecting frames vs gradient updates.

    python benchmarks/bench_train.py                      # T1, the default agent
    python benchmarks/bench_train.py --frames 40000 -- obstacles=t4 torch_threads=1

Runs four timed parts on the composed config (same world and agent as `fbcl train`):
collection alone (agent.updates_per_batch=0), gradient updates alone on the filled replay (the
update `fbcl` trains with, and one through TorchRL's replay sample and DQNLoss.forward, which the
fused loss is tested against; benchmarks/bench_update.py splits an update into its parts), and a
normal round.
Prints one JSON object: frames/s, ms per update and per collector batch, and the share of a round
that the updates take.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import torch
from torchrl.objectives import DQNLoss


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=20_000, help="env frames per timed round")
    parser.add_argument("--updates", type=int, default=640, help="gradient updates in the update-only part")
    parser.add_argument("overrides", nargs="*", help="Hydra overrides")
    args = parser.parse_args()

    from fbcl.benchmarks import bench_agent
    from fbcl.config.loader import load_config
    from fbcl.layouts.resolve import arena_params, layout_from_config
    from fbcl.training.collect import train_round
    from fbcl.world.arena import World

    cfg = load_config(args.overrides)
    layout = layout_from_config(cfg.obstacles, **arena_params(cfg))
    robot, world_spec, agent = bench_agent(cfg, layout)

    def world() -> World:
        return World(robot, world_spec, layout, int(cfg.agent.num_robots), seed=int(cfg.seed))

    updates_per_batch = int(cfg.agent.updates_per_batch)
    agent.cfg.updates_per_batch = 0
    collect = train_round(agent, world(), args.frames, seed=1, label="collect only", log_every_s=1e9)
    batches = collect.frames // int(cfg.agent.frames_per_batch)

    def time_updates() -> float:
        start = time.perf_counter()
        agent.update(args.updates)
        return time.perf_counter() - start

    def time_reference_updates() -> float:
        # the same steps through TorchRL's own path: the replay's sample as a tensordict and
        # DQNLoss.forward (FusedDQNLoss's parent; without the action-gap term, which costs one more
        # target pass there); agent.update no longer calls the loss's forward
        start = time.perf_counter()
        for _ in range(args.updates):
            loss = DQNLoss.forward(agent.loss, agent.replay.sample(batch_size=agent.cfg.batch_size))["loss"]
            agent.optimizer.zero_grad(set_to_none=True)
            loss.backward()
            if float(agent.cfg.grad_clip) > 0:
                torch.nn.utils.clip_grad_norm_(agent.loss.parameters(), float(agent.cfg.grad_clip))
            agent.optimizer.step()
            agent.target_updater.step()
            float(loss.detach())
        return time.perf_counter() - start

    time_updates()  # warm-up
    update_s = time_updates()
    reference_s = time_reference_updates()

    agent.cfg.updates_per_batch = updates_per_batch
    full = train_round(agent, world(), args.frames, seed=2, label="full round", log_every_s=1e9)

    ms_per_update = 1000 * update_s / args.updates
    ms_per_batch = 1000 * collect.wall_s / batches
    print(
        json.dumps(
            {
                "overrides": args.overrides,
                "torch_threads": int(cfg.torch_threads),
                "collect_only_frames_per_s": round(collect.frames_per_s, 1),
                "ms_per_collector_batch": round(ms_per_batch, 2),
                "frames_per_batch": int(cfg.agent.frames_per_batch),
                "ms_per_update": round(ms_per_update, 3),
                "ms_per_update_torchrl_dqnloss": round(1000 * reference_s / args.updates, 3),
                "batch_size": int(cfg.agent.batch_size),
                "updates_per_batch": updates_per_batch,
                "full_round_frames_per_s": round(full.frames_per_s, 1),
                "update_share_of_round": round(
                    updates_per_batch * ms_per_update / (updates_per_batch * ms_per_update + ms_per_batch), 3
                ),
                "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "torch": torch.__version__},
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
