"""Behaviour pinned across refactors: ``fbcl train experiment=smoke seed=0`` (rectangles in
training and restarts turned off) makes the same curriculum decisions and trains the same weights
as the code did before its modules were reorganised.

What is exact: the decisions, the success rates, the counts of rounds and frames. What is not:
the trained weights' last bits, which depend on the kernels torch picks for the CPU (AVX-512,
AVX2 or the portable ones; ``ATEN_CPU_CAPABILITY`` chooses). The weights are therefore pinned by a
fingerprint per tensor (sum, Euclidean norm and the dot product with a fixed pseudo-random vector)
within ``WEIGHTS_ATOL``: the three kernel families differ by at most 3e-6 in any fingerprint value
on this run, while one update more or a different learning rate moves them by more than 1e-2.

A change that moves these figures changes what fbcl computes: record why in CHANGELOG.md and
record the new figures here.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from fbcl.config.loader import load_config
from fbcl.training import train

# (sum, norm, dot with np.random.default_rng(numel).standard_normal(numel)) per q_network tensor
FINAL_WEIGHTS_FINGERPRINT = {
    "0.scale": (602.0155897736549, 122.47725896473013, 77.21259283513054),
    "1.0.bias": (0.14262398588471115, 0.6555326600754794, 0.22019659665118307),
    "1.0.weight": (-0.060773516292101704, 3.3485819518304467, -5.82072158097163),
    "1.2.bias": (0.3812120910733938, 0.5127999663360261, 0.763511065692156),
    "1.2.weight": (0.855887376863393, 3.2951013532015656, -1.9773123370627865),
    "1.4.bias": (-0.4857267998158932, 0.2925849852234796, 0.20289692081968644),
    "1.4.weight": (-2.275839460780844, 1.4262638220888533, -0.5152718135580051),
}
WEIGHTS_ATOL = 1e-4
DECISIONS = [  # (round, action, validated, Algorithm 2's parent and seed, next training layout)
    (1, "new_env", [("V1", 0.0)], ("V1", 885223441), "T2"),
    (2, "new_env", [("V1", 0.0)], ("V1", 1637518916), "T3"),
    (3, "budget", [("V1", 0.0)], None, None),
]
# rectangles in training and restarts change what the run computes; the pin predates both
WITHOUT_EXTRAS = ["curriculum.extra_fraction=0", "curriculum.extra_layouts=[]", "curriculum.restart_after=null"]


def weights_fingerprint(state_dict: dict) -> dict[str, tuple[float, float, float]]:
    fingerprint = {}
    for key in sorted(state_dict):
        value = state_dict[key]
        if torch.is_tensor(value):
            flat = value.detach().cpu().double().flatten().numpy()
            probe = np.random.default_rng(flat.size).standard_normal(flat.size)
            fingerprint[key] = (float(flat.sum()), float(np.sqrt(flat @ flat)), float(flat @ probe))
    return fingerprint


def _smoke_run(tmp_path, *overrides: str):
    threads = torch.get_num_threads()
    try:
        return train(
            load_config(
                ["experiment=smoke", "seed=0", f"logger.tracking_uri=sqlite:///{tmp_path}/m.db", *WITHOUT_EXTRAS]
                + list(overrides)
            )
        )
    finally:
        torch.set_num_threads(threads)


def test_smoke_run_makes_the_same_decisions_and_weights(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = _smoke_run(tmp_path)
    decisions = [
        (
            d["round"],
            d["action"],
            [(v["env"], v["success_rate"]) for v in d["validated"]],
            d["layout"] and (d["layout"]["parent"], d["layout"]["seed"]),
            d["next_training_env"],
        )
        for d in result.decisions
    ]
    assert decisions == DECISIONS
    assert (result.rounds, result.frames, result.final_round, result.final) == (3, 1536, 3, {"V1": 0.0, "V4": 0.0})
    state = torch.load(result.checkpoint, map_location="cpu", weights_only=True)
    fingerprint = weights_fingerprint(state["q_network"])
    assert fingerprint.keys() == FINAL_WEIGHTS_FINGERPRINT.keys()
    for key, expected in FINAL_WEIGHTS_FINGERPRINT.items():
        assert fingerprint[key] == pytest.approx(expected, abs=WEIGHTS_ATOL), key


def test_the_fingerprint_tolerance_still_tells_a_changed_computation(tmp_path, monkeypatch):
    """The tolerance is no blanket: a learning rate 1 % off is caught."""
    monkeypatch.chdir(tmp_path)
    state = torch.load(_smoke_run(tmp_path, "agent.lr=0.00101").checkpoint, map_location="cpu", weights_only=True)
    fingerprint = weights_fingerprint(state["q_network"])
    moved = max(
        abs(a - b) for key, expected in FINAL_WEIGHTS_FINGERPRINT.items() for a, b in zip(fingerprint[key], expected)
    )
    assert moved > 100 * WEIGHTS_ATOL
