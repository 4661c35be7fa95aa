"""``fbcl train``: the curriculum driving DQN training rounds, validation feedback and MLflow records.

One module per role: :mod:`.checks` (the config, checked before any work), :mod:`.worlds` (which
robots train where), :mod:`.collect` (one round of collection and learning), :mod:`.state` (the
resumable state on disk), :mod:`.publish` (MLflow records), :mod:`.figures` (the run's plots) and
:mod:`.loop` (Algorithm 1 over them). :func:`train` is the plain function the command and tests call.
"""

from __future__ import annotations

from omegaconf import DictConfig

from fbcl.training.loop import CurriculumTrainer, RoundCallback, TrainResult
from fbcl.training.state import RoundRecord

__all__ = ["CurriculumTrainer", "RoundCallback", "RoundRecord", "TrainResult", "train"]


def train(cfg: DictConfig, on_round: RoundCallback | None = None) -> TrainResult:
    """Check the config, open the MLflow run, run the curriculum; ``on_round`` as CurriculumTrainer's."""
    from fbcl.runtime import set_torch_threads
    from fbcl.tracking import Tracker
    from fbcl.training.checks import check_train_config

    setup = check_train_config(cfg)
    set_torch_threads(cfg.torch_threads)
    with Tracker(cfg, command="train") as tracker:
        result = CurriculumTrainer(cfg, setup, tracker, on_round=on_round).run()
    result.ui = tracker.ui_command
    return result
