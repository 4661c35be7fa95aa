"""A command's fixed cost: what ``fbcl <command>`` costs besides its work (imports, Hydra, the store).

    python benchmarks/command_cost.py                  # all commands, 5 timed runs each
    python benchmarks/command_cost.py --repeats 3 --commands help,validate
    python benchmarks/command_cost.py --repeats 2 --jobs 4 --commands pipeline-validate,pipeline-train

Each command runs as a subprocess exactly as the console script runs it (``sys.exit(main())``
from ``fbcl.cli``), from a fresh directory, with ``logger.tracking_uri=sqlite:///<tmp>/m.db``.
A small launcher notes, in the child, when the command's work starts and ends, by wrapping one
function as its module is imported (nothing is imported early, so the timings are not shifted),
and how long the big libraries take to import (``import_<group>_s``, with what each imports):

- ``help``: ``fbcl --help``; no work, the whole wall is fixed cost.
- ``layouts``: ``fbcl layouts list``; the work is ``fbcl.commands.layouts.run`` (loading and
  tabling every layout in conf/obstacles/).
- ``validate``: ``fbcl validate policy=apf 'validation.envs=[v1]' validation.max_starts=1``
  (one episode); the work is the episodes (``evaluate_suite``, ``episodes_s``) and drawing the
  failure map and trajectories that the run logs (``write_figures`` less matplotlib's import
  inside it, ``drawing_s``). ``wall_s - episodes_s`` is the strictest reading of the fixed cost.
- ``train``: ``fbcl train experiment=smoke``; the fixed cost is the start-up until the first
  round, i.e. until ``fbcl.training.collect.train_round`` is first called.
- ``pipeline-validate``, ``pipeline-train``: the same validate and train jobs as one stage of
  ``fbcl pipeline run``, ``--jobs`` of them (a sweep over seeds) through the basic launcher, which
  runs them in the pipeline's own process, so torch and MLflow are imported once. A job's fixed
  cost is measured from the end of the job before it (``run_job``'s return), so the first job,
  which pays the imports, is left out: for train until the job's first round, for validate its
  whole span less its episodes and drawing. Each timed run sweeps new seeds, so no job is found done.

``fixed_s`` is ``wall_s - work_s``; ``exit_s`` the interpreter's shutdown after the last exit
handler. The store is created by one untimed run of each command first (``first_run_s``: MLflow
creates its tables then, about 1.5 s once per store); the timed runs then reuse it, as the jobs of
a pipeline do. Prints one JSON object (min and median of each figure); figures go to
docs/benchmarks.md. To time another checkout (a "before"), put it first on ``PYTHONPATH``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

# Runs in the child: marks (epoch seconds) at the entry and exit of watched functions, and the
# intervals in which watched libraries' modules execute, written to $FBCL_COST_EVENTS when the
# process exits. A function is wrapped as its module finishes executing, so that a
# `from module import name` elsewhere binds the wrapper.
LAUNCHER = r"""
import atexit, functools, importlib.abc, importlib.util, json, os, sys, time
EVENTS = {"start": time.time(), "calls": {}, "imports": {}}
WATCH = json.loads(os.environ["FBCL_COST_WATCH"])  # {module: [function, ...]}
GROUPS = json.loads(os.environ["FBCL_COST_GROUPS"])  # {group: [top-level package, ...]}
GROUP_OF = {top: group for group, tops in GROUPS.items() for top in tops}

def _wrap(label, fn):
    @functools.wraps(fn)
    def timed(*args, **kwargs):
        t0 = time.time()
        try:
            return fn(*args, **kwargs)
        finally:
            EVENTS["calls"].setdefault(label, []).append([t0, time.time()])
    return timed

