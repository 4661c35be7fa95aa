"""The paper's published numbers that fbcl's reports set beside its own.

Kept as data, not parsed at run time: the table is the specification ``report=table4`` reproduces,
and a reader checks it against the paper in one place.
"""

from __future__ import annotations

from typing import NamedTuple


class PaperCell(NamedTuple):
    """One cell of the paper's Table 4, as printed: "success rate (# of success/# of trials)"."""

    percent: float  # the printed success rate, %, rounded to one decimal by the authors
    successes: int  # the printed number of successful episodes
    trials: int  # the printed number of episodes (400 starts per layout, paper VI-A 2)


# The paper's Table 4 ("Success rates of reaching the goal with collision avoidance"): column ->
# validation layout -> cell, transcribed from the paper (section VI-B, TABLE 4). Columns: APF [44]
# (`fbcl validate policy=apf`), the DQN trained "w/o curriculum" in T_env^1..T_env^4 alone
# (`fbcl train curriculum=single obstacles=t1..t4`), and the proposed feedback curriculum.
# Every printed percentage equals its printed counts (rounded to 0.1 %) but one: V7 under T1 is
# printed "86.8% (369/400)", and 369/400 is 92.3 % (347/400 would be 86.8 %, as in V6 beside
# it). It is kept as printed; the mean row of the report uses the printed percentages.
PAPER_TABLE4: dict[str, dict[str, PaperCell]] = {
    "APF": {
        "V1": PaperCell(98.5, 394, 400),
        "V2": PaperCell(95.3, 381, 400),
        "V3": PaperCell(78.5, 314, 400),
        "V4": PaperCell(95.0, 380, 400),
        "V5": PaperCell(19.5, 78, 400),
        "V6": PaperCell(4.3, 17, 400),
        "V7": PaperCell(75.8, 303, 400),
        "V8": PaperCell(15.8, 63, 400),
        "V9": PaperCell(5.0, 20, 400),
    },
    "T1": {
        "V1": PaperCell(92.3, 369, 400),
        "V2": PaperCell(92.3, 369, 400),
        "V3": PaperCell(92.3, 369, 400),
        "V4": PaperCell(92.3, 369, 400),
        "V5": PaperCell(92.3, 369, 400),
        "V6": PaperCell(86.8, 347, 400),
        "V7": PaperCell(86.8, 369, 400),  # sic: the percentage and the count disagree (see above)
        "V8": PaperCell(74.0, 296, 400),
        "V9": PaperCell(77.5, 310, 400),
    },
    "T2": {
        "V1": PaperCell(100.0, 400, 400),
        "V2": PaperCell(100.0, 400, 400),
        "V3": PaperCell(100.0, 400, 400),
        "V4": PaperCell(100.0, 400, 400),
        "V5": PaperCell(100.0, 400, 400),
        "V6": PaperCell(99.8, 399, 400),
        "V7": PaperCell(99.8, 399, 400),
        "V8": PaperCell(96.5, 386, 400),
        "V9": PaperCell(98.5, 394, 400),
    },
    "T3": {
        "V1": PaperCell(10.5, 42, 400),
        "V2": PaperCell(13.5, 54, 400),
        "V3": PaperCell(4.5, 18, 400),
        "V4": PaperCell(9.0, 36, 400),
        "V5": PaperCell(3.5, 14, 400),
        "V6": PaperCell(2.3, 9, 400),
        "V7": PaperCell(1.8, 7, 400),
        "V8": PaperCell(0.0, 0, 400),
        "V9": PaperCell(0.0, 0, 400),
    },
    "T4": {
        "V1": PaperCell(100.0, 400, 400),
        "V2": PaperCell(100.0, 400, 400),
        "V3": PaperCell(98.8, 395, 400),
        "V4": PaperCell(100.0, 400, 400),
        "V5": PaperCell(100.0, 400, 400),
        "V6": PaperCell(100.0, 400, 400),
        "V7": PaperCell(100.0, 400, 400),
        "V8": PaperCell(96.3, 385, 400),
        "V9": PaperCell(82.3, 329, 400),
    },
    "Proposed": {
        "V1": PaperCell(100.0, 400, 400),
        "V2": PaperCell(100.0, 400, 400),
        "V3": PaperCell(99.8, 399, 400),
        "V4": PaperCell(100.0, 400, 400),
        "V5": PaperCell(100.0, 400, 400),
        "V6": PaperCell(99.8, 399, 400),
        "V7": PaperCell(100.0, 400, 400),
        "V8": PaperCell(100.0, 400, 400),
        "V9": PaperCell(100.0, 400, 400),
    },
}

# Cells whose printed percentage and counts disagree (column, layout): see PAPER_TABLE4's comment.
PAPER_TABLE4_MISPRINTS = frozenset({("T1", "V7")})
