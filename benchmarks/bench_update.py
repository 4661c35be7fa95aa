"""Milliseconds per DQN update, the former code against today's and against each fusion tried.

    python benchmarks/bench_update.py                            # the default agent, 1 and 2 threads
    python benchmarks/bench_update.py --threads 1 --repeats 60 -- agent.batch_size=64

The agent is `fbcl train`'s default (`load_config([])`, or with the overrides given), its replay
filled with random transitions (random stacks, actions, rewards, terminations, step counts, as in
tests/test_dqn.py). Every variant is one full `DQNAgent.update` step (sample, loss,
zero_grad, backward, clip_grad_norm_, Adam, HardUpdate) with one change:

- `before`: the code before the fusions, copied here verbatim (`replay.sample`, the loss's
  `forward` on the tensordict with the target swapped into the module by `to_module`,
  `optimizer.zero_grad`, `clip_grad_norm_(loss.parameters())`);
- `after`: `DQNAgent.update` as it is now;
- `before+X`, `after+X`: that code with change X alone (below).

The variants are timed interleaved in one process (each round runs every variant for `--block`
updates, in a rotating order, `--repeats` rounds), because the machine may be shared: report the
median and the spread, and the median of the per-round ratios to `before` (a pairing that cancels
slow drifts in the background load). Each variant also runs `--check-updates` updates from the same
seed as `before` and is compared with it bit for bit: every loss, and after the last update every
gradient, online and target weight and Adam moment (max abs differences where not identical).

Changes (X):
  storage_sample   draw the indices with the replay's own sampler, gather the rows from its storage
                   straight into the loss's tensors (index_select), no tensordict batch
  functional_net   run the networks as their layers' functions: F.linear on the online weights,
                   on the target's tensors read in place (no to_module swap, no module calls)
  zero_none        p.grad = None over the optimizer's parameters instead of optimizer.zero_grad
  clip_params      clip_grad_norm_ over the optimizer's parameter list, not loss.parameters()
  clip_foreach     clip_grad_norm_(..., foreach=True)
  adam_foreach     Adam(foreach=True)
  adam_fused       Adam(fused=True)
  stacked_online   one online forward over cat([s, s′]) with gradient, its s′ rows detached for
                   double DQN's argmax (instead of a no-grad pass on s′ and a pass on s)
Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import statistics
import time
from dataclasses import dataclass, replace

import torch
import torch.nn.functional as F
from omegaconf import OmegaConf

from fbcl.agents.dqn import DQNAgent, observation_scale
from fbcl.agents.dqn.data import random_transitions
from fbcl.config.agent import AgentConfig
from fbcl.config.loader import load_config
from fbcl.envs import STACK_KEY

OBS_DIM, N_ACTIONS = 30, 6  # the e-puck's stack of 3 states [d, θ, ps0..ps7], six actions


@dataclass(frozen=True)
class Flags:
    """One way to run an update; the defaults are the code before the fusions."""

    sample: str = "replay"  # replay | storage
    net: str = "modules"  # modules | functional
    online: str = "separate"  # separate | stacked
    zero: str = "optimizer"  # optimizer | none
    clip: str = "loss_params"  # loss_params | params | foreach
    adam: str = "single"  # single | foreach | fused


BEFORE = Flags()
# what DQNAgent.update does now (the "after" variant runs DQNAgent.update itself; "after+X" runs these flags)
AFTER = Flags(sample="storage", net="functional", zero="none", clip="params")
CHANGES = {
    "storage_sample": {"sample": "storage"},
    "functional_net": {"net": "functional"},
    "zero_none": {"zero": "none"},
    "clip_params": {"clip": "params"},
    "clip_foreach": {"clip": "foreach"},
    "adam_foreach": {"adam": "foreach"},
    "adam_fused": {"adam": "fused"},
    "stacked_online": {"online": "stacked"},
}


class Clock:
    """Splits one update into named parts (``lap``); a disabled clock costs a call per lap."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.parts: dict[str, list[float]] = {}
        self._last = 0.0

    def start(self) -> None:
        if self.enabled:
            self._last = time.perf_counter()

    def lap(self, name: str) -> None:
        if self.enabled:
            now = time.perf_counter()
            self.parts.setdefault(name, []).append(now - self._last)
            self._last = now


