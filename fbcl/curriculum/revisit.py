"""Which earlier training layouts a round revisits, and with how many robots (pure logic).

``curriculum.revisit_fraction`` puts a share of the training robots in earlier training layouts
of the run, so that a long retrain in the newest layout keeps meeting the old ones with the
current policy (the replay buffer holds about one round). The draw is seeded from the run seed and
the round, so an interrupted-and-resumed run revisits the same layouts.
"""

from __future__ import annotations

import random
from collections.abc import Sequence


def revisit_plan(num_robots: int, fraction: float, earlier: Sequence[str], max_layouts: int,
                 seed: int) -> list[tuple[str, int]]:
    """[(earlier layout name, robots)] for one round, in the order of ``earlier``; [] = none.

    ``round(fraction * num_robots)`` robots are split as evenly as possible (the first picked get
    the extra ones) over ``min(len(earlier), max_layouts)`` layouts drawn without replacement; the
    current layout always keeps at least one robot and a revisited layout at least one.
    """
    n_revisit = min(int(round(fraction * num_robots)), num_robots - 1)
    if n_revisit <= 0 or not earlier:
        return []
    k = min(len(earlier), max_layouts, n_revisit)
    picked = sorted(random.Random(seed).sample(range(len(earlier)), k))
    base, extra = divmod(n_revisit, k)
    return [(earlier[i], base + (1 if j < extra else 0)) for j, i in enumerate(picked)]
