"""The interpolations a stage's overrides and sweep values may hold that only the runner fills:

* ``${stages.<stage>.outputs.<key>}``: an output of a stage of one job it needs;
* ``${job.outputs.<key>}`` and ``${job.<sweep key>}`` (``${job.seed}``, ``${job.curriculum.p_success}``),
  in a stage with ``foreach: STAGE``: an output, or a sweep value, of the job of STAGE this job was
  made for.

The file's own variables (``${seeds}``) are resolved when the file is loaded; these are kept as
written until what they name exists, and filled with stand-ins (``pending-...``) for the checks
before any job runs.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping
from typing import Any

OUTPUT_REF = re.compile(r"\$\{stages\.([^.}]+)\.outputs\.([^.}]+)\}")
JOB_REF = re.compile(r"\$\{job\.([A-Za-z_][A-Za-z0-9_.-]*)\}")
JOB_OUTPUTS = "outputs"  # ${job.outputs.<key>}: the upstream job's outputs, not a sweep value
# The first key of an interpolation (${seeds}, ${stages.x...}, ${oc.select:seeds,...}'s argument)
_FIRST_KEY = re.compile(r"\$\{\s*([A-Za-z_][A-Za-z0-9_-]*)\s*(?=[.}\[])")
_SELECT_KEY = re.compile(r"\$\{\s*oc\.select\s*:\s*([A-Za-z_][A-Za-z0-9_-]*)")
_TOKEN = "@@fbcl-ref-{}@@"


def output_refs(texts: Iterable[str]) -> list[tuple[str, str]]:
    """(stage, key) of every ``${stages.<stage>.outputs.<key>}`` in ``texts``."""
    return [(m.group(1), m.group(2)) for text in texts for m in OUTPUT_REF.finditer(text)]


def job_refs(texts: Iterable[str]) -> list[str]:
    """The path of every ``${job.<path>}`` in ``texts`` (``outputs.model``, ``seed``, ``curriculum.p_success``)."""
    return [m.group(1) for text in texts for m in JOB_REF.finditer(text)]


def referenced_keys(value: Any) -> set[str]:
    """The top-level keys the interpolations anywhere in ``value`` (a plain container) name."""
    out: set[str] = set()
    if isinstance(value, str):
        out |= {m.group(1) for m in _FIRST_KEY.finditer(value)}
        out |= {m.group(1) for m in _SELECT_KEY.finditer(value)}
    elif isinstance(value, Mapping):
        for v in value.values():
            out |= referenced_keys(v)
    elif isinstance(value, (list, tuple)):
        for v in value:
            out |= referenced_keys(v)
    return out


def protect(text: str) -> tuple[str, Callable[[Any], Any]]:
    """``text`` with the runner's interpolations swapped for inert tokens, so the file's own variables
    around them can resolve, and the function that puts them back into the resolved value."""
    kept: list[str] = []

    def keep(m: re.Match[str]) -> str:
        kept.append(m.group(0))
        return _TOKEN.format(len(kept) - 1)

    masked = JOB_REF.sub(keep, OUTPUT_REF.sub(keep, text))

    def restore(value: Any) -> Any:
        if not isinstance(value, str):
            return value
        for i, original in enumerate(kept):
            value = value.replace(_TOKEN.format(i), original)
        return value

    return masked, restore


def has_refs(text: Any) -> bool:
    return isinstance(text, str) and bool(OUTPUT_REF.search(text) or JOB_REF.search(text))


def fill(
    text: Any,
    stage_outputs: Mapping[str, Mapping[str, str]],
    job_values: Mapping[str, str] | None = None,
    job_outputs: Mapping[str, str] | None = None,
    stand_in: Callable[[str, str], str] | None = None,
) -> Any:
    """``text`` with the interpolations whose values are known filled in: stage outputs from
    ``stage_outputs`` (stage -> key -> value), ``${job.<key>}`` from ``job_values`` (override text),
    ``${job.outputs.<key>}`` from ``job_outputs``. An unknown one is ``stand_in(stage or "job", key)``
    when given, else kept as written."""
    if not isinstance(text, str):
        return text

    def stage_ref(m: re.Match[str]) -> str:
        ref, key = m.group(1), m.group(2)
        if ref in stage_outputs and key in stage_outputs[ref]:
            return str(stage_outputs[ref][key])
        return stand_in(ref, key) if stand_in is not None else m.group(0)

    def job_ref(m: re.Match[str]) -> str:
        path = m.group(1)
        if path.startswith(JOB_OUTPUTS + "."):
            key = path[len(JOB_OUTPUTS) + 1 :]
            if job_outputs is not None and key in job_outputs:
                return str(job_outputs[key])
            return stand_in("job", key) if stand_in is not None else m.group(0)
        if job_values is not None and path in job_values:
            return job_values[path]
        return m.group(0)

    return JOB_REF.sub(job_ref, OUTPUT_REF.sub(stage_ref, text))


def stand_in_output(stage: str, key: str) -> str:
    """What an output not made yet reads as for the checks (a ``runs:/`` URI where a model goes)."""
    if key == "model":
        return f"runs:/pending-{stage}/model/final.pt"
    if key == "results":
        return f"runs:/pending-{stage}/validation/results.json"
    return f"pending-{stage}-{key}"
