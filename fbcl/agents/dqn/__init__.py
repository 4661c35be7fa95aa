"""The DQN on TorchRL, split along TorchRL's own roles: :mod:`.modules` (the Q-network and the
greedy policy), :mod:`.data` (transitions, replay, n-step returns), :mod:`.objectives` (the loss),
:mod:`.agent` (exploration, updates, targets, the learner's state) and :mod:`.checkpoint`."""

from fbcl.agents.dqn.agent import Counters, DQNAgent
from fbcl.agents.dqn.checkpoint import CHECKPOINT_FORMAT, check_compatible, load_checkpoint, load_greedy_policy
from fbcl.agents.dqn.modules import GreedyPolicy, build_q_network, observation_scale

__all__ = [
    "CHECKPOINT_FORMAT",
    "Counters",
    "DQNAgent",
    "GreedyPolicy",
    "build_q_network",
    "check_compatible",
    "load_checkpoint",
    "load_greedy_policy",
    "observation_scale",
]
