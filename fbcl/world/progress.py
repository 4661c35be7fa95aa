"""The immobile rule's bookkeeping, one function for the world and for the progress memory.

A step improves when the goal distance falls below the episode's best by more than
``min_progress`` (m); the best then moves to it and the count of steps without progress restarts.
"""

from __future__ import annotations

import numpy as np


def progress_step(
    best: np.ndarray, steps: np.ndarray, distance: np.ndarray, min_progress: float
) -> tuple[np.ndarray, np.ndarray]:
    """One step: the new bests (m) and steps since each robot last improved by ``min_progress``."""
    improved = distance < best - min_progress
    return np.where(improved, distance, best), np.where(improved, 0, steps + 1)
