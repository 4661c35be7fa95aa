"""Behaviour pinned across refactors: ``fbcl train experiment=smoke seed=0`` makes the decisions and
trains the weights, bit for bit, that the code made before the house was cleaned (commit b113e62),
with session 17's two new defaults turned off.

The figures were recorded with that commit on this project's CPU (torch 2.13.0 CPU wheel, the
default torch_threads=2). A change that alters them changes what fbcl computes: say so and why in
docs/results.md, and record the new figures here.
"""

from __future__ import annotations

import hashlib

import torch

from fbcl.config.loader import load_config
from fbcl.training import train

# sha256 over the q_network state dict's tensors, in sorted key order (see _weights_sha256)
FINAL_WEIGHTS_SHA256 = "68d1d357dbad7c617ae1696a56e49c538127a458278743e5116e4ec7ccc3a842"
DECISIONS = [  # (round, action, validated, Algorithm 2's parent and seed, next training layout)
    (1, "new_env", [("V1", 0.0)], ("V1", 885223441), "T2"),
    (2, "new_env", [("V1", 0.0)], ("V1", 1637518916), "T3"),
    (3, "budget", [("V1", 0.0)], None, None),
]


def _weights_sha256(state_dict: dict) -> str:
    digest = hashlib.sha256()
    for key in sorted(state_dict):
        value = state_dict[key]
        if torch.is_tensor(value):
            digest.update(key.encode())
            digest.update(value.detach().cpu().contiguous().numpy().tobytes())
    return digest.hexdigest()


def test_smoke_run_makes_the_same_decisions_with_bitwise_identical_weights(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    threads = torch.get_num_threads()
    try:
        # without session 17's defaults (rectangles in training, restarts), which change what it computes
        overrides = ["curriculum.extra_fraction=0", "curriculum.extra_layouts=[]", "curriculum.restart_after=null"]
        result = train(
            load_config(["experiment=smoke", "seed=0", f"logger.tracking_uri=sqlite:///{tmp_path}/m.db", *overrides])
        )
    finally:
        torch.set_num_threads(threads)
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
    assert _weights_sha256(state["q_network"]) == FINAL_WEIGHTS_SHA256
