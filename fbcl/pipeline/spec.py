"""The pipeline file: its format, loading it with overrides, and every check that needs no run.

    name: paper_table4
    stages:
      apf:      {command: validate, overrides: [policy=apf, validation=paper]}
      single:   {command: train, overrides: [curriculum=single], sweep: {obstacles: [t1, t2], seed: [0, 1]}}
      table:    {command: report, needs: [apf, single], overrides: [report=table4]}

A stage runs one fbcl command with Hydra overrides; ``sweep`` fans it out over the product of its
lists (in the order written); ``needs`` orders stages, and a stage may interpolate an earlier
stage's outputs, ``${stages.<stage>.outputs.<key>}`` (the keys each command exposes: OUTPUTS).
The file is OmegaConf YAML: any other top-level key is a variable stages may interpolate.
The format is documented in docs/pipelines.md.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from omegaconf import DictConfig, ListConfig, OmegaConf

from fbcl.errors import ConfigError

# What a job of each command exposes to later stages. Commands that record no MLflow run (rollout,
# layouts, bench) expose nothing and are never skipped as cached: there is no record to trust.
OUTPUTS: dict[str, tuple[str, ...]] = {
    "train": ("run_id", "model", "results"),
    "validate": ("run_id", "results"),
    "report": ("run_id", "dir"),
    "rollout": (),
    "layouts": (),
    "bench": (),
}
TRACKED = frozenset(name for name, keys in OUTPUTS.items() if "run_id" in keys)
STAGE_KEYS = ("command", "overrides", "sweep", "needs", "description")
TOP_KEYS_RESERVED = ("name", "description", "stages", "launcher", "reuse", "overrides")
REUSE = ("code", "config")  # a FINISHED run counts if it has the same config hash and code version, or config only
_OUTPUT_REF = re.compile(r"\$\{stages\.([^.}]+)\.outputs\.([^.}]+)\}")
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


class PipelineError(ConfigError):
    """A pipeline file that cannot run as written; the message names the file, the stage and the key."""


class StageFailed(RuntimeError):
    """A job of a stage failed while running (not a problem of the file): fix it and run again."""


@dataclass(frozen=True)
class StageSpec:
    name: str
    command: str  # an fbcl command, with its verb where it has verbs ("layouts generate")
    overrides: tuple[str, ...]  # Hydra overrides, as written (may hold ${stages.X.outputs.K})
    sweep: tuple[tuple[str, tuple[Any, ...]], ...]  # key -> values, in the file's order
    needs: tuple[str, ...]
    description: str = ""

    @property
    def base(self) -> str:
        """The command without its verb (``layouts`` of ``layouts generate``)."""
        return self.command.split()[0]

    @property
    def verb(self) -> str | None:
        parts = self.command.split()
        return parts[1] if len(parts) > 1 else None

    @property
    def output_refs(self) -> list[tuple[str, str]]:
        """(stage, key) of every ``${stages.<stage>.outputs.<key>}`` in the overrides and sweep."""
        texts = list(self.overrides) + [str(v) for _, values in self.sweep for v in values]
        return [(m.group(1), m.group(2)) for text in texts for m in _OUTPUT_REF.finditer(text)]

    def jobs(self) -> list[dict[str, Any]]:
        """The sweep's points, one dict per job (one empty dict when the stage does not fan out)."""
        keys = [k for k, _ in self.sweep]
        return [dict(zip(keys, point)) for point in itertools.product(*(values for _, values in self.sweep))]


@dataclass
class PipelineSpec:
    path: Path
    name: str
    description: str
    stages: dict[str, StageSpec]  # in run order (needs first, otherwise as written)
    launcher: str | None  # hydra/launcher for every stage that does not choose one
    reuse: str
    common_overrides: tuple[str, ...]  # given to every stage's jobs (before the stage's own)
    config: DictConfig = field(repr=False)  # the composed file, for interpolation
    spec_hash: str = ""

    def where(self, stage: str | None = None, key: str | None = None) -> str:
        parts = [str(self.path)]
        if stage is not None:
            parts.append(f"stage {stage!r}")
        if key is not None:
            parts.append(key)
        return ": ".join(parts)


