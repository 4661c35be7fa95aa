"""fbcl installed from a built wheel, used from a study's own folder outside the checkout: the wheel
ships conf/, and the study's own configs (a preset, a layout) extend fbcl's through Hydra's search
path (``--config-dir DIR`` or ``hydra.searchpath=[file://DIR]``)."""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import mlflow
import pytest
from conftest import REPO

pytestmark = pytest.mark.slow

PRESET = """\
# @package _global_
defaults:
  - smoke
curriculum:
  max_rounds: 1
validation:
  envs: [my_room, v1]
"""
LAYOUT = """\
name: MY_ROOM
obstacles:
- {type: circle, x: 0.5, y: 0.5, radius: 0.05}
- {type: rectangle, x: 1.5, y: 0.6, width: 0.2, height: 0.05, yaw: 0.3}
"""


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """A venv whose fbcl is the wheel built from this checkout; the other packages are this venv's."""
    root = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(root), str(REPO)],
        check=True,
        cwd=root,
    )
    (wheel,) = root.glob("fbcl-*.whl")
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    site = next((venv / "lib").glob("python*/site-packages"))
    # this venv's packages (torch, mlflow, ...) but not its editable fbcl: a path line's own .pth
    # files are not processed, so the editable finder stays out
    (site / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True)
    return venv


def _fbcl(venv: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("MLFLOW_TRACKING_URI", "FBCL_CONF_DIR", "PYTHONPATH")}
    return subprocess.run(
        [str(venv / "bin" / "fbcl"), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600
    )


def test_the_wheel_ships_conf_and_a_study_folder_extends_it(installed, tmp_path):
    study = tmp_path / "study"
    (study / "conf" / "experiment").mkdir(parents=True)
    (study / "conf" / "obstacles").mkdir()
    (study / "conf" / "experiment" / "mine.yaml").write_text(PRESET)
    (study / "conf" / "obstacles" / "my_room.yaml").write_text(LAYOUT)

    # the package's own conf/, not the checkout's
    where = subprocess.run(
        [str(installed / "bin" / "python"), "-c", "from fbcl.config.loader import conf_dir; print(conf_dir())"],
        cwd=study,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    assert "site-packages" in where and not where.startswith(str(REPO))

    done = _fbcl(installed, study, "train", "--config-dir", str(study / "conf"), "experiment=mine", "test=none")
    assert done.returncode == 0, done.stderr[-3000:]
    client = mlflow.MlflowClient(f"sqlite:///{study}/outputs/mlflow.db")
    (run,) = client.search_runs([e.experiment_id for e in client.search_experiments()])
    assert run.info.status == "FINISHED"
    assert {"final/MY_ROOM/success_rate", "final/V1/success_rate"} <= set(run.data.metrics)

    # the same through hydra.searchpath, relative to the study folder: the same config hash
    dry = _fbcl(installed, study, "train", "hydra.searchpath=[file://conf]", "experiment=mine", "--cfg", "job")
    assert dry.returncode == 0, dry.stderr[-3000:]
    assert "my_room" in dry.stdout

    # a study's layout may not take the name of one of fbcl's
    (study / "conf" / "obstacles" / "v1.yaml").write_text(LAYOUT.replace("MY_ROOM", "V1"))
    refused = _fbcl(installed, study, "validate", "--config-dir", str(study / "conf"), "experiment=mine", "policy=apf")
    assert refused.returncode == 2
    assert "layout V1:" in refused.stderr and "both define it" in refused.stderr


def test_a_layout_list_names_the_study_s_layouts_too(installed, tmp_path):
    (tmp_path / "conf" / "obstacles").mkdir(parents=True)
    (tmp_path / "conf" / "obstacles" / "my_room.yaml").write_text(LAYOUT)
    listed = _fbcl(installed, tmp_path, "layouts", "list", "--config-dir", str(tmp_path / "conf"))
    assert listed.returncode == 0, listed.stderr[-3000:]
    assert "MY_ROOM" in listed.stdout and "V9" in listed.stdout
