"""Obstacle layouts: the model, geometry, checks, generators, Algorithm 2 mutation and pictures.

Modules, each importing only those above it (``fbcl.layouts`` never imports ``fbcl.world``; the
world builds on it): ``model`` (the data, layout references), ``geometry`` (distances),
``checks`` (validity), ``generators`` (generator configs -> layouts), ``mutate`` (Algorithm 2),
``resolve`` (references and config nodes -> layouts), ``suite`` (validation suites, start poses),
``render`` (pictures).

Light to import: the names below load on first use (``fbcl.layouts.model`` alone loads neither
numpy's geometry nor the generators), and the suite and rendering (matplotlib) modules on demand:
``fbcl.layouts.suite``, ``fbcl.layouts.render``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fbcl.lazy import lazy_exports

if TYPE_CHECKING:
    from fbcl.layouts.checks import check_layout, layout_violations
    from fbcl.layouts.model import Circle, Layout, LayoutError, Rectangle, is_layout_file, layout_from_dict
    from fbcl.layouts.mutate import mutate_layout
    from fbcl.layouts.resolve import arena_params, generate, layout_from_config, load_layout_file

__all__ = [
    "Circle",
    "Layout",
    "LayoutError",
    "Rectangle",
    "arena_params",
    "check_layout",
    "generate",
    "is_layout_file",
    "layout_from_config",
    "layout_from_dict",
    "layout_violations",
    "load_layout_file",
    "mutate_layout",
]

_HOME = {  # name -> the module that defines it
    **dict.fromkeys(("check_layout", "layout_violations"), "fbcl.layouts.checks"),
    **dict.fromkeys(
        ("Circle", "Layout", "LayoutError", "Rectangle", "is_layout_file", "layout_from_dict"), "fbcl.layouts.model"
    ),
    "mutate_layout": "fbcl.layouts.mutate",
    **dict.fromkeys(("arena_params", "generate", "layout_from_config", "load_layout_file"), "fbcl.layouts.resolve"),
}


__getattr__ = lazy_exports(__name__, _HOME, globals())
