"""``fbcl validate``: the command end to end once, and bad input caught before any simulation (an
unknown policy=...: tests/test_config_refusals.py)."""

from __future__ import annotations

import json

import pytest

from fbcl.agents.policy import ConstantPolicy
from fbcl.commands import validate
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError

MINI = """\
name: MINI
obstacles:
  - {type: circle, x: 0.6, y: 0.6, radius: 0.05}
  - {type: rectangle, x: 1.4, y: 1.3, width: 0.1, height: 0.3, yaw: 0.4}
"""


@pytest.fixture
def mini_file(tmp_path):
    path = tmp_path / "layouts" / "mini.yaml"
    path.parent.mkdir()
    path.write_text(MINI)
    return path


def test_validate_cli_writes_the_json_contract(tmp_path, mini_file, fbcl_cli):
    out = tmp_path / "val.json"
    proc = fbcl_cli(
        "validate",
        "policy=apf",
        "validation.max_starts=8",
        f"validation.envs=[t1,{mini_file}]",
        f"out={out}",
        f"hydra.run.dir={tmp_path / 'run'}",
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "success_rate" in proc.stdout and "MINI" in proc.stdout
    payload = json.loads(out.read_text())
    assert payload["policy"] == "apf" and payload["wall_s"] > 0
    assert [e["name"] for e in payload["envs"]] == ["T1", "MINI"]
    for env in payload["envs"]:
        assert set(env) >= {"name", "episodes", "success", "collision", "timeout", "immobile", "success_rate"}
        assert env["episodes"] == 8
        assert env["success"] + env["collision"] + env["timeout"] + env["immobile"] == 8
    assert payload["envs"][0]["success"] == 8  # APF in the empty arena


def _no_simulation(monkeypatch):
    def boom(*args, **kwargs):
        raise AssertionError("simulation started before the config was checked")

    monkeypatch.setattr(validate, "evaluate_suite", boom)


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["policy=checkpoint"], r"policy\.path: policy=checkpoint needs a checkpoint"),
        (
            ["policy=checkpoint", "policy.path=/nonexistent/final.pt"],
            r"policy\.path: '/nonexistent/final\.pt' is not a file",
        ),
        (["policy.kind=foo"], r"policy\.kind: 'foo' is not a policy kind; allowed: \['apf', 'checkpoint', 'random'\]"),
        (["out=results.csv"], r"out: 'results\.csv' must end in \.json"),
        (["validation.max_steps=0"], r"validation\.max_steps"),
        (["policy=apf", "policy.apf.influence_distance=-1"], r"policy\.apf\.influence_distance"),
    ],
)
def test_bad_input_fails_before_any_simulation(monkeypatch, overrides, message):
    _no_simulation(monkeypatch)
    with pytest.raises(ConfigError, match=message):
        validate.run(load_config(overrides))


def test_unknown_layout_is_named_before_the_policy_loads(monkeypatch):
    _no_simulation(monkeypatch)
    with pytest.raises(ConfigError, match="nosuch"):
        validate.run(load_config(["validation.envs=[t1,nosuch]"]))


def test_checkpoint_policy_goes_through_load_greedy_policy(monkeypatch, tmp_path, capsys):
    ckpt = tmp_path / "final.pt"
    ckpt.write_bytes(b"not really a checkpoint")
    calls = []

    def load_greedy_policy(path_or_uri: str, obs_dim: int, n_actions: int, device: str = "cpu", cfg=None, **_):
        calls.append((path_or_uri, device, n_actions))
        return ConstantPolicy(3, name="fake-dqn")

    monkeypatch.setattr("fbcl.agents.dqn.checkpoint.load_greedy_policy", load_greedy_policy)
    out_dir = tmp_path / "res"
    payload = validate.run(
        load_config(
            [
                "policy=checkpoint",
                f"policy.path={ckpt}",
                "validation.envs=[t1]",
                "validation.max_starts=4",
                "validation.max_steps=10",
                f"out={out_dir}/",
            ]
        )
    )
    assert calls == [(str(ckpt), "cpu", 6)]  # the configured robot's six actions
    assert payload["policy"] == "fake-dqn" and payload["envs"][0]["timeout"] == 4
    assert json.loads((out_dir / "validation.json").read_text())["envs"][0]["episodes"] == 4
    assert sorted(p.name for p in out_dir.glob("*.png")) == ["failure_T1.png", "trajectories.png"]
    assert "fake-dqn" in capsys.readouterr().out
