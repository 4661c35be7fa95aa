"""The pipeline file: its format, loading it with overrides, and every check that needs no run.

    name: paper_table4
    stages:
      apf:      {command: validate, overrides: [policy=apf, validation=paper]}
      single:   {command: train, overrides: [curriculum=single], sweep: {obstacles: [t1, t2], seed: [0, 1]}}
      test:     {command: validate, foreach: single, overrides: [policy=checkpoint, "policy.path=${job.outputs.model}"]}
      table:    {command: report, needs: [apf, single], overrides: [report=table4]}

A stage runs one fbcl command with Hydra overrides; ``sweep`` fans it out over the product of its
lists (in the order written); ``needs`` orders stages, and a stage may interpolate an earlier
stage's outputs, ``${stages.<stage>.outputs.<key>}`` (the keys each command exposes: OUTPUTS).
``foreach: STAGE`` makes one job per job of STAGE (times its own sweep), each reading that job's
outputs and sweep values as ``${job.outputs.<key>}`` and ``${job.<sweep key>}`` (fbcl.pipeline.refs).
The file is OmegaConf YAML: any other top-level key is a variable stages interpolate, and one that
no interpolation uses is refused as a typo. The format is documented in docs/pipelines.md.
"""

from __future__ import annotations

import difflib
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
from fbcl.pipeline.refs import JOB_OUTPUTS, job_refs, output_refs, protect, referenced_keys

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
STAGE_KEYS = ("command", "overrides", "sweep", "needs", "foreach", "description")
TOP_KEYS_RESERVED = ("name", "description", "stages", "launcher", "reuse", "overrides")
JOB_NAMESPACE = "job"  # ${job.<key>}: a foreach job's upstream job, never a variable of the file
REUSE = ("code", "config")  # a FINISHED run counts if it has the same config hash and code version, or config only
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_-]*$")


class PipelineError(ConfigError):
    """A pipeline file that cannot run as written; the message names the file, the stage and the key."""


class StageFailed(RuntimeError):
    """A job of a stage failed while running (not a problem of the file): fix it and run again."""


@dataclass(frozen=True)
class StageSpec:
    name: str
    command: str  # an fbcl command, with its verb where it has verbs ("layouts generate")
    overrides: tuple[str, ...]  # Hydra overrides, as written (may hold ${stages.X.outputs.K}, ${job.K})
    sweep: tuple[tuple[str, tuple[Any, ...]], ...]  # key -> values, in the file's order
    needs: tuple[str, ...]  # what it runs after: the stages of `needs`, and the `foreach` stage
    description: str = ""
    foreach: str | None = None  # one job per job of this stage (times the sweep)

    @property
    def base(self) -> str:
        """The command without its verb (``layouts`` of ``layouts generate``)."""
        return self.command.split()[0]

    @property
    def verb(self) -> str | None:
        parts = self.command.split()
        return parts[1] if len(parts) > 1 else None

    @property
    def texts(self) -> list[str]:
        """Every override and sweep value as text, where interpolations may be."""
        return list(self.overrides) + [str(v) for _, values in self.sweep for v in values]

    @property
    def output_refs(self) -> list[tuple[str, str]]:
        """(stage, key) of every ``${stages.<stage>.outputs.<key>}`` in the overrides and sweep."""
        return output_refs(self.texts)

    @property
    def job_refs(self) -> list[str]:
        """The path of every ``${job.<path>}`` in the overrides and sweep."""
        return job_refs(self.texts)

    def jobs(self) -> list[dict[str, Any]]:
        """The sweep's points, one dict per job (one empty dict when the stage does not fan out);
        a foreach stage makes these for each job of its upstream stage."""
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

    def edges(self) -> list[tuple[str, str]]:
        """(upstream, stage) for every dependency (``needs`` and ``foreach``), in run order."""
        return [(need, name) for name, stage in self.stages.items() for need in stage.needs]

    def dependents(self, stage: str) -> set[str]:
        """Every stage that depends on ``stage``, directly or through others."""
        return {name for name in self.stages if stage in needed(self.stages, name)}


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
    """Resolve the file's variables (``${seeds}``) in one value; the runner's interpolations
    (stage outputs, ``${job.…}``) stay as written."""
    if not isinstance(value, str) or "${" not in value:
        return value
    masked, restore = protect(value)
    if "${" not in masked:
        return value
    try:
        probe = OmegaConf.merge(cfg, {"_probe": masked})
        resolved = probe._probe
    except Exception as exc:
        raise _fail(file, stage, key, f"cannot resolve {value!r}: {str(exc).splitlines()[0]}") from None
    if isinstance(resolved, ListConfig):
        return [restore(v) for v in cast(list[Any], OmegaConf.to_container(resolved, resolve=True))]
    return restore(resolved)


