"""Which parts of the composed config a command reads, and the check that refuses an override it would not.

Each command module declares ``reads(cfg, verb) -> Reads``: the dotted config prefixes it reads for
that composed config (``"world"``, ``"validation.starts"``, ...; the set may depend on the config,
e.g. ``fbcl train`` reads ``obstacles`` only with ``curriculum=single`` and no
``curriculum.layouts``) and, for prefixes it does not read, why not and what to use instead.
:func:`check_overrides` checks the user's own command-line overrides (Hydra's task overrides, as
typed: ``key=value``, ``group=option``, ``+key=value``, ``~key``) against it before any work or
MLflow run starts; an ``experiment=`` preset's own values are never checked. :data:`ALWAYS` are
read by every command.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from omegaconf.errors import OmegaConfBaseException

from fbcl.errors import ConfigError

log = logging.getLogger(__name__)

# Top-level keys every command accepts: the run's identity, output, tracking and Hydra itself.
ALWAYS = frozenset({"seed", "out", "hydra", "logger", "torch_threads", "device", "experiment"})

# Why a prefix is not read: a template (``{key}``, ``{value}``, ``{ref}``, ``{job}``) or a callable
# (key, value) -> text. ``{ref}`` is the layout an ``obstacles=NAME`` / ``obstacles.file=PATH``
# override names (else "NAME"), for hints like "set curriculum.initial={ref}".
Why = str | Callable[[str, str | None], str]

# Who reads each top-level section, for the message when a command declares no reason of its own.
OWNERS = {
    "robot": "the robot model",
    "world": "the arena and episode rules",
    "obstacles": "the one layout of fbcl rollout, fbcl layouts export/show/mutate and fbcl train with "
    "curriculum=single",
    "validation": "the suite of fbcl validate and fbcl train, and the starts of fbcl layouts",
    "agent": "fbcl train's DQN",
    "curriculum": "fbcl train's curriculum",
    "mutation": "Algorithm 2, used by fbcl train with curriculum=feedback and fbcl layouts mutate",
    "policy": "the controller fbcl validate and fbcl rollout play",
    "rollout": "fbcl rollout's starts and actions",
    "bench": "fbcl bench env's settings",
    "resume": "continuing an unfinished MLflow run of fbcl train or fbcl validate",
}


@dataclass(frozen=True)
class Reads:
    """What a command reads of one composed config: ``keys`` (dotted prefixes) and ``why`` (dotted
    prefix -> why such a key is not read and what to use instead; the longest matching prefix wins)."""

    keys: frozenset[str]
    why: Mapping[str, Why] = field(default_factory=dict)

    def reads(self, key: str) -> bool:
        """A key is read when it lies under a read prefix, or above one (``validation=paper`` sets
        ``validation.starts``, which is read)."""
        key = normalize(key)
        return any(_under(key, p) or _under(p, key) for p in self.keys | ALWAYS)


def _under(key: str, prefix: str) -> bool:
    return key == prefix or key.startswith(prefix + ".")


def normalize(key: str) -> str:
    """``hydra/launcher`` -> ``hydra.launcher``; ``a.b[0]`` -> ``a.b``."""
    return key.replace("/", ".").split("[", 1)[0].strip(".")


# The policy kind each policy.* field belongs to (fbcl.config.policy); a field not named here is
# read by every kind.
POLICY_FIELD_KIND = {
    "apf": "apf",
    "path": "checkpoint",
    "device": "checkpoint",
    "turn_hysteresis": "checkpoint",
    "seed": "random",
}


def policy_reads(kind: str) -> tuple[set[str], dict[str, Why]]:
    """The ``policy.*`` keys a policy of ``kind`` reads; the other kinds' keys with why not."""
    from fbcl.config.policy import POLICY_KINDS, PolicyConfig

    if kind not in POLICY_KINDS:  # an unknown kind: let the policy check name it
        return {"policy"}, {}
    keys: set[str] = set()
    why: dict[str, Why] = {}
    for f in dataclasses.fields(PolicyConfig):
        owner = POLICY_FIELD_KIND.get(f.name, kind)
        if owner == kind:
            keys.add(f"policy.{f.name}")
        else:
            why[f"policy.{f.name}"] = (
                f"{{job}} with policy={kind} never reads policy.{f.name} (a "
                f"policy={owner} setting); add policy={owner} to use it"
            )
    return keys, why


