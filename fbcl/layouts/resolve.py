"""Turn layout references and ``obstacles`` config nodes into Layouts.

A reference (:func:`resolve_layout_ref`) is a conf/obstacles/ name or a layout file path
(:func:`fbcl.layouts.model.is_layout_file` tells which); a config node (:func:`layout_from_config`:
conf/obstacles/NAME.yaml, or ``obstacles.file=PATH``) holds an explicit list, a generator or a file.

Every layout returned here has passed :func:`fbcl.layouts.checks.check_layout` (unless the caller
asks for ``check=False`` to collect the violations itself, as ``fbcl layouts check`` does).

Role: config references -> layouts, including the conf/obstacles/ lookup and generators whose
``base`` is itself a reference (:func:`generate`). Imports ``model``, ``checks`` and
``generators``; :mod:`fbcl.layouts.suite` builds on it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, cast

import yaml
from omegaconf import DictConfig, OmegaConf

from fbcl.layouts.checks import check_layout
from fbcl.layouts.generators import generate as _generate
from fbcl.layouts.model import Layout, LayoutError, canonical_name, is_layout_file, layout_from_dict

# The obstacles config keys (fbcl.config.obstacles.ObstaclesConfig); a layout file may use the same.
_CONFIG_KEYS = ("name", "file", "obstacles", "generator", "goal", "min_gap", "starts", "source")

DEFAULT_ARENA: dict[str, Any] = {"size": (2.0, 2.0), "goal": (1.0, 1.0), "goal_radius": 0.1, "robot_radius": 0.035}


def arena_params(cfg: Any) -> dict[str, Any]:
    """``size``, ``goal``, ``goal_radius`` and ``robot_radius`` of a full config, for the checks."""
    return {
        "size": tuple(float(v) for v in cfg.world.size),
        "goal": tuple(float(v) for v in cfg.world.goal),
        "goal_radius": float(cfg.world.goal_radius),
        "robot_radius": float(cfg.robot.diameter) / 2,
    }


def _plain(node: Any) -> dict[str, Any]:
    if isinstance(node, DictConfig):
        out = OmegaConf.to_container(node, resolve=True)
        assert isinstance(out, dict)  # a DictConfig's container is a dict
        return cast(dict[str, Any], out)  # omegaconf types keys as DictKeyType; a layout config's are str
    if not isinstance(node, Mapping):
        raise LayoutError(f"obstacles: expected a mapping (a layout config), got {node!r}")
    return dict(node)


# ------------------------------------------------------------------------------------ references
def obstacles_dir() -> Path:
    from fbcl.config.loader import conf_dir  # on use: it loads hydra, and fbcl.config calls into fbcl.layouts

    return conf_dir() / "obstacles"


def available_layouts() -> dict[str, Path]:
    """Canonical name (the file stem, upper-cased) -> its file, sorted by name: fbcl's conf/obstacles/
    and the obstacles/ folder of each config directory a user put on the search path. A user's
    layout may not take the name of another (it would silently replace V1, say)."""
    from fbcl.config.loader import user_conf_dirs

    found = {canonical_name(p.stem): p for p in sorted(obstacles_dir().glob("*.yaml"))}
    for folder in user_conf_dirs():
        for path in sorted((folder / "obstacles").glob("*.yaml")):
            name = canonical_name(path.stem)
            if name in found and found[name] != path:
                raise LayoutError(
                    f"layout {name}: {path} and {found[name]} both define it; rename one (a layout's "
                    f"name is its metric key)"
                )
            found[name] = path
    return dict(sorted(found.items()))


def resolve_layout_ref(ref: str, check: bool = True, **arena: Any) -> Layout:
    """A layout by conf/obstacles/ name (case-insensitive: "v1" or "V1") or by layout file path."""
    if not isinstance(ref, str) or not ref.strip():
        raise LayoutError(f"layout reference {ref!r}: give a conf/obstacles name (e.g. v1) or a file path")
    ref = ref.strip()
    if is_layout_file(ref):
        layout = load_layout_file(ref)
        if check:
            check_layout(layout, **{**DEFAULT_ARENA, **arena})
        return layout
    known = available_layouts()
    path = known.get(canonical_name(ref))
    if path is None:
        raise LayoutError(
            f"layout {ref!r} is not in {obstacles_dir()} or a config directory on the search path; available: "
            f"{[n.lower() for n in known]} (or give a layout file path: an entry "
            f"with '/' or ending in .yaml)"
        )
    data = yaml.safe_load(path.read_text()) or {}
    data.setdefault("name", path.stem)
    try:
        return layout_from_config(data, check=check, **arena)
    except LayoutError as exc:
        raise LayoutError(f"{path.name}: {exc}") from None


def generate(
    generator: Any, name: str, goal: Sequence[float] | None = None, starts: Sequence[Sequence[float]] | None = None
) -> Layout:
    """:func:`fbcl.layouts.generators.generate` with a ``base`` reference resolved by
    :func:`resolve_layout_ref` (checked against the default arena)."""
    return _generate(generator, name, goal, starts, resolve_ref=resolve_layout_ref)


def load_layout_file(path: str | Path) -> Layout:
    """A layout file: the explicit layout format, or an obstacles config with a ``generator`` block.

    Not checked here (``layout_from_config`` checks); its name defaults to the file's stem.
    """
    path = Path(path)
    if not path.is_file():
        raise LayoutError(f"obstacles.file: {str(path)!r} does not exist")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise LayoutError(f"obstacles.file: {str(path)!r} is not valid YAML: {exc}") from None
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise LayoutError(f"{path}: a layout file must be a mapping with an 'obstacles' list")
    data = dict(data)
    data.setdefault("name", path.stem)
    if data.get("file"):
        raise LayoutError(f"{path}: a layout file cannot point at another file ('file' key)")
    try:
        return _build(data, check=False)
    except LayoutError as exc:
        raise LayoutError(f"{path}: {exc}") from None


def _build(data: Mapping[str, Any], check: bool, **arena: Any) -> Layout:
    unknown = sorted(set(data) - set(_CONFIG_KEYS))
    if unknown:
        raise LayoutError(f"layout: unknown key(s) {unknown}; allowed: {sorted(_CONFIG_KEYS)}")
    if data.get("file"):
        layout = load_layout_file(data["file"])
    else:
        name = data.get("name")
        if not name or name == "???":
            raise LayoutError("obstacles.name: a layout config needs a name (e.g. T2)")
        generator = data.get("generator")
        if generator:
            if data.get("obstacles"):
                raise LayoutError(
                    f"obstacles ({name}): give either an explicit 'obstacles' list or a 'generator', not both"
                )
            if data.get("source"):
                raise LayoutError(
                    f"obstacles ({name}): a generated layout records its own 'source'; remove the 'source' key"
                )
            layout = generate(generator, name=name, goal=data.get("goal"), starts=data.get("starts"))
            if data.get("min_gap") is not None:  # a declared gap overrides the generator's own
                layout = layout_from_dict({**layout.to_dict(), "min_gap": data["min_gap"]})
        else:
            explicit = {
                k: data.get(k)
                for k in ("name", "obstacles", "goal", "min_gap", "starts", "source")
                if data.get(k) is not None
            }
            layout = layout_from_dict(explicit)
    if check:
        check_layout(layout, **{**DEFAULT_ARENA, **arena})
    return layout


def layout_from_config(
    node: Any,
    *,
    check: bool = True,
    size: Sequence[float] = (2.0, 2.0),
    goal: Sequence[float] = (1.0, 1.0),
    goal_radius: float = 0.1,
    robot_radius: float = 0.035,
) -> Layout:
    """The layout an ``obstacles`` config names: a file, a generator, or an explicit list.

    Checked (:func:`fbcl.layouts.checks.check_layout`) against the arena given here; pass
    ``**arena_params(cfg)`` to check against the configured world and robot.
    """
    return _build(_plain(node), check, size=size, goal=goal, goal_radius=goal_radius, robot_radius=robot_radius)
