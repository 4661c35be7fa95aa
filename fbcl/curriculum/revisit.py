"""Which earlier training layouts a round revisits, and with how many robots (pure logic).

Two options share this: ``curriculum.revisit_fraction`` (earlier layouts drawn at random every
round) and ``curriculum.retrain_children_fraction`` (after a retrain decision, the layouts made
from the validation layout that failed; ``retrain_targets`` names them). ``extra_robots`` splits
``curriculum.extra_fraction``'s share over fixed extra layouts, every round.

``curriculum.revisit_fraction`` puts a share of the training robots in earlier training layouts
of the run, so that a long retrain in the newest layout keeps meeting the old ones with the
current policy (the 200 k replay holds 1.25 rounds). The draw is a function of a seed the runner
derives from the run seed and the round, so an interrupted-and-resumed run revisits the same
layouts; it ranks by SHA-256, not ``random``, whose ``sample`` may change between Python versions.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence


def _rank(seed: int, index: int) -> bytes:
    return hashlib.sha256(f"fbcl/curriculum/revisit/v1:{seed}:{index}".encode()).digest()


def revisit_plan(num_robots: int, fraction: float, earlier: Sequence[str], max_layouts: int,
                 seed: int) -> list[tuple[int, int]]:
    """[(index into ``earlier``, robots)] for one round, in run order; [] = nobody revisits.

    ``round(fraction * num_robots)`` robots are split as evenly as possible over
    ``min(len(earlier), max_layouts)`` layouts drawn without replacement (the earliest drawn get
    the remainder); the current layout always keeps at least one robot and a revisited layout
    gets at least one. Indices, not names, because a ``fixed`` list may name a layout twice.
    """
    if max_layouts < 1:
        raise ValueError(f"max_layouts: {max_layouts!r} must be >= 1")
    n_revisit = min(int(round(fraction * num_robots)), num_robots - 1)
    if n_revisit <= 0 or not earlier:
        return []
    k = min(len(earlier), max_layouts, n_revisit)
    picked = sorted(sorted(range(len(earlier)), key=lambda i: _rank(seed, i))[:k])
    base, extra = divmod(n_revisit, k)
    return [(i, base + (1 if j < extra else 0)) for j, i in enumerate(picked)]



def retrain_targets(action: str | None, failed_env: str | None, parents: Sequence[str | None]) -> list[int]:
    """Indices of the earlier training layouts that a round after a ``retrain`` decision revisits.

    ``action``/``failed_env``: the last decision's; ``parents``: the parent validation layout of
    each earlier training layout of the run, in run order (None for T1 and listed layouts). A
    retrain means ``failed_env`` passed in an earlier round and has failed again; the layouts made
    from it (Algorithm 2) are where the network learnt it, so those are the ones to revisit.
    Any other action, or a failed layout with no children among ``parents``, revisits nothing.
    """
    if action != "retrain" or not failed_env:
        return []
    return [i for i, parent in enumerate(parents) if parent == failed_env]


def extra_robots(num_robots: int, fraction: float, n_layouts: int) -> list[int]:
    """Robots per extra layout (``curriculum.extra_fraction``), in order; [] when off.

    ``round(fraction * num_robots)`` robots split as evenly as possible (the first layouts get the
    remainder). Raises ConfigError when a listed layout would get no robot or the curriculum's
    layout none, rather than silently dropping one.
    """
    from fbcl.errors import ConfigError

    if fraction <= 0 or n_layouts == 0:
        return []
    total = int(round(fraction * num_robots))
    if total < n_layouts or total >= num_robots:
        raise ConfigError(f"curriculum.extra_fraction: {fraction} of agent.num_robots={num_robots} is {total} "
                          f"robots for {n_layouts} extra layout(s); each needs at least one and the "
                          f"curriculum's layout keeps at least one")
    base, rest = divmod(total, n_layouts)
    return [base + (1 if j < rest else 0) for j in range(n_layouts)]
