"""Layout generators: a ``generator:`` config block (with a seed) becomes a checked Layout.

Kinds (fields and units in :data:`KINDS`; docs/layouts.md has examples):

- ``scattered``: circles of one radius, a radius range, or an explicit list of radii, dropped at
  random positions one at a time keeping ``min_gap`` edge to edge (optionally added to a ``base``
  layout's obstacles, as the paper's T3 adds four circles to T2).
- ``grid``: equal circles on a square (or, with ``stagger``, hexagonal) lattice filling a region,
  neighbouring edges exactly ``gap`` apart.
- ``mixed``: circles and rectangles of random sizes and yaws, keeping ``min_gap``.
- ``warehouse``: rows of rectangular shelves separated by aisles, centred on a point.

Every kind leaves the goal region clear (``goal_clearance``), keeps declared start poses free
(``start_clearance``) and is deterministic: the same config (seed included) gives the same list,
coordinates rounded to ``decimals`` places *before* they are checked, so the stored list meets its
constraints exactly as written. Random kinds draw from ``numpy.random.default_rng(seed)``.

Impossible requests fail fast: a packing bound (Oler's inequality for points at a minimum mutual
distance in a rectangle, and a plain area bound) rejects requests no placement could meet, and the
random placement tries at most ``max_attempts`` positions per obstacle before a clear error; it
never returns fewer obstacles than asked.

Role: making layouts from generator configs. Imports ``model``, ``geometry`` and ``checks``, never
the modules that turn references into layouts: a ``scattered`` generator's ``base`` reference is
looked up through the ``resolve_ref`` function the caller passes (:func:`fbcl.layouts.resolve.generate`
and ``layout_from_config`` pass :func:`fbcl.layouts.resolve.resolve_layout_ref`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from fbcl.layouts.checks import TOL, Placer
from fbcl.layouts.geometry import extent, inner_radius, point_distances
from fbcl.layouts.model import Circle, Layout, LayoutError, Obstacle, Rectangle, _pose, canonical_name

log = logging.getLogger(__name__)

_REQUIRED = object()
_BATCH = 256  # candidate positions drawn per numpy call

# Field kinds: float (m unless noted), int, bool, str, pair [a, b], range [lo, hi] or one value,
# box [x_min, y_min, x_max, y_max], floats (list), boxes (list of boxes), ref (a layout name/path).
_COMMON: dict[str, tuple[str, Any, str]] = {
    "kind": ("str", _REQUIRED, "generator kind"),
    "seed": ("int", _REQUIRED, "seed of the layout's own random stream (never the run seed)"),
    "size": ("pair", [2.0, 2.0], "m, arena [width x, height y] the layout is made for"),
    "goal_clearance": (
        "float",
        0.15,
        "m, obstacle edges keep this far from the goal (>= "
        "goal_radius 0.1 + robot radius 0.035 keeps the goal region clear)",
    ),
    "start_clearance": (
        "float",
        0.04,
        "m, obstacle edges keep this far from declared start positions (robot radius 0.035 + 5 mm)",
    ),
    "decimals": ("int", 4, "decimal places coordinates and sizes are rounded to (4: 0.1 mm)"),
}
_PLACED = {
    "min_gap": ("float", 0.0, "m, smallest edge-to-edge gap between any two obstacles"),
    "wall_gap": ("float", 0.0, "m, smallest gap between an obstacle and a wall"),
    "region": ("box", None, "m, [x_min, y_min, x_max, y_max] the obstacles lie in; null = arena"),
    "max_attempts": ("int", 20000, "random positions tried per obstacle before giving up"),
}
_LATTICE_SEED = {"seed": ("int", 0, "recorded only: a lattice has no randomness")}
KINDS: dict[str, dict[str, tuple[str, Any, str]]] = {
    "scattered": {
        **_COMMON,
        **_PLACED,
        "count": ("int", None, "number of circles (with radius); omit when radii is given"),
        "radius": ("range", None, "m, one radius or a [min, max] range drawn uniformly"),
        "radii": ("floats", None, "m, one circle per listed radius (instead of count + radius)"),
        "base": ("ref", None, "layout (conf/obstacles name or file) whose obstacles are kept first"),
    },
    "grid": {
        **_COMMON,
        **_LATTICE_SEED,
        "radius": ("float", _REQUIRED, "m, circle radius"),
        "gap": ("float", _REQUIRED, "m, edge-to-edge gap between neighbouring circles"),
        "region": (
            "box",
            _REQUIRED,
            "m, [x_min, y_min, x_max, y_max]; circles lie inside, the lattice is centred in it",
        ),
        "stagger": (
            "bool",
            False,
            "offset every other row by half a pitch (hexagonal lattice, "
            "rows sqrt(3)/2 pitch apart, all neighbours gap apart)",
        ),
        "exclude": ("boxes", [], "m, boxes no circle may touch (e.g. to open a corridor)"),
    },
    "mixed": {
        **_COMMON,
        **_PLACED,
        "circles": ("int", _REQUIRED, "number of circles"),
        "radius": ("range", None, "m, circle radius or [min, max] (needed when circles > 0)"),
        "rectangles": ("int", _REQUIRED, "number of rectangles"),
        "side": (
            "range",
            None,
            "m, each rectangle side or [min, max] drawn independently (needed when rectangles > 0)",
        ),
        "yaw": ("range", [0.0, math.pi], "rad, rectangle yaw or [min, max] drawn uniformly"),
    },
    "warehouse": {
        **_COMMON,
        **_LATTICE_SEED,
        "shelf": (
            "pair",
            _REQUIRED,
            "m, [length, depth] of one shelf (each rounded to an even number of "
            "rounding units, so shelf centres stay on the rounding grid)",
        ),
        "rows": ("int", _REQUIRED, "shelf rows"),
        "cols": ("int", _REQUIRED, "shelves per row"),
        "aisle": ("float", _REQUIRED, "m, gap between neighbouring rows"),
        "cross_aisle": ("float", None, "m, gap between neighbouring shelves of a row; null = aisle"),
        "center": ("pair", None, "m, centre of the shelf block; null = the goal"),
        "orientation": (
            "str",
            "horizontal",
            "'horizontal': shelves' length along x, rows stacked "
            "in y; 'vertical': length along y, rows side by side in x",
        ),
    },
}


def _err(name: str, text: str) -> LayoutError:
    return LayoutError(f"obstacles.generator ({name}): {text}")


def _number(value: Any, key: str, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(name, f"generator.{key}: {value!r} is not a finite number")
    return float(value)


def _parse_field(kind: str, value: Any, key: str, name: str) -> Any:
    """Type-check one field value; ranges become [lo, hi] (equal for a single value)."""
    if kind == "float":
        return _number(value, key, name)
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise _err(name, f"generator.{key}: {value!r} must be an integer")
        return int(value)
    if kind == "bool":
        if not isinstance(value, bool):
            raise _err(name, f"generator.{key}: {value!r} must be true or false")
        return value
    if kind in ("str", "ref"):
        if not isinstance(value, str) or not value:
            raise _err(name, f"generator.{key}: {value!r} must be a non-empty string")
        return value
    seq = isinstance(value, Sequence) and not isinstance(value, (str, bytes))
    if kind == "range":
        if not seq:
            v = _number(value, key, name)
            return [v, v]
        if len(value) != 2:
            raise _err(name, f"generator.{key}: {list(value)!r} must be one value or [min, max]")
        lo, hi = (_number(v, key, name) for v in value)
        if lo > hi:
            raise _err(name, f"generator.{key}: [{lo}, {hi}] has min > max")
        return [lo, hi]
    if kind in ("pair", "box"):
        n = 2 if kind == "pair" else 4
        if not seq or len(value) != n:
            shape = "[a, b]" if n == 2 else "[x_min, y_min, x_max, y_max]"
            raise _err(name, f"generator.{key}: {value!r} must be {shape} (m)")
        out = [_number(v, key, name) for v in value]
        if kind == "box" and not (out[0] < out[2] and out[1] < out[3]):
            raise _err(name, f"generator.{key}: {out} must have x_min < x_max and y_min < y_max")
        return out
    if kind == "floats":
        if not seq:
            raise _err(name, f"generator.{key}: {value!r} must be a list of numbers")
        return [_number(v, key, name) for v in value]
    if kind == "boxes":
        if not seq:
            raise _err(name, f"generator.{key}: {value!r} must be a list of boxes")
        return [_parse_field("box", v, f"{key}[{i}]", name) for i, v in enumerate(value)]
    raise AssertionError(kind)


def normalize(generator: Mapping[str, Any], name: str = "LAYOUT") -> dict[str, Any]:
    """The generator config with every field type-checked and defaults filled (what ``source`` records)."""
    fields: object = generator
    if hasattr(generator, "_content"):  # an OmegaConf node
        from omegaconf import OmegaConf

        fields = OmegaConf.to_container(generator, resolve=True)
    if not isinstance(fields, Mapping):
        raise _err(name, f"expected a mapping like {{kind: scattered, seed: 0, ...}}, got {fields!r}")
    generator = fields
    kind = generator.get("kind")
    if kind not in KINDS:
        raise _err(name, f"generator.kind: {kind!r} is not a generator kind; allowed: {sorted(KINDS)}")
    spec = KINDS[kind]
    unknown = sorted(set(generator) - set(spec))
    if unknown:
        raise _err(name, f"unknown field(s) {unknown} for a {kind!r} generator; allowed: {sorted(spec)}")
    out: dict[str, Any] = {}
    for key, (ftype, default, _doc) in spec.items():
        if generator.get(key) is None:
            if default is _REQUIRED:
                raise _err(
                    name,
                    f"generator.{key} is missing for a {kind!r} generator "
                    f"(needs {[k for k, v in spec.items() if v[1] is _REQUIRED]})",
                )
            out[key] = default
        else:
            out[key] = _parse_field(ftype, generator[key], key, name)
    for key in ("goal_clearance", "start_clearance", "min_gap", "wall_gap", "gap", "aisle", "cross_aisle"):
        if out.get(key) is not None and out[key] < 0:
            raise _err(name, f"generator.{key}: {out[key]} must be >= 0 (m)")
    for key in ("count", "circles", "rectangles"):
        if out.get(key) is not None and out[key] < 0:
            raise _err(name, f"generator.{key}: {out[key]} must be >= 0")
    for key in ("rows", "cols", "max_attempts"):
        if out.get(key) is not None and out[key] < 1:
            raise _err(name, f"generator.{key}: {out[key]} must be >= 1")
    for key in ("radius", "side", "radii", "shelf", "size"):
        value = out.get(key)
        if value is None:
            continue
        values = value if isinstance(value, list) else [value]
        if any(v <= 0 for v in values):
            raise _err(name, f"generator.{key}: {value} must be > 0 (m)")
    if not 0 <= out["decimals"] <= 9:
        raise _err(name, f"generator.decimals: {out['decimals']} must lie in [0, 9]")
    if kind == "warehouse" and out["orientation"] not in ("horizontal", "vertical"):
        raise _err(name, f"generator.orientation: {out['orientation']!r}; allowed: ['horizontal', 'vertical']")
    return out


# ------------------------------------------------------------------------------------ entry point
def generate(
    generator: Mapping[str, Any],
    name: str,
    goal: Sequence[float] | None = None,
    starts: Sequence[Sequence[float]] | None = None,
    resolve_ref: Callable[[str], Layout] | None = None,
) -> Layout:
    """Build the layout a generator config describes; deterministic from its ``seed``.

    ``goal`` is the layout's own goal (None: the arena centre, as the world's default (1, 1) for
    a 2 m arena); ``starts`` its declared start poses, kept free of obstacles. ``resolve_ref``
    turns a ``base`` reference into its (checked) layout; a config with a ``base`` needs it
    (:func:`fbcl.layouts.resolve.generate` passes :func:`fbcl.layouts.resolve.resolve_layout_ref`).
    """
    name = canonical_name(name)
    cfg = normalize(generator, name)
    w, h = cfg["size"]
    goal_xy = (float(goal[0]), float(goal[1])) if goal is not None else (w / 2, h / 2)
    poses = None if starts is None else tuple(_pose(s, f"starts[{i}]") for i, s in enumerate(starts))
    keepout = [(x, y, cfg["start_clearance"]) for x, y, _ in (poses or ())]
    builder = _BUILDERS[cfg["kind"]]
    obstacles, min_gap, stats = builder(cfg, name, goal_xy, keepout, resolve_ref)
    plain = {k: v for k, v in cfg.items() if v is not None}
    source = {"generator": plain, **stats}
    layout = Layout(
        name=name,
        obstacles=tuple(obstacles),
        goal=(float(goal[0]), float(goal[1])) if goal is not None else None,
        min_gap=min_gap,
        starts=poses,
        source=source,
    )
    log.debug("generated %s: %d obstacles (%s)", name, len(obstacles), cfg["kind"])
    return layout


def _r(value: float, decimals: int) -> float:
    return float(np.round(float(value), decimals))


def _centre_box(cfg: Mapping[str, Any], ex: float, ey: float) -> tuple[float, float, float, float]:
    """Where the centre of an obstacle with half extents (ex, ey) may lie (region and wall gap)."""
    w, h = cfg["size"]
    x0, y0, x1, y1 = cfg["region"] or (0.0, 0.0, w, h)
    m = cfg["wall_gap"]
    return (max(x0 + ex, m + ex), max(y0 + ey, m + ey), min(x1 - ex, w - m - ex), min(y1 - ey, h - m - ey))


def _check_region(cfg: Mapping[str, Any], name: str) -> None:
    w, h = cfg["size"]
    region = cfg["region"]
    if region is not None and (region[0] < -TOL or region[1] < -TOL or region[2] > w + TOL or region[3] > h + TOL):
        raise _err(name, f"generator.region: {region} leaves the arena [0, {w:g}] x [0, {h:g}]")


def _oler_bound(lx: float, ly: float, distance: float) -> float:
    """At most this many points with mutual distance >= ``distance`` fit in an lx x ly rectangle.

    Oler's inequality (1961) for a convex polygon X: N <= 2/sqrt(3) A(X)/d^2 + P(X)/(2d) + 1.
    """
    lx, ly = max(lx, 0.0), max(ly, 0.0)
    if distance <= 0:
        return math.inf
    return 2 / math.sqrt(3) * lx * ly / distance**2 + (lx + ly) / distance + 1


def _precheck(cfg: Mapping[str, Any], name: str, shapes: Sequence[Obstacle], what: str) -> None:
    """Reject requests that no placement could meet (necessary conditions only)."""
    if not shapes:
        return
    g = cfg["min_gap"]
    w, h = cfg["size"]
    for o in shapes:
        bx0, by0, bx1, by1 = _centre_box(cfg, *extent(o))
        if bx0 > bx1 + TOL or by0 > by1 + TOL:
            raise _err(
                name,
                f"impossible request: {what}: an obstacle of half extents "
                f"{[round(v, 4) for v in extent(o)]} m does not fit in the region "
                f"{cfg['region'] or [0, 0, w, h]} with wall_gap {cfg['wall_gap']:g} m",
            )
    # Oler: every centre lies in the box of the smallest extents, and any two sit at least
    # 2 * (smallest inner radius) + min_gap apart (inner discs are inside the obstacles).
    bx0, by0, bx1, by1 = _centre_box(cfg, min(extent(o)[0] for o in shapes), min(extent(o)[1] for o in shapes))
    d = 2 * min(inner_radius(o) for o in shapes) + g
    bound = _oler_bound(bx1 - bx0, by1 - by0, d)
    # Area: the obstacles grown by min_gap/2 are disjoint and lie in the region grown by min_gap/2.
    x0, y0, x1, y1 = cfg["region"] or (0.0, 0.0, w, h)
    x0, y0, x1, y1 = (
        max(x0, cfg["wall_gap"]),
        max(y0, cfg["wall_gap"]),
        min(x1, w - cfg["wall_gap"]),
        min(y1, h - cfg["wall_gap"]),
    )
    room = (x1 - x0) * (y1 - y0) + (g / 2) * 2 * ((x1 - x0) + (y1 - y0)) + math.pi * g * g / 4
    need = sum(
        math.pi * (o.radius + g / 2) ** 2
        if isinstance(o, Circle)
        else o.width * o.height + (g / 2) * 2 * (o.width + o.height) + math.pi * g * g / 4
        for o in shapes
    )
    if len(shapes) > bound or need > room:
        raise _err(
            name,
            f"impossible request: {what} with min_gap {g:g} m cannot fit in "
            f"{x1 - x0:g} m x {y1 - y0:g} m (at most {int(bound)} obstacles keep "
            f"{d:g} m between centres; they need {need:.3f} m² of {room:.3f} m²); "
            f"lower the count or min_gap, or enlarge the region",
        )


def _place_random(
    cfg: Mapping[str, Any], name: str, rng: np.random.Generator, shapes: Sequence[Obstacle], placer: Placer, what: str
) -> int:
    """Drop each shape (its size and yaw fixed) at random positions until one fits; returns attempts."""
    total = 0
    dec = cfg["decimals"]
    for k, shape in enumerate(shapes):
        bx0, by0, bx1, by1 = _centre_box(cfg, *extent(shape))
        tried = 0
        while True:
            if tried >= cfg["max_attempts"]:
                raise _err(
                    name,
                    f"could not place the {_shape_text(shape)} ({k + 1} of {what}) "
                    f"after {cfg['max_attempts']} random positions (generator."
                    f"max_attempts); the request is too dense for random placement: "
                    f"lower the count or min_gap {cfg['min_gap']:g} m, enlarge "
                    f"the region, or try another seed",
                )
            n = min(_BATCH, cfg["max_attempts"] - tried)
            xy = np.round(np.column_stack([rng.uniform(bx0, bx1, n), rng.uniform(by0, by1, n)]), dec)
            if isinstance(shape, Circle):
                ok = placer.fits_circles(xy, shape.radius)
                hit = int(np.argmax(ok)) if ok.any() else -1
                if hit >= 0:
                    placer.add(Circle(float(xy[hit, 0]), float(xy[hit, 1]), shape.radius))
            else:
                hit = -1
                for i in range(n):
                    cand = Rectangle(float(xy[i, 0]), float(xy[i, 1]), shape.width, shape.height, shape.yaw)
                    if placer.reason(cand) is None:
                        placer.add(cand)
                        hit = i
                        break
            if hit >= 0:
                tried += hit + 1
                break
            tried += n
        total += tried
    return total


def _shape_text(o: Obstacle) -> str:
    if isinstance(o, Circle):
        return f"circle of radius {o.radius:g} m"
    return f"rectangle {o.width:g} x {o.height:g} m (yaw {o.yaw:g} rad)"


def _declared_gap(g: float) -> float | None:
    return g if g > 0 else None


# ----------------------------------------------------------------------------------------- kinds
def _scattered(
    cfg: dict[str, Any],
    name: str,
    goal: tuple[float, float],
    keepout: list,
    resolve_ref: Callable[[str], Layout] | None,
) -> tuple[list[Obstacle], float | None, dict[str, Any]]:
    _check_region(cfg, name)
    rng = np.random.default_rng(cfg["seed"])
    dec = cfg["decimals"]
    if cfg["radii"] is not None:
        if cfg["count"] is not None or cfg["radius"] is not None:
            raise _err(name, "give either generator.radii or generator.count + generator.radius, not both")
        radii = [_r(r, dec) for r in cfg["radii"]]
    else:
        if cfg["count"] is None or cfg["radius"] is None:
            raise _err(name, "a 'scattered' generator needs count + radius (m, or [min, max]) or radii")
        lo, hi = cfg["radius"]
        radii = [_r(r, dec) for r in rng.uniform(lo, hi, cfg["count"])] if lo < hi else [_r(lo, dec)] * cfg["count"]
    if any(r <= 0 for r in radii):
        raise _err(name, f"generator.radius: rounded to {dec} decimals a radius becomes 0")
    # Largest first: big circles find room while the arena is empty, small ones fill the gaps.
    shapes = [Circle(0.0, 0.0, r) for r in sorted(radii, reverse=True)]
    lo, hi = min(radii, default=0.0), max(radii, default=0.0)
    what = f"{len(shapes)} circles (radius {lo:g} m)" if lo == hi else f"{len(shapes)} circles (radius {lo:g}-{hi:g} m)"
    _precheck(cfg, name, shapes, what)
    base_obstacles: tuple[Obstacle, ...] = ()
    min_gap = _declared_gap(cfg["min_gap"])
    if cfg["base"] is not None:
        if resolve_ref is None:
            raise _err(
                name,
                f"generator.base: {cfg['base']!r} is a layout reference; generate through "
                f"fbcl.layouts.resolve.generate (or layout_from_config), which resolves it",
            )
        base = resolve_ref(cfg["base"])
        base_obstacles = base.obstacles
        min_gap = None if base.min_gap is None else min(base.min_gap, cfg["min_gap"])
        min_gap = _declared_gap(min_gap) if min_gap is not None else None
    placer = Placer(
        cfg["size"],
        cfg["min_gap"],
        cfg["wall_gap"],
        goal,
        cfg["goal_clearance"],
        cfg["region"],
        base_obstacles,
        keepout,
    )
    attempts = _place_random(cfg, name, rng, shapes, placer, what)
    return placer.obstacles, min_gap, {"attempts": attempts}


def _mixed(
    cfg: dict[str, Any],
    name: str,
    goal: tuple[float, float],
    keepout: list,
    resolve_ref: Callable[[str], Layout] | None,
) -> tuple[list[Obstacle], float | None, dict[str, Any]]:
    _check_region(cfg, name)
    rng = np.random.default_rng(cfg["seed"])
    dec = cfg["decimals"]
    for count_key, size_key in (("circles", "radius"), ("rectangles", "side")):
        if cfg[count_key] > 0 and cfg[size_key] is None:
            raise _err(name, f"generator.{size_key} is needed (m, or [min, max]) for {count_key}={cfg[count_key]}")
    shapes: list[Obstacle] = []
    if cfg["circles"]:
        r_lo, r_hi = cfg["radius"]  # ranges are [lo, hi] once normalized
        shapes += [Circle(0.0, 0.0, _r(r, dec)) for r in rng.uniform(r_lo, r_hi, cfg["circles"])]
    if cfg["rectangles"]:
        (s_lo, s_hi), (y_lo, y_hi) = cfg["side"], cfg["yaw"]
        sides = np.round(rng.uniform(s_lo, s_hi, (cfg["rectangles"], 2)), dec)
        # rounding may step past the range's end (π rounds up to 3.1416): clip back into it
        yaws = np.clip(np.round(rng.uniform(y_lo, y_hi, cfg["rectangles"]), dec), y_lo, y_hi)
        shapes += [Rectangle(0.0, 0.0, float(a), float(b), float(y)) for (a, b), y in zip(sides, yaws, strict=True)]
    if any((o.radius if isinstance(o, Circle) else min(o.width, o.height)) <= 0 for o in shapes):
        raise _err(name, f"rounded to {dec} decimals a size becomes 0")
    shapes.sort(key=lambda o: -bounding_area(o))  # largest first, as for scattered
    what = f"{cfg['circles']} circles and {cfg['rectangles']} rectangles"
    _precheck(cfg, name, shapes, what)
    placer = Placer(
        cfg["size"], cfg["min_gap"], cfg["wall_gap"], goal, cfg["goal_clearance"], cfg["region"], (), keepout
    )
    attempts = _place_random(cfg, name, rng, shapes, placer, what)
    return placer.obstacles, _declared_gap(cfg["min_gap"]), {"attempts": attempts}


def bounding_area(o: Obstacle) -> float:
    return math.pi * o.radius**2 if isinstance(o, Circle) else o.width * o.height


def _keep(o: Obstacle, goal: tuple[float, float], cfg: Mapping[str, Any], keepout: list) -> bool:
    """Lattice kinds drop what would block the goal or a declared start (and say how many)."""
    if float(point_distances(np.array([goal]), [o])[0, 0]) < cfg["goal_clearance"] - TOL:
        return False
    if keepout:
        pts = np.array([(x, y) for x, y, _ in keepout])
        if (point_distances(pts, [o])[:, 0] < np.array([d for *_, d in keepout]) - TOL).any():
            return False
    return True


def _grid(
    cfg: dict[str, Any],
    name: str,
    goal: tuple[float, float],
    keepout: list,
    resolve_ref: Callable[[str], Layout] | None,
) -> tuple[list[Obstacle], float | None, dict[str, Any]]:
    w, h = cfg["size"]
    x0, y0, x1, y1 = cfg["region"]
    if x0 < -TOL or y0 < -TOL or x1 > w + TOL or y1 > h + TOL:
        raise _err(name, f"generator.region: {cfg['region']} leaves the arena [0, {w:g}] x [0, {h:g}]")
    dec = cfg["decimals"]
    r, gap = _r(cfg["radius"], dec), _r(cfg["gap"], dec)
    # Work in integer units of 10^-decimals m so the rounded lattice keeps its gaps exactly.
    q = 10**dec
    pitch = round((2 * r + gap) * q)
    shift = (pitch + 1) // 2 if cfg["stagger"] else 0
    if cfg["stagger"]:  # smallest row pitch keeping the diagonal neighbours a full pitch apart
        need = pitch * pitch - (pitch - shift) ** 2
        row_pitch = math.isqrt(need - 1) + 1
    else:
        row_pitch = pitch
    ri = round(r * q)
    # Centre range in integer units (circles inside the region), then as many pitches as fit.
    lo_x, hi_x = math.ceil(x0 * q - 1e-6) + ri, math.floor(x1 * q + 1e-6) - ri
    lo_y, hi_y = math.ceil(y0 * q - 1e-6) + ri, math.floor(y1 * q + 1e-6) - ri
    if hi_x - lo_x < shift or hi_y < lo_y:
        raise _err(
            name, f"impossible request: generator.region {cfg['region']} is too small for one circle of radius {r:g} m"
        )
    cols = (hi_x - lo_x - shift) // pitch + 1
    rows = (hi_y - lo_y) // row_pitch + 1
    # Centred in the region (the slack split evenly, rounded down to whole units).
    cx = lo_x + (hi_x - lo_x - (cols - 1) * pitch - shift) // 2
    cy = lo_y + (hi_y - lo_y - (rows - 1) * row_pitch) // 2
    out: list[Obstacle] = []
    removed_goal = removed_excluded = 0
    for j in range(rows):
        for i in range(cols):
            c = Circle((cx + i * pitch + (shift if j % 2 else 0)) / q, (cy + j * row_pitch) / q, r)
            if any(
                float(
                    point_distances(
                        np.array([[c.x, c.y]]),
                        [Rectangle((b[0] + b[2]) / 2, (b[1] + b[3]) / 2, b[2] - b[0], b[3] - b[1])],
                    )[0, 0]
                )
                < r
                for b in cfg["exclude"]
            ):
                removed_excluded += 1
                continue
            if not _keep(c, goal, cfg, keepout):
                removed_goal += 1
                continue
            out.append(c)
    if not out:
        raise _err(name, "the grid is empty once the goal region, starts and exclude boxes are kept free")
    stats = {
        "rows": rows,
        "cols": cols,
        "removed_near_goal_or_starts": removed_goal,
        "removed_excluded": removed_excluded,
    }
    return out, _declared_gap((pitch - 2 * ri) / q), stats


def _warehouse(
    cfg: dict[str, Any],
    name: str,
    goal: tuple[float, float],
    keepout: list,
    resolve_ref: Callable[[str], Layout] | None,
) -> tuple[list[Obstacle], float | None, dict[str, Any]]:
    w, h = cfg["size"]
    dec = cfg["decimals"]
    q = 10**dec
    # Integer units of 10^-decimals m; shelf sizes to an even number of units, so every shelf
    # centre lands on the rounding grid and the aisles stay exactly as wide as written.
    length, depth = (2 * max(1, round(v * q / 2)) for v in cfg["shelf"])
    aisle = round(cfg["aisle"] * q)
    cross = aisle if cfg["cross_aisle"] is None else round(cfg["cross_aisle"] * q)
    cx, cy = cfg["center"] if cfg["center"] is not None else goal
    horizontal = cfg["orientation"] == "horizontal"
    # Along a row shelves follow each other (pitch length + cross); rows follow at depth + aisle.
    span_along = cfg["cols"] * length + (cfg["cols"] - 1) * cross
    span_across = cfg["rows"] * depth + (cfg["rows"] - 1) * aisle
    sx, sy = (span_along, span_across) if horizontal else (span_across, span_along)
    x0, y0 = round(cx * q - sx / 2), round(cy * q - sy / 2)  # the block's lower-left corner
    if x0 < 0 or y0 < 0 or x0 + sx > w * q + 1e-6 or y0 + sy > h * q + 1e-6:
        raise _err(
            name,
            f"impossible request: {cfg['rows']} rows x {cfg['cols']} shelves "
            f"{length / q:g} x {depth / q:g} m with aisles {aisle / q:g}/{cross / q:g} m "
            f"span {sx / q:.3f} x {sy / q:.3f} m around {[cx, cy]}, beyond the arena "
            f"[0, {w:g}] x [0, {h:g}]",
        )
    out: list[Obstacle] = []
    removed = 0
    for j in range(cfg["rows"]):
        for i in range(cfg["cols"]):
            a = i * (length + cross) + length // 2
            b = j * (depth + aisle) + depth // 2
            x, y = (x0 + a, y0 + b) if horizontal else (x0 + b, y0 + a)
            sw, sh = (length, depth) if horizontal else (depth, length)
            shelf = Rectangle(x / q, y / q, sw / q, sh / q, 0.0)
            if not _keep(shelf, goal, cfg, keepout):
                removed += 1
                continue
            out.append(shelf)
    if not out:
        raise _err(name, "every shelf blocks the goal region or a start")
    return out, _declared_gap(min(aisle, cross) / q), {"removed_near_goal_or_starts": removed}


_BUILDERS: dict[str, Callable[..., tuple[list[Obstacle], float | None, dict[str, Any]]]] = {
    "scattered": _scattered,
    "grid": _grid,
    "mixed": _mixed,
    "warehouse": _warehouse,
}


def describe_kinds() -> str:
    """Every generator kind with its fields, defaults and units (for docs and errors)."""
    lines = []
    for kind, spec in KINDS.items():
        lines.append(f"{kind}:")
        for key, (ftype, default, doc) in spec.items():
            d = "required" if default is _REQUIRED else f"default {default!r}"
            lines.append(f"  {key} ({ftype}, {d}): {doc}")
    return "\n".join(lines)


__all__ = ["KINDS", "describe_kinds", "generate", "normalize"]
