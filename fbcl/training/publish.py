"""What a training run writes to MLflow: each round's metrics and artifacts, the final pass, the
models, the figures and the run's description (the tracking contract, docs/tracking.md).

Everything a round publishes is derived from state already saved on disk, so publishing a round
twice (a resumed run catching up on what an interrupted launch saved but did not publish) writes
the same records: decisions.jsonl is rewritten whole from the controller.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fbcl.curriculum import CurriculumController, Decision
from fbcl.evaluation.results import SuiteResult, outcome_metrics
from fbcl.layouts.model import Layout
from fbcl.tracking import rates_summary
from fbcl.training.state import RoundRecord, RunState

if TYPE_CHECKING:
    from torch import nn


class RunPublisher:
    """Writes a training run's records through a ``fbcl.tracking.Tracker``."""

    def __init__(self, tracker: Any, state: RunState) -> None:
        self.tracker = tracker
        self.state = state
        self._skip_train_steps_upto = -1

    def skip_logged_train_steps(self) -> None:
        """A resumed run replays its interrupted round deterministically: train/ steps the earlier
        launch logged are not logged again."""
        last = self.tracker.last_step("train/epsilon")
        self._skip_train_steps_upto = -1 if last is None else int(last)

    def last_published_round(self) -> int:
        return int(self.tracker.last_step("curriculum/round") or 0)

    def train_metrics(self, metrics: dict[str, float], frames: int) -> None:
        """The collector's train/ metrics, at step = env frames over the run."""
        if frames > self._skip_train_steps_upto:
            self.tracker.log_metrics(metrics, step=frames)

    def extra_layouts(self, layouts: Sequence[Layout]) -> None:
        """The obstacle lists of curriculum.extra_layouts, as the tracking contract keeps layouts."""
        for layout in layouts:
            self.tracker.log_text(layout.to_yaml(), f"layouts/extra/{layout.name}.yaml")

    def round(self, record: RoundRecord, controller: CurriculumController) -> None:
        """Metrics and artifacts of a round whose state is saved."""
        metrics: dict[str, float] = {
            "curriculum/round": record.round,
            "curriculum/id_train": record.decision["id_train"],
            "curriculum/id_val": record.decision["id_val"],
            "curriculum/attempt": record.decision.get("attempt", 1),
            "curriculum/frames": record.frames,
            "train/round_success_rate": record.train_success_rate,
        }
        metrics.update(outcome_metrics("val", ((v["env"], v) for v in record.validated)))
        self.tracker.log_metrics(metrics, step=record.round)
        decisions = self.state.dir / "decisions.jsonl"
        decisions.write_text("".join(json.dumps(d.to_record()) + "\n" for d in controller.decisions))
        self.tracker.log_artifact(decisions, "curriculum")
        self.copy(self.state.agent_path, "checkpoints", f"round_{record.round:03d}.pt")
        if record.decision["action"] == "new_env":
            name = record.decision["next_training_env"]
            for suffix in (".yaml", ".png"):
                path = self.state.layouts_dir / f"{name}{suffix}"
                if path.is_file():
                    self.tracker.log_artifact(path, "layouts")
        self.tracker.log_dict(
            {"round": record.round, "validated": record.validated}, f"validation/round_{record.round:03d}.json"
        )

    def final_pass(self, result: SuiteResult, prefix: str, step: int) -> None:
        """``{prefix}/<ENV>/..._rate`` and ``{prefix}/mean_success_rate``, and the result JSON."""
        metrics = outcome_metrics(prefix, ((r.name, r.rates()) for r in result.layouts), mean=True)
        self.tracker.log_metrics(metrics, step=step)
        self.tracker.log_dict(result.to_dict(), f"validation/{prefix}.json")

    def copy(self, path: Path, artifact_dir: str, name: str) -> None:
        """Log ``path`` as ``artifact_dir/name`` (MLflow keeps a file's own name)."""
        with tempfile.TemporaryDirectory() as tmp:
            target = Path(tmp) / name
            shutil.copy2(path, target)
            self.tracker.log_artifact(target, artifact_dir)

    def model(self, network: nn.Module, input_example: Any, step: int) -> str | None:
        """The final greedy Q network (observation scaling included) as the run's MLflow model
        ``model``, beside the plain checkpoint model/final.pt; None when logger.log_model=false."""
        return self.tracker.log_model(network, input_example, name="model", step=step)

    def describe(self, stop: Decision, **summary: Any) -> None:
        """The run's description: the final rates, rounds, layouts, frames, wall time and why it
        stopped (``summary``: :func:`train_summary`'s arguments)."""
        self.tracker.set_description(train_summary(stop=stop, **summary))

    def figures(self, history: Sequence[RoundRecord], validation_order: Sequence[str], result: SuiteResult) -> None:
        """The paper's figures: success per round (Fig. 5), rewards (Fig. 6), trajectories of the
        final pass (Fig. 7) and the curriculum graph (Fig. 2)."""
        from fbcl.evaluation.figures import fig7_layouts, trajectory_figure
        from fbcl.training.figures import curriculum_graph, reward_curves, success_per_round

        figures = {
            "plots/success_per_round.png": success_per_round(history, validation_order),
            "plots/reward_curves.png": reward_curves(history),
            "plots/curriculum_graph.png": curriculum_graph(history, validation_order),
            "plots/trajectories.png": trajectory_figure(fig7_layouts(result)),
        }
        for name, fig in figures.items():
            self.tracker.log_figure(fig, name)


def _count(n: int) -> str:
    return str(n) if n < 10_000 else f"{n / 1e3:.0f}k" if n < 1_000_000 else f"{n / 1e6:.1f}M"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.1f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


def train_summary(
    *,
    final: Mapping[str, float],
    mean: float,
    rounds: int,
    final_round: int,
    last_mean: float | None,
    training_layouts: Sequence[str],
    frames: int,
    wall_s: float,
    stop: Decision,
    attempts: int = 1,
    test: Mapping[str, float] | None = None,
) -> str:
    """One line for the runs table, e.g. ``V1 1.000 V4 0.975 mean 0.988; 5 rounds, 3 training
    layouts (T1 T2 T3), 2.6k frames, 42 s; done: all 2 validation layouts passed (success >= 0.99)``."""
    text = rates_summary(final, mean)
    if final_round != rounds:
        text += (
            f" (round {final_round}'s network"
            + ("" if last_mean is None else f"; the last: mean {last_mean:.3f}")
            + ")"
        )
    names = list(training_layouts)
    shown = " ".join(names) if len(names) <= 6 else f"{names[0]} … {names[-1]}"
    why = stop.reason.split("; the run ends")[0]  # a budget's reason goes on with what it would have done
    if test:
        lowest = min(test, key=test.__getitem__)
        text += f"; test mean {float(np.mean(list(test.values()))):.3f} (lowest {lowest} {test[lowest]:.3f})"
    return (
        f"{text}; {rounds} round{'s' if rounds != 1 else ''}, {len(names)} training "
        f"layout{'s' if len(names) != 1 else ''} ({shown}), {_count(frames)} frames, "
        f"{_duration(wall_s)}{f', {attempts} attempts' if attempts > 1 else ''}; {stop.action}: {why}"
    )
