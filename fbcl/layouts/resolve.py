"""Turn an ``obstacles`` config node (conf/obstacles/NAME.yaml, or ``obstacles.file=PATH``) into a Layout."""

from __future__ import annotations

from typing import Any

from omegaconf import DictConfig, OmegaConf

from fbcl.layouts.model import Layout, LayoutError, layout_from_dict, load_layout


def layout_from_config(node: Any) -> Layout:
    """The layout an ``obstacles`` config names: a file, a generator, or an explicit list."""
    data = OmegaConf.to_container(node, resolve=True) if isinstance(node, DictConfig) else dict(node)
    if data.get("file"):
        return load_layout(data["file"])
    name = data.get("name")
    if not name or name == "???":
        raise LayoutError("obstacles.name: a layout config needs a name (e.g. T2)")
    generator = data.get("generator")
    if generator:
        if data.get("obstacles"):
            raise LayoutError(f"obstacles ({name}): give either an explicit 'obstacles' list or a "
                              f"'generator', not both")
        from fbcl.layouts.generators import generate  # generators import the model, not this module

        return generate(generator, name=name, goal=data.get("goal"), starts=data.get("starts"))
    explicit = {k: data.get(k) for k in ("name", "obstacles", "goal", "min_gap", "starts", "source")
                if data.get(k) is not None}
    return layout_from_dict(explicit)
