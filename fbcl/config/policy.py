"""Schema of conf/policy/*.yaml: which controller drives the robots in ``fbcl validate`` / ``rollout``.

One dataclass serves every kind so that ``policy=apf`` and ``policy=checkpoint`` compose into the
same typed node; the fields a kind does not use stay at their defaults (``apf`` stays null unless
kind is apf). Values are checked in :func:`fbcl.agents.policy.policy_from_config`.
"""

from __future__ import annotations

from dataclasses import dataclass

POLICY_KINDS = ("apf", "checkpoint", "random")


@dataclass
class ApfConfig:
    """The artificial potential field baseline (fbcl.agents.apf); forces are in units of the
    attraction, which has magnitude ``attractive_gain`` everywhere (a conic potential)."""

    attractive_gain: float = 1.0  # dimensionless, magnitude of the pull toward the goal
    # Khatib's repulsion per sensor that sees something: η (1/ρ − 1/ρ0) / ρ², ρ = reading (m).
    repulsive_gain: float = 1.0e-5  # η, m³ (1e-5: equals the attraction at ρ ≈ 18 mm, ρ0 = 4 cm)
    influence_distance: float = 0.04  # ρ0, m: readings at or beyond this push nothing
    min_distance: float = 0.002  # m, readings are floored here so the force stays finite at contact
    turn_in_place: float = 1.3  # rad: |desired heading| at or above this turns on the spot (TL/TR)
    turn_arc: float = 0.15  # rad: |desired heading| at or above this (and below turn_in_place) arcs
    # m: a front or side sensor (|angle| ≤ π/2) reading below this drives SF instead of FF; at the
    # sensor range (0.04) anything seen slows the robot: FF covers 16 mm a step, and a corner
    # between two rays can be far closer than either ray reads.
    slow_distance: float = 0.04
    sensor_memory: int = 3  # states: each reading is its minimum over this many newest states
    # Keep spinning the way the last step spun (read from the frame stack) while a spin is still
    # wanted; off, the discrete rays flip the desired heading every step and the robot dithers.
    keep_turning: bool = True


@dataclass
class PolicyConfig:
    kind: str = "apf"  # one of POLICY_KINDS: apf | checkpoint | random
    name: str | None = None  # label in results and tables; default: the policy's own name
    path: str | None = None  # kind=checkpoint: a checkpoint file or runs:/RUN_ID/PATH
    device: str | None = None  # kind=checkpoint: torch device; default the top-level `device`
    # kind=checkpoint: the greedy policy's turn hysteresis, Q units (agent.turn_hysteresis);
    # null = the checkpoint's own agent.turn_hysteresis (0 for checkpoints from before it)
    turn_hysteresis: float | None = None
    seed: int | None = None  # kind=random: action seed; default the run `seed`
    apf: ApfConfig | None = None  # kind=apf: controller parameters (conf/policy/apf.yaml)
