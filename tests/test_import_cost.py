"""Guards of a command's fixed cost: what the light paths must not import (the seconds themselves are
figures of benchmarks/command_cost.py, never a test). Each path runs in one fresh interpreter that
reports the heavy libraries in sys.modules after it."""

from __future__ import annotations

import gc
import json
import os
import subprocess
import sys

import pytest

# seconds each to import on the development machine: torchrl 3.7 (torch and tensordict with it),
# mlflow 2.0 (SQLAlchemy and pandas with it); matplotlib 0.3, scipy 0.1 (PyBullet's 10 ms are not heavy)
HEAVY = ("torch", "torchrl", "tensordict", "mlflow", "sqlalchemy", "pandas", "matplotlib", "scipy")

_PROBE = r"""
import contextlib, io, json, sys

HEAVY = json.loads(sys.argv[1])
seen = {}

def note(step):
    seen[step] = sorted(name for name in HEAVY if name in sys.modules)

quiet = contextlib.redirect_stdout(io.StringIO())
with quiet:
    from fbcl.cli import main

    main(["--help"])
note("help")
import fbcl.commands.bench, fbcl.commands.layouts, fbcl.commands.rollout, fbcl.commands.train
import fbcl.commands.validate
note("command modules")
from fbcl.commands import layouts
from fbcl.config.loader import load_config

with contextlib.redirect_stdout(io.StringIO()):
    layouts.run(load_config([]), "list")
note("layouts list")
from fbcl.commands.validate import run_validation

run_validation(load_config(["policy=apf", "validation.envs=[v1]", "validation.max_starts=1"]))
note("apf validation")
print(json.dumps(seen))
"""


@pytest.fixture(scope="module")
def loaded() -> dict[str, list[str]]:
    result = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(HEAVY)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )
    assert result.returncode == 0, result.stderr[-4000:]
    return json.loads(result.stdout.strip().splitlines()[-1])


def test_help_loads_no_heavy_library(loaded):
    assert loaded["help"] == []


def test_command_modules_import_light(loaded):
    # `fbcl --help` imports every command module for its summary: each defers its heavy imports
    assert loaded["command modules"] == []


def test_layouts_list_loads_no_heavy_library(loaded):
    assert loaded["layouts list"] == []


def test_apf_validation_loads_neither_torch_nor_mlflow(loaded):
    # no TorchRL for a policy without a network, no MLflow before a run starts, no figures unasked
    assert loaded["apf validation"] == []


def test_main_with_argv_leaves_the_garbage_collector_alone(capsys):
    from fbcl.cli import main

    frozen = gc.get_freeze_count()
    main(["--help"])  # a caller's process goes on: only the console script freezes before exiting
    assert "commands:" in capsys.readouterr().out
    assert gc.get_freeze_count() == frozen
