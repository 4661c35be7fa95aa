"""The curriculum controller: pure decision logic for paper V-B, Algorithm 1 (docs/curriculum.md).

The runner trains a round in ``current_training_env``, plays the validation suite in order up to
the first failure (``play``/``play_in_order``), and hands the rates to ``decide``, which returns one
``Decision`` (written as a line of curriculum/decisions.jsonl via ``to_record``; the record types
live in :mod:`fbcl.curriculum.records`). No torch, PyBullet or MLflow here: the controller only
names layouts and seeds; the runner makes, trains and logs.
"""

from __future__ import annotations

import hashlib
import math
import numbers
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import replace
from typing import Any

from fbcl.config.curriculum import CurriculumConfig, canonical_layout_name, validate_curriculum_config
from fbcl.curriculum.records import Decision, LayoutRef, TrainingLayout

STATE_VERSION = 1

# Success rates are k/n fractions; a rate equal to P_success up to float noise passes.
_RATE_TOL = 1e-12


def passes(success_rate: float, p_success: float) -> bool:
    """A validation layout passes at success_rate >= P_success (Algorithm 1, line 28)."""
    return float(success_rate) >= float(p_success) - _RATE_TOL


# Typed ``object`` on purpose: checks of ``int``/``float``-annotated arguments must not be narrowed
# away (for typeshed, int is no Integral and float no Real, so mypy skipped the code after them).
def _is_integer(value: object) -> bool:
    """An integral number that is not a bool (numpy integers too)."""
    return not isinstance(value, bool) and isinstance(value, numbers.Integral)


def _is_real(value: object) -> bool:
    """A real number that is not a bool (numpy floats and integers too)."""
    return not isinstance(value, bool) and isinstance(value, numbers.Real)


def _check_rate(name: str, rate: Any) -> float:
    if (
        isinstance(rate, bool)
        or not isinstance(rate, numbers.Real)
        or not math.isfinite(float(rate))
        or not 0.0 <= float(rate) <= 1.0
    ):
        raise ValueError(f"success rate of {name}: {rate!r} must be a number in [0, 1]")
    return float(rate)


def validation_progress(validated: Sequence[tuple[str, float]], p_success: float) -> tuple[int, float]:
    """How far one round's in-order validation got: (layouts passed before the first failure, the
    success rate of that failure, or 1.0 when none failed). Larger is further (compare as tuples)."""
    passed = 0
    for name, rate in validated:
        rate = _check_rate(name, rate)
        if not passes(rate, p_success):
            return passed, rate
        passed += 1
    return passed, 1.0


def furthest_round(rounds: Sequence[tuple[int, Sequence[tuple[str, float]]]], p_success: float) -> int | None:
    """The round (from ``(round, validated)`` pairs) whose validation got furthest; the later one on
    ties. None when there are no rounds."""
    best: tuple[tuple[int, float], int] | None = None
    for round_no, validated in rounds:
        key = (validation_progress(validated, p_success), int(round_no))
        if best is None or key >= best:
            best = key
    return None if best is None else best[1]


def play_in_order(names: Iterable[str], evaluate: Callable[[str], float], p_success: float) -> list[tuple[str, float]]:
    """Evaluate ``names`` in order; stop at, and include, the first with success < ``p_success``.

    ``evaluate(name)`` returns a success rate in [0, 1]; names are passed through as given.
    """
    played: list[tuple[str, float]] = []
    for name in names:
        rate = _check_rate(name, evaluate(name))
        played.append((name, rate))
        if not passes(rate, p_success):
            break
    return played


def derive_layout_seed(run_seed: int, round: int) -> int:
    """Seed of the training layout generated after round ``round`` of a run seeded ``run_seed``.

    The first 4 bytes of SHA-256("fbcl/curriculum/layout-seed/v1:<run_seed>:<round>"), big-endian,
    masked to 31 bits (0 <= seed < 2**31, valid for numpy, torch and random). Stable across Python
    versions, platforms and processes (unlike hash()), so a resumed run generates the same layouts.
    """
    for key, value in (("run_seed", run_seed), ("round", round)):
        if not _is_integer(value):
            raise ValueError(f"derive_layout_seed: {key}={value!r} must be an integer")
    if round < 1:
        raise ValueError(f"derive_layout_seed: round={round!r} must be >= 1 (rounds count from 1)")
    digest = hashlib.sha256(f"fbcl/curriculum/layout-seed/v1:{int(run_seed)}:{int(round)}".encode()).digest()
    return int.from_bytes(digest[:4], "big") & 0x7FFFFFFF