def _check_top_keys(file: Path, cfg: DictConfig, plain: Mapping[str, Any]) -> None:
    """Every top-level key is reserved or a variable some interpolation uses: a typo
    (``launchr: joblib``) would otherwise be a variable nothing reads, silently."""
    if JOB_NAMESPACE in plain:
        raise _fail(
            file,
            None,
            JOB_NAMESPACE,
            "reserved: ${job.<key>} names the upstream job of a foreach stage; rename this variable",
        )
    used = referenced_keys(plain)
    known = [*TOP_KEYS_RESERVED, *sorted(k for k in used if k in plain and k not in TOP_KEYS_RESERVED)]
    for key in plain:
        if key in TOP_KEYS_RESERVED or key in used:
            continue
        close = difflib.get_close_matches(str(key), known, n=1, cutoff=0.6)
        hint = f"; did you mean {close[0]!r}?" if close else "."
        raise _fail(
            file,
            None,
            str(key),
            f"unknown top-level key{hint} A pipeline file has {', '.join(TOP_KEYS_RESERVED)}, and variables "
            f"that an interpolation uses (${{{key}}}); no interpolation uses {key!r}",
        )


def _check(file: Path, cfg: DictConfig) -> PipelineSpec:
    name = cfg.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise _fail(file, None, "name", f"{name!r}: give the pipeline a name (letters, digits, _ or -)")
    # unresolved: the outputs of stages that have not run yet cannot resolve
    plain = cast(dict[str, Any], OmegaConf.to_container(cfg, resolve=False))
    stages_node = plain.get("stages")
    if not isinstance(stages_node, dict) or not stages_node:
        raise _fail(file, None, "stages", "a mapping of stage name -> {command, overrides, sweep, needs, foreach}")
    _check_top_keys(file, cfg, plain)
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
        _check_foreach(file, stages, spec)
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
        close = difflib.get_close_matches(str(unknown[0]), STAGE_KEYS, n=1, cutoff=0.6)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise _fail(file, stage, unknown[0], f"unknown stage key{hint}; a stage has {', '.join(STAGE_KEYS)}")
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
    foreach = body.get("foreach")
    if foreach is not None and (not isinstance(foreach, str) or not foreach):
        raise _fail(file, stage, "foreach", f"{foreach!r}: the name of one stage, whose every job gets one of these")
    if foreach is not None and foreach not in needs:
        needs = [*needs, foreach]  # a foreach stage runs after its upstream stage
    return StageSpec(
        name=stage,
        command=str(command),
        overrides=tuple(str(o) for o in overrides),
        sweep=tuple(points),
        needs=tuple(needs),
        description=str(body.get("description") or ""),
        foreach=foreach,
    )


def _order(file: Path, stages: Mapping[str, StageSpec]) -> list[str]:
    """Stages in run order: each after what it needs, otherwise as written; a cycle is an error."""
    for spec in stages.values():
        for need in spec.needs:
            key = "foreach" if need == spec.foreach else "needs"
            if need not in stages:
                raise _fail(file, spec.name, key, f"{need!r} is not a stage of this pipeline ({', '.join(stages)})")
            if need == spec.name:
                raise _fail(file, spec.name, key, "a stage cannot need itself")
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


