"""Validation suites: ordered layouts by name or file, and the paper's start protocol.

Start protocol (paper VI-A-2, ``validation.starts``): ``per_side`` starts on each side of the
square inset ``inset`` m from the walls, 4 x per_side in all (400 for the paper). The first start
is the square's lower-left corner; they go up the left side, right along the top, down the right
side and left along the bottom (clockwise as seen from above), ``per_side`` equal steps per side,
each side's starts including its first corner and not its last. Headings are drawn uniformly from
[-pi, pi) by ``numpy.random.default_rng(validation.seed)``, all 4 x per_side at once, so the
first N starts are the same whatever ``validation.max_starts`` keeps and every layout of a suite
gets the same headings.

Blocked starts (``validation.starts.blocked_rule``): a start whose robot disc has less than
``starts.clearance`` m of free space (obstacles and walls) is

- ``nearest_free``: moved along the square's perimeter (either way round) to the nearest point
  with at least that clearance, keeping its heading. The perimeter is searched in 1 mm steps, so
  the moved start lies within 1 mm of the exact nearest free point; ties go clockwise (forward).
  Several blocked starts may end up on the same point.
- ``error``: rejected with a LayoutError naming each blocked start.

A layout that declares its own ``starts`` is validated from those (checked free, never moved).

Role: validation suites (ordered references -> checked layouts with unique names) and their start
poses. Imports ``model``, ``geometry`` and ``resolve``; the references themselves are resolved by
:mod:`fbcl.layouts.resolve`, whose ``available_layouts``, ``obstacles_dir`` and
``resolve_layout_ref`` are also importable from here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from fbcl.config.validation import nonempty_suite
from fbcl.layouts.geometry import ObstacleArrays, clearance
from fbcl.layouts.model import Layout, LayoutError
from fbcl.layouts.resolve import available_layouts, obstacles_dir, resolve_layout_ref

__all__ = [
    "BLOCKED_RULES",
    "available_layouts",
    "load_suite",
    "moved_starts",
    "obstacles_dir",
    "protocol_starts",
    "resolve_layout_ref",
    "suite_entries",
    "validation_starts",
]

BLOCKED_RULES = ("nearest_free", "error")
_PERIMETER_STEP = 0.001  # m, resolution of the nearest_free search


def suite_entries(validation_cfg: Any) -> list[str]:
    envs = validation_cfg.envs
    if isinstance(envs, str):
        envs = [envs]
    return [str(e) for e in nonempty_suite(list(envs))]


def load_suite(validation_cfg: Any, check: bool = True, **arena: Any) -> list[Layout]:
    """The suite's layouts in order; every entry resolved and checked, names unique."""
    layouts: list[Layout] = []
    for i, ref in enumerate(suite_entries(validation_cfg)):
        try:
            layouts.append(resolve_layout_ref(ref, check=check, **arena))
        except LayoutError as exc:
            raise LayoutError(f"validation.envs[{i}] ({ref!r}): {exc}") from None
    names = [lay.name for lay in layouts]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise LayoutError(
            f"validation.envs: layout name(s) {dupes} appear more than once in {names}; "
            f"each layout of a suite needs its own name (its metric key)"
        )
    return layouts


# --------------------------------------------------------------------------------- start protocol
def _protocol(validation_cfg: Any, robot_radius: float, size: Sequence[float]) -> dict[str, Any]:
    starts = validation_cfg.starts
    per_side = starts.per_side
    inset = float(starts.inset)
    clearance = float(starts.clearance)
    rule = starts.blocked_rule
    max_starts = validation_cfg.max_starts
    seed = validation_cfg.seed
    w, h = float(size[0]), float(size[1])
    if isinstance(per_side, bool) or not isinstance(per_side, int) or per_side < 1:
        raise LayoutError(f"validation.starts.per_side: {per_side!r} must be an integer >= 1")
    if not robot_radius < inset < min(w, h) / 2:
        raise LayoutError(
            f"validation.starts.inset: {inset} m must lie between the robot radius "
            f"{robot_radius} m and half the arena ({min(w, h) / 2} m)"
        )
    if clearance < 0:
        raise LayoutError(f"validation.starts.clearance: {clearance} m must be >= 0")
    if rule not in BLOCKED_RULES:
        raise LayoutError(f"validation.starts.blocked_rule: {rule!r}; allowed: {list(BLOCKED_RULES)}")
    if max_starts is not None and (isinstance(max_starts, bool) or not isinstance(max_starts, int) or max_starts < 1):
        raise LayoutError(f"validation.max_starts: {max_starts!r} must be null or an integer >= 1")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise LayoutError(f"validation.seed: {seed!r} must be an integer")
    return {
        "per_side": per_side,
        "inset": inset,
        "clearance": clearance,
        "rule": rule,
        "max_starts": max_starts,
        "seed": seed,
        "size": (w, h),
    }


