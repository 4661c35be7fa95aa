"""Everything a training run could fail on from its config, checked before any simulation or MLflow
run starts; the checked, typed pieces the run is built from."""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import DictConfig, OmegaConf

from fbcl.config.agent import AgentConfig, check_agent_config
from fbcl.config.curriculum import CurriculumConfig
from fbcl.config.validation import suite_envs
from fbcl.curriculum import validate_curriculum_config
from fbcl.errors import ConfigError
from fbcl.evaluation.held_out import HeldOutPart, check_held_out, load_test_suite
from fbcl.layouts.model import Layout
from fbcl.layouts.resolve import arena_params, layout_from_config
from fbcl.layouts.suite import available_layouts, load_suite, resolve_layout_ref
from fbcl.runtime import check_torch_threads
from fbcl.training.worlds import check_extra_layouts
from fbcl.world.robot import RobotSpec, WorldSpec, training_robot


@dataclass
class TrainSetup:
    """A checked training config: typed where the run reads it, and the layouts it loaded."""

    agent: AgentConfig
    curriculum: CurriculumConfig
    robot: RobotSpec  # the robot as validation and the final pass read it
    train_robot: RobotSpec  # the robot as the training worlds simulate it (robot.train_sensor_*)
    world: WorldSpec
    suite: list[Layout]  # the validation layouts, in order
    extra_layouts: list[Layout]  # curriculum.extra_layouts when extra_fraction > 0, else []
    test: list[HeldOutPart]  # the held-out test suite's parts (cfg.test), [] for test=none
    train_metrics_every: int  # collector batches per train/ metrics write


def check_train_config(cfg: DictConfig) -> TrainSetup:
    """Every error a run could hit from its config, raised before any simulation or run starts."""
    agent = OmegaConf.to_object(cfg.agent)
    assert isinstance(agent, AgentConfig)
    check_agent_config(agent)
    robot = RobotSpec.from_config(cfg.robot)
    train_robot = training_robot(robot, cfg.robot)
    world = WorldSpec.from_config(cfg.world)
    envs = suite_envs(cfg.validation)
    suite = load_suite(cfg.validation, **arena_params(cfg))
    curriculum = validate_curriculum_config(cfg.curriculum, envs, known_layouts=set(available_layouts()))
    trained: dict[str, Layout] = {}  # every layout the config names to train in, by its key
    if curriculum.kind == "single" and not curriculum.layouts:
        trained["obstacles"] = layout_from_config(cfg.obstacles, **arena_params(cfg))  # it must load and pass
    refs = list(curriculum.extra_layouts)
    extra = [resolve_layout_ref(ref, **arena_params(cfg)) for ref in refs]  # checked whenever listed
    check_extra_layouts(curriculum, refs, extra, suite, agent.num_robots)
    trained.update({f"curriculum.extra_layouts[{i}]": layout for i, layout in enumerate(extra)})
    if curriculum.kind == "feedback":
        trained["curriculum.initial"] = resolve_layout_ref(curriculum.initial, **arena_params(cfg))
    else:
        for i, ref in enumerate(curriculum.layouts):
            trained[f"curriculum.layouts[{i}]"] = resolve_layout_ref(ref, **arena_params(cfg))
    test = load_test_suite(cfg)
    check_held_out(test, trained, suite, cfg)
    check_torch_threads(cfg.torch_threads)
    every = cfg.logger.train_metrics_every
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ConfigError(f"logger.train_metrics_every: {every!r} must be an integer >= 1 (collector batches)")
    return TrainSetup(
        agent=agent,
        curriculum=curriculum,
        robot=robot,
        train_robot=train_robot,
        world=world,
        suite=suite,
        extra_layouts=extra if curriculum.extra_fraction > 0 else [],
        test=test,
        train_metrics_every=every,
    )
