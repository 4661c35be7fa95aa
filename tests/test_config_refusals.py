"""What the config refuses, one test per kind of refusal, one row per case.

A value of the wrong type and a key or option the schema does not know are refused when the config
is composed (``load_config``, as every command composes it). A value out of its range and a
combination of values that cannot run together are refused by ``fbcl train``'s checks
(``check_train_config``) before any simulation or MLflow run starts, with a message that begins by
naming the key and its value, then the rule. The checks of one component alone (the curriculum's
validator, a RobotSpec, a WorldSpec, a layout, a policy, the other commands' inputs) are tested
with that component.
"""

from __future__ import annotations

import math
import re

import pytest
from conftest import smoke_cfg
from hydra.errors import ConfigCompositionException
from omegaconf.errors import ValidationError

from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.training import train
from fbcl.training.checks import check_train_config


# ---------------------------------------------------------------- at compose time
@pytest.mark.parametrize(
    "overrides, message",
    [
        (["curriculum.restart_after=2.5"], "Value '2.5' of type 'float' could not be converted to Integer"),
        (["curriculum.restart_after=five"], "Value 'five' of type 'str' could not be converted to Integer"),
        (["curriculum.n_train=many"], "Value 'many' of type 'str' could not be converted to Integer"),
        (["agent.frame_stack=2.5"], "Value '2.5' of type 'float' could not be converted to Integer"),
        (["agent.frame_stack=three"], "Value 'three' of type 'str' could not be converted to Integer"),
        (["robot.sensor_rays=1.5"], "Value '1.5' of type 'float' could not be converted to Integer"),
        (["robot.sensor_rays=three"], "Value 'three' of type 'str' could not be converted to Integer"),
        (["robot.sensor_rays=true"], "Value 'True' of type 'bool' could not be converted to Integer"),
        (["robot.train_sensor_rays=1.5"], "Value '1.5' of type 'float' could not be converted to Integer"),
        (["robot.train_sensor_rays=three"], "Value 'three' of type 'str' could not be converted to Integer"),
    ],
)
def test_a_value_of_the_wrong_type_is_refused_at_compose(overrides, message):
    key = overrides[-1].split("=")[0]
    with pytest.raises(ConfigCompositionException, match=f"^Error merging override {re.escape(overrides[-1])}$") as err:
        load_config(overrides)
    cause = err.value.__cause__
    assert isinstance(cause, ValidationError)  # the typed schema's
    assert message in str(cause) and f"full_key: {key}\n" in str(cause), str(cause)


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["curriculum.p_sucess=0.9"], "Key 'p_sucess' not in 'CurriculumConfig'"),  # a typo
        # options measured worse and deleted (docs/results.md): the typo-proof schema refuses them
        (["agent.dueling=true"], "Key 'dueling' not in 'AgentConfig'"),
        (["agent.rehearsal_fraction=0.25"], "Key 'rehearsal_fraction' not in 'AgentConfig'"),
        (["agent.eps_spread=3"], "Key 'eps_spread' not in 'AgentConfig'"),
        (["agent.target_update=soft"], "Key 'target_update' not in 'AgentConfig'"),
        # an option of a config group that has no file
        (["policy=foo"], "Could not find 'policy/foo'"),
        (["curriculum=nosuch"], "Could not find 'curriculum/nosuch'"),
    ],
)
def test_an_unknown_key_or_option_is_refused_at_compose(overrides, message):
    with pytest.raises(ConfigCompositionException) as err:
        load_config(overrides)
    text = f"{err.value} {err.value.__cause__}"
    assert message in text, text


# ---------------------------------------------------------------- by fbcl train's checks, before any work
def refused_before_any_work(tmp_path, overrides: list[str]) -> str:
    """The message with which ``check_train_config`` refuses ``experiment=smoke`` plus
    ``overrides``; ``train`` refuses it with the same message before a run is recorded."""
    cfg = smoke_cfg(tmp_path, *overrides)
    with pytest.raises(ConfigError) as checked:
        check_train_config(cfg)
    with pytest.raises(ConfigError) as trained:
        train(cfg)
    assert str(trained.value) == str(checked.value)
    assert not (tmp_path / "mlflow.db").exists()  # no run was started
    return str(checked.value)