def batch_tensors(agent: DQNAgent, flags: Flags) -> list[torch.Tensor | None]:
    """[s, s′, action, reward, terminated, steps or None] of one sampled batch."""
    keys = [STACK_KEY, ("next", STACK_KEY), "action", ("next", "reward"), ("next", "terminated")]
    if flags.sample == "storage":
        index, _ = agent.replay.sampler.sample(agent.replay.storage, int(agent.cfg.batch_size))
        stored = agent.replay.storage.get(slice(None))
        steps = stored.get("steps_to_next_obs", None)
        return [torch.index_select(stored.get(k), 0, index) for k in keys] + [
            None if steps is None else torch.index_select(steps, 0, index)
        ]
    td = agent.replay.sample(batch_size=agent.cfg.batch_size)
    return [td.get(k) for k in keys] + [td.get("steps_to_next_obs", None)]


def loss_of(agent: DQNAgent, flags: Flags, tensors: list, clock: Clock) -> torch.Tensor:
    """The former ``FusedDQNLoss.forward``, verbatim but for the flags' options and the laps."""
    loss_module = agent.loss
    q_network = loss_module.q_network
    obs, next_obs, action, reward, terminated, steps = tensors
    functional = flags.net == "functional"

    def online(x: torch.Tensor) -> torch.Tensor:
        return loss_module.online_q(x) if functional else q_network(x)

    def target(x: torch.Tensor) -> torch.Tensor:
        if functional:
            return loss_module.target_q(x)
        with loss_module.target_value_network_params.to_module(loss_module.value_network, preserve_module_state=False):
            return q_network(x)

    action = action.long().reshape(-1, 1)
    reward = reward.reshape(-1)
    not_terminated = (~terminated.reshape(-1)).to(reward.dtype)
    discount = torch.full_like(reward, loss_module.discount)
    if steps is not None:
        discount = discount ** steps.reshape(-1).to(reward.dtype)
    alpha = loss_module.advantage_learning
    n = obs.shape[0]
    stacked = flags.online == "stacked" and loss_module.double_dqn
    clock.lap("unpack")
    if stacked:
        both = online(torch.cat([obs, next_obs]))
        predicted_all, next_online_q = both[:n], both[n:].detach()
        clock.lap("online forward [s; s'] (grad)")
    with torch.no_grad():
        target_q = target(torch.cat([next_obs, obs]) if alpha > 0.0 else next_obs)
        clock.lap("target forward [s'; s]")
        next_target_q = target_q[:n]
        if loss_module.double_dqn:
            next_action = (next_online_q if stacked else online(next_obs)).argmax(-1, keepdim=True)
            clock.lap("online forward s' (argmax)")
            next_value = next_target_q.gather(-1, next_action).squeeze(-1)
        else:
            next_value = next_target_q.max(-1).values
        if alpha > 0.0:
            start_target_q = target_q[n:]
            reward = reward - alpha * (start_target_q.max(-1).values - start_target_q.gather(-1, action).squeeze(-1))
        target_value = reward + discount * not_terminated * next_value
        clock.lap("target arithmetic")
    predicted = (predicted_all if stacked else online(obs)).gather(-1, action).squeeze(-1)
    clock.lap("online forward s (grad)")
    if loss_module.loss_function == "smooth_l1":
        value = F.smooth_l1_loss(predicted, target_value)
    else:
        value = F.mse_loss(predicted, target_value)
    clock.lap("loss")
    return value


def flagged_update(agent: DQNAgent, flags: Flags, clock: Clock) -> float:
    """One update of the former ``DQNAgent.update`` with the flags' options; its loss."""
    params = [p for group in agent.optimizer.param_groups for p in group["params"]]
    clock.start()
    tensors = batch_tensors(agent, flags)
    clock.lap("sample")
    loss = loss_of(agent, flags, tensors, clock)
    if flags.zero == "none":
        for p in params:
            p.grad = None
    else:
        agent.optimizer.zero_grad(set_to_none=True)
    clock.lap("zero_grad")
    loss.backward()
    clock.lap("backward")
    if float(agent.cfg.grad_clip) > 0:
        if flags.clip == "loss_params":
            torch.nn.utils.clip_grad_norm_(agent.loss.parameters(), float(agent.cfg.grad_clip))
        else:
            torch.nn.utils.clip_grad_norm_(params, float(agent.cfg.grad_clip), foreach=flags.clip == "foreach" or None)
    clock.lap("clip_grad_norm_")
    agent.optimizer.step()
    clock.lap("Adam step")
    agent.target_updater.step()
    clock.lap("HardUpdate step")
    agent.counters.updates += 1
    value = float(loss.detach())
    clock.lap("loss.item")
    return value


