"""Agents: the Policy protocol and frame stacking, the APF baseline, and (in fbcl.agents.dqn*) the
DQN on TorchRL. Importing this package stays light: torch loads only with the DQN modules, and the
names below load on first use (``fbcl.agents.policy`` alone does not load the APF)."""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fbcl.agents.apf import ApfPolicy
    from fbcl.agents.policy import (
        ConstantPolicy,
        FrameStack,
        Policy,
        RandomPolicy,
        policy_config,
        policy_from_config,
    )

__all__ = ["ApfPolicy", "ConstantPolicy", "FrameStack", "Policy", "RandomPolicy", "policy_config", "policy_from_config"]

_HOME = {name: "fbcl.agents.policy" for name in __all__} | {"ApfPolicy": "fbcl.agents.apf"}


def __getattr__(name: str) -> object:
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_HOME[name]), name)
    globals()[name] = value  # once: later lookups find it without this hook
    return value
