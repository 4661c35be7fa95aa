"""Schema of conf/curriculum/*.yaml and the value checks run before training (docs/curriculum.md).

Three kinds, picked with ``curriculum=KIND``:

* ``feedback`` (default): the paper's Algorithm 1; starts in ``initial`` and makes a new training
  layout from each validation layout that fails for the first time.
* ``fixed``: the training layouts of ``layouts`` in the order given (e.g. the paper's T1..T4).
* ``single``: one training layout, no curriculum (the paper's "w/o curriculum" baselines);
  ``layouts: []`` means the run's own ``obstacles=NAME``, or ``layouts: [NAME]``.

Layout references (``initial``, ``layouts``, ``validation.envs``) are a conf/obstacles/ name (any
case) or a layout file path (contains "/" or ends in .yaml/.yml), as elsewhere in fbcl.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path, PurePath
from typing import Any

from fbcl.config.obstacles import is_layout_file
from fbcl.config.validation import nonempty_suite
from fbcl.errors import ConfigError

KINDS = ("feedback", "fixed", "single")
FINAL_NETWORKS = ("best", "last")


@dataclass
class CurriculumConfig:
    kind: str = "feedback"  # one of KINDS
    # P_success: fraction of a validation layout's starts that must reach the goal for it to pass
    # (passes at success_rate >= p_success); in (0, 1].
    p_success: float = 0.99
    # N_train: most training layouts a run may use, the first one included, retrains not counted
    # (paper Table 3: 4). A new layout that would be number n_train + 1 ends the run ("budget").
    n_train: int = 30
    # rounds (train, then validate) at most; null = unlimited (a run that keeps retraining never
    # ends, hence a finite default, as in conf/curriculum/*.yaml)
    max_rounds: int | None = 50
    max_frames: int | None = None  # env frames (one robot's control step) over the run; null = unlimited
    max_wall_s: float | None = 1620.0  # s, wall time over the run incl. validation and resumed parts; null = unlimited
    initial: str = "t1"  # feedback: the first training layout T1 (conf/obstacles/ name or file)
    # fixed: the training layouts in order (required); single: [] = the run's obstacles, or [NAME];
    # feedback: must be empty (its layouts are generated).
    layouts: list[str] = field(default_factory=list)
    # fixed only: rounds trained in a listed layout before advancing to the next one, or null =
    # advance on feedback (when a validation layout never passed before fails).
    rounds_per_layout: int | None = None
    # Whether ε-greedy exploration restarts from ε_init on a new training layout (new_env/advance).
    restart_exploration: bool = False
    # feedback only: rounds an attempt may take without passing every validation layout; then the
    # run starts over in ``initial`` with a fresh network and an empty replay ("restart"), the
    # furthest network so far kept for the final pass. null = never (the paper), the schema's value
    # so that kinds fixed and single compose without it; conf/curriculum/feedback.yaml sets 5.
    restart_after: int | None = None
    # Which network the final pass scores (and model/final.pt holds) when a budget ends the run:
    # "best" = the round's network that got furthest through the ordered validation (most layouts
    # passed in order, then the highest success on the first failed one); "last" = the last one.
    # A run that ends "done" scores its last network either way (it is the furthest).
    final_network: str = "best"
    # Extra training layouts (not in the paper; off here, on in conf/curriculum/feedback.yaml):
    # every round, this fraction of agent.num_robots trains in ``extra_layouts`` (split evenly, in
    # order) beside the curriculum's layout, whatever the curriculum decides. They are
    # conf/obstacles/ names or layout files and may not be validation layouts. The curriculum's own
    # layout keeps the rest of the robots. 0 = off. In [0, 1).
    extra_layouts: list[str] = field(default_factory=list)
    extra_fraction: float = 0.0


_FIELDS = tuple(f.name for f in dataclasses.fields(CurriculumConfig))


def canonical_layout_name(ref: str) -> str:
    """Canonical upper-case name of a layout reference: "v3" -> "V3", "out/t2.yaml" -> "T2".

    A file's stem stands for its name here; a runner that has loaded the layouts may pass their
    declared names instead.
    """
    ref = str(ref).strip()
    if is_layout_file(ref):
        ref = PurePath(ref).stem
    return ref.upper()


def _get(cfg: Any, key: str) -> Any:
    default = getattr(CurriculumConfig, key, None)
    if key == "layouts":
        default = []
    if isinstance(cfg, Mapping):
        return cfg[key] if key in cfg else default
    return getattr(cfg, key, default)


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(float(value))


def _str_list(value: Any, key: str) -> list[str]:
    if value is None:
        return []
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise ConfigError(f"{key}: {value!r} must be a list of layout names or files, e.g. [t1, t2]")
    out = []
    for i, item in enumerate(value):
        if not isinstance(item, str) or not item.strip():
            raise ConfigError(f"{key}[{i}]: {item!r} must be a non-empty layout name or file")
        out.append(item.strip())
    return out


def _check_kind_count(cfg: CurriculumConfig, key: str, kind: str, meaning: str, null_means: str) -> None:
    """A count only ``kind`` reads: null, or an integer >= 1 on that kind."""
    value = getattr(cfg, key)
    if value is None:
        return
    if cfg.kind != kind:
        raise ConfigError(f"curriculum.{key}: {value!r} is only for kind={kind} (kind is {cfg.kind!r}); set it to null")
    if not _is_int(value) or value < 1:
        raise ConfigError(f"curriculum.{key}: {value!r} must be an integer >= 1 ({meaning}), or null {null_means}")


def to_curriculum_config(cfg: Any) -> CurriculumConfig:
    """A plain CurriculumConfig from a DictConfig, mapping or dataclass (no value checks here)."""
    if isinstance(cfg, CurriculumConfig):
        return dataclasses.replace(
            cfg,
            layouts=_str_list(cfg.layouts, "curriculum.layouts"),
            extra_layouts=_str_list(cfg.extra_layouts, "curriculum.extra_layouts"),
        )
    if cfg is None:
        raise ConfigError("curriculum: no curriculum config; pick one with curriculum=feedback|fixed|single")
    if isinstance(cfg, Mapping):
        unknown = sorted(str(k) for k in cfg if k not in _FIELDS)
        if unknown:
            raise ConfigError(f"curriculum: unknown key(s) {unknown}; allowed: {list(_FIELDS)}")
    values = {name: _get(cfg, name) for name in _FIELDS}
    values["layouts"] = _str_list(values["layouts"], "curriculum.layouts")
    values["extra_layouts"] = _str_list(values["extra_layouts"], "curriculum.extra_layouts")
    return CurriculumConfig(**values)


def validate_curriculum_config(
    cfg_curriculum: Any, validation_env_names: Iterable[str], known_layouts: Iterable[str] | None = None
) -> CurriculumConfig:
    """Check a curriculum config against the validation suite before any training; return it plain.

    ``validation_env_names``: the suite in order (``validation.envs``). ``known_layouts``: names
    (any case) and paths of layouts that exist, e.g. the stems of conf/obstacles/*.yaml; when given,
    every layout the curriculum names (``initial`` for feedback, ``layouts`` for fixed/single) must
    be among them, or be a layout file path that exists on disk. Raises ConfigError naming the key,
    the value and what is allowed.
    """
    cfg = to_curriculum_config(cfg_curriculum)

    if not isinstance(cfg.kind, str) or cfg.kind not in KINDS:
        raise ConfigError(f"curriculum.kind: unknown kind {cfg.kind!r}; allowed: {list(KINDS)}")
    if not _is_number(cfg.p_success) or not 0.0 < float(cfg.p_success) <= 1.0:
        raise ConfigError(f"curriculum.p_success: {cfg.p_success!r} must be in (0, 1] (a success rate)")
    if not _is_int(cfg.n_train) or cfg.n_train < 1:
        raise ConfigError(
            f"curriculum.n_train: {cfg.n_train!r} must be an integer >= 1 (training layouts, T1 included)"
        )
    for key in ("max_rounds", "max_frames"):
        value = getattr(cfg, key)
        if value is not None and (not _is_int(value) or value < 1):
            raise ConfigError(f"curriculum.{key}: {value!r} must be an integer >= 1, or null for unlimited")
    if cfg.max_wall_s is not None and (not _is_number(cfg.max_wall_s) or cfg.max_wall_s <= 0):
        raise ConfigError(f"curriculum.max_wall_s: {cfg.max_wall_s!r} must be > 0 seconds, or null for unlimited")
    _check_kind_count(cfg, "rounds_per_layout", "fixed", "rounds per listed layout", "to advance on feedback")
    _check_kind_count(cfg, "restart_after", "feedback", "rounds per attempt before the run starts over", "for never")
    if not isinstance(cfg.restart_exploration, bool):
        raise ConfigError(f"curriculum.restart_exploration: {cfg.restart_exploration!r} must be true or false")
    if cfg.final_network not in FINAL_NETWORKS:
        raise ConfigError(f"curriculum.final_network: {cfg.final_network!r}; allowed: {list(FINAL_NETWORKS)}")
    if not _is_number(cfg.extra_fraction) or not 0.0 <= float(cfg.extra_fraction) < 1.0:
        raise ConfigError(
            f"curriculum.extra_fraction: {cfg.extra_fraction!r} must be in [0, 1) "
            f"(the fraction of training robots in curriculum.extra_layouts; 0 = off)"
        )
    extra = _str_list(cfg.extra_layouts, "curriculum.extra_layouts")
    if float(cfg.extra_fraction) > 0 and not extra:
        raise ConfigError(
            f"curriculum.extra_fraction: {cfg.extra_fraction} needs layouts to train in: "
            f"curriculum.extra_layouts is empty (e.g. curriculum.extra_layouts=[mixed_example])"
        )
    if not isinstance(cfg.initial, str) or not cfg.initial.strip():
        raise ConfigError(f"curriculum.initial: {cfg.initial!r} must name the first training layout, e.g. t1")

    if cfg.kind == "feedback" and cfg.layouts:
        raise ConfigError(
            f"curriculum.layouts: {cfg.layouts} is only for kind=fixed or single; "
            f"feedback generates its layouts from curriculum.initial ({cfg.initial!r})"
        )
    if cfg.kind == "fixed" and not cfg.layouts:
        raise ConfigError(
            "curriculum.layouts: kind=fixed needs the training layouts in order, e.g. curriculum.layouts=[t1,t2,t3,t4]"
        )
    if cfg.kind == "single" and len(cfg.layouts) > 1:
        raise ConfigError(
            f"curriculum.layouts: kind=single trains in one layout, got {cfg.layouts}; "
            f"give [] (the run's obstacles) or [NAME]"
        )

    if validation_env_names is not None and not isinstance(validation_env_names, (str, bytes, Sequence)):
        validation_env_names = list(validation_env_names)  # a generator or set view
    names = _str_list(validation_env_names, "validation.envs")
    nonempty_suite(names)
    canon = [canonical_layout_name(n) for n in names]
    dupes = sorted({c for c in canon if canon.count(c) > 1})
    if dupes:
        raise ConfigError(
            f"validation.envs: {names} names {dupes} more than once; each validation "
            f"layout must appear once (the curriculum tracks passes by name)"
        )

    for i, ref in enumerate(extra):
        if canonical_layout_name(ref) in canon:
            raise ConfigError(
                f"curriculum.extra_layouts[{i}]: {ref!r} is a validation layout "
                f"(validation.envs: {names}); training in it would score the policy on "
                f"layouts it trained in"
            )

    if known_layouts is not None:
        known = {str(k) for k in known_layouts}
        known_lower = {k.lower() for k in known}
        if cfg.kind == "feedback":
            refs = [("curriculum.initial", cfg.initial)]
        else:
            refs = [(f"curriculum.layouts[{i}]", ref) for i, ref in enumerate(cfg.layouts)]
        refs += [(f"curriculum.extra_layouts[{i}]", ref) for i, ref in enumerate(extra)]
        for key, ref in refs:
            on_disk = is_layout_file(ref) and Path(ref).is_file()
            if ref not in known and ref.lower() not in known_lower and not on_disk:
                raise ConfigError(f"{key}: layout {ref!r} does not exist; known layouts: {sorted(known)}")
    return cfg
