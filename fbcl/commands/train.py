"""``fbcl train``: the feedback curriculum (default), a fixed list, or one layout (``curriculum=single``)."""

from __future__ import annotations

from typing import Any

from omegaconf import DictConfig

from fbcl.commands.common import format_table, output_path, show, write_json

SUMMARY = "train the DQN under the curriculum; validates each round and records everything in MLflow"


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    from fbcl.trainer import train

    out = output_path(cfg, (".json",))
    result = train(cfg)
    rows = [(name, rate) for name, rate in result.final.items()]
    show(f"fbcl train ({cfg.curriculum.kind}): {result.rounds} rounds, {result.frames} frames, "
         f"{result.wall_s:.0f} s, training layouts {', '.join(result.training_layouts)}")
    if result.last is not None:
        show(f"final pass: round {result.final_round}'s network (furthest validated; "
             f"curriculum.final_network={cfg.curriculum.get('final_network', 'best')}); "
             f"the last network (round {result.rounds}) beside it")
        rows = [(name, rate, result.last[name]) for name, rate in result.final.items()]
        show(format_table(rows + [("mean", result.mean_success_rate, result.last_mean_success_rate)],
                          ["layout", "final_success_rate", "last_network"]))
    else:
        show(format_table(rows + [("mean", result.mean_success_rate)], ["layout", "final_success_rate"]))
    payload = result.to_dict()
    if getattr(result, "ui", None):
        show(result.ui)
    if out is not None:
        write_json(out, payload)
    return payload
