"""The typed schema shared by every generator kind, and the checks that read it.

Each kind is one ``@dataclass`` (in its own module) built on :class:`GeneratorConfig`: its fields'
types say what a value may be (``float``: a finite number, in m unless its doc says otherwise;
:data:`Pair`, :data:`Box`, :data:`Range`, ...), its defaults what an absent or null key means, and
a field without a default is required. :func:`parse` turns a ``generator:`` block into that
dataclass before any work: an unknown key, a missing one or a value of the wrong type fails with an
error naming the key, the value and what is allowed, as the config checks in ``fbcl.config`` do;
then the value checks (:func:`check_values`) refuse what no kind can use (a negative gap, a size
<= 0, ...).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar, TypeVar

import numpy as np

from fbcl.layouts.model import Layout, LayoutError, Obstacle

# Field shapes besides float, int, bool and str (the tag is the shape describe_kinds prints):
Pair = Annotated[list[float], "pair"]  # [a, b]
Box = Annotated[list[float], "box"]  # m, [x_min, y_min, x_max, y_max] with x_min < x_max, y_min < y_max
Range = Annotated[list[float], "range"]  # one value v or [min, max]; parsed to [v, v] or [min, max]
LayoutName = Annotated[str, "ref"]  # a conf/obstacles/ layout name or a layout file path

# What a kind's builder returns: the obstacles, the layout's declared min_gap, and the statistics
# recorded in the layout's ``source`` beside the generator block.
Built = tuple[list[Obstacle], float | None, dict[str, Any]]
Keepout = list[tuple[float, float, float]]  # (x m, y m, distance m) every obstacle edge keeps away from
ResolveRef = Callable[[str], Layout]

C = TypeVar("C", bound="GeneratorConfig")


def param(default: Any = dataclasses.MISSING, doc: str = "") -> Any:
    """A schema field with its documentation (unit first, then meaning); no default = required."""
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: copy.deepcopy(default), metadata={"doc": doc})
    return dataclasses.field(default=default, metadata={"doc": doc})


def generator_error(name: str, text: str) -> LayoutError:
    """The error every generator raises: ``obstacles.generator (NAME): text``."""
    return LayoutError(f"obstacles.generator ({name}): {text}")


@dataclass(kw_only=True)
class GeneratorConfig:
    """The fields every kind has; a kind subclasses it and implements :meth:`build`."""

    KIND: ClassVar[str] = ""

    kind: str = param(doc="generator kind")
    seed: int = param(doc="seed of the layout's own random stream (never the run seed)")
    size: Pair = param([2.0, 2.0], "m, arena [width x, height y] the layout is made for")
    goal_clearance: float = param(
        0.15,
        "m, obstacle edges keep this far from the goal (>= "
        "goal_radius 0.1 + robot radius 0.035 keeps the goal region clear)",
    )
    start_clearance: float = param(
        0.04, "m, obstacle edges keep this far from declared start positions (robot radius 0.035 + 5 mm)"
    )
    decimals: int = param(4, "decimal places coordinates and sizes are rounded to (4: 0.1 mm)")

    def check(self, name: str) -> None:
        """Checks of this kind's own values, run after :func:`check_values`."""

    def build(self, name: str, goal: tuple[float, float], keepout: Keepout, resolve_ref: ResolveRef | None) -> Built:
        """The obstacles of this config around ``goal``, keeping ``keepout`` free."""
        raise NotImplementedError(self.KIND)

    def to_dict(self) -> dict[str, Any]:
        """Every field in schema order, defaults filled in (what ``source.generator`` records)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(kw_only=True)
class LatticeConfig(GeneratorConfig):
    """A kind without randomness: its seed is only recorded."""

    seed: int = param(0, "recorded only: a lattice has no randomness")


# ---------------------------------------------------------------------------------------- parsing
def _number(value: Any, key: str, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise generator_error(name, f"generator.{key}: {value!r} is not a finite number")
    return float(value)


def _parse_value(shape: str, value: Any, key: str, name: str) -> Any:
    """Type-check one field value; ranges become [lo, hi] (equal for a single value)."""
    if shape == "float":
        return _number(value, key, name)
    if shape == "int":
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise generator_error(name, f"generator.{key}: {value!r} must be an integer")
        return int(value)
    if shape == "bool":
        if not isinstance(value, bool):
            raise generator_error(name, f"generator.{key}: {value!r} must be true or false")
        return value
    if shape in ("str", "ref"):
        if not isinstance(value, str) or not value:
            raise generator_error(name, f"generator.{key}: {value!r} must be a non-empty string")
        return value
    seq = isinstance(value, Sequence) and not isinstance(value, (str, bytes))
    if shape == "range":
        if not seq:
            v = _number(value, key, name)
            return [v, v]
        if len(value) != 2:
            raise generator_error(name, f"generator.{key}: {list(value)!r} must be one value or [min, max]")
        lo, hi = (_number(v, key, name) for v in value)
        if lo > hi:
            raise generator_error(name, f"generator.{key}: [{lo}, {hi}] has min > max")
        return [lo, hi]
    if shape in ("pair", "box"):
        n = 2 if shape == "pair" else 4
        if not seq or len(value) != n:
            form = "[a, b]" if n == 2 else "[x_min, y_min, x_max, y_max]"
            raise generator_error(name, f"generator.{key}: {value!r} must be {form} (m)")
        out = [_number(v, key, name) for v in value]
        if shape == "box" and not (out[0] < out[2] and out[1] < out[3]):
            raise generator_error(name, f"generator.{key}: {out} must have x_min < x_max and y_min < y_max")
        return out
    if shape == "floats":
        if not seq:
            raise generator_error(name, f"generator.{key}: {value!r} must be a list of numbers")
        return [_number(v, key, name) for v in value]
    if shape == "boxes":
        if not seq:
            raise generator_error(name, f"generator.{key}: {value!r} must be a list of boxes")
        return [_parse_value("box", v, f"{key}[{i}]", name) for i, v in enumerate(value)]
    raise AssertionError(shape)


def _shape(hint: Any) -> str:
    """The shape name of a field's type: float, int, bool, str, an Annotated alias's name, or
    floats / boxes for a list of numbers / of boxes; ``X | None`` is X's."""
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        (hint,) = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) is Annotated:
        return str(hint.__metadata__[0])
    if typing.get_origin(hint) is list:
        (item,) = typing.get_args(hint)
        return "boxes" if typing.get_origin(item) is Annotated else "floats"
    return {float: "float", int: "int", bool: "bool", str: "str"}[hint]


