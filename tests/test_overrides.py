"""A command refuses a command-line override it would not read (fbcl.commands.overrides)."""

from __future__ import annotations

import re
import sqlite3

import pytest

from fbcl.commands import bench, layouts, rollout, train, validate
from fbcl.commands.overrides import Reads, check_overrides, check_sweep, sweep_jobs, unread_overrides
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError

TRAIN_MESSAGE = (
    "obstacles.file: fbcl train with curriculum.kind=feedback starts from curriculum.initial and "
    "never reads obstacles; set curriculum.initial=/no/such.yaml, or use curriculum=single"
)
VALIDATE_MESSAGE = (
    "obstacles.file: fbcl validate plays the suite in validation.envs and never reads obstacles; "
    "set 'validation.envs=[/no/such.yaml]' (or add it to the list)"
)
MODULES = {"train": train, "validate": validate, "rollout": rollout, "layouts": layouts, "bench": bench}


def unread(command: str, overrides: list[str], verb: str | None = None) -> list[str]:
    """The checker as the CLI calls it, on the config those overrides compose."""
    module = MODULES[command]
    return unread_overrides(
        overrides, module.reads(load_config(overrides), verb), f"{command} {verb}" if verb else command
    )


# ------------------------------------------------------------------------------ the plain checker
def test_the_two_examples_name_the_key_why_and_what_instead():
    assert unread("train", ["experiment=smoke", "obstacles.file=/no/such.yaml"]) == [TRAIN_MESSAGE]
    assert unread("validate", ["policy=apf", "validation.envs=[v1]", "obstacles.file=/no/such.yaml"]) == [
        VALIDATE_MESSAGE
    ]
    with pytest.raises(ConfigError, match=r"^obstacles\.file: fbcl train with curriculum\.kind=feedback"):
        check_overrides(["obstacles.file=/no/such.yaml"], train.reads(load_config([]), None), "train")


@pytest.mark.parametrize(
    "command, verb, overrides",
    [
        (
            "train",
            None,
            [
                "experiment=smoke",
                "seed=3",
                "out=r.json",
                "logger.enabled=false",
                "torch_threads=1",
                "device=cpu",
                "hydra.run.dir=h",
                "resume=true",
                "curriculum.p_success=0.9",
                "agent.lr=0.01",
                "validation=paper",
                "world.max_steps=20",
                "mutation=paper",
            ],
        ),
        ("train", None, ["curriculum=single", "obstacles=t2"]),  # the run's obstacles: read
        ("train", None, ["curriculum=single", "obstacles.file=/data/my.yaml"]),
        ("train", None, ["experiment=paper"]),  # a preset sets curriculum, policy-free keys and more itself
        (
            "validate",
            None,
            [
                "experiment=smoke",
                "policy=checkpoint",
                "policy.path=x.pt",
                "validation.envs=[v1]",
                "validation.max_starts=4",
            ],
        ),
        ("validate", None, ["policy=random", "policy.seed=3", "robot=epuck"]),
        ("rollout", None, ["policy=apf", "obstacles=v3", "rollout.start=[0.5,1.0,0.0]", "rollout.max_steps=3"]),
        ("rollout", None, ["rollout.start=[0.5,1.0,0.0]", "rollout.actions=[FF]", "obstacles=v1"]),
        ("layouts", "check", ["obstacles.file=x.yaml", "validation.starts.per_side=10", "world.size=[2,2]"]),
        ("layouts", "check", ["validation.envs=[v1]"]),
        ("layouts", "mutate", ["obstacles=v1", "mutation=paper", "seed=3", "out=t.yaml"]),
        ("layouts", "gallery", ["validation=paper", "out=pics/"]),
        ("bench", "env", ["bench.robots=[1,4]", "bench.obstacles=v2", "torch_threads=1"]),
    ],
)
def test_overrides_a_command_reads_are_accepted(command, verb, overrides):
    assert unread(command, overrides, verb) == []