class CurriculumController:
    """Algorithm 1's state and decisions for one run (kinds feedback, fixed, single).

    ``cfg``: the ``curriculum`` config node (or a CurriculumConfig); ``validation_envs``: the
    suite in order (``validation.envs``: names or files); ``run_seed``: the run's ``seed`` (layout
    seeds derive from it); ``obstacles``: the run's obstacles name, used by kind=single with
    ``layouts: []``. The config is checked here too (without known_layouts).
    """

    def __init__(
        self, cfg: Any, validation_envs: Iterable[str], run_seed: int = 0, obstacles: str | None = None
    ) -> None:
        if validation_envs is not None and not isinstance(validation_envs, (str, bytes, Sequence)):
            validation_envs = list(validation_envs)  # read twice below
        self.config: CurriculumConfig = validate_curriculum_config(cfg, validation_envs)
        if not _is_integer(run_seed):
            raise ValueError(f"run_seed: {run_seed!r} must be an integer")
        self.run_seed: int = int(run_seed)
        refs = [str(r).strip() for r in validation_envs]
        self._order: tuple[str, ...] = tuple(canonical_layout_name(r) for r in refs)
        self._val_sources: dict[str, str] = dict(zip(self._order, refs))
        self._plan: list[TrainingLayout] = self._make_plan(obstacles)
        self._round: int = 0
        # every training layout of the run, in the order first used; the current one is
        # _layouts[_current] (T1 again after a restart, whose new layouts are numbered on)
        self._layouts: list[TrainingLayout] = [self._plan[0]]
        self._current: int = 0
        self._rounds_in_layout: int = 0  # completed rounds trained in the current layout
        self._attempt: int = 1  # curriculum.restart_after: the run's attempts, counted from 1
        self._attempt_start: int = 0  # rounds completed before the current attempt began
        self._attempt_layouts: int = 1  # training layouts the current attempt used (n_train counts these)
        self._passed: set[str] = set()
        self._frames: int = 0
        self._wall_s: float = 0.0
        self._finished: bool = False
        self._decisions: list[Decision] = []

    def _make_plan(self, obstacles: str | None) -> list[TrainingLayout]:
        cfg = self.config
        if cfg.kind == "feedback":
            return [TrainingLayout(canonical_layout_name(cfg.initial), "config", source=cfg.initial)]
        if cfg.kind == "fixed":
            return [TrainingLayout(canonical_layout_name(r), "config", source=r) for r in cfg.layouts]
        if cfg.layouts:  # single, explicit layout
            return [TrainingLayout(canonical_layout_name(cfg.layouts[0]), "config", source=cfg.layouts[0])]
        if not obstacles or not str(obstacles).strip() or str(obstacles) == "???":
            raise ValueError(
                "kind=single with curriculum.layouts: [] trains in the run's obstacles; "
                "pass obstacles=<the run's obstacles name> to CurriculumController"
            )
        return [TrainingLayout(canonical_layout_name(obstacles), "run_obstacles", source=None)]

    # -- read-only views ---------------------------------------------------------------------
    @property
    def kind(self) -> str:
        return self.config.kind

    @property
    def p_success(self) -> float:
        return float(self.config.p_success)

    @property
    def round(self) -> int:
        """Rounds completed (decided) so far; the round being trained is ``round + 1``."""
        return self._round

    @property
    def id_train(self) -> int:
        """1-based index of the current training layout among the run's (T1 = 1)."""
        return self._current + 1

    @property
    def attempt(self) -> int:
        """The current attempt: 1, then one more after each ``restart`` decision."""
        return self._attempt

    @property
    def current_training_layout(self) -> TrainingLayout:
        return self._layouts[self._current]

    @property
    def current_training_env(self) -> str:
        return self.current_training_layout.name

    @property
    def training_layouts(self) -> tuple[TrainingLayout, ...]:
        return tuple(self._layouts)

    @property
    def passed_before(self) -> tuple[str, ...]:
        """Validation layouts passed in any completed round of this attempt, in suite order."""
        return tuple(n for n in self._order if n in self._passed)

    @property
    def decisions(self) -> tuple[Decision, ...]:
        return tuple(self._decisions)

    @property
    def last_decision(self) -> Decision | None:
        return self._decisions[-1] if self._decisions else None

    @property
    def is_finished(self) -> bool:
        return self._finished

    def validation_order(self) -> list[str]:
        """The suite's canonical names in the order played ("V1", "V2", ...)."""
        return list(self._order)

    def validation_source(self, name: str) -> str:
        """The reference (conf name or file) a canonical validation name came from."""
        return self._val_sources[canonical_layout_name(name)]

    def play(self, evaluate: Callable[[str], float]) -> list[tuple[str, float]]:
        """``play_in_order`` over this suite with this P_success."""
        return play_in_order(self._order, evaluate, self.p_success)

    def out_of_budget(self, frames: int, wall_s: float) -> str | None:
        """Why training must stop now (max_frames or max_wall_s spent), or None.

        For the runner mid-round: stop training, validate, then ``decide`` (which returns budget).
        """
        out = []
        if self.config.max_frames is not None and frames >= self.config.max_frames:
            out.append(f"max_frames={self.config.max_frames} reached ({frames} frames)")
        if self.config.max_wall_s is not None and wall_s >= self.config.max_wall_s:
            out.append(f"max_wall_s={self.config.max_wall_s:g} reached ({wall_s:.1f} s)")
        return "; ".join(out) or None

    # -- deciding ----------------------------------------------------------------------------
    def _check_validated(self, validated: Sequence[Any]) -> tuple[tuple[str, float], ...]:
        played = []
        for item in validated:
            if isinstance(item, Mapping):
                name, rate = item["env"], item["success_rate"]
            else:
                name, rate = item
            name = canonical_layout_name(name)
            played.append((name, _check_rate(name, rate)))
        if not played:
            raise ValueError(
                f"decide: no validation results; play the suite from {self._order[0]} "
                f"(every round validates at least V1 of {list(self._order)})"
            )
        names = [n for n, _ in played]
        if names != list(self._order[: len(names)]):
            raise ValueError(
                f"decide: validated {names} must follow the suite order {list(self._order)} from its start"
            )
        for name, rate in played[:-1]:
            if not passes(rate, self.p_success):
                raise ValueError(
                    f"decide: validation must stop at the first failure, but {name} "
                    f"failed ({rate:g} < {self.p_success:g}) and play went on"
                )
        if passes(played[-1][1], self.p_success) and len(played) < len(self._order):
            raise ValueError(
                f"decide: {names[-1]} passed, so play must go on to "
                f"{self._order[len(played)]}; validated stops early at {names}"
            )
        return tuple(played)

    def _next_generated_name(self) -> str:
        used = {t.name for t in self._layouts}
        n = len(self._layouts) + 1
        while f"T{n}" in used:  # e.g. initial=t2: skip a name already taken
            n += 1
        return f"T{n}"

    def decide(self, validated: Sequence[Any], frames: int, wall_s: float) -> Decision:
        """Decide after the round just trained in ``current_training_env`` and validated.

        ``validated``: (name, success_rate) pairs (or {"env", "success_rate"} dicts) in suite order,
        ending at the first failure (see ``play``). ``frames``/``wall_s``: the run's totals so far
        (frames: env frames of training; wall_s: seconds incl. validation and resumed parts).
        """
        if self._finished:
            raise RuntimeError(
                f"decide: the curriculum already finished at round {self._round} ({self._decisions[-1].action})"
            )
        if not _is_integer(frames) or frames < self._frames:
            raise ValueError(f"decide: frames={frames!r} must be an integer total >= the last one ({self._frames})")
        if not _is_real(wall_s) or not math.isfinite(wall_s) or wall_s < self._wall_s:
            raise ValueError(f"decide: wall_s={wall_s!r} must be a total in seconds >= the last one ({self._wall_s})")
        played = self._check_validated(validated)
        cfg, p = self.config, self.p_success
        k = self._round + 1
        current = self.current_training_env
        rounds_here = self._rounds_in_layout + 1
        last_name, last_rate = played[-1]
        failed = None if passes(last_rate, p) else last_name
        # "Passed before" = passed in ANY earlier round of the run (paper text and Fig. 2, row 4).
        # Algorithm 1 tracks it through id_val (line 31: id_val > i), which forgets a pass as soon as
        # a later round stops earlier; we keep the set of every layout ever passed instead.
        seen = failed in self._passed if failed else False
        fail_txt = f"{failed} failed ({last_rate:g} < {p:g})" if failed else ""

        next_layout: TrainingLayout | None = None
        if failed is None:
            natural, why = "done", f"all {len(played)} validation layouts passed (success >= {p:g})"
        elif cfg.kind == "feedback":
            if seen:
                natural, why = "retrain", f"{fail_txt} but was passed in an earlier round: retrain in {current}"
            else:
                name = self._next_generated_name()
                seed = derive_layout_seed(self.run_seed, k)
                next_layout = TrainingLayout(name, "generated", parent=failed, seed=seed)
                natural = "new_env"
                why = (
                    f"{fail_txt} and was never passed before: new training layout {name} from "
                    f"{failed} (Algorithm 2, seed {seed}), weights carried over"
                )
        elif cfg.kind == "single":
            natural, why = "retrain", f"{fail_txt}: kind=single, retrain in {current}"
        else:  # fixed
            has_next = len(self._layouts) < len(self._plan)
            upcoming = self._plan[len(self._layouts)] if has_next else None
            if cfg.rounds_per_layout is None:
                if seen:
                    natural, why = "retrain", f"{fail_txt} but was passed in an earlier round: retrain in {current}"
                elif upcoming is not None:
                    next_layout, natural = upcoming, "advance"
                    why = f"{fail_txt} and was never passed before: advance to the next listed layout {upcoming.name}"
                else:
                    natural, why = "retrain", f"{fail_txt}; {current} is the last listed layout: retrain in it"
            elif rounds_here >= cfg.rounds_per_layout and upcoming is not None:
                next_layout, natural = upcoming, "advance"
                why = (
                    f"{fail_txt}; {rounds_here} round(s) in {current} (rounds_per_layout="
                    f"{cfg.rounds_per_layout}): advance to the next listed layout {upcoming.name}"
                )
            elif upcoming is None:
                natural, why = "retrain", f"{fail_txt}; {current} is the last listed layout: retrain in it"
            else:
                natural, why = (
                    "retrain",
                    (f"{fail_txt}; round {rounds_here} of {cfg.rounds_per_layout} in {current}: retrain in it"),
                )

        attempt_rounds = k - self._attempt_start
        if natural != "done" and cfg.restart_after is not None and attempt_rounds >= cfg.restart_after:
            # a fresh network passes more often within a few rounds than a stuck one goes on to
            # (docs/results.md, "Restarts"); the furthest network so far stays for the final pass
            next_layout = None
            natural = "restart"
            why = (
                f"{fail_txt} after {attempt_rounds} rounds of attempt {self._attempt} "
                f"(restart_after={cfg.restart_after}): start over in {self._layouts[0].name} "
                f"with a fresh network and an empty replay (attempt {self._attempt + 1})"
            )

        spent = []
        if natural != "done":  # a round that passes everything is done, whatever the budgets say
            if cfg.max_rounds is not None and k >= cfg.max_rounds:
                spent.append(f"max_rounds={cfg.max_rounds} reached (round {k})")
            spent.extend(filter(None, [self.out_of_budget(int(frames), float(wall_s))]))
            if next_layout is not None and self._attempt_layouts + 1 > cfg.n_train:
                spent.append(
                    f"n_train={cfg.n_train} reached: {next_layout.name} would be training "
                    f"layout {self._attempt_layouts + 1}"
                    + (f" of attempt {self._attempt}" if self._attempt > 1 else "")
                )

        if spent:
            action = "budget"
            reason = f"{'; '.join(spent)}; the run ends (otherwise {natural}: {why})"
            next_name, layout_ref = None, None
        else:
            action, reason = natural, why
            if action == "done":
                next_name, layout_ref = None, None
            elif action == "restart":
                next_name, layout_ref = self._layouts[0].name, None
            elif next_layout is not None:
                next_name = next_layout.name
                layout_ref = (
                    LayoutRef(parent=next_layout.parent, seed=next_layout.seed) if action == "new_env" else None
                )
            else:
                next_name, layout_ref = current, None

        decision = Decision(
            round=k,
            id_train=self.id_train,
            id_val=len(played),
            training_env=current,
            validated=played,
            p_success=p,
            action=action,
            failed_env=failed,
            next_training_env=next_name,
            layout=layout_ref,
            reason=reason,
            attempt=self._attempt,
        )

        # Commit the state only once the decision is complete.
        self._round = k
        self._frames, self._wall_s = int(frames), float(wall_s)
        self._passed.update(n for n, r in played if passes(r, p))
        if action in ("new_env", "advance"):
            assert next_layout is not None  # both actions chose the next layout above
            self._layouts.append(next_layout)
            self._current = len(self._layouts) - 1
            self._attempt_layouts += 1
            self._rounds_in_layout = 0
        elif action == "restart":  # the new network has passed nothing yet
            self._current, self._rounds_in_layout = 0, 0
            self._attempt, self._attempt_start, self._attempt_layouts = self._attempt + 1, k, 1
            self._passed = set()
        else:
            self._rounds_in_layout = rounds_here
        self._finished = action in ("done", "budget")
        self._decisions.append(decision)
        return decision

    def attach_layout(self, path: str, parent: str | None = None, seed: int | None = None) -> Decision:
        """Record where the runner saved the layout of the last (new_env) decision; return the
        completed decision (write this one to decisions.jsonl). Kept in ``state_dict`` for resume."""
        last = self.last_decision
        if last is None or last.action != "new_env":
            raise ValueError(
                f"attach_layout: the last decision is {'none' if last is None else repr(last.action)}, not new_env"
            )
        done = last.with_layout(path, parent=parent, seed=seed)
        ref = done.layout
        assert ref is not None  # with_layout always sets it
        self._decisions[-1] = done
        self._layouts[-1] = replace(self._layouts[-1], parent=ref.parent, seed=ref.seed, path=ref.path)
        return done

    # -- resume ------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        """Plain JSON-able state; ``load_state_dict`` on a controller of the same config resumes it."""
        return {
            "version": STATE_VERSION,
            "kind": self.kind,
            "validation_order": list(self._order),
            "p_success": self.p_success,
            "run_seed": self.run_seed,
            "round": self._round,
            "training_layouts": [t.to_dict() for t in self._layouts],
            "rounds_in_layout": self._rounds_in_layout,
            "current": self._current,
            "attempt": self._attempt,
            "attempt_start_round": self._attempt_start,
            "attempt_layouts": self._attempt_layouts,
            "passed_before": list(self.passed_before),
            "frames": self._frames,
            "wall_s": self._wall_s,
            "finished": self._finished,
            "decisions": [d.to_record() for d in self._decisions],
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        if state.get("version") != STATE_VERSION:
            raise ValueError(f"curriculum state: version {state.get('version')!r}; this fbcl reads {STATE_VERSION}")
        mine = {
            "kind": self.kind,
            "validation_order": list(self._order),
            "p_success": self.p_success,
            "run_seed": self.run_seed,
        }
        for key, value in mine.items():
            theirs = list(state[key]) if key == "validation_order" else state[key]
            if theirs != value:
                raise ValueError(
                    f"curriculum state: {key} is {theirs!r} in the saved state but {value!r} "
                    f"in this run's config; resume with the config that made it"
                )
        layouts = [TrainingLayout.from_dict(t) for t in state["training_layouts"]]
        if not layouts or layouts[0].name != self._plan[0].name:
            raise ValueError(
                f"curriculum state: starts in {layouts[0].name if layouts else None!r}, "
                f"this config in {self._plan[0].name!r}"
            )
        self._round = int(state["round"])
        self._layouts = layouts
        self._rounds_in_layout = int(state["rounds_in_layout"])
        # states saved before restarts existed: one attempt, in the last layout
        self._current = int(state.get("current", len(layouts) - 1))
        self._attempt = int(state.get("attempt", 1))
        self._attempt_start = int(state.get("attempt_start_round", 0))
        self._attempt_layouts = int(state.get("attempt_layouts", len(layouts)))
        self._passed = set(state["passed_before"])
        self._frames = int(state["frames"])
        self._wall_s = float(state["wall_s"])
        self._finished = bool(state["finished"])
        self._decisions = [Decision.from_record(r) for r in state["decisions"]]