_SHAPES: dict[type[GeneratorConfig], dict[str, str]] = {}


def _shapes(schema: type[GeneratorConfig]) -> dict[str, str]:
    if schema not in _SHAPES:
        hints = typing.get_type_hints(schema, include_extras=True)
        _SHAPES[schema] = {f.name: _shape(hints[f.name]) for f in dataclasses.fields(schema)}
    return _SHAPES[schema]


def fields_of(schema: type[GeneratorConfig]) -> list[tuple[str, str, Any, str]]:
    """(key, shape, default or ``dataclasses.MISSING`` when required, doc) per field, in order;
    a default list is a fresh copy."""
    shapes = _shapes(schema)
    out = []
    for f in dataclasses.fields(schema):
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = dataclasses.MISSING
        out.append((f.name, shapes[f.name], default, str(f.metadata.get("doc", ""))))
    return out


def parse(schema: type[C], generator: Mapping[str, Any], name: str) -> C:
    """``generator`` as a ``schema`` instance: unknown keys refused, each value type-checked (a
    null or absent key takes the default; a required one is refused), then the value checks."""
    spec = fields_of(schema)
    allowed = [key for key, *_ in spec]
    unknown = sorted(set(generator) - set(allowed))
    if unknown:
        raise generator_error(
            name, f"unknown field(s) {unknown} for a {schema.KIND!r} generator; allowed: {sorted(allowed)}"
        )
    values: dict[str, Any] = {}
    for key, shape, default, _doc in spec:
        if generator.get(key) is None:
            if default is dataclasses.MISSING:
                required = [k for k, _, d, _ in spec if d is dataclasses.MISSING]
                raise generator_error(
                    name, f"generator.{key} is missing for a {schema.KIND!r} generator (needs {required})"
                )
            values[key] = default
        else:
            values[key] = _parse_value(shape, generator[key], key, name)
    cfg = schema(**values)
    check_values(cfg, name)
    cfg.check(name)
    return cfg


# ------------------------------------------------------------------------------------ value checks
NONNEGATIVE_LENGTHS = ("goal_clearance", "start_clearance", "min_gap", "wall_gap", "gap", "aisle", "cross_aisle")
COUNTS = ("count", "circles", "rectangles", "pockets", "bars")  # integers >= 0
AT_LEAST_ONE = ("rows", "cols", "max_attempts")
POSITIVE_SIZES = ("radius", "side", "radii", "shelf", "size")  # m, every value > 0


def check_values(cfg: GeneratorConfig, name: str) -> None:
    """Refuse values no kind can use; the error names the key and the value."""
    for key in NONNEGATIVE_LENGTHS:
        value = getattr(cfg, key, None)
        if value is not None and value < 0:
            raise generator_error(name, f"generator.{key}: {value} must be >= 0 (m)")
    for key in COUNTS:
        value = getattr(cfg, key, None)
        if value is not None and value < 0:
            raise generator_error(name, f"generator.{key}: {value} must be >= 0")
    for key in AT_LEAST_ONE:
        value = getattr(cfg, key, None)
        if value is not None and value < 1:
            raise generator_error(name, f"generator.{key}: {value} must be >= 1")
    for key in POSITIVE_SIZES:
        value = getattr(cfg, key, None)
        if value is None:
            continue
        values = value if isinstance(value, list) else [value]
        if any(v <= 0 for v in values):
            raise generator_error(name, f"generator.{key}: {value} must be > 0 (m)")
    if not 0 <= cfg.decimals <= 9:
        raise generator_error(name, f"generator.decimals: {cfg.decimals} must lie in [0, 9]")