def _square(inset: float, size: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The square's corners in protocol order and its side lengths."""
    w, h = size
    corners = np.array([[inset, inset], [inset, h - inset], [w - inset, h - inset], [w - inset, inset]])
    sides = np.array([h - 2 * inset, w - 2 * inset, h - 2 * inset, w - 2 * inset])
    return corners, sides


def _perimeter_point(s: np.ndarray, corners: np.ndarray, sides: np.ndarray) -> np.ndarray:
    """Points at arc length ``s`` (from the lower-left corner, clockwise) on the square."""
    total = sides.sum()
    s = np.mod(s, total)
    ends = np.cumsum(sides)
    side = np.minimum(np.searchsorted(ends, s, side="right"), 3)
    start = ends[side] - sides[side]
    t = (s - start) / sides[side]
    a, b = corners[side], corners[(side + 1) % 4]
    return a + (b - a) * t[:, None]


def protocol_starts(validation_cfg: Any, size: Sequence[float] = (2.0, 2.0)) -> tuple[np.ndarray, np.ndarray]:
    """The unmoved protocol starts (n, 3) and their perimeter arc lengths (n,)."""
    p = _protocol(validation_cfg, 0.0, size)
    corners, sides = _square(p["inset"], p["size"])
    k = np.arange(4 * p["per_side"])
    side, frac = k // p["per_side"], (k % p["per_side"]) / p["per_side"]
    s = np.cumsum(np.concatenate([[0.0], sides[:3]]))[side] + frac * sides[side]
    xy = _perimeter_point(s, corners, sides)
    headings = np.random.default_rng(p["seed"]).uniform(-math.pi, math.pi, len(k))
    return np.column_stack([xy, headings]), s


def validation_starts(
    validation_cfg: Any,
    layout: Layout,
    robot_radius: float,
    size: Sequence[float] = (2.0, 2.0),
    use_layout_starts: bool = True,
) -> np.ndarray:
    """Start poses (n, 3) [x m, y m, heading rad] of ``layout`` under the suite's start protocol.

    See the module docstring for the order, the headings and the blocked-start rule. Deterministic
    in ``validation.seed``, the layout and the arena; ``validation.max_starts`` keeps the first N.
    """
    p = _protocol(validation_cfg, robot_radius, size)
    arrays = ObstacleArrays.from_layout(layout)
    if use_layout_starts and layout.starts is not None:
        poses = np.asarray(layout.starts, dtype=np.float64).reshape(-1, 3)
        free = clearance(poses[:, :2], robot_radius, arrays, p["size"])
        bad = np.nonzero(free <= 0)[0]
        if bad.size:
            raise LayoutError(
                f"layout {layout.name}: starts {bad.tolist()} put the robot inside or "
                f"touching an obstacle or wall (clearance {free[bad].round(4).tolist()} m)"
            )
        return poses[: p["max_starts"]] if p["max_starts"] else poses
    poses, s = protocol_starts(validation_cfg, size)
    free = clearance(poses[:, :2], robot_radius, arrays, p["size"])
    blocked = np.nonzero(free < p["clearance"])[0]
    if blocked.size and p["rule"] == "error":
        raise LayoutError(
            f"layout {layout.name}: validation starts {blocked.tolist()} have less than "
            f"validation.starts.clearance={p['clearance']} m free space "
            f"(blocked_rule=error; use nearest_free to move them)"
        )
    if blocked.size:
        corners, sides = _square(p["inset"], p["size"])
        total = float(sides.sum())
        grid = np.arange(0.0, total, _PERIMETER_STEP)
        ok = clearance(_perimeter_point(grid, corners, sides), robot_radius, arrays, p["size"]) >= p["clearance"]
        if not ok.any():
            raise LayoutError(
                f"layout {layout.name}: no point of the start square (inset "
                f"{p['inset']} m) has {p['clearance']} m clearance for the robot; "
                f"every validation start is blocked"
            )
        free_s = grid[ok]
        for k in blocked:
            forward = np.mod(free_s - s[k], total)  # clockwise distance
            backward = np.mod(s[k] - free_s, total)
            fi, bi = int(np.argmin(forward)), int(np.argmin(backward))
            target = free_s[fi] if forward[fi] <= backward[bi] else free_s[bi]
            poses[k, :2] = _perimeter_point(np.array([target]), corners, sides)[0]
    if p["max_starts"]:
        poses = poses[: p["max_starts"]]
    return poses


def moved_starts(
    validation_cfg: Any, layout: Layout, robot_radius: float, size: Sequence[float] = (2.0, 2.0)
) -> np.ndarray:
    """Indices of the protocol starts the blocked-start rule moved for this layout."""
    base, _ = protocol_starts(validation_cfg, size)
    moved = validation_starts(validation_cfg, layout, robot_radius, size, use_layout_starts=False)
    return np.nonzero(np.any(np.abs(moved[:, :2] - base[: len(moved), :2]) > 0, axis=1))[0]