@dataclass
class Variant:
    name: str
    flags: Flags | None  # None: DQNAgent.update itself

    def new_agent(self, cfg: AgentConfig, replay, seed: int) -> DQNAgent:
        torch.manual_seed(seed)
        agent = DQNAgent(cfg, OBS_DIM, N_ACTIONS, observation_scale(2.83, 0.04, 8))
        agent.replay = replay
        adam = "single" if self.flags is None else self.flags.adam
        if adam != "single":
            agent.optimizer = torch.optim.Adam(agent.loss.parameters(), lr=cfg.lr, **{adam: True})
        return agent

    def step(self, agent: DQNAgent) -> float:
        if self.flags is None:
            return agent.update(1)[0]
        return flagged_update(agent, self.flags, NO_CLOCK)


NO_CLOCK = Clock(enabled=False)


def variants() -> list[Variant]:
    out = [Variant("before", BEFORE), Variant("after", None)]
    out += [Variant(f"before+{name}", replace(BEFORE, **change)) for name, change in CHANGES.items()]
    for name in ("adam_foreach", "adam_fused", "clip_foreach", "stacked_online"):
        out.append(Variant(f"after+{name}", replace(AFTER, **CHANGES[name])))
    return out


def state_of(agent: DQNAgent) -> dict[str, list[torch.Tensor]]:
    params = [p for group in agent.optimizer.param_groups for p in group["params"]]
    moments = [agent.optimizer.state[p][k] for p in params for k in ("exp_avg", "exp_avg_sq")]
    return {
        "gradients": [p.grad.detach().clone() for p in params],
        "online_weights": [p.detach().clone() for p in params],
        "target_weights": [t.clone() for t in agent.loss.target_value_network_params.values(True, True)],
        "adam_moments": [m.clone() for m in moments],
    }


def check(variant: Variant, cfg: AgentConfig, replay, updates: int, seed: int) -> tuple[list[float], dict]:
    agent = variant.new_agent(cfg, replay, seed)
    torch.manual_seed(seed + 1)  # the replay's sampler draws from torch's global generator
    losses = [variant.step(agent) for _ in range(updates)]
    return losses, state_of(agent)


def compare(reference: tuple[list[float], dict], other: tuple[list[float], dict]) -> dict:
    (ref_losses, ref_state), (losses, state) = reference, other
    out: dict = {"bitwise_identical": ref_losses == losses}
    diffs = {"loss": max(abs(a - b) for a, b in zip(ref_losses, losses))}
    for key, tensors in ref_state.items():
        same = all(torch.equal(a, b) for a, b in zip(tensors, state[key]))
        out["bitwise_identical"] = out["bitwise_identical"] and same
        diffs[key] = max((a - b).abs().max().item() for a, b in zip(tensors, state[key]))
    if not out["bitwise_identical"]:
        out["max_abs_diff"] = {k: float(f"{v:.3g}") for k, v in diffs.items()}
    return out


def spread(values: list[float]) -> dict:
    q = statistics.quantiles(values, n=4) if len(values) > 1 else values * 3
    return {
        "median": round(statistics.median(values), 3),
        "p25": round(q[0], 3),
        "p75": round(q[2], 3),
        "min": round(min(values), 3),
        "max": round(max(values), 3),
    }


def time_interleaved(
    all_variants: list[Variant], cfg: AgentConfig, replay, repeats: int, block: int, seed: int
) -> dict[str, list[float]]:
    """ms per update of each variant, one list entry per round; rounds run every variant in turn."""
    agents = {v.name: v.new_agent(cfg, replay, seed) for v in all_variants}
    for v in all_variants:  # warm-up
        for _ in range(block):
            v.step(agents[v.name])
    ms: dict[str, list[float]] = {v.name: [] for v in all_variants}
    for r in range(repeats):
        shift = r % len(all_variants)
        for v in all_variants[shift:] + all_variants[:shift]:  # a rotating order
            agent, step = agents[v.name], v.step
            start = time.perf_counter()
            for _ in range(block):
                step(agent)
            ms[v.name].append(1000 * (time.perf_counter() - start) / block)
    return ms


