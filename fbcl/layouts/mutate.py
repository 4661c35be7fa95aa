"""Algorithm 2 (paper V-C): a new training layout from a failed validation layout.

Read as docs/architecture.md ("Reading the paper") reads it: Table 3's σ_x² = σ_y² = 0.1 m² and
σ_r² = 0.01 m² taken as standard deviations σ_x = σ_y = 0.1 m, σ_r = 0.01 m; σ_n² = 64 as printed,
σ_n = 8. Every σ comes from ``mutation_cfg``. With ``rng = numpy.random.default_rng(seed)``:

1. ``n = n_V + round(N(0, σ_n²))``, clamped to ``n >= 1`` (a training layout with no obstacle
   would teach nothing about the failure; the clamp biases the count up only for parents with
   few obstacles: below 1 % of draws for n_V >= 20 with σ_n = 8).
2. Reach n: draw ``n - n_V`` parent obstacles uniformly with replacement and append copies
   (duplicate), or drop ``n_V - n`` distinct random ones (the survivors keep their order).
3. Jitter each obstacle from its source (the parent obstacle it copies): centre
   ``x + N(0, σ_x²)``, ``y + N(0, σ_y²)``; a circle's radius ``r + N(0, σ_r²)``; a rectangle's
   width and height each ``+ N(0, σ_r²)`` independently. A rectangle keeps its yaw: Algorithm 2
   has no orientation term, and kept yaws keep a failed warehouse's shelf alignment.
4. Check obstacles in order 0..n-1 against those already accepted: one that overlaps an accepted
   obstacle (gap < ``mutation.min_gap``; 0: any overlap), leaves the arena, has a non-positive
   size or comes closer than ``goal_radius + robot_radius`` to the goal (blocks the goal region,
   see :mod:`fbcl.layouts.checks`) is redrawn alone, re-jittered from its source, up to
   ``mutation.max_attempts`` draws in all. (``mutation.min_size``, default 0, can also reject
   slivers below a few millimetres.)
5. When one obstacle finds no valid draw, the whole algorithm runs again ("the algorithm 2 is
   executed again if the overlap between obstacles occurs", paper V-C), count included, from
   ``SeedSequence([seed, k])`` for restart k, up to ``mutation.restarts`` times; then a clear
   LayoutError names the obstacle, its source and why. Restart 0 is the plain run on ``seed``.
   Crowded parents need restarts: with the paper's σ about a third of the V7 (14 circles of
   5-20 cm) and a quarter of the V9 (shelves) runs restart at least once.

The first jitters of all n obstacles are drawn before any check (lines 6-9 of the algorithm, then
its line 10), the redraws after them, in obstacle order, so the same parent and seed always give
the same layout. The result records ``source = {kind: mutation, parent, seed, sigmas, counts,
duplicated/dropped parent indices, attempts per obstacle and in total, restarts used}``.

Role: Algorithm 2, a layout from a layout. Imports ``model`` and ``checks`` (its :class:`Placer`);
every ``mutation.*`` term comes from the config (fbcl.config.mutation holds the defaults).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from fbcl.layouts.checks import Placer, check_layout
from fbcl.layouts.model import Circle, Layout, LayoutError, Obstacle, Rectangle, canonical_name

log = logging.getLogger(__name__)

_KEYS = ("sigma_n", "sigma_x", "sigma_y", "sigma_r", "max_attempts", "min_gap")
_ALL_KEYS = (*_KEYS, "min_size", "restarts")


def _read(mutation_cfg: Any, key: str) -> Any:
    """``mutation.KEY`` (a MutationConfig, its DictConfig, or a plain mapping); its schema
    (fbcl.config.mutation.MutationConfig) holds the defaults, so a missing key is an error."""
    value = mutation_cfg.get(key) if hasattr(mutation_cfg, "get") else getattr(mutation_cfg, key, None)
    if value is None:
        raise LayoutError(f"mutation.{key} is missing; Algorithm 2 needs {list(_ALL_KEYS)}")
    return value


def _params(mutation_cfg: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key in _KEYS:
        value = _read(mutation_cfg, key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise LayoutError(f"mutation.{key}: {value!r} is not a finite number")
        if value < 0:
            raise LayoutError(f"mutation.{key}: {value} must be >= 0")
        out[key] = value
    if not isinstance(out["max_attempts"], int) or out["max_attempts"] < 1:
        raise LayoutError(f"mutation.max_attempts: {out['max_attempts']!r} must be an integer >= 1")
    min_size = _read(mutation_cfg, "min_size")
    if isinstance(min_size, bool) or not isinstance(min_size, (int, float)) or not min_size >= 0:
        raise LayoutError(f"mutation.min_size: {min_size!r} must be a number >= 0 (m)")
    out["min_size"] = float(min_size)
    restarts = _read(mutation_cfg, "restarts")
    if isinstance(restarts, bool) or not isinstance(restarts, int) or restarts < 0:
        raise LayoutError(f"mutation.restarts: {restarts!r} must be an integer >= 0")
    out["restarts"] = restarts
    return out


def derive_seed(run_seed: int, round_index: int, salt: int = 2) -> int:
    """A training layout's seed from the run seed and the curriculum round (recorded with it).

    Independent streams per (run seed, round) via numpy's SeedSequence; ``salt`` separates this use
    from other seeds derived from the same pair.
    """
    return int(np.random.SeedSequence([int(run_seed), int(round_index), int(salt)]).generate_state(1)[0])


def _jitter(src: Obstacle, noise: np.ndarray, p: dict[str, Any]) -> Obstacle:
    x = src.x + p["sigma_x"] * noise[0]
    y = src.y + p["sigma_y"] * noise[1]
    if isinstance(src, Circle):
        return Circle(float(x), float(y), float(src.radius + p["sigma_r"] * noise[2]))
    return Rectangle(
        float(x),
        float(y),
        float(src.width + p["sigma_r"] * noise[2]),
        float(src.height + p["sigma_r"] * noise[3]),
        src.yaw,
    )


def _reason(candidate: Obstacle, placer: Placer, p: dict[str, Any]) -> str | None:
    sizes = [candidate.radius] if isinstance(candidate, Circle) else [candidate.width, candidate.height]
    if p["min_size"] > 0 and min(sizes) > 0 and min(sizes) < p["min_size"]:
        return f"has size {min(sizes):.4f} m < mutation.min_size {p['min_size']:g} m"
    why = placer.reason(candidate)
    return None if why is None else ("gets a " + why if why.startswith("non-positive") else why)


class _Stuck(Exception):
    """One obstacle found no valid draw within mutation.max_attempts."""


def _algorithm2(
    parent: Layout,
    rng: np.random.Generator,
    p: dict[str, Any],
    size: Sequence[float],
    goal: Sequence[float],
    goal_clearance: float,
) -> tuple[list[Obstacle], dict[str, Any]]:
    """One run of Algorithm 2 lines 4-10 on ``rng``; raises _Stuck naming the obstacle that failed."""
    n_parent = len(parent.obstacles)
    # Normal draws are scaled, not drawn with sigma, so that sigma = 0 still consumes the stream.
    delta = int(round(float(rng.standard_normal()) * p["sigma_n"]))
    n = max(1, n_parent + delta)
    duplicated: list[int] = []
    dropped: list[int] = []
    if n >= n_parent:
        duplicated = [int(i) for i in rng.integers(0, n_parent, n - n_parent)]
        sources = list(range(n_parent)) + duplicated
    else:
        dropped = sorted(int(i) for i in rng.choice(n_parent, n_parent - n, replace=False))
        gone = set(dropped)
        sources = [i for i in range(n_parent) if i not in gone]
    first = rng.standard_normal((n, 4))  # lines 6-9: every obstacle's jitter before any check
    placer = Placer(size, p["min_gap"], 0.0, goal, goal_clearance)
    attempts: list[int] = []
    for k, src_index in enumerate(sources):
        src = parent.obstacles[src_index]
        candidate = _jitter(src, first[k], p)
        tries = 1
        why = _reason(candidate, placer, p)
        while why is not None:
            if tries >= p["max_attempts"]:
                raise _Stuck(
                    f"obstacle {k} of {n} (a jittered copy of {parent.name} "
                    f"obstacles[{src_index}] {src.to_dict()}) still {why} after {tries} draws"
                )
            candidate = _jitter(src, rng.standard_normal(4), p)
            tries += 1
            why = _reason(candidate, placer, p)
        placer.add(candidate)
        attempts.append(tries)
    info = {
        "count_change": delta,
        "n": n,
        "duplicated": duplicated,
        "dropped": dropped,
        "attempts": attempts,
        "attempts_total": int(sum(attempts)),
    }
    return placer.obstacles, info


def mutate_layout(
    parent: Layout,
    seed: int,
    mutation_cfg: Any,
    name: str,
    size: Sequence[float] = (2.0, 2.0),
    goal: Sequence[float] = (1.0, 1.0),
    goal_radius: float = 0.1,
    robot_radius: float = 0.035,
) -> Layout:
    """Algorithm 2 once: a new layout named ``name`` from ``parent`` (see the module docstring)."""
    p = _params(mutation_cfg)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise LayoutError(f"seed: {seed!r} must be an integer (the mutation seed)")
    n_parent = len(parent.obstacles)
    if n_parent == 0:
        raise LayoutError(
            f"layout {parent.name}: Algorithm 2 duplicates or drops the parent's "
            f"obstacles, and it has none; mutate a layout with obstacles"
        )
    g = parent.goal if parent.goal is not None else goal
    failures: list[str] = []
    for restart in range(p["restarts"] + 1):
        # Restart 0 is Algorithm 2 on default_rng(seed); restart k draws from SeedSequence([seed, k]).
        rng = np.random.default_rng(int(seed) if restart == 0 else np.random.SeedSequence([int(seed), restart]))
        try:
            obstacles, info = _algorithm2(parent, rng, p, size, g, goal_radius + robot_radius)
            break
        except _Stuck as exc:
            failures.append(f"restart {restart}: {exc}")
    else:
        raise LayoutError(
            f"Algorithm 2 ({parent.name} -> {canonical_name(name)}, seed {seed}): no valid layout in "
            f"{p['restarts'] + 1} run(s) (mutation.restarts={p['restarts']}, each obstacle redrawn up "
            f"to mutation.max_attempts={p['max_attempts']} times); lower mutation.sigma_n/sigma_x/"
            f"sigma_y/sigma_r or raise mutation.max_attempts / mutation.restarts. Last: {failures[-1]}"
        )
    source = {
        "kind": "mutation",
        "parent": parent.name,
        "seed": int(seed),
        "sigma_n": p["sigma_n"],
        "sigma_x": p["sigma_x"],
        "sigma_y": p["sigma_y"],
        "sigma_r": p["sigma_r"],
        "max_attempts": p["max_attempts"],
        "min_gap": p["min_gap"],
        "min_size": p["min_size"],
        "restarts_used": restart,
        "n_parent": n_parent,
        **info,
    }
    n, attempts = info["n"], info["attempts"]
    layout = Layout(
        name=canonical_name(name),
        obstacles=tuple(obstacles),
        goal=parent.goal,
        min_gap=p["min_gap"] if p["min_gap"] > 0 else None,
        source=source,
    )
    check_layout(layout, size, goal, goal_radius, robot_radius)  # by construction; never trust alone
    log.info(
        "Algorithm 2: %s -> %s (seed %d): %d -> %d obstacles, %d draws",
        parent.name,
        layout.name,
        seed,
        n_parent,
        n,
        sum(attempts),
    )
    return layout
