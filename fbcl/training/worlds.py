"""Which robots train where in a round: all of ``agent.num_robots`` in the curriculum's layout, or
with ``curriculum.extra_fraction`` > 0 (feedback's default, conf/curriculum/feedback.yaml) a
share of them in fixed extra layouts, the worlds stepped as one batch (fbcl.world.WorldGroup).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

from fbcl.config.curriculum import CurriculumConfig
from fbcl.errors import ConfigError
from fbcl.layouts.model import Layout
from fbcl.world.arena import World
from fbcl.world.group import WorldGroup
from fbcl.world.robot import RobotSpec, WorldSpec

log = logging.getLogger(__name__)


def extra_robots(num_robots: int, fraction: float, n_layouts: int) -> list[int]:
    """Robots per extra layout (``curriculum.extra_fraction``), in order; [] when off.

    ``round(fraction * num_robots)`` robots split as evenly as possible (the first layouts get the
    remainder). Raises ConfigError when a listed layout would get no robot or the curriculum's
    layout none, rather than silently dropping one.
    """
    if fraction <= 0 or n_layouts == 0:
        return []
    total = int(round(fraction * num_robots))
    if total < n_layouts or total >= num_robots:
        raise ConfigError(
            f"curriculum.extra_fraction: {fraction} of agent.num_robots={num_robots} is {total} "
            f"robots for {n_layouts} extra layout(s); each needs at least one and the "
            f"curriculum's layout keeps at least one"
        )
    base, rest = divmod(total, n_layouts)
    return [base + (1 if j < rest else 0) for j in range(n_layouts)]


def check_extra_layouts(
    curriculum: CurriculumConfig,
    refs: Sequence[str],
    layouts: Sequence[Layout],
    suite: Sequence[Layout],
    num_robots: int,
) -> None:
    """curriculum.extra_layouts (``refs``, loaded as ``layouts``) against the validation ``suite``.

    None may be a layout of the suite, by the name it declares or by its obstacles (a renamed
    copy), nor share a name with another; with extra_fraction > 0 each must get a robot.
    """
    seen: dict[str, int] = {}
    for i, layout in enumerate(layouts):
        for v in suite:
            same_name = layout.name.upper() == v.name.upper()
            if same_name or layout.obstacles == v.obstacles:
                raise ConfigError(
                    f"curriculum.extra_layouts[{i}]: {refs[i]!r} holds validation layout "
                    f"{v.name} ({'its name' if same_name else 'its obstacles'}); "
                    f"training in it would score the policy on a layout it trained in"
                )
        if layout.name.upper() in seen:
            raise ConfigError(
                f"curriculum.extra_layouts[{i}]: {refs[i]!r} holds layout {layout.name}, as "
                f"curriculum.extra_layouts[{seen[layout.name.upper()]}] does; list each layout once"
            )
        seen[layout.name.upper()] = i
    extra_robots(num_robots, curriculum.extra_fraction, len(layouts))  # raises if a share is empty


class TrainingWorlds:
    """Builds each round's training world from the round's layout and the fixed extra shares."""

    def __init__(
        self,
        robot: RobotSpec,
        world_cfg: object,
        num_robots: int,
        extra_layouts: Sequence[Layout],
        extra_fraction: float,
    ) -> None:
        self.robot = robot
        self.world_cfg = world_cfg
        self.num_robots = num_robots
        self.extra = list(zip(extra_layouts, extra_robots(num_robots, extra_fraction, len(extra_layouts))))

    def build(self, layout: Layout, seed: int) -> World | WorldGroup:
        """Every robot in ``layout``, less the extra layouts' shares; ``seed`` seeds the starts."""
        n = self.num_robots - sum(count for _, count in self.extra)
        if not self.extra:
            return World(self.robot, WorldSpec.from_config(self.world_cfg, goal=layout.goal), layout, n, seed=seed)
        worlds: list[World] = []
        try:
            for share_layout, count in [(layout, n), *self.extra]:
                spec = WorldSpec.from_config(self.world_cfg, goal=share_layout.goal)
                worlds.append(World(self.robot, spec, share_layout, count))
            group = WorldGroup(worlds, seed=seed)
        except BaseException:
            for w in worlds:
                w.close()
            raise
        log.info(
            "%d robots in %s, %s",
            n,
            layout.name,
            ", ".join(f"{count} in {share.name} (curriculum.extra_layouts)" for share, count in self.extra),
        )
        return group