def profile(cfg: AgentConfig, replay, flags: Flags, updates: int, seed: int) -> dict[str, float]:
    """Median ms of each part of an update (the laps of ``flagged_update``)."""
    agent = Variant("profile", flags).new_agent(cfg, replay, seed)
    clock = Clock(enabled=True)
    for _ in range(updates):
        flagged_update(agent, flags, clock)
    parts = {k: round(1000 * statistics.median(v[updates // 5 :]), 3) for k, v in clock.parts.items()}
    parts["sum of parts"] = round(sum(parts.values()), 3)
    return parts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", default="1,2", help="torch threads, comma-separated")
    parser.add_argument("--repeats", type=int, default=30, help="interleaved rounds per thread count")
    parser.add_argument("--block", type=int, default=10, help="updates per variant per round")
    parser.add_argument("--check-updates", type=int, default=600, help="updates of the bitwise check (C = 500)")
    parser.add_argument("--profile-updates", type=int, default=300, help="updates of the per-part profile")
    parser.add_argument("--transitions", type=int, default=0, help="replay transitions (0: agent.replay_size)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("overrides", nargs="*", help="Hydra overrides of the agent")
    args = parser.parse_args()
    logging.getLogger("torchrl").setLevel(logging.WARNING)  # stdout carries the JSON object alone

    cfg = OmegaConf.to_object(load_config(args.overrides).agent)
    assert isinstance(cfg, AgentConfig)
    transitions = args.transitions or int(cfg.replay_size)
    replay = DQNAgent(cfg, OBS_DIM, N_ACTIONS, observation_scale(2.83, 0.04, 8)).replay
    replay.extend(random_transitions(transitions, int(cfg.n_step), seed=args.seed))
    all_variants = variants()
    load_before = os.getloadavg()
    results: dict = {}
    for threads in [int(t) for t in args.threads.split(",")]:
        torch.set_num_threads(threads)
        reference = check(all_variants[0], cfg, replay, args.check_updates, args.seed)
        bitwise = {
            v.name: compare(reference, check(v, cfg, replay, args.check_updates, args.seed)) for v in all_variants
        }
        ms = time_interleaved(all_variants, cfg, replay, args.repeats, args.block, args.seed)
        per_variant = {}
        for v in all_variants:
            ratios = [a / b for a, b in zip(ms[v.name], ms["before"])]
            per_variant[v.name] = {
                "ms_per_update": spread(ms[v.name]),
                "ratio_to_before_median": round(statistics.median(ratios), 3),
                **bitwise[v.name],
            }
        results[str(threads)] = {
            "variants": per_variant,
            "parts_ms_median": {
                "before": profile(cfg, replay, BEFORE, args.profile_updates, args.seed),
                "after": profile(cfg, replay, AFTER, args.profile_updates, args.seed),
            },
        }
    print(
        json.dumps(
            {
                "overrides": args.overrides,
                "network": f"{OBS_DIM}-{'-'.join(str(h) for h in cfg.hidden)}-{N_ACTIONS} {cfg.activation}",
                "batch_size": int(cfg.batch_size),
                "n_step": int(cfg.n_step),
                "double_dqn": bool(cfg.double_dqn),
                "advantage_learning": float(cfg.advantage_learning),
                "replay_transitions": transitions,
                "timing": (
                    f"variants interleaved in one process: {args.repeats} rounds x {args.block} updates each, "
                    "rotating order; ms per update median and spread over rounds; ratio = median of per-round "
                    "ratios to 'before'"
                ),
                "bitwise_check": f"{args.check_updates} updates from one seed against 'before'",
                "load_average_before_after": [round(load_before[0], 2), round(os.getloadavg()[0], 2)],
                "threads": results,
                "machine": {"cpus": os.cpu_count(), "python": platform.python_version(), "torch": torch.__version__},
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
