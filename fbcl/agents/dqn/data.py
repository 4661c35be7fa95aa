"""The DQN's data (TorchRL's "data" role): what a transition holds, the replay buffer, and n-step
returns.

Why not TorchRL's ``MultiStepTransform``: it holds back n (not n − 1) steps of every robot and
has no flush, so at the end of each round the last steps of each of the 128 robots (640 of a
round's 160,000 transitions, 0.4 %, with n = 5) would either be lost or be joined to the next
round's batches, which come from another world. :class:`NStepAccumulator` emits them as shorter
returns with a correct bootstrap when the round ends, and gives the transitions the loss expects
(``steps_to_next_obs``) without the extra ``gamma``/``nonterminal``/``original_reward`` entries.
"""

from __future__ import annotations

from typing import cast

import torch
from tensordict import NestedKey, TensorDict, TensorDictBase
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from fbcl.envs import STACK_KEY

# the collector's keys a stored transition keeps
TRANSITION_KEYS: list[NestedKey] = [
    STACK_KEY,
    "action",
    ("next", STACK_KEY),
    ("next", "reward"),
    ("next", "done"),
    ("next", "terminated"),
]


def random_transitions(n: int, n_step: int, seed: int = 0, obs_dim: int = 30, n_actions: int = 6) -> TensorDict:
    """``n`` synthetic stored transitions (benchmarks and tests): e-puck-like observation stacks
    (distance up to 2 m, bearing up to 3 rad, readings up to 0.04 m), random actions and rewards,
    30 % terminated, and with ``n_step`` > 1 random step counts in [1, n_step]."""
    gen = torch.Generator().manual_seed(seed)
    scale = torch.tensor([2.0, 3.0] + [0.04] * (obs_dim // 3 - 2)).repeat(3)
    obs, nxt = torch.rand(n, obs_dim, generator=gen) * scale, torch.rand(n, obs_dim, generator=gen) * scale
    terminated = torch.rand(n, 1, generator=gen) < 0.3
    nxt_td = TensorDict(
        {
            STACK_KEY: nxt,
            "reward": torch.randn(n, 1, generator=gen),
            "done": terminated.clone(),
            "terminated": terminated,
        },
        batch_size=[n],
    )
    data = {STACK_KEY: obs, "action": torch.randint(0, n_actions, (n,), generator=gen), "next": nxt_td}
    if n_step > 1:
        data["steps_to_next_obs"] = torch.randint(1, n_step + 1, (n, 1), generator=gen)
    return TensorDict(data, batch_size=[n])


def new_replay(size: int, device: torch.device) -> TensorDictReplayBuffer:
    """A uniform replay of ``size`` transitions; no batch size of its own (``sample(batch_size=)``)."""
    return TensorDictReplayBuffer(storage=LazyTensorStorage(int(size), device=device))


class NStepAccumulator:
    """Turns [robots, time] collector batches into n-step transitions, across batch boundaries.

    A transition from step t carries R = Σ_{k<m} γ^k r_{t+k}, the observation after step t+m−1, that
    step's done/terminated flags and ``steps_to_next_obs`` = m (the loss then discounts the
    bootstrap by γ^m). m = n, or less where the episode ends within n steps. The last n−1 steps of
    a batch wait for the next batch; :meth:`flush` emits them with the steps they have (a shorter
    return, still a correct bootstrap) when a round ends. With n = 1 batches pass through as they are.
    """

    def __init__(self, n_step: int, gamma: float) -> None:
        self.n_step, self.gamma = int(n_step), float(gamma)
        self._tail: TensorDictBase | None = None

    def __call__(self, batch: TensorDictBase) -> TensorDictBase | None:
        if self.n_step == 1:
            return batch
        # torch.cat dispatches to tensordict (__torch_function__); torch's stubs only know Tensors
        window = batch if self._tail is None else cast(TensorDictBase, torch.cat([self._tail, batch], dim=-1))
        ready = window.shape[-1] - (self.n_step - 1)
        self._tail = window[..., max(ready, 0) :].clone()
        return self._transitions(window, max(ready, 0)) if ready > 0 else None

    def flush(self) -> TensorDictBase | None:
        tail, self._tail = self._tail, None
        return None if tail is None or tail.shape[-1] == 0 else self._transitions(tail, tail.shape[-1])

    def _transitions(self, window: TensorDictBase, count: int) -> TensorDictBase:
        reward = window.get(("next", "reward"))  # [N, L, 1]
        done = window.get(("next", "done"))
        length = window.shape[-1]
        total = torch.zeros_like(reward[:, :count])
        steps = torch.zeros_like(total, dtype=torch.int64)
        alive = torch.ones_like(total, dtype=torch.bool)
        for k in range(self.n_step):
            idx = torch.arange(count) + k
            valid = idx < length  # flush: fewer steps are left
            idx = idx.clamp_max(length - 1)
            take = alive & valid.view(1, -1, 1)
            total = total + take * (self.gamma**k) * reward[:, idx]
            steps = steps + take
            alive = take & ~done[:, idx]
        last = (torch.arange(count).view(1, -1, 1) + steps - 1).squeeze(-1)  # [N, count]
        head = window[:, :count]
        nxt = window.get("next")
        gathered = nxt.select(STACK_KEY, "done", "terminated").apply(
            lambda x: torch.gather(x, 1, last.view(*last.shape, *([1] * (x.ndim - 2))).expand(-1, -1, *x.shape[2:])),
            batch_size=last.shape,
        )
        out = head.select(STACK_KEY, "action")
        out.set("next", gathered)
        out.set(("next", "reward"), total)
        out.set("steps_to_next_obs", steps)
        return out