def _override(text: str) -> tuple[str, str | None, bool]:
    """(key, value or None, is a sweep) of one override string, parsed as Hydra parses it."""
    # Hydra imported where it parses: `fbcl --help` lists the commands without loading it
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    try:
        (o,) = OverridesParser.create().parse_overrides([text])
    except HydraException:  # Hydra has accepted it already; fall back to the plain key=value split
        key, _, value = text.lstrip("+~").partition("=")
        return key.split("@", 1)[0], value or None, False
    key = o.key_or_group
    if o.package and o.package not in ("_global_", "_here_"):
        key = o.package  # group@package=option lands at the package
    if o.is_sweep_override():
        return key, None, True
    parsed = o.value()
    return key, parsed if isinstance(parsed, str) else None, False


def unread_overrides(overrides: Sequence[str], reads: Reads, job: str) -> list[str]:
    """One message per override whose key the command does not read (empty: all are read)."""
    problems = []
    for text in overrides:
        key, value, _ = _override(text)
        if reads.reads(key):
            continue
        key = normalize(key)
        matches = [p for p in reads.why if _under(key, p)]
        section = key.split(".", 1)[0]
        if matches:
            why = reads.why[max(matches, key=len)]
        else:
            owner = f" ({OWNERS[section]})" if section in OWNERS else ""
            read = ", ".join(sorted(reads.keys))
            why = (
                f"{{job}} never reads {section}{owner}; drop it ({{job}} reads {read}, and {', '.join(sorted(ALWAYS))})"
            )
        ref = value if value and section == "obstacles" and key in ("obstacles", "obstacles.file") else "NAME"
        text_why = why(key, value) if callable(why) else why.format(key=key, value=value, ref=ref, job=f"fbcl {job}")
        problems.append(f"{key}: {text_why}")
    return problems


def check_overrides(overrides: Sequence[str], reads: Reads, job: str) -> None:
    """Raise ConfigError naming every override in ``overrides`` that ``job`` would not read."""
    problems = unread_overrides(overrides, reads, job)
    if problems:
        raise ConfigError("\n".join(problems))


def sweep_jobs(overrides: Sequence[str]) -> list[list[str]] | None:
    """Each job's overrides of a ``-m`` sweep, expanded as Hydra's basic sweeper does; None when
    another sweeper is picked or the sweep cannot be expanded here (then each job checks itself)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    from fbcl.commands.hydra_internals import basic_sweep

    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides))
        if any(normalize(o.key_or_group).startswith("hydra.sweeper") for o in parsed):
            return None
        (batch,) = basic_sweep(parsed)
    except HydraException:  # a sweep type the basic sweeper refuses: Hydra says so itself
        return None
    return batch


def check_sweep(overrides: Sequence[str], reads_of: Callable[[object], Reads], job: str) -> None:
    """Check every job of a ``-m`` sweep before any runs: compose each job's config (once per
    distinct set of overrides that could change what the command reads) and check its overrides."""
    from hydra.errors import HydraException

    from fbcl.config.loader import load_config

    jobs = sweep_jobs(overrides)
    if jobs is None:
        return
    inert = {"seed", "out", "hydra", "logger", "torch_threads", "device"}  # cannot change a read set
    seen: set[tuple[str, ...]] = set()
    for job_overrides in jobs:
        mine = [o for o in job_overrides if normalize(_override(o)[0]).split(".", 1)[0] not in inert]
        signature = tuple(mine)
        if signature in seen:
            continue
        seen.add(signature)
        try:
            cfg = load_config([o for o in job_overrides if not normalize(_override(o)[0]).startswith("hydra")])
        except (HydraException, OmegaConfBaseException, ConfigError) as exc:
            log.debug("sweep job %s does not compose (%s); Hydra reports it when the job runs", job_overrides, exc)
            continue
        problems = unread_overrides(job_overrides, reads_of(cfg), job)
        if problems:
            raise ConfigError(
                "\n".join(problems) + f"\n(in the -m sweep's job {' '.join(job_overrides)}; no job was started)"
            )
