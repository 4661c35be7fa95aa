"""Wall time of a full validation suite (default: the paper's V1..V9, 400 starts each).

    python benchmarks/bench_validate.py                       # APF
    python benchmarks/bench_validate.py --checkpoint final.pt # APF and a DQN
    python benchmarks/bench_validate.py --override validation.max_starts=100

Prints one JSON object: per policy the suite's wall seconds, episodes/s, robot-steps/s, the time
spent inside the policy's ``act`` and the per-layout figures; plus the machine. Results go to
docs/validation.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from typing import Any

from fbcl.agents.policy import policy_from_config
from fbcl.config.loader import load_config
from fbcl.evaluation import evaluate_suite
from fbcl.layouts.resolve import arena_params
from fbcl.layouts.suite import load_suite


class TimedPolicy:
    """Wraps a policy and adds up the seconds spent in its ``act``."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.name = inner.name
        self.frames = getattr(inner, "frames", 3)
        self.seconds = 0.0

    def act(self, stack):
        t = time.perf_counter()
        out = self.inner.act(stack)
        self.seconds += time.perf_counter() - t
        return out


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def bench(overrides: list[str], repeats: int) -> dict[str, Any]:
    cfg = load_config(overrides)
    layouts = load_suite(cfg.validation, **arena_params(cfg))  # loading is not part of the timing
    policy = TimedPolicy(policy_from_config(cfg))
    runs = []
    for _ in range(repeats):
        policy.seconds = 0.0
        t = time.perf_counter()
        result = evaluate_suite(cfg, policy, layouts, keep_trajectories=True)
        runs.append((time.perf_counter() - t, policy.seconds, result))
    wall, act_s, result = min(runs, key=lambda r: r[0])
    return {
        "policy": result.policy,
        "overrides": overrides,
        "layouts": result.names,
        "episodes": result.episodes,
        "robot_steps": result.robot_steps,
        "wall_s": round(wall, 3),
        "policy_act_s": round(act_s, 3),
        "episodes_per_s": round(result.episodes / wall, 1),
        "robot_steps_per_s": round(result.robot_steps / wall),
        "repeats": repeats,
        "envs": [
            {"name": r.name, "success_rate": r.success_rate, "robot_steps": r.robot_steps, "wall_s": round(r.wall_s, 3)}
            for r in result.layouts
        ],
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--checkpoint", help="also time a trained policy (file or runs:/RUN_ID/PATH)")
    parser.add_argument("--override", action="append", default=[], help="Hydra override, repeatable")
    parser.add_argument("--repeats", type=int, default=1, help="timed repetitions; the best is reported")
    args = parser.parse_args(argv)
    base = ["validation=paper", *args.override]
    results = [bench(["policy=apf", *base], args.repeats)]
    if args.checkpoint:
        results.append(bench(["policy=checkpoint", f"policy.path={args.checkpoint}", *base], args.repeats))
    machine = {
        "cpu": _cpu(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
    sys.stdout.write(json.dumps({"machine": machine, "results": results}, indent=2) + "\n")


if __name__ == "__main__":
    main()