@pytest.mark.parametrize(
    "command, verb, overrides, message",
    [
        ("train", None, ["policy=checkpoint"], r"^policy: fbcl train trains a DQN and never reads policy"),
        ("train", None, ["rollout.start=[0.5,1.0,0.0]"], r"^rollout\.start: fbcl train never reads rollout"),
        ("train", None, ["bench.steps=3"], r"^bench\.steps: .*use fbcl bench env"),
        (
            "train",
            None,
            ["curriculum=fixed", "obstacles=t3"],
            r"^obstacles: fbcl train with curriculum\.kind=fixed .*'curriculum\.layouts=\[t3\]'",
        ),
        (
            "train",
            None,
            ["curriculum=single", "curriculum.layouts=[t2]", "obstacles=t3"],
            r"^obstacles: .*curriculum\.layouts=\['t2'\] trains in that layout .*curriculum\.layouts=\[\] to train",
        ),
        (
            "train",
            None,
            ["curriculum=fixed", "mutation.sigma_x=0.2"],
            r"^mutation\.sigma_x: fbcl train with curriculum\.kind=fixed .*never mutates",
        ),
        ("validate", None, ["agent.lr=0.1"], r"^agent\.lr: fbcl validate .*never reads agent.*policy=checkpoint"),
        ("validate", None, ["curriculum.p_success=0.5"], r"^curriculum\.p_success: .*validation\.p_success"),
        ("validate", None, ["curriculum=single"], r"^curriculum: fbcl validate .*never reads curriculum"),
        ("validate", None, ["obstacles=v3"], r"^obstacles: .*'validation\.envs=\[v3\]'"),
        (
            "validate",
            None,
            ["policy.path=final.pt"],
            r"^policy\.path: fbcl validate with policy=apf never reads policy\.path .*add policy=checkpoint",
        ),
        (
            "rollout",
            None,
            ["rollout.actions=[FF]", "policy=checkpoint"],
            r"^policy: fbcl rollout with rollout\.actions plays those actions",
        ),
        ("rollout", None, ["rollout.actions=[FF]", "rollout.max_steps=3"], r"^rollout\.max_steps: "),
        ("rollout", None, ["validation.max_starts=3"], r"^validation\.max_starts: .*rollout\.start"),
        ("layouts", "check", ["obstacles=v3"], r"^obstacles: fbcl layouts check without obstacles\.file .*=PATH"),
        ("layouts", "check", ["obstacles.file=x.yaml", "validation.envs=[v1]"], r"^validation\.envs: "),
        ("layouts", "list", ["world.size=[3,3]"], r"^world\.size: fbcl layouts list"),
        ("layouts", "gallery", ["obstacles=v3"], r"^obstacles: fbcl layouts gallery draws T1-T4"),
        ("layouts", "export", ["validation.envs=[v1]"], r"^validation\.envs: fbcl layouts export works on"),
        ("bench", "env", ["obstacles=v2"], r"^obstacles: fbcl bench env .*set bench\.obstacles=v2$"),
    ],
)
def test_unread_overrides_are_named_with_why_and_instead(command, verb, overrides, message):
    problems = unread(command, overrides, verb)
    assert len(problems) == 1, problems
    assert re.search(message, problems[0]), problems[0]


def test_add_delete_and_package_forms_are_checked_by_their_key():
    reads = train.reads(load_config([]), None)
    problems = unread_overrides(
        ["+rollout.extra=1", "~policy", "++bench.steps=2", "+seed=1", "~out", "obstacles@validation=v3"], reads, "train"
    )
    assert [p.split(":", 1)[0] for p in problems] == ["rollout.extra", "policy", "bench.steps"]


def test_a_group_choice_is_read_when_part_of_its_node_is():
    reads = Reads(frozenset({"validation.starts"}))
    assert reads.reads("validation") and reads.reads("validation.starts.per_side")
    assert not reads.reads("validation.envs") and not reads.reads("validations")
    assert reads.reads("seed") and reads.reads("hydra/launcher") and reads.reads("logger.enabled")


