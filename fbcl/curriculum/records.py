"""The curriculum's decision records: what a round decided (:class:`Decision`, one line of
curriculum/decisions.jsonl via ``to_record``), the layouts a run trains in (:class:`TrainingLayout`)
and the reference to a layout the runner generates (:class:`LayoutRef`). Plain data: each type
writes itself as a JSON-able dict and reads itself back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

# Every action a Decision may carry (docs/curriculum.md).
ACTIONS = ("done", "retrain", "new_env", "advance", "restart", "budget")


@dataclass(frozen=True)
class LayoutRef:
    """The ``layout`` of a new_env decision: made from ``parent`` (the failed V) with ``seed``,
    saved by the runner at ``path`` (null until the runner attaches it)."""

    parent: str | None
    seed: int | None
    path: str | None = None

    def to_dict(self) -> dict:
        return {"parent": self.parent, "seed": self.seed, "path": self.path}


@dataclass(frozen=True)
class TrainingLayout:
    """One training layout of the run, in the order used.

    ``origin``: "config" (``source`` is a conf/obstacles/ name or a layout file to load),
    "run_obstacles" (kind=single with ``layouts: []``: the run's ``obstacles`` node) or "generated"
    (Algorithm 2 from ``parent`` with ``seed``; ``path`` once the runner attached it).
    """

    name: str
    origin: str
    source: str | None = None
    parent: str | None = None
    seed: int | None = None
    path: str | None = None

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "origin": self.origin,
            "source": self.source,
            "parent": self.parent,
            "seed": self.seed,
            "path": self.path,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrainingLayout:
        return cls(
            name=str(data["name"]),
            origin=str(data["origin"]),
            source=data.get("source"),
            parent=data.get("parent"),
            seed=data.get("seed"),
            path=data.get("path"),
        )


@dataclass(frozen=True)
class Decision:
    """What the curriculum does after a round; ``to_record()`` is the decisions.jsonl contract.

    ``round``: 1 for the first round. ``id_train``: 1-based index of the training layout trained in
    this round (T1 = 1). ``id_val``: 1-based index in the suite of the last validation layout played
    this round, i.e. the failed one, or N when all N passed. ``failed_env``: the first failure, also
    on a budget decision; null when all passed. ``next_training_env``: the layout the next round
    trains in (the current one on retrain, T1 on restart); null when the run ends (done, budget).
    ``attempt``: 1 until a ``restart`` (curriculum.restart_after) starts the run over, then 2, ...
    """

    round: int
    id_train: int
    id_val: int
    training_env: str
    validated: tuple[tuple[str, float], ...]
    p_success: float
    action: str
    failed_env: str | None
    next_training_env: str | None
    layout: LayoutRef | None
    reason: str
    attempt: int = 1

    @property
    def ends_run(self) -> bool:
        return self.action in ("done", "budget")

    @property
    def changes_training_env(self) -> bool:
        """The next round trains in another layout (new_env, advance): weights carry over, and
        exploration restarts when ``curriculum.restart_exploration``."""
        return self.action in ("new_env", "advance")

    def with_layout(self, path: str, parent: str | None = None, seed: int | None = None) -> Decision:
        """This new_env decision with the runner's generated layout; parent/seed default to the proposal."""
        if self.action != "new_env" or self.layout is None:
            raise ValueError(
                f"with_layout: only a new_env decision has a generated layout (round {self.round} is {self.action!r})"
            )
        return replace(
            self,
            layout=LayoutRef(
                parent=self.layout.parent if parent is None else parent,
                seed=self.layout.seed if seed is None else int(seed),
                path=str(path),
            ),
        )

    def to_record(self) -> dict:
        return {
            "round": int(self.round),
            "id_train": int(self.id_train),
            "id_val": int(self.id_val),
            "training_env": self.training_env,
            "validated": [{"env": name, "success_rate": float(rate)} for name, rate in self.validated],
            "p_success": float(self.p_success),
            "action": self.action,
            "failed_env": self.failed_env,
            "next_training_env": self.next_training_env,
            "layout": None if self.layout is None else self.layout.to_dict(),
            "reason": self.reason,
            "attempt": int(self.attempt),
        }

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> Decision:
        layout = record.get("layout")
        return cls(
            round=int(record["round"]),
            id_train=int(record["id_train"]),
            id_val=int(record["id_val"]),
            training_env=str(record["training_env"]),
            validated=tuple((str(v["env"]), float(v["success_rate"])) for v in record["validated"]),
            p_success=float(record["p_success"]),
            action=str(record["action"]),
            failed_env=record.get("failed_env"),
            next_training_env=record.get("next_training_env"),
            layout=None if layout is None else LayoutRef(layout.get("parent"), layout.get("seed"), layout.get("path")),
            reason=str(record["reason"]),
            attempt=int(record.get("attempt", 1)),  # records from before restarts: one attempt
        )
