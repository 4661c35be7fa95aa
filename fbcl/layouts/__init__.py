"""Obstacle layouts: the model, checks, generators, Algorithm 2 mutation and pictures."""

from fbcl.layouts.model import Circle, Layout, LayoutError, Rectangle, load_layout
from fbcl.layouts.resolve import layout_from_config

__all__ = ["Circle", "Layout", "LayoutError", "Rectangle", "layout_from_config", "load_layout"]