@pytest.mark.parametrize(
    "overrides, message",
    [
        # curriculum
        (["curriculum.p_success=1.5"], "curriculum.p_success: 1.5 must be in (0, 1]"),
        (["curriculum.p_success=0"], "curriculum.p_success: 0.0 must be in (0, 1]"),
        (["curriculum.n_train=0"], "curriculum.n_train: 0 must be an integer >= 1"),
        (["curriculum.max_frames=0"], "curriculum.max_frames: 0 must be an integer >= 1"),
        (["curriculum.final_network=middle"], "curriculum.final_network: 'middle'; allowed: ['best', 'last']"),
        (["curriculum.restart_after=0"], "curriculum.restart_after: 0 must be an integer >= 1"),
        (["curriculum.extra_fraction=1.0"], "curriculum.extra_fraction: 1.0 must be in [0, 1)"),
        (["curriculum.extra_fraction=-0.1"], "curriculum.extra_fraction: -0.1 must be in [0, 1)"),
        (
            ["curriculum.extra_fraction=0.25", "curriculum.extra_layouts=[mixed_example,nosuchlayout]"],
            "curriculum.extra_layouts[1]: layout 'nosuchlayout' does not exist",
        ),
        (["curriculum=fixed", "curriculum.layouts=[t1,t9]"], "curriculum.layouts[1]: layout 't9' does not exist"),
        # validation
        (["validation.envs=[]"], "validation.envs: the validation suite is empty"),
        (["validation.envs=[v1,nosuchlayout]"], "validation.envs[1] ('nosuchlayout'): layout 'nosuchlayout' is not in"),
        # agent
        (["agent.frame_stack=0"], "agent.frame_stack: 0 must be an integer >= 1"),
        (["agent.frame_stack=-2"], "agent.frame_stack: -2 must be an integer >= 1"),
        (["agent.batch_size=0"], "agent.batch_size: 0 must be an integer >= 1"),
        (["agent.frames_per_round=-5"], "agent.frames_per_round: -5 must be an integer >= 1"),
        (["agent.n_step=0"], "agent.n_step: 0 must be an integer >= 1"),
        (["agent.lr_anneal_frames=0"], "agent.lr_anneal_frames: 0 must be an integer >= 1"),
        (["agent.eps_final=1.5"], "agent.eps_final: 1.5 must lie in [0, 1]"),
        (["agent.lr_final=0"], "agent.lr_final: 0.0 must lie in (0, agent.lr = 0.001]"),
        (["agent.advantage_learning=1.0"], "agent.advantage_learning: 1.0 must lie in [0, 1) (0 = off)"),
        (["agent.advantage_learning=-0.1"], "agent.advantage_learning: -0.1 must lie in [0, 1) (0 = off)"),
        (["agent.ema_decay=1.0"], "agent.ema_decay: 1.0 must lie in [0, 1) (0 = off)"),
        (["agent.activation=swish"], "agent.activation: 'swish'; allowed: ['elu', 'relu', 'tanh']"),
        (["agent.loss=huber"], "agent.loss: 'huber'; allowed: ['l2', 'smooth_l1']"),
        (["agent.turn_hysteresis=-0.1"], "agent.turn_hysteresis: -0.1 must be a number >= 0 (Q units"),
        (["agent.turn_hysteresis=nan"], "agent.turn_hysteresis: nan must be a number >= 0 (Q units"),
        # robot: each IR sensor a cone of rays, for validation and for the training worlds
        (["robot.sensor_rays=0"], "robot.sensor_rays: 0 must be an integer >= 1 (rays per sensor)"),
        (["robot.sensor_rays=-3"], "robot.sensor_rays: -3 must be an integer >= 1 (rays per sensor)"),
        (["robot.sensor_rays=3", "robot.sensor_aperture=-0.1"], "robot.sensor_aperture: -0.1 must lie in [0, π)"),
        (["robot.sensor_rays=3", "robot.sensor_aperture=3.15"], "robot.sensor_aperture: 3.15 must lie in [0, π)"),
        (
            ["robot.sensor_rays=3", f"robot.sensor_aperture={math.pi}"],
            f"robot.sensor_aperture: {math.pi} must lie in [0, π)",
        ),
        (["robot.sensor_rays=3", "robot.sensor_aperture=nan"], "robot.sensor_aperture: nan must lie in [0, π)"),
        (["robot.train_sensor_rays=0"], "robot.train_sensor_rays: 0 must be an integer >= 1 (rays per sensor)"),
        (
            ["robot.train_sensor_rays=3", "robot.train_sensor_aperture=3.2"],
            "robot.train_sensor_aperture: 3.2 must lie in [0, π)",
        ),
        (
            ["robot.train_sensor_rays=3", "robot.train_sensor_aperture=-0.5"],
            "robot.train_sensor_aperture: -0.5 must lie in [0, π)",
        ),
        # the run itself
        (["logger.train_metrics_every=0"], "logger.train_metrics_every: 0 must be an integer >= 1 (collector batches)"),
        (["torch_threads=-1"], "torch_threads: -1 must be an integer >= 0"),
    ],
)
def test_a_value_out_of_its_range_is_refused_before_any_work(tmp_path, overrides, message):
    refused = refused_before_any_work(tmp_path, overrides)
    assert refused.startswith(message), refused


@pytest.mark.parametrize(
    "overrides, message",
    [
        (
            ["curriculum=fixed", "curriculum.restart_after=2"],
            "curriculum.restart_after: 2 is only for kind=feedback (kind is 'fixed')",
        ),
        (
            ["curriculum.extra_fraction=0.25", "curriculum.extra_layouts=[]"],
            "curriculum.extra_fraction: 0.25 needs layouts to train in: curriculum.extra_layouts is empty",
        ),
        (
            ["curriculum.extra_fraction=0.25", "curriculum.extra_layouts=[V4]"],
            "curriculum.extra_layouts[0]: 'V4' is a validation layout (validation.envs: ['v1', 'v4'])",
        ),
        (  # 0.05 of 8 robots is 0 robots for two layouts
            ["curriculum.extra_fraction=0.05", "curriculum.extra_layouts=[mixed_example,warehouse_vertical]"],
            "curriculum.extra_fraction: 0.05 of agent.num_robots=8 is 0 robots for 2 extra layout(s); "
            "each needs at least one",
        ),
        (["agent.lr_final=0.01"], "agent.lr_final: 0.01 must lie in (0, agent.lr = 0.001]"),
        (["agent.frames_per_batch=100"], "agent.frames_per_batch: 100 must be a multiple of agent.num_robots (8)"),
    ],
)
def test_values_that_cannot_run_together_are_refused_before_any_work(tmp_path, overrides, message):
    refused = refused_before_any_work(tmp_path, overrides)
    assert refused.startswith(message), refused
