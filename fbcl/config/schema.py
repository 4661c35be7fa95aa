"""The top-level config schema, registered as ``fbcl_schema`` (first in conf/config.yaml's defaults)."""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass, field
from typing import Any, cast

from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from fbcl.config.agent import AgentConfig
from fbcl.config.commands import BenchConfig, RolloutConfig
from fbcl.config.curriculum import CurriculumConfig
from fbcl.config.held_out import HeldOutSuiteConfig
from fbcl.config.mutation import MutationConfig
from fbcl.config.obstacles import ObstaclesConfig
from fbcl.config.policy import PolicyConfig
from fbcl.config.report import ReportConfig
from fbcl.config.robot import RobotConfig
from fbcl.config.tracking import LoggerConfig
from fbcl.config.validation import ValidationConfig
from fbcl.config.world import WorldConfig


@dataclass
class FbclConfig:
    # The suite `fbcl validate` plays: "validation" (validation.envs, the curriculum's feedback) or
    # "test" (the held-out test suite, cfg.test)
    suite: str = "validation"
    seed: int = 0  # run seed: training, exploration, random starts (never a layout's own seed)
    out: str | None = None  # result file written by the command (JSON for numbers, PNG pictures)
    resume: bool = False  # continue the unfinished run with the same config hash
    device: str = "cpu"  # torch device
    torch_threads: int = 2  # torch.set_num_threads
    robot: RobotConfig = field(default_factory=RobotConfig)
    world: WorldConfig = field(default_factory=WorldConfig)
    obstacles: ObstaclesConfig = field(default_factory=ObstaclesConfig)
    rollout: RolloutConfig = field(default_factory=RolloutConfig)
    bench: BenchConfig = field(default_factory=BenchConfig)
    mutation: MutationConfig = field(default_factory=MutationConfig)
    validation: ValidationConfig = field(default_factory=ValidationConfig)
    # the held-out test suite (conf/test/): played by every training run's final network; no parts = off
    test: HeldOutSuiteConfig = field(default_factory=HeldOutSuiteConfig)
    agent: AgentConfig = field(default_factory=AgentConfig)
    curriculum: CurriculumConfig = field(default_factory=CurriculumConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    # fbcl report's settings (conf/report/<kind>.yaml, chosen with report=KIND); None unless chosen,
    # so it is absent from every other command's config and config hash.
    report: ReportConfig | None = None
    experiment: Any = None  # the chosen conf/experiment preset (its values land at the top level)


# The resume hash (fbcl.tracking.params.hash_of) covers the values that differ from this schema's
# defaults and this version: bump it when a default changes meaning, so that no run made under the
# old meaning is resumed under the new one.
SCHEMA_VERSION = 1


def register_configs() -> None:
    ConfigStore.instance().store(name="fbcl_schema", node=FbclConfig)


def schema_defaults() -> dict[str, Any]:
    """The typed schema's defaults as a plain resolved container (what a config is hashed against)."""
    return copy.deepcopy(_schema_defaults(FbclConfig))  # a fresh copy: callers may change theirs


@functools.cache
def _schema_defaults(schema: type) -> dict[str, Any]:
    # once per schema and process: the structured config takes 35 ms, and every tracked job hashes against it
    out = OmegaConf.to_container(OmegaConf.structured(schema), resolve=True)
    assert isinstance(out, dict)
    return cast(dict[str, Any], out)  # omegaconf types keys as DictKeyType; a structured config's are str