class _Watch(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        group = GROUP_OF.get(name.partition(".")[0])
        if name not in WATCH and group is None:
            return None
        sys.meta_path.remove(self)
        try:
            spec = importlib.util.find_spec(name)
        finally:
            sys.meta_path.insert(0, self)
        loader = spec.loader if spec is not None else None
        if loader is None or isinstance(loader, type) or not hasattr(loader, "exec_module"):
            return spec  # a class-level loader (builtins) is shared: leave it alone
        execute = loader.exec_module
        def exec_module(module):
            t0 = time.time()
            try:
                execute(module)
            finally:
                if group is not None:
                    EVENTS["imports"].setdefault(group, []).append([t0, time.time()])
            for fn in WATCH.get(name, ()):
                setattr(module, fn, _wrap(f"{name}.{fn}", getattr(module, fn)))
        loader.exec_module = exec_module
        return spec

sys.meta_path.insert(0, _Watch())

@atexit.register  # registered first, so it runs last: after MLflow's own exit handlers
def _write():
    EVENTS["atexit"] = time.time()
    with open(os.environ["FBCL_COST_EVENTS"], "w") as fh:
        json.dump(EVENTS, fh)

sys.argv = ["fbcl", *sys.argv[1:]]
from fbcl.cli import main
sys.exit(main())
"""

# Libraries whose import time is reported (each with what it imports in turn).
GROUPS = {
    "hydra": ["hydra", "omegaconf"],
    "torch": ["torch", "tensordict", "torchrl"],
    "mlflow": ["mlflow"],
    "matplotlib": ["matplotlib"],
}

COMMANDS: dict[str, dict[str, Any]] = {
    "help": {"args": ["--help"], "watch": {}},
    "layouts": {"args": ["layouts", "list"], "watch": {"fbcl.commands.layouts": ["run"]}},
    "validate": {
        "args": ["validate", "policy=apf", "validation.envs=[v1]", "validation.max_starts=1"],
        "watch": {"fbcl.evaluation.runner": ["evaluate_suite"], "fbcl.evaluation.figures": ["write_figures"]},
    },
    "train": {
        "args": ["train", "experiment=smoke"],
        "watch": {"fbcl.training.collect": ["train_round"]},
    },
}
# The pipeline forms: one stage of the command's job above, fanned out over seeds.
PIPELINES: dict[str, dict[str, Any]] = {
    "pipeline-validate": {
        "command": "validate",
        "overrides": COMMANDS["validate"]["args"][1:],
        "watch": {**COMMANDS["validate"]["watch"], "fbcl.pipeline.runner": ["run_job"]},
    },
    "pipeline-train": {
        "command": "train",
        "overrides": COMMANDS["train"]["args"][1:],
        "watch": {**COMMANDS["train"]["watch"], "fbcl.pipeline.runner": ["run_job"]},
    },
}


def _union(intervals: list[list[float]], within: tuple[float, float] | None = None) -> float:
    """Seconds covered by the intervals (nested imports counted once), optionally clipped."""
    total, end = 0.0, float("-inf")
    for t0, t1 in sorted(intervals):
        if within is not None:
            t0, t1 = max(t0, within[0]), min(t1, within[1])
            if t1 <= t0:
                continue
        if t0 > end:
            total += t1 - t0
            end = t1
        elif t1 > end:
            total += t1 - end
            end = t1
    return total


def run_once(name: str, workdir: Path, store: str) -> dict[str, float]:
    spec = COMMANDS[name]
    events_file = workdir / f"events-{name}.json"
    args = list(spec["args"])
    if name != "help":
        args += [f"logger.tracking_uri={store}", f"hydra.run.dir={workdir}/hydra/{time.time_ns()}"]
    env = {
        **os.environ,
        "FBCL_COST_EVENTS": str(events_file),
        "FBCL_COST_WATCH": json.dumps(spec["watch"]),
        "FBCL_COST_GROUPS": json.dumps(GROUPS),
    }
    env.pop("MLFLOW_TRACKING_URI", None)
    t0 = time.time()
    proc = subprocess.run(
        [sys.executable, "-c", LAUNCHER, *args], cwd=workdir, env=env, capture_output=True, text=True, timeout=600
    )
    wall = time.time() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"fbcl {' '.join(args)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    events = json.loads(events_file.read_text())
    calls, imports = events["calls"], events["imports"]
    row = {"wall_s": wall}
    if name == "train":  # the fixed cost: from the spawn to the first round
        first = calls["fbcl.training.collect.train_round"][0][0]
        row["fixed_s"] = first - t0
        for group, intervals in imports.items():
            row[f"import_{group}_s"] = _union(intervals, (t0, first))
    else:
        if name == "validate":
            episodes = _union(calls["fbcl.evaluation.runner.evaluate_suite"])
            figures = calls["fbcl.evaluation.figures.write_figures"]
            # drawing is work; matplotlib's import inside the first call is not
            drawing = _union(figures) - sum(_union(imports.get("matplotlib", []), (a, b)) for a, b in figures)
            row.update(episodes_s=episodes, drawing_s=drawing, work_s=episodes + drawing)
        else:
            row["work_s"] = sum(_union(v) for v in calls.values())
        row["fixed_s"] = wall - row["work_s"]
        for group, intervals in imports.items():
            row[f"import_{group}_s"] = _union(intervals)
    row["exit_s"] = t0 + wall - events["atexit"]  # the interpreter's shutdown after the last exit handler
    return row


def pipeline_once(name: str, workdir: Path, store: str, jobs: int, first_seed: int) -> list[dict[str, float]]:
    """One ``fbcl pipeline run`` of ``jobs`` jobs (seeds from ``first_seed``); a row per job after the first."""
    spec = PIPELINES[name]
    seeds = list(range(first_seed, first_seed + jobs))
    quoted = ", ".join(json.dumps(o) for o in spec["overrides"])
    pipeline = workdir / f"cost-{first_seed}.yaml"
    pipeline.write_text(
        f"name: cost_{first_seed}\nlauncher: basic\noverrides: [{json.dumps(f'logger.tracking_uri={store}')}]\n"
        f"stages:\n  jobs:\n    command: {spec['command']}\n    overrides: [{quoted}]\n    sweep: {{seed: {seeds}}}\n"
    )
    events_file = workdir / f"events-{name}-{first_seed}.json"
    env = {
        **os.environ,
        "FBCL_COST_EVENTS": str(events_file),
        "FBCL_COST_WATCH": json.dumps(spec["watch"]),
        "FBCL_COST_GROUPS": json.dumps(GROUPS),
    }
    env.pop("MLFLOW_TRACKING_URI", None)
    args = ["pipeline", "run", str(pipeline)]
    proc = subprocess.run(
        [sys.executable, "-c", LAUNCHER, *args], cwd=workdir, env=env, capture_output=True, text=True, timeout=900
    )
    if proc.returncode != 0:
        raise RuntimeError(f"fbcl {' '.join(args)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    calls = json.loads(events_file.read_text())["calls"]
    spans = sorted(calls["fbcl.pipeline.runner.run_job"])
    rows = []
    for (_, before_end), (t0, t1) in zip(spans, spans[1:]):
        if spec["command"] == "train":
            first = min(a for a, _ in calls["fbcl.training.collect.train_round"] if t0 <= a <= t1)
            rows.append({"fixed_s": first - before_end, "job_s": t1 - before_end})
        else:
            episodes = _union(calls["fbcl.evaluation.runner.evaluate_suite"], (t0, t1))
            drawing = _union(calls["fbcl.evaluation.figures.write_figures"], (t0, t1))
            job = t1 - before_end
            rows.append({"fixed_s": job - episodes - drawing, "job_s": job, "work_s": episodes + drawing})
    return rows


def summarize(rows: list[dict[str, float]]) -> dict[str, Any]:
    out: dict[str, Any] = {"runs": len(rows)}
    for key in sorted({k for r in rows for k in r}, key=lambda k: (k != "wall_s", k != "fixed_s", k)):
        values = [r.get(key, 0.0) for r in rows]  # a library a run never imported: 0 s
        out[key] = {"min": round(min(values), 3), "median": round(statistics.median(values), 3)}
    return out


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per command (default 5)")
    every = [*COMMANDS, *PIPELINES]
    parser.add_argument("--commands", default=",".join(every), help=f"comma-separated, of {every}")
    parser.add_argument("--jobs", type=int, default=4, help="jobs per pipeline run (the first is not timed)")
    args = parser.parse_args(argv)
    names = [n for n in args.commands.split(",") if n]
    unknown = sorted(set(names) - set(every))
    if unknown:
        parser.error(f"unknown commands {unknown}; choose from {every}")
    if args.jobs < 2:
        parser.error("--jobs: a pipeline's first job pays the imports and is not timed; give 2 or more")
    result: dict[str, Any] = {"load_average_before": os.getloadavg(), "cores": os.cpu_count(), "commands": {}}
    with tempfile.TemporaryDirectory(prefix="fbcl-cost-") as tmp:
        for name in names:
            workdir = Path(tmp) / name
            workdir.mkdir()
            store = f"sqlite:///{workdir}/m.db"
            if name in PIPELINES:
                pipeline_once(name, workdir, store, 2, 0)  # creates the store; not part of the figures
                rows = []
                for r in range(args.repeats):
                    rows += pipeline_once(name, workdir, store, args.jobs, 1000 * (r + 1))
                result["commands"][name] = {"jobs_per_run": args.jobs, **summarize(rows)}
                continue
            first = run_once(name, workdir, store)  # creates the store; not part of the figures
            rows = [run_once(name, workdir, store) for _ in range(args.repeats)]
            result["commands"][name] = {
                "argv": ["fbcl", *COMMANDS[name]["args"]],
                "first_run_s": round(first["wall_s"], 3),
                **summarize(rows),
            }
    result["load_average_after"] = os.getloadavg()
    sys.stdout.write(json.dumps(result, indent=2) + "\n")
    return result


if __name__ == "__main__":
    main()
