"""Agents: the Policy protocol and frame stacking, the APF baseline, and (in fbcl.agents.dqn*) the
DQN on TorchRL. Importing this package stays light: torch loads only with the DQN modules, and the
names below load on first use (``fbcl.agents.policy`` alone does not load the APF)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from fbcl.lazy import lazy_exports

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

__all__ = [
    "ApfPolicy",
    "ConstantPolicy",
    "FrameStack",
    "Policy",
    "RandomPolicy",
    "StatefulPolicy",
    "policy_config",
    "policy_from_config",
]

_HOME = {name: "fbcl.agents.policy" for name in __all__} | {"ApfPolicy": "fbcl.agents.apf"}


__getattr__ = lazy_exports(__name__, _HOME, globals())
