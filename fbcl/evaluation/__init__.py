"""Batched validation from fixed start positions: outcomes, rates, trajectories and their figures.

The names below load on first use: importing ``fbcl.evaluation.results`` or ``.figures`` must not
load the runner, and with it the PyBullet world.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fbcl.lazy import lazy_exports

if TYPE_CHECKING:
    from fbcl.evaluation.figures import failure_map, trajectory_figure, write_figures
    from fbcl.evaluation.results import RESULT_OUTCOMES, LayoutResult, SuiteResult
    from fbcl.evaluation.runner import evaluate_layout, evaluate_suite, validation_max_steps

__all__ = [
    "RESULT_OUTCOMES",
    "LayoutResult",
    "SuiteResult",
    "evaluate_layout",
    "evaluate_suite",
    "failure_map",
    "trajectory_figure",
    "validation_max_steps",
    "write_figures",
]

_HOME = {  # name -> the module that defines it
    "failure_map": "fbcl.evaluation.figures",
    "trajectory_figure": "fbcl.evaluation.figures",
    "write_figures": "fbcl.evaluation.figures",
    "RESULT_OUTCOMES": "fbcl.evaluation.results",
    "LayoutResult": "fbcl.evaluation.results",
    "SuiteResult": "fbcl.evaluation.results",
    "evaluate_layout": "fbcl.evaluation.runner",
    "evaluate_suite": "fbcl.evaluation.runner",
    "validation_max_steps": "fbcl.evaluation.runner",
}


__getattr__ = lazy_exports(__name__, _HOME, globals())