def _fail(path: Path, stage: str | None, key: str | None, message: str) -> PipelineError:
    where = [str(path)] + ([f"stage {stage!r}"] if stage is not None else []) + ([key] if key else [])
    return PipelineError(": ".join(where) + ": " + message)


def load_pipeline(path: str | Path, overrides: Sequence[str] = ()) -> PipelineSpec:
    """Read a pipeline file, apply ``key=value`` overrides of its own keys, and check it whole."""
    file = Path(path)
    if not file.is_file():
        raise PipelineError(f"{file}: no such pipeline file (pipelines/ holds the shipped ones)")
    try:
        raw = OmegaConf.load(file)
    except Exception as exc:  # YAML syntax: the parser's first line has the line and column
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise PipelineError(f"{file}: not a readable pipeline file: {first}") from None
    if not isinstance(raw, DictConfig):
        raise PipelineError(f"{file}: a pipeline file is a mapping with 'name' and 'stages', not a list")
    for text in overrides:
        if "=" not in text or text.startswith("="):
            raise PipelineError(f"{file}: override {text!r}: write key=value (e.g. 'stages.proposed.sweep.seed=[0]')")
    try:
        cfg = OmegaConf.merge(raw, OmegaConf.from_dotlist(list(overrides))) if overrides else raw
    except Exception as exc:
        raise PipelineError(f"{file}: overrides {list(overrides)}: {str(exc).splitlines()[0]}") from None
    assert isinstance(cfg, DictConfig)
    return _check(file, cfg)


def _resolve_text(cfg: DictConfig, file: Path, stage: str, key: str, value: Any) -> Any:
    """Resolve interpolations other than stage outputs (variables of the file) in one value."""
    if not isinstance(value, str) or "${" not in value or _OUTPUT_REF.search(value):
        return value
    try:
        probe = OmegaConf.merge(cfg, {"_probe": value})
        return probe._probe
    except Exception as exc:
        raise _fail(file, stage, key, f"cannot resolve {value!r}: {str(exc).splitlines()[0]}") from None


def _check(file: Path, cfg: DictConfig) -> PipelineSpec:
    name = cfg.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise _fail(file, None, "name", f"{name!r}: give the pipeline a name (letters, digits, _ or -)")
    # unresolved: the outputs of stages that have not run yet cannot resolve
    stages_node = cast(dict[str, Any], OmegaConf.to_container(cfg, resolve=False)).get("stages")
    if not isinstance(stages_node, dict) or not stages_node:
        raise _fail(file, None, "stages", "a mapping of stage name -> {command, overrides, sweep, needs}")
    launcher = cfg.get("launcher")
    if launcher is not None and not isinstance(launcher, str):
        raise _fail(file, None, "launcher", f"{launcher!r}: a Hydra launcher name (basic, joblib, ray, submitit)")
    reuse = cfg.get("reuse", "code")
    if reuse not in REUSE:
        raise _fail(
            file,
            None,
            "reuse",
            f"{reuse!r}: 'code' (a finished run counts when config and code version match) or "
            f"'config' (config alone, across code versions)",
        )
    common = cfg.get("overrides", [])
    if not isinstance(common, (list, ListConfig)) or not all(isinstance(o, str) for o in common):
        raise _fail(file, None, "overrides", "a list of Hydra overrides given to every stage")

    stages: dict[str, StageSpec] = {}
    for stage, body in stages_node.items():
        stages[str(stage)] = _stage(cfg, file, str(stage), body)
    order = _order(file, stages)
    for spec in stages.values():
        if spec.base == "report":
            for need in spec.needs:
                if stages[need].base not in TRACKED:
                    raise _fail(
                        file,
                        spec.name,
                        "needs",
                        f"{need!r} runs fbcl {stages[need].command}, which records no MLflow run for a report to read",
                    )
    for spec in stages.values():
        for ref_stage, ref_key in spec.output_refs:
            _check_output_ref(file, stages, spec, ref_stage, ref_key)
    # what the jobs are; not how finished runs are matched (reuse), so `reuse=config` continues the same parent run
    hashed = OmegaConf.masked_copy(cfg, [str(k) for k in cfg if k != "reuse"])
    text = OmegaConf.to_yaml(hashed, resolve=False)
    return PipelineSpec(
        path=file,
        name=name,
        description=str(cfg.get("description") or ""),
        stages={s: stages[s] for s in order},
        launcher=launcher,
        reuse=str(reuse),
        common_overrides=tuple(str(o) for o in common),
        config=cfg,
        spec_hash=hashlib.sha256(text.encode()).hexdigest()[:16],
    )


