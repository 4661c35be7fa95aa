"""``fbcl bench <what>``: speed figures printed as a table and written as JSON with ``out=``."""

from __future__ import annotations

import platform
from typing import Any

from omegaconf import DictConfig

from fbcl.commands.common import output_path, write_json
from fbcl.commands.overrides import Reads
from fbcl.console import format_table, show
from fbcl.errors import ConfigError

SUMMARY = "speed benchmarks (figures, not pass/fail)"
VERBS = {"env": "random-action robot-steps/s for bench.robots, vs. the rays+collision floor"}
OUT = (".json",)


def reads(cfg: DictConfig, verb: str | None = None) -> Reads:
    """What ``fbcl bench env`` reads: bench.*, the robot and the world (its layout is bench.obstacles)."""
    return Reads(
        frozenset({"bench", "robot", "world"}),
        {
            "obstacles": "{job} benchmarks the layout bench.obstacles and never reads obstacles; set "
            "bench.obstacles={ref}",
            "policy": "{job} drives random actions and never reads policy; use fbcl rollout or fbcl validate",
            "rollout": "{job} plays episodes from the env's own starts and never reads rollout; use fbcl rollout",
            "agent": "{job} times the environment only and never reads agent (fbcl train's DQN); use fbcl train",
            "curriculum": "{job} never trains and never reads curriculum (fbcl train's); use fbcl train",
            "validation": "{job} never validates and never reads validation; use fbcl validate",
            "mutation": "{job} never mutates a layout and never reads mutation; use fbcl layouts mutate",
            "resume": "{job} records no MLflow run and never reads resume; drop it",
        },
    )


def machine() -> dict[str, Any]:
    import os

    import torch  # imported here: torch costs seconds to import and `fbcl --help` lists this module

    return {
        "cpu": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "torch": torch.__version__,
        "torch_threads": torch.get_num_threads(),
    }


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    out = output_path(cfg, OUT)
    if verb != "env":
        raise ConfigError(f"bench: unknown verb {verb!r}; allowed: {list(VERBS)}")
    robots = [int(n) for n in cfg.bench.robots]
    if not robots or min(robots) < 1:
        raise ConfigError(f"bench.robots: {robots} must be a non-empty list of integers >= 1")
    for key in ("steps", "repeats"):
        if int(cfg.bench[key]) < 1:
            raise ConfigError(f"bench.{key}: {cfg.bench[key]} must be >= 1")
    from fbcl.benchmarks import bench_env, training_specs
    from fbcl.layouts.suite import resolve_layout_ref
    from fbcl.runtime import set_torch_threads

    set_torch_threads(cfg.torch_threads)
    layout = resolve_layout_ref(str(cfg.bench.obstacles))
    sensor = training_specs(cfg, layout)[0]  # the training worlds' cone, which bench_env times
    rows = [
        bench_env(
            cfg, layout, n, int(cfg.bench.steps), int(cfg.bench.warmup), int(cfg.bench.repeats), seed=int(cfg.seed)
        )
        for n in robots
    ]
    base = rows[0].robot_steps_per_s / rows[0].robots if rows[0].robots == 1 else None
    table = [
        (
            r.robots,
            r.rays_per_step,
            round(r.robot_steps_per_s),
            round(r.floor_robot_steps_per_s),
            r.robot_steps_per_s / r.floor_robot_steps_per_s,
            None if base is None else r.robot_steps_per_s / base,
            r.env_step_ms,
        )
        for r in rows
    ]
    show(
        f"fbcl bench env: layout {layout.name} ({len(layout.obstacles)} obstacles), "
        f"{cfg.bench.steps} steps x best of {cfg.bench.repeats}, the training worlds' sensor: "
        f"{sensor.sensor_rays} ray(s) over {sensor.sensor_aperture:g} rad"
    )
    show(format_table(table, ["robots", "rays/step", "robot_steps/s", "floor/s", "of_floor", "x_vs_N=1", "step_ms"]))
    payload = {
        "layout": layout.name,
        "sensor": {"rays": sensor.sensor_rays, "aperture": sensor.sensor_aperture},
        "machine": machine(),
        "results": [r.to_dict() for r in rows],
    }
    if out is not None:
        write_json(out, payload)
    return payload