def test_the_fallback_message_lists_what_the_command_reads():
    (problem,) = unread_overrides(["agent.lr=1"], Reads(frozenset({"world"})), "bench env")
    assert problem.startswith(
        "agent.lr: fbcl bench env never reads agent (fbcl train's DQN); drop it (fbcl bench env reads world, and "
    )


# ------------------------------------------------------------------------------------------ sweeps
def test_sweep_jobs_expand_like_the_basic_sweeper():
    assert sweep_jobs(["seed=0,1", "obstacles.file=a.yaml"]) == [
        ["seed=0", "obstacles.file=a.yaml"],
        ["seed=1", "obstacles.file=a.yaml"],
    ]
    assert sweep_jobs(["hydra/sweeper=other", "seed=0,1"]) is None


def test_a_sweep_is_checked_job_by_job_before_any_runs():
    def reads_of(cfg):
        return train.reads(cfg, None)

    check_sweep(
        ["experiment=smoke", "seed=0,1", "curriculum=feedback,single", "mutation=paper"],
        lambda cfg: Reads(frozenset({"mutation", "curriculum"})),
        "train",
    )
    # obstacles is read by the curriculum=single job only: the feedback job refuses it
    with pytest.raises(ConfigError, match=r"^obstacles: fbcl train with curriculum\.kind=feedback"):
        check_sweep(["curriculum=single,feedback", "obstacles=t2"], reads_of, "train")
    check_sweep(["curriculum=single", "obstacles=t2,t3", "seed=0,1"], reads_of, "train")


# ---------------------------------------------------------------------------- the real command line
def _runs_recorded(cwd) -> int:
    """Runs in the store the CLI uses without MLFLOW_TRACKING_URI (outputs/mlflow.db under cwd)."""
    db = cwd / "outputs" / "mlflow.db"
    if not db.exists():
        return 0
    with sqlite3.connect(db) as con:
        return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]


def test_cli_train_refuses_obstacles_under_feedback(tmp_path, fbcl_cli):
    result = fbcl_cli("train", "experiment=smoke", "obstacles.file=/no/such.yaml", cwd=tmp_path)
    assert result.returncode == 2, result.stderr[-2000:]
    assert f"fbcl train: error: {TRAIN_MESSAGE}\n" in result.stderr
    assert _runs_recorded(tmp_path) == 0


def test_cli_validate_refuses_obstacles(tmp_path, fbcl_cli):
    result = fbcl_cli("validate", "policy=apf", "validation.envs=[v1]", "obstacles.file=/no/such.yaml", cwd=tmp_path)
    assert result.returncode == 2, result.stderr[-2000:]
    assert f"fbcl validate: error: {VALIDATE_MESSAGE}\n" in result.stderr
    assert _runs_recorded(tmp_path) == 0


def test_cli_sweep_over_an_unread_key_fails_before_any_job(tmp_path, fbcl_cli):
    result = fbcl_cli(
        "train", "-m", "experiment=smoke", "seed=0,1", "obstacles.file=/no/a.yaml,/no/b.yaml", cwd=tmp_path
    )
    assert result.returncode == 2, result.stderr[-2000:]
    assert "fbcl train: error: obstacles.file: fbcl train with curriculum.kind=feedback" in result.stderr
    assert "curriculum.initial=/no/a.yaml" in result.stderr
    assert not (tmp_path / "outputs" / "multirun").exists()  # no job started
    assert _runs_recorded(tmp_path) == 0


def test_cli_accepts_a_read_override_beside_a_preset(tmp_path, fbcl_cli):
    out = tmp_path / "v3.yaml"
    result = fbcl_cli("layouts", "export", "experiment=smoke", "obstacles=v3", f"out={out}", cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    assert out.is_file() and "V3" in result.stdout