def job_count(stages: Mapping[str, StageSpec], stage: str) -> int:
    """How many jobs ``stage`` has: its sweep's points, times its foreach stage's jobs."""
    spec = stages[stage]
    own = len(spec.jobs())
    return own * job_count(stages, spec.foreach) if spec.foreach is not None else own


def job_keys(stages: Mapping[str, StageSpec], stage: str) -> list[str]:
    """The values that tell the jobs of ``stage`` apart, as ``${job.<key>}`` reads them from a
    foreach stage below it: its foreach stage's, then its own sweep keys."""
    spec = stages[stage]
    inherited = job_keys(stages, spec.foreach) if spec.foreach is not None else []
    return [*inherited, *(k for k, _ in spec.sweep if k not in inherited)]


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
    count = job_count(stages, ref)
    if count != 1:
        hint = f"; for one job per job of {ref!r}, give this stage foreach: {ref} and use ${{job.outputs.{key}}}"
        raise _fail(
            file,
            spec.name,
            where,
            f"stage {ref!r} fans out into {count} jobs; an output is taken from a stage with one job{hint}",
        )


def _check_foreach(file: Path, stages: Mapping[str, StageSpec], spec: StageSpec) -> None:
    """``${job.…}`` only in a foreach stage, naming what the upstream stage's jobs have."""
    refs = spec.job_refs
    if spec.foreach is None:
        if refs:
            raise _fail(
                file,
                spec.name,
                f"${{job.{refs[0]}}}",
                "${job.…} is the upstream job of a foreach stage; give this stage foreach: STAGE",
            )
        return
    upstream = stages[spec.foreach]
    if spec.base == "report":
        raise _fail(
            file,
            spec.name,
            "foreach",
            "a report reads whole stages (needs), not one job of a stage; drop foreach and list the stage in needs",
        )
    if not refs:
        raise _fail(
            file,
            spec.name,
            "foreach",
            f"no override or sweep value uses ${{job.…}}: every job made for a job of {spec.foreach!r} would be "
            f"the same; use e.g. ${{job.outputs.model}} or ${{job.seed}}",
        )
    outputs = OUTPUTS[upstream.base]
    keys = job_keys(stages, spec.foreach)
    for path in refs:
        where = f"${{job.{path}}}"
        if path.startswith(JOB_OUTPUTS + "."):
            key = path[len(JOB_OUTPUTS) + 1 :]
            if key not in outputs:
                have = ", ".join(outputs) if outputs else "nothing (it records no MLflow run)"
                raise _fail(
                    file,
                    spec.name,
                    where,
                    f"the jobs of {spec.foreach!r} (fbcl {upstream.command}) expose {have}; no output {key!r}",
                )
        elif path not in keys:
            have = ", ".join(f"${{job.{k}}}" for k in keys) if keys else "no sweep values (one job, no sweep)"
            outs = ", ".join(f"${{job.{JOB_OUTPUTS}.{k}}}" for k in outputs) or "no outputs"
            raise _fail(
                file,
                spec.name,
                where,
                f"the jobs of {spec.foreach!r} have no value {path!r}; they have {have}, and {outs}",
            )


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


def foreach_label(upstream_stage: str, upstream_label: str, point: Mapping[str, Any]) -> str:
    """A foreach job's label: the upstream job it belongs to, then its own sweep values
    (``train[seed=0] world.noise.sensor_std=0.01``; ``train`` for an upstream stage of one job)."""
    head = f"{upstream_stage}[{upstream_label}]" if upstream_label else upstream_stage
    own = job_label(point)
    return f"{head} {own}" if own else head


def stable_json(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, default=str)
