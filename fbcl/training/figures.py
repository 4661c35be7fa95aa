"""The trainer's run figures, like the paper's: success per round (Fig. 5), rewards (Fig. 6), curriculum graph (Fig. 2).

Each takes the run's round records (``RoundRecord``: ``round``, ``training_env``, ``validated``,
``decision``, ``episode_rewards``) and returns a pyplot-free Figure (:mod:`fbcl.figures`) the
trainer logs with ``Tracker.log_figure``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from fbcl.figures import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

CURVE_SIZE = (7, 4)  # inches, the success and reward curves


def success_per_round(history: Sequence[Any], envs: Sequence[str]) -> Figure:
    """Validation success rate of each layout per round (missing = not played that round)."""
    fig = new_figure(CURVE_SIZE, layout="tight")
    ax = fig.subplots()
    rounds = [h.round for h in history]
    for env in envs:
        rates = [next((v["success_rate"] for v in h.validated if v["env"] == env), np.nan) for h in history]
        if not all(np.isnan(rates)):
            ax.plot(rounds, rates, marker="o", label=env)
    if history:
        p = history[-1].decision["p_success"]
        ax.axhline(p, color="k", ls="--", lw=0.8, label=f"P_success {p:g}")
    ax.set_xlabel("curriculum round")
    ax.set_ylabel("validation success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(ncol=3, fontsize=8)
    ax.set_title("Success per round (cf. paper Fig. 5)")
    return fig


def reward_curves(history: Sequence[Any], window: int = 25) -> Figure:
    """Episode reward per training round with a moving average and ±1 std band (cf. Fig. 6)."""
    fig = new_figure(CURVE_SIZE, layout="tight")
    ax = fig.subplots()
    offset = 0
    for h in history:
        rewards = np.asarray(h.episode_rewards, dtype=float)
        if rewards.size == 0:
            continue
        x = offset + np.arange(rewards.size)
        w = min(window, rewards.size)
        kernel = np.ones(w) / w
        mean = np.convolve(rewards, kernel, mode="valid")
        sq = np.convolve(rewards**2, kernel, mode="valid")
        std = np.sqrt(np.maximum(sq - mean**2, 0))
        xs = x[w - 1 :]
        ax.plot(xs, mean, lw=1.2, label=f"round {h.round} ({h.training_env})")
        ax.fill_between(xs, mean - std, mean + std, alpha=0.2)
        offset += rewards.size
    ax.set_xlabel("training episode")
    ax.set_ylabel(f"episode reward ({window}-episode moving average)")
    ax.set_title("Training reward (cf. paper Fig. 6)")
    if offset:
        ax.legend(fontsize=7, ncol=2)
    return fig


_ACTION_COLOURS = {
    "done": "#2a9d8f",
    "retrain": "#e9c46a",
    "new_env": "#e76f51",
    "advance": "#457b9d",
    "restart": "#9b5de5",
    "budget": "#6c757d",
}


def curriculum_graph(history: Sequence[Any], envs: Sequence[str]) -> Figure:
    """One row per round: its training layout, each validated layout passed/failed, the decision."""
    rows = max(len(history), 1)
    fig = new_figure((1.2 + 0.8 * (len(envs) + 2), 0.9 + 0.5 * rows), layout="tight")
    ax = fig.subplots()
    for i, h in enumerate(history):
        y = rows - 1 - i
        ax.text(0, y, h.training_env, ha="center", va="center", fontsize=9, bbox={"boxstyle": "round", "fc": "#dee2e6"})
        p = h.decision["p_success"]
        for v in h.validated:
            j = list(envs).index(v["env"]) + 1 if v["env"] in envs else None
            if j is None:
                continue
            ok = v["success_rate"] >= p - 1e-12
            ax.text(
                j,
                y,
                f"{v['env']}\n{v['success_rate']:.2f}",
                ha="center",
                va="center",
                fontsize=7,
                bbox={"boxstyle": "round", "fc": "#b7e4c7" if ok else "#f4a3a3"},
            )
        action = h.decision["action"]
        nxt = h.decision.get("next_training_env") or ""
        ax.text(
            len(envs) + 1.3,
            y,
            f"{action} {nxt}".strip(),
            ha="left",
            va="center",
            fontsize=8,
            color=_ACTION_COLOURS.get(action, "k"),
            fontweight="bold",
        )
    ax.set_xlim(-0.7, len(envs) + 3.2)
    ax.set_ylim(-0.7, rows - 0.3)
    ax.set_yticks(range(rows))
    ax.set_yticklabels([f"round {h.round}" for h in reversed(history)] or [""], fontsize=8)
    ax.set_xticks([])
    for side in ("top", "right", "bottom"):
        ax.spines[side].set_visible(False)
    ax.set_title("Curriculum (cf. paper Fig. 2): green passed, red failed")
    return fig
