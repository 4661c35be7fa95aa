"""The console script: dispatch, help, bad commands, and the bench contract."""

from __future__ import annotations

import json


def test_usage_lists_commands(tmp_path, fbcl_cli):
    result = fbcl_cli("--help", cwd=tmp_path)
    assert result.returncode == 0
    for command in ("train", "validate", "rollout", "layouts", "bench"):
        assert f"  {command}" in result.stdout
    assert "unavailable" not in result.stdout


def test_unknown_command_and_verb(tmp_path, fbcl_cli):
    result = fbcl_cli("trian", cwd=tmp_path)
    assert result.returncode == 2 and "unknown command 'trian'" in result.stderr
    result = fbcl_cli("layouts", "lst", cwd=tmp_path)
    assert result.returncode == 2 and "unknown verb 'lst'" in result.stderr and "list" in result.stderr


def test_cfg_job_prints_the_composed_config(tmp_path, fbcl_cli):
    result = fbcl_cli("train", "--cfg", "job", "curriculum.p_success=0.95", cwd=tmp_path)
    assert result.returncode == 0
    assert "p_success: 0.95" in result.stdout


def test_typo_in_override_fails_at_compose(tmp_path, fbcl_cli):
    result = fbcl_cli("train", "curriculum.p_sucess=0.95", f"hydra.run.dir={tmp_path}/h", cwd=tmp_path)
    assert result.returncode != 0 and "p_sucess" in result.stderr


def test_bench_env_writes_the_contract(tmp_path, fbcl_cli):
    out = tmp_path / "bench.json"
    result = fbcl_cli(
        "bench",
        "env",
        "bench.robots=[1,4]",
        "bench.steps=5",
        "bench.repeats=1",
        "robot.train_sensor_rays=3",  # bench env times the training worlds' sensor
        "robot.train_sensor_aperture=0.5",
        f"out={out}",
        f"hydra.run.dir={tmp_path}/h",
        cwd=tmp_path,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    payload = json.loads(out.read_text())
    assert [r["robots"] for r in payload["results"]] == [1, 4]
    assert payload["sensor"] == {"rays": 3, "aperture": 0.5}
    for row in payload["results"]:
        assert row["robot_steps_per_s"] > 0 and row["floor_robot_steps_per_s"] > 0
        assert row["rays_per_step"] == row["robots"] * 8 * 3  # every sensor's cone of 3 rays
    assert "robot_steps/s" in result.stdout and "rays/step" in result.stdout


def test_bad_out_suffix_is_refused_before_work(tmp_path, fbcl_cli):
    result = fbcl_cli("bench", "env", f"out={tmp_path}/bench.txt", f"hydra.run.dir={tmp_path}/h", cwd=tmp_path)
    assert result.returncode == 2 and "out:" in result.stderr and ".json" in result.stderr
