"""Schema of conf/mutation/*.yaml: Algorithm 2's terms for making a training layout from a failed one."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class MutationConfig:
    # Table 3 prints σ_n² = 64, σ_x² = σ_y² = 0.1 m², σ_r² = 0.01 m². Taken literally most radii
    # of a 2.5 cm obstacle come out negative, so the position and size terms are read as standard
    # deviations (docs/architecture.md "Reading the paper"); σ_n = sqrt(64) = 8.
    sigma_n: float = 8.0  # obstacles, std of the count change round(N(0, σ_n²))
    sigma_x: float = 0.1  # m, std of each centre's x jitter
    sigma_y: float = 0.1  # m, std of each centre's y jitter
    sigma_r: float = 0.01  # m, std of each radius (a rectangle's sides) jitter
    max_attempts: int = 200  # draws of one offending obstacle (first + redraws) before a clear error
    min_gap: float = 0.0  # m, edge-to-edge gap kept between generated obstacles (0 = no overlap)
    # m, smallest radius / rectangle side accepted. 0 keeps the paper's rule (only non-positive
    # sizes are redrawn); a few mm keeps slivers that the 8 IR rays could miss out of training.
    min_size: float = 0.0
    # Whole-algorithm reruns (count redrawn too, from SeedSequence([seed, k])) when one obstacle
    # exhausts max_attempts, as the paper re-executes Algorithm 2 on overlap; then a clear error.
    restarts: int = 10
