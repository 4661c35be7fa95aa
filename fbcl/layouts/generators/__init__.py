"""Layout generators: a ``generator:`` config block (with a seed) becomes a checked Layout.

This package owns the registry of kinds and the entry points (:func:`generate`, :func:`normalize`,
:func:`describe_kinds`); each kind is a typed schema with its builder in its own module:

- ``scattered``: circles of one radius, a radius range, or an explicit list of radii, dropped at
  random positions one at a time keeping ``min_gap`` edge to edge (optionally added to a ``base``
  layout's obstacles, as the paper's T3 adds four circles to T2).
- ``grid``: equal circles on a square (or, with ``stagger``, hexagonal) lattice filling a region,
  neighbouring edges exactly ``gap`` apart.
- ``mixed``: circles and rectangles of random sizes and yaws, keeping ``min_gap``.
- ``warehouse``: rows of rectangular shelves separated by aisles, centred on a point.
- ``dead_ends``: U-shaped pockets whose mouths face away from the goal, and long thin bars.

``schema`` holds the fields every kind shares and the checks run before any work, ``placement`` the
sampling, packing and retry logic the random kinds share. Every kind leaves the goal region clear
(``goal_clearance``), keeps declared start poses free (``start_clearance``) and is deterministic:
the same config (seed included) gives the same list, coordinates rounded to ``decimals`` places
*before* they are checked, so the stored list meets its constraints exactly as written. Random
kinds draw from ``numpy.random.default_rng(seed)``.

Imports ``model``, ``geometry`` and ``checks``, never the modules that turn references into
layouts: a ``scattered`` generator's ``base`` reference is looked up through the ``resolve_ref``
function the caller passes (:func:`fbcl.layouts.resolve.generate` and ``layout_from_config`` pass
:func:`fbcl.layouts.resolve.resolve_layout_ref`).
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from fbcl.layouts.generators.dead_ends import DeadEndsConfig
from fbcl.layouts.generators.grid import GridConfig
from fbcl.layouts.generators.mixed import MixedConfig
from fbcl.layouts.generators.scattered import ScatteredConfig
from fbcl.layouts.generators.schema import GeneratorConfig, fields_of, generator_error, parse
from fbcl.layouts.generators.warehouse import WarehouseConfig
from fbcl.layouts.model import Layout, _pose, canonical_name

log = logging.getLogger(__name__)

# kind -> its schema (fields, defaults, units) and builder
KINDS: dict[str, type[GeneratorConfig]] = {
    schema.KIND: schema for schema in (ScatteredConfig, GridConfig, MixedConfig, WarehouseConfig, DeadEndsConfig)
}


def parse_generator(generator: Mapping[str, Any], name: str = "LAYOUT") -> GeneratorConfig:
    """The generator config as its kind's checked schema (an OmegaConf node or a plain mapping)."""
    fields: object = generator
    if hasattr(generator, "_content"):  # an OmegaConf node
        from omegaconf import OmegaConf

        fields = OmegaConf.to_container(generator, resolve=True)
    if not isinstance(fields, Mapping):
        raise generator_error(name, f"expected a mapping like {{kind: scattered, seed: 0, ...}}, got {fields!r}")
    kind = fields.get("kind")
    if not isinstance(kind, str) or kind not in KINDS:
        raise generator_error(name, f"generator.kind: {kind!r} is not a generator kind; allowed: {sorted(KINDS)}")
    return parse(KINDS[kind], fields, name)


def normalize(generator: Mapping[str, Any], name: str = "LAYOUT") -> dict[str, Any]:
    """The generator config with every field type-checked and defaults filled (what ``source`` records)."""
    return parse_generator(generator, name).to_dict()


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
    cfg = parse_generator(generator, name)
    w, h = cfg.size
    goal_xy = (float(goal[0]), float(goal[1])) if goal is not None else (w / 2, h / 2)
    poses = None if starts is None else tuple(_pose(s, f"starts[{i}]") for i, s in enumerate(starts))
    keepout = [(x, y, cfg.start_clearance) for x, y, _ in (poses or ())]
    obstacles, min_gap, stats = cfg.build(name, goal_xy, keepout, resolve_ref)
    plain = {k: v for k, v in cfg.to_dict().items() if v is not None}
    layout = Layout(
        name=name,
        obstacles=tuple(obstacles),
        goal=(float(goal[0]), float(goal[1])) if goal is not None else None,
        min_gap=min_gap,
        starts=poses,
        source={"generator": plain, **stats},
    )
    log.debug("generated %s: %d obstacles (%s)", name, len(obstacles), cfg.kind)
    return layout


def describe_kinds() -> str:
    """Every generator kind with its fields, defaults and units (for docs and errors)."""
    lines = []
    for kind, schema in KINDS.items():
        lines.append(f"{kind}:")
        for key, shape, default, doc in fields_of(schema):
            d = "required" if default is dataclasses.MISSING else f"default {default!r}"
            lines.append(f"  {key} ({shape}, {d}): {doc}")
    return "\n".join(lines)


__all__ = ["KINDS", "GeneratorConfig", "describe_kinds", "generate", "normalize", "parse_generator"]
