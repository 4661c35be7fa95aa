"""What a run is called and what it says about itself: the default run name, read from the resolved
config and the job's overrides with each command's own words, and the description a caller that
does not hold the run's Tracker hands it (:func:`run_description`)."""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from fbcl.config.obstacles import is_layout_file

_MAX_RUN_NAME = 200

# set by ``run_description``; a Tracker started inside that block takes it
_PENDING_DESCRIPTION: contextvars.ContextVar[str | None] = contextvars.ContextVar("fbcl_description", default=None)

# Override keys the default run name leaves out: they do not change what a run computes
_NAME_SKIP = ("resume", "out", "logger", "hydra")


def _dig(container: Mapping[str, Any], dotted: str) -> Any:
    node: Any = container
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _layout_label(ref: Any) -> str:
    """A layout reference as its canonical name: ``t2`` -> ``T2``, a file by its stem."""
    text = str(ref)
    return Path(text).stem if is_layout_file(text) else text.upper()


def _obstacles_label(container: Mapping[str, Any]) -> str | None:
    if _dig(container, "obstacles.file"):
        return Path(str(_dig(container, "obstacles.file"))).stem
    name = _dig(container, "obstacles.name")
    return None if name in (None, "", "???") else str(name)


def _number(value: Any) -> str:
    return format(value, "g") if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)


def default_run_name(
    command: str, container: Mapping[str, Any], overrides: Sequence[str] = (), verb: str | None = None
) -> str:
    """What ran, from the resolved config, then the job's other command-line overrides.

    ``train feedback seed=0 p=0.99``, ``train single T2 seed=1 p=0.99``, ``validate apf paper``,
    ``validate checkpoint paper``, ``rollout apf V3``, ``report table4`` (the verb), each followed
    by the overrides the name does not already say (``experiment=smoke``; ``resume``, ``out``,
    ``logger.*`` and ``hydra.*`` left out). At most 200 characters.
    """
    parts = [command] + ([verb] if verb else [])
    said: set[str] = set()  # override keys the parts already say
    if command == "train":
        kind = _dig(container, "curriculum.kind")
        if kind is not None:
            parts.append(str(kind))
            said |= {"curriculum", "curriculum.kind"}
        if kind == "single":
            layouts = _dig(container, "curriculum.layouts") or []
            label = _layout_label(layouts[0]) if layouts else _obstacles_label(container)
            if label:
                parts.append(label)
                said |= {"curriculum.layouts", "obstacles", "obstacles.name", "obstacles.file"}
        if _dig(container, "seed") is not None:
            parts.append(f"seed={_number(_dig(container, 'seed'))}")
            said.add("seed")
        p = _dig(container, "curriculum.p_success")
        if p is not None:
            parts.append(f"p={_number(p)}")
            said.add("curriculum.p_success")
            if _dig(container, "validation.p_success") == p:  # the curriculum's p interpolates it
                said.add("validation.p_success")
    elif command in ("validate", "rollout"):
        scripted = command == "rollout" and _dig(container, "rollout.actions") is not None
        kind = "scripted" if scripted else _dig(container, "policy.kind")
        if kind is not None:
            parts.append(str(kind))
            said |= {"policy", "policy.kind"}
        if command == "validate":
            suite = _dig(container, "validation.name")
            if suite:
                parts.append(str(suite))
                said |= {"validation", "validation.name"}
        elif (label := _obstacles_label(container)) is not None:
            parts.append(label)
            said |= {"obstacles", "obstacles.name", "obstacles.file"}
    for override in overrides:
        key = override.lstrip("+~").split("=", 1)[0].split("@", 1)[0]
        if key in said or any(key == skip or key.startswith((skip + ".", skip + "/")) for skip in _NAME_SKIP):
            continue
        parts.append(override)
    return " ".join(parts)[:_MAX_RUN_NAME]


def rates_summary(rates: Mapping[str, float], mean: float | None = None) -> str:
    """``V1 1.000 V2 0.998 mean 0.999``: success rate per layout, then their mean (for descriptions)."""
    text = " ".join(f"{name} {float(rate):.3f}" for name, rate in rates.items())
    return text if mean is None else f"{text} mean {float(mean):.3f}"


@contextlib.contextmanager
def run_description(text: str) -> Iterator[None]:
    """A Tracker started inside this block that ends FINISHED gets ``text`` as its description,
    unless it sets its own (``Tracker.set_description``): for a caller that can sum a run up but
    does not hold its Tracker."""
    token = _PENDING_DESCRIPTION.set(str(text))
    try:
        yield
    finally:
        _PENDING_DESCRIPTION.reset(token)


def pending_description() -> str | None:
    """The text of the :func:`run_description` block this code runs in, if any."""
    return _PENDING_DESCRIPTION.get()
