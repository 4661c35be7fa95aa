"""Agents: the Policy protocol and frame stacking, the APF baseline, and (in fbcl.agents.dqn*) the
DQN on TorchRL. Importing this package stays light: torch loads only with the DQN modules."""

from fbcl.agents.apf import ApfPolicy
from fbcl.agents.policy import ConstantPolicy, FrameStack, Policy, RandomPolicy, policy_config, policy_from_config

__all__ = ["ApfPolicy", "ConstantPolicy", "FrameStack", "Policy", "RandomPolicy", "policy_config", "policy_from_config"]