def _stage(cfg: DictConfig, file: Path, stage: str, body: Any) -> StageSpec:
    if not _NAME.match(stage):
        raise _fail(file, stage, None, "a stage name is letters, digits, _ or - (it names runs and interpolations)")
    if not isinstance(body, dict):
        raise _fail(file, stage, None, f"{body!r}: a stage is a mapping with at least 'command'")
    unknown = sorted(set(body) - set(STAGE_KEYS))
    if unknown:
        raise _fail(file, stage, unknown[0], f"unknown stage key; a stage has {', '.join(STAGE_KEYS)}")
    command = body.get("command")
    words = command.split() if isinstance(command, str) else []
    if not words or words[0] not in OUTPUTS or len(words) > 2:
        raise _fail(file, stage, "command", f"{command!r}: unknown command; one of {', '.join(OUTPUTS)}")
    overrides = body.get("overrides") or []
    if not isinstance(overrides, list) or not all(isinstance(o, str) for o in overrides):
        raise _fail(file, stage, "overrides", f"{overrides!r}: a list of Hydra overrides (strings, key=value)")
    overrides = [_resolve_text(cfg, file, stage, "overrides", o) for o in overrides]
    for text in overrides:
        if "=" not in str(text) and not str(text).startswith("~"):
            raise _fail(file, stage, "overrides", f"{text!r} is not a Hydra override (key=value)")
    sweep = body.get("sweep") or {}
    if not isinstance(sweep, dict):
        raise _fail(file, stage, "sweep", f"{sweep!r}: a mapping of config key -> list of values")
    points: list[tuple[str, tuple[Any, ...]]] = []
    for key, values in sweep.items():
        values = _resolve_text(cfg, file, stage, f"sweep.{key}", values)  # e.g. seed: ${seeds}
        if isinstance(values, ListConfig):
            values = OmegaConf.to_container(values, resolve=True)
        if not isinstance(values, list) or not values:
            raise _fail(file, stage, f"sweep.{key}", f"{values!r}: a non-empty list of values to fan out over")
        points.append((str(key), tuple(_resolve_text(cfg, file, stage, f"sweep.{key}", v) for v in values)))
    needs = body.get("needs") or []
    if isinstance(needs, str):
        needs = [needs]
    if not isinstance(needs, list) or not all(isinstance(n, str) for n in needs):
        raise _fail(file, stage, "needs", f"{needs!r}: a list of stage names")
    return StageSpec(
        name=stage,
        command=str(command),
        overrides=tuple(str(o) for o in overrides),
        sweep=tuple(points),
        needs=tuple(needs),
        description=str(body.get("description") or ""),
    )


