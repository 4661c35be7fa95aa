"""Obstacle layouts: the model, checks, generators, Algorithm 2 mutation and pictures.

Light to import: the suite (conf/ lookup) and rendering (matplotlib) modules load on demand:
``fbcl.layouts.suite``, ``fbcl.layouts.render``.
"""

from fbcl.layouts.checks import check_layout, layout_violations
from fbcl.layouts.generators import generate
from fbcl.layouts.model import Circle, Layout, LayoutError, Rectangle, layout_from_dict
from fbcl.layouts.mutate import mutate_layout
from fbcl.layouts.resolve import arena_params, layout_from_config, load_layout_file

__all__ = ["Circle", "Layout", "LayoutError", "Rectangle", "arena_params", "check_layout", "generate",
           "layout_from_config", "layout_from_dict", "layout_violations",
           "load_layout_file", "mutate_layout"]
