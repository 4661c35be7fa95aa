"""The held-out test suite (``cfg.test``, conf/test/): layouts, starts and noise the curriculum never
sees, played after the final pass.

A suite is a list of parts; each part plays its layouts under its own start protocol (heading seed,
start square) and noise, exactly as validation plays a suite (:func:`fbcl.evaluation.runner.
evaluate_suite`, every layout, no stop at a failure). A layout's result is named with the part's
suffix (V1 with ``_FRESH`` is ``V1_FRESH``), so one metric key ``test/<ENV>/...`` per entry.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from dataclasses import dataclass
from typing import Any

from omegaconf import DictConfig, OmegaConf, open_dict

from fbcl.agents.policy import Policy
from fbcl.errors import ConfigError
from fbcl.evaluation.results import SuiteResult
from fbcl.layouts.model import Layout, LayoutError


@dataclass(frozen=True)
class HeldOutPart:
    """One part of the test suite: its name, the config validation plays it with, its layouts."""

    name: str
    suffix: str
    cfg: DictConfig  # the run's config with this part's layouts, start protocol and noise
    layouts: tuple[Layout, ...]

    def entry(self, layout: Layout) -> str:
        return f"{layout.name}{self.suffix}"


def part_config(cfg: DictConfig, index: int) -> DictConfig:
    """The run's config as validation reads it, with ``test.parts[index]`` in place of the
    validation suite's layouts, starts and seed, and of the world's noise."""
    test, part = cfg.test, cfg.test.parts[index]
    derived = copy.deepcopy(cfg)
    with open_dict(derived):
        derived.validation.name = f"{test.name}/{part.name}"
        derived.validation.envs = list(part.envs)
        derived.validation.seed = part.seed
        derived.validation.starts = part.starts
        derived.validation.max_starts = test.max_starts
        derived.validation.max_steps = test.max_steps
        derived.world.noise = part.noise
    return derived


def load_test_suite(cfg: DictConfig, check: bool = True) -> list[HeldOutPart]:
    """Every part with its layouts resolved and checked, before any work; [] for ``test=none``.

    Refused: a part without layouts or name, and two entries with the same metric name.
    """
    from fbcl.layouts.resolve import arena_params
    from fbcl.layouts.suite import load_suite

    parts: list[HeldOutPart] = []
    seen: dict[str, str] = {}
    for i, part in enumerate(cfg.test.parts):
        key = f"test.parts[{i}]"
        if not str(part.name) or part.name == "???":
            raise ConfigError(f"{key}.name: every part of the test suite needs a name (e.g. unseen)")
        if not part.envs:
            raise ConfigError(f"{key}.envs: part {part.name!r} has no layouts; give conf/obstacles names or files")
        derived = part_config(cfg, i)
        try:
            layouts = load_suite(derived.validation, check=check, **arena_params(derived))
        except LayoutError as exc:
            raise ConfigError(f"{key} ({part.name}): {str(exc).replace('validation.envs', 'envs')}") from None
        tp = HeldOutPart(name=str(part.name), suffix=str(part.suffix), cfg=derived, layouts=tuple(layouts))
        for layout in layouts:
            entry = tp.entry(layout)
            if entry.upper() in seen:
                raise ConfigError(
                    f"{key}.suffix: entry {entry} of part {part.name!r} is also an entry of part "
                    f"{seen[entry.upper()]!r}; give the parts different suffixes (its metric key)"
                )
            seen[entry.upper()] = str(part.name)
        parts.append(tp)
    return parts


def check_held_out(parts: list[HeldOutPart], trained: dict[str, Layout], validation: list[Layout], cfg: Any) -> None:
    """A test entry is held out: no training layout (``trained``: what the config names to train
    in, by reference) is a test layout, and no part plays a validation layout with validation's
    own heading seed, start square and noise (it would be the same 400 episodes)."""
    for part in parts:
        for layout in part.layouts:
            for ref, other in trained.items():
                if layout.name.upper() == other.name.upper() or layout.obstacles == other.obstacles:
                    raise ConfigError(
                        f"{ref}: {other.name} is test layout {layout.name} of test part {part.name!r}; "
                        f"training in it would score the network on a layout it trained in"
                    )
        same_protocol = (
            int(part.cfg.validation.seed) == int(cfg.validation.seed)
            and OmegaConf.to_container(part.cfg.validation.starts) == OmegaConf.to_container(cfg.validation.starts)
            and OmegaConf.to_container(part.cfg.world.noise) == OmegaConf.to_container(cfg.world.noise)
        )
        if not same_protocol:
            continue
        for layout in part.layouts:
            for v in validation:
                if layout.obstacles == v.obstacles:
                    raise ConfigError(
                        f"test part {part.name!r}: {layout.name} is validation layout {v.name} played from "
                        f"validation's own starts and noise; give the part another seed, start square or noise"
                    )


def evaluate_test_suite(parts: list[HeldOutPart], policy: Policy, keep_trajectories: bool = False) -> SuiteResult:
    """Play every layout of every part; one result per entry, named with its part's suffix."""
    from fbcl.evaluation.runner import evaluate_suite

    t0 = time.perf_counter()
    results = []
    planned: list[str] = []
    for part in parts:
        played = evaluate_suite(part.cfg, policy, layouts=list(part.layouts), keep_trajectories=keep_trajectories)
        for layout, result in zip(part.layouts, played.layouts):
            results.append(dataclasses.replace(result, name=part.entry(layout)))
            planned.append(part.entry(layout))
    p_success = float(parts[0].cfg.validation.p_success) if parts else 0.0
    suite = str(parts[0].cfg.test.name) if parts else "none"
    return SuiteResult(
        policy=policy.name,
        layouts=results,
        wall_s=time.perf_counter() - t0,
        p_success=p_success,
        suite=suite,
        stopped_early=False,
        planned=planned,
    )


__all__ = ["HeldOutPart", "check_held_out", "evaluate_test_suite", "load_test_suite", "part_config"]