def _order(file: Path, stages: Mapping[str, StageSpec]) -> list[str]:
    """Stages in run order: each after what it needs, otherwise as written; a cycle is an error."""
    for spec in stages.values():
        for need in spec.needs:
            if need not in stages:
                raise _fail(file, spec.name, "needs", f"{need!r} is not a stage of this pipeline ({', '.join(stages)})")
            if need == spec.name:
                raise _fail(file, spec.name, "needs", "a stage cannot need itself")
    order: list[str] = []
    state: dict[str, str] = {}

    def visit(name: str, path: list[str]) -> None:
        if state.get(name) == "done":
            return
        if state.get(name) == "open":
            cycle = path[path.index(name) :] + [name]
            raise _fail(file, name, "needs", f"the stages' needs form a cycle: {' -> '.join(cycle)}")
        state[name] = "open"
        for need in stages[name].needs:
            visit(need, path + [name])
        state[name] = "done"
        order.append(name)

    for name in stages:
        visit(name, [])
    return order


def needed(stages: Mapping[str, StageSpec], stage: str) -> set[str]:
    """Every stage ``stage`` needs, directly or through others."""
    out: set[str] = set()
    todo = list(stages[stage].needs)
    while todo:
        name = todo.pop()
        if name not in out:
            out.add(name)
            todo.extend(stages[name].needs)
    return out


def _check_output_ref(file: Path, stages: Mapping[str, StageSpec], spec: StageSpec, ref: str, key: str) -> None:
    where = f"${{stages.{ref}.outputs.{key}}}"
    if ref not in stages:
        raise _fail(file, spec.name, where, f"there is no stage {ref!r} ({', '.join(stages)})")
    if ref not in needed(stages, spec.name):
        raise _fail(file, spec.name, where, f"stage {ref!r} must be in needs (it has to run first)")
    keys = OUTPUTS[stages[ref].base]
    if key not in keys:
        have = ", ".join(keys) if keys else "nothing (it records no MLflow run)"
        raise _fail(file, spec.name, where, f"fbcl {stages[ref].command} exposes {have}; no output {key!r}")
    if len(stages[ref].jobs()) != 1:
        raise _fail(
            file,
            spec.name,
            where,
            f"stage {ref!r} fans out into {len(stages[ref].jobs())} jobs; an output is taken from a stage with one job",
        )


def resolve_stage(spec: PipelineSpec, stage: StageSpec, outputs: Mapping[str, Mapping[str, str]]) -> StageSpec:
    """The stage with ``${stages.X.outputs.K}`` filled in from the outputs of finished stages."""

    def fill(text: Any) -> Any:
        if not isinstance(text, str):
            return text

        def one(m: re.Match[str]) -> str:
            ref, key = m.group(1), m.group(2)
            if ref not in outputs or key not in outputs[ref]:
                raise _fail(spec.path, stage.name, m.group(0), f"stage {ref!r} has not produced output {key!r}")
            return str(outputs[ref][key])

        return _OUTPUT_REF.sub(one, text)

    return StageSpec(
        name=stage.name,
        command=stage.command,
        overrides=tuple(fill(o) for o in stage.overrides),
        sweep=tuple((k, tuple(fill(v) for v in values)) for k, values in stage.sweep),
        needs=stage.needs,
        description=stage.description,
    )


def placeholder_outputs(spec: PipelineSpec) -> dict[str, dict[str, str]]:
    """Stand-ins for outputs not made yet, so later stages can be composed and checked up front."""
    return {
        name: {
            key: f"runs:/pending-{name}/model/final.pt" if key == "model" else f"pending-{name}-{key}"
            for key in OUTPUTS[s.base]
        }
        for name, s in spec.stages.items()
    }


def override_value(value: Any) -> str:
    """A sweep value as Hydra override text (quoted where the grammar needs it)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(override_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ",".join(f"{k}:{override_value(v)}" for k, v in value.items()) + "}"
    text = str(value)
    if re.fullmatch(r"[A-Za-z0-9_./:+-]+", text) and text.lower() not in ("null", "true", "false"):
        return text
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def job_label(point: Mapping[str, Any]) -> str:
    """``obstacles=t1 seed=0``: what tells a stage's jobs apart (empty for a stage of one job)."""
    return " ".join(f"{k}={override_value(v)}" for k, v in point.items())


def stable_json(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, default=str)
