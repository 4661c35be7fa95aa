"""The DQN's objective (TorchRL's "objectives" role): ``FusedDQNLoss``, TorchRL's ``DQNLoss`` with a
``forward`` that computes the same loss on plain tensors.

Why: updates take ~90 % of a training round, and at this network size ``DQNLoss.forward`` spends
8 % (2 torch threads) to 19 % (1 thread) of an update in tensordict bookkeeping and parameter swaps
(benchmarks/bench_train.py). The subclass keeps DQNLoss's parameters (online and target, which
``HardUpdate`` moves) and its state dict; only the arithmetic is done directly. The parent's
``forward`` is the reference the tests check this one against, in value and gradient.

The networks run as their layers' own functions (``F.linear`` on the online weights or, for the
target, on the target's tensors read in place) instead of swapping the target's tensors into the
module: the same operations on the same tensors, so the same bits, without the swap and the module
calls (0.2 ms of a 4.3 ms update, 1 or 2 threads). benchmarks/bench_update.py times this against
the former code and what was tried and not adopted (one online pass over s and s′ together, fused Adam).
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from tensordict import NestedKey, TensorDict, TensorDictBase
from torch import nn
from torchrl.modules import MLP, QValueActor
from torchrl.objectives import DQNLoss

from fbcl.agents.dqn.modules import ObservationScale
from fbcl.envs import STACK_KEY

# a layer of a network run as its function: the module, and the keys of its tensors in the loss's
# parameter tensordicts (weight and bias of a Linear, the scale of an ObservationScale, none else)
_Layer = tuple[nn.Module, tuple[NestedKey, ...]]


def _sequential_layers(module: nn.Module, key: tuple[str, ...]) -> list[_Layer] | None:
    """``module``'s leaf layers in call order, when it is nested ``nn.Sequential`` containers (a
    torchrl ``MLP`` with an int ``out_features`` is one: its forward on one input is Sequential's) of
    ``Linear``, ``ObservationScale`` and parameter-free layers; None for anything else."""
    if type(module) is nn.Sequential or (type(module) is MLP and isinstance(module.out_features, int)):
        layers: list[_Layer] = []
        for name, child in module.named_children():
            inner = _sequential_layers(child, (*key, name))
            if inner is None:
                return None
            layers += inner
        return layers
    if type(module) is nn.Linear:
        return [(module, ((*key, "weight"), (*key, "bias")) if module.bias is not None else ((*key, "weight"),))]
    if type(module) is ObservationScale:
        return [(module, ((*key, "scale"),))]
    if next(module.parameters(), None) is None and next(module.buffers(), None) is None:
        return [(module, ())]
    return None


class FusedDQNLoss(DQNLoss):
    """DQNLoss (delayed target, optionally double DQN) with advantage learning, on plain tensors.

    The target of a transition (s, a, R, s′, m steps) is

        R − α (max_b Q′(s, b) − Q′(s, a)) + γ^m (1 − terminated) Q′(s′, a*),

    Q′ the target network, a* = argmax Q(s′) for double DQN, else argmax Q′(s′).

    Advantage learning (Bellemare et al. 2016, "Increasing the action gap"), α = ``advantage_learning``:
    at 0.1 s per step one action's effect on the return is a few hundredths of a Q value (measured:
    FF over TR by 0.01–0.08 at Q ≈ 1–3), so approximation noise flips the greedy action and
    validation swings; the α term widens the gaps between actions to about 1/(1 − α) times theirs
    while leaving the greedy action's value alone. α = 0 is plain DQN.
    """

    def __init__(
        self, actor: QValueActor, *, loss_function: str, double_dqn: bool, gamma: float, advantage_learning: float
    ) -> None:
        super().__init__(actor, loss_function=loss_function, delay_value=True, double_dqn=double_dqn)
        self.make_value_estimator(gamma=gamma)  # the parent's forward, the tests' reference
        self.discount = float(gamma)
        self.advantage_learning = float(advantage_learning)
        # the Q-network's layers, keyed as in the parameter tensordicts (under the actor's path to it);
        # None: a network of other layers runs as a module, the target swapped in
        path = next(name for name, m in self.value_network.named_modules() if m is self.q_network)
        self._layers = _sequential_layers(self.q_network, tuple(path.split(".")) if path else ())

    @property
    def q_network(self) -> nn.Module:
        """The plain network inside the actor; its parameters are the online ones."""
        return self.value_network.module[0].module

    def online_q(self, x: torch.Tensor) -> torch.Tensor:
        """Q(x) of the online network (what ``q_network(x)`` computes, bit for bit)."""
        if self._layers is None:
            return self.q_network(x)
        for layer, _ in self._layers:
            if type(layer) is nn.Linear:
                x = F.linear(x, layer.weight, layer.bias)
            elif type(layer) is ObservationScale:
                x = x * layer.scale
            else:
                x = layer(x)
        return x

    @torch.no_grad()
    def target_q(self, x: torch.Tensor) -> torch.Tensor:
        """Q′(x) of the target network (what ``q_network(x)`` computes with the target's tensors)."""
        if self._layers is None:
            with self.target_value_network_params.to_module(self.value_network, preserve_module_state=False):
                return self.q_network(x)
        params = self.target_value_network_params
        for layer, keys in self._layers:
            if type(layer) is nn.Linear:
                x = F.linear(x, params.get(keys[0]), params.get(keys[1]) if len(keys) > 1 else None)
            elif type(layer) is ObservationScale:
                x = x * params.get(keys[0])
            else:
                x = layer(x)
        return x

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        """``{"loss": scalar}`` for a batch of transitions."""
        return TensorDict({"loss": self.loss_of_rows(tensordict)}, batch_size=[])

    def loss_of_rows(self, transitions: TensorDictBase, index: torch.Tensor | None = None) -> torch.Tensor:
        """The loss of rows ``index`` of ``transitions`` (None: all of them), what
        ``forward(transitions[index])`` computes bit for bit, the rows gathered straight into the
        tensors the loss reads, in three network calls: the target on [s′; s] (s only with advantage
        learning), the online network on s′ (double DQN's argmax), the online network on s (with
        gradient)."""

        def rows(x: torch.Tensor) -> torch.Tensor:
            return x if index is None else torch.index_select(x, 0, index)

        obs = rows(transitions.get(STACK_KEY))
        next_obs = rows(transitions.get(("next", STACK_KEY)))
        action = rows(transitions.get("action")).long().reshape(-1, 1)
        reward = rows(transitions.get(("next", "reward"))).reshape(-1)
        not_terminated = (~rows(transitions.get(("next", "terminated"))).reshape(-1)).to(reward.dtype)
        steps = transitions.get("steps_to_next_obs", None)
        discount = torch.full_like(reward, self.discount)
        if steps is not None:
            discount = discount ** rows(steps).reshape(-1).to(reward.dtype)
        alpha = self.advantage_learning
        n = obs.shape[0]
        with torch.no_grad():
            target_q = self.target_q(torch.cat([next_obs, obs]) if alpha > 0.0 else next_obs)
            next_target_q = target_q[:n]
            if self.double_dqn:
                next_action = self.online_q(next_obs).argmax(-1, keepdim=True)
                next_value = next_target_q.gather(-1, next_action).squeeze(-1)
            else:
                next_value = next_target_q.max(-1).values
            if alpha > 0.0:
                start_target_q = target_q[n:]
                reward = reward - alpha * (
                    start_target_q.max(-1).values - start_target_q.gather(-1, action).squeeze(-1)
                )
            target = reward + discount * not_terminated * next_value
        predicted = self.online_q(obs).gather(-1, action).squeeze(-1)
        if self.loss_function == "smooth_l1":
            return F.smooth_l1_loss(predicted, target)
        return F.mse_loss(predicted, target)
