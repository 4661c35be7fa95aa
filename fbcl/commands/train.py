"""``fbcl train``: the feedback curriculum (default), a fixed list, or one layout (``curriculum=single``)."""

from __future__ import annotations

from typing import Any

from omegaconf import DictConfig

from fbcl.commands.common import output_path, write_json
from fbcl.commands.overrides import Reads, Why
from fbcl.console import format_table, show

SUMMARY = "train the DQN under the curriculum; validates each round and records everything in MLflow"
OUT = (".json",)


def reads(cfg: DictConfig, verb: str | None = None) -> Reads:
    """What ``fbcl train`` reads (fbcl.training, fbcl.curriculum.controller): ``obstacles`` only with
    ``curriculum=single`` and ``curriculum.layouts: []`` (the "run_obstacles" training layout),
    ``mutation`` only with ``curriculum=feedback`` (Algorithm 2 makes its new layouts)."""
    kind, layouts = str(cfg.curriculum.kind), list(cfg.curriculum.layouts)
    keys = {"robot", "world", "validation", "test", "agent", "curriculum", "resume"}
    why: dict[str, Why] = {
        "policy": "{job} trains a DQN and never reads policy (what fbcl validate and fbcl rollout play); "
        "play the trained network with fbcl validate policy=checkpoint policy.path=PATH",
        "rollout": "{job} never reads rollout (fbcl rollout's starts and actions); use fbcl rollout",
        "bench": "{job} never reads bench (fbcl bench env's settings); use fbcl bench env",
        "suite": "{job} plays the validation suite for its feedback and the test suite (test=...) at its end; "
        "suite= is what fbcl validate plays",
    }
    if kind == "single" and not layouts or kind not in ("feedback", "fixed", "single"):
        keys.add("obstacles")  # an unknown kind: the curriculum check names it
    elif kind == "feedback":
        why["obstacles"] = (
            "{job} with curriculum.kind=feedback starts from curriculum.initial and never "
            "reads obstacles; set curriculum.initial={ref}, or use curriculum=single"
        )
    elif kind == "fixed":
        why["obstacles"] = (
            "{job} with curriculum.kind=fixed trains in curriculum.layouts and never reads "
            "obstacles; list the layout there, e.g. 'curriculum.layouts=[{ref}]', or use "
            "curriculum=single"
        )
    else:
        why["obstacles"] = (
            f"{{job}} with curriculum.kind=single and curriculum.layouts={layouts} trains in "
            f"that layout and never reads obstacles; set 'curriculum.layouts=[{{ref}}]', or "
            f"curriculum.layouts=[] to train in obstacles"
        )
    if kind in ("fixed", "single"):
        why["mutation"] = (
            f"{{job}} with curriculum.kind={kind} trains in given layouts and never mutates "
            f"one (Algorithm 2 makes layouts only for curriculum=feedback); use "
            f"curriculum=feedback, or fbcl layouts mutate"
        )
    else:
        keys.add("mutation")
    return Reads(frozenset(keys), why)


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    from fbcl.training import train

    out = output_path(cfg, OUT)
    result = train(cfg)
    rows = [(name, rate) for name, rate in result.final.items()]
    show(
        f"fbcl train ({cfg.curriculum.kind}): {result.rounds} rounds, {result.frames} frames, "
        f"{result.wall_s:.0f} s, training layouts {', '.join(result.training_layouts)}"
    )
    if result.last is not None:
        show(
            f"final pass: round {result.final_round}'s network (furthest validated; "
            f"curriculum.final_network={cfg.curriculum.final_network}); "
            f"the last network (round {result.rounds}) beside it"
        )
        both = [(name, rate, result.last[name]) for name, rate in result.final.items()]
        show(
            format_table(
                both + [("mean", result.mean_success_rate, result.last_mean_success_rate)],
                ["layout", "final_success_rate", "last_network"],
            )
        )
    else:
        show(format_table(rows + [("mean", result.mean_success_rate)], ["layout", "final_success_rate"]))
    payload = result.to_dict()
    if result.ui:
        show(result.ui)
    if out is not None:
        write_json(out, payload)
    return payload
