"""The DQN's objective (TorchRL's "objectives" role): ``FusedDQNLoss``, TorchRL's ``DQNLoss`` with a
``forward`` that computes the same loss on plain tensors.

Why: updates take ~90 % of a training round, and at this network size ``DQNLoss.forward`` spends
8 % (2 torch threads) to 19 % (1 thread) of an update in tensordict bookkeeping and parameter swaps
(benchmarks/bench_train.py). The subclass keeps DQNLoss's parameters (online and target, which
``HardUpdate`` moves) and its state dict; only the arithmetic is done directly. The parent's
``forward`` is the reference the tests check this one against, in value and gradient.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torch import nn
from torchrl.modules import QValueActor
from torchrl.objectives import DQNLoss

from fbcl.envs import STACK_KEY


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

    @property
    def q_network(self) -> nn.Module:
        """The plain network inside the actor; its parameters are the online ones."""
        return self.value_network.module[0].module

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        """``{"loss": scalar}`` for a batch of transitions, in three network calls."""
        q_network = self.q_network
        obs = tensordict.get(STACK_KEY)
        next_obs = tensordict.get(("next", STACK_KEY))
        action = tensordict.get("action").long().reshape(-1, 1)
        reward = tensordict.get(("next", "reward")).reshape(-1)
        not_terminated = (~tensordict.get(("next", "terminated")).reshape(-1)).to(reward.dtype)
        steps = tensordict.get("steps_to_next_obs", None)
        discount = torch.full_like(reward, self.discount)
        if steps is not None:
            discount = discount ** steps.reshape(-1).to(reward.dtype)
        alpha = self.advantage_learning
        n = obs.shape[0]
        with torch.no_grad():
            with self.target_value_network_params.to_module(self.value_network, preserve_module_state=False):
                target_q = q_network(torch.cat([next_obs, obs]) if alpha > 0.0 else next_obs)
            next_target_q = target_q[:n]
            if self.double_dqn:
                next_action = q_network(next_obs).argmax(-1, keepdim=True)
                next_value = next_target_q.gather(-1, next_action).squeeze(-1)
            else:
                next_value = next_target_q.max(-1).values
            if alpha > 0.0:
                start_target_q = target_q[n:]
                reward = reward - alpha * (
                    start_target_q.max(-1).values - start_target_q.gather(-1, action).squeeze(-1)
                )
            target = reward + discount * not_terminated * next_value
        predicted = q_network(obs).gather(-1, action).squeeze(-1)
        if self.loss_function == "smooth_l1":
            loss = torch.nn.functional.smooth_l1_loss(predicted, target)
        else:
            loss = torch.nn.functional.mse_loss(predicted, target)
        return TensorDict({"loss": loss}, batch_size=[])
