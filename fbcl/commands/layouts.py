"""``fbcl layouts <verb>``: list, check, export, picture and mutate obstacle layouts; the gallery.

    fbcl layouts list
    fbcl layouts check                                   # every layout in conf/obstacles/
    fbcl layouts check obstacles.file=my_layout.yaml     # one file; exit status 1 on a violation
    fbcl layouts export obstacles=scattered_example out=my_layout.yaml
    fbcl layouts show obstacles=v6 out=v6.png            # with the suite protocol's start positions
    fbcl layouts mutate obstacles=v1 seed=3 out=t_v1_3.yaml   # Algorithm 2 once (+ t_v1_3.png)
    fbcl layouts gallery out=docs/img/layouts            # T1-T4 and the suite, like Fig. 3 and 4

``obstacles=NAME`` picks conf/obstacles/NAME.yaml (lower-case, as Hydra names the file);
``obstacles.file=PATH`` any layout file. For ``mutate``, ``seed`` is the mutation seed.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig, OmegaConf

from fbcl.commands.common import output_path
from fbcl.commands.overrides import Reads, Why
from fbcl.config.validation import suite_envs
from fbcl.console import format_table, show
from fbcl.errors import ConfigError
from fbcl.layouts.checks import layout_violations, reachable_mask
from fbcl.layouts.geometry import min_pair_gap, point_distances
from fbcl.layouts.model import Layout, LayoutError
from fbcl.layouts.resolve import arena_params, layout_from_config, load_layout_file

SUMMARY = "obstacle layouts: list, check, export, show, mutate (Algorithm 2), gallery"
VERBS = {
    "list": "every layout in conf/obstacles/: name, obstacles, kind, source",
    "check": "check all layouts (or obstacles.file=PATH); exit status 1 on any violation",
    "export": "obstacles=NAME out=FILE.yaml: any layout, explicit or generated, as a layout file",
    "show": "obstacles=NAME out=FILE.png: top-down picture with the validation starts",
    "mutate": "obstacles=NAME seed=K out=FILE.yaml: Algorithm 2 once (cfg.mutation), plus FILE.png",
    "gallery": "out=DIR: PNGs of T1-T4 and the validation suite (paper Fig. 3 and 4)",
}
TRAINING = ("t1", "t2", "t3", "t4")  # the paper's training layouts (Fig. 3)
log = logging.getLogger(__name__)


# ------------------------------------------------------------------------------------ what is read
STARTS = ("validation.starts", "validation.max_starts", "validation.seed")  # the start protocol
ARENA = ("world", "robot")  # fbcl.layouts.resolve.arena_params: size, goal, robot radius


def reads(cfg: DictConfig, verb: str | None = None) -> Reads:
    """What ``fbcl layouts <verb>`` reads; ``check`` reads ``obstacles.file`` only (without it, every
    layout in conf/obstacles/ and the suite's layout files)."""
    one = "{job} works on the one layout obstacles=NAME (or obstacles.file=PATH)"
    why: dict[str, Why] = {
        "agent": "{job} never trains and never reads agent (fbcl train's DQN); use fbcl train",
        "curriculum": "{job} never trains and never reads curriculum (fbcl train's); use fbcl train",
        "policy": "{job} drives no robot and never reads policy; use fbcl rollout or fbcl validate",
        "rollout": "{job} drives no robot and never reads rollout; use fbcl rollout",
        "bench": "{job} never reads bench (fbcl bench env's settings); use fbcl bench env",
        "resume": "{job} records no MLflow run and never reads resume; drop it",
        "mutation": "{job} never mutates a layout and never reads mutation; use fbcl layouts mutate",
        "validation": f"{one} and never reads {{key}}",
        "validation.starts": f"{one} and draws no validation starts, so never reads {{key}}; use fbcl layouts show",
    }
    if verb == "list":
        keys = {"validation.envs"}  # the suite column
        del why["validation.starts"]
        why.update(
            {
                "obstacles": "{job} lists every layout in conf/obstacles/ and never reads obstacles; see one "
                "with fbcl layouts export obstacles=NAME",
                "validation": "{job} marks the suite's layouts (validation.envs) and never reads {key}",
                "world": "{job} loads the layouts unchecked and never reads {key}; use fbcl layouts check",
                "robot": "{job} loads the layouts unchecked and never reads {key}; use fbcl layouts check",
            }
        )
    elif verb == "check" and cfg.obstacles.file:
        keys = {"obstacles.file", *ARENA, *STARTS}
        why.update(
            {
                "obstacles": "{job} with obstacles.file checks that file only and never reads {key}; drop it",
                "validation": "{job} with obstacles.file checks that file (with the start protocol "
                "validation.starts) and never reads {key}; drop obstacles.file to check the suite",
            }
        )
    elif verb == "check":
        keys = {"validation", *ARENA}
        why.update(
            {
                "obstacles": "{job} without obstacles.file checks every layout in conf/obstacles/ and the suite's "
                "files and never reads obstacles; check one file with obstacles.file=PATH "
                "(conf/obstacles/NAME.yaml for a named one)",
            }
        )
    elif verb == "export":
        keys = {"obstacles", *ARENA}
    elif verb == "show":
        keys = {"obstacles", *ARENA, *STARTS}
        why["validation"] = "{job} draws the start protocol (validation.starts) and never reads {key}"
    elif verb == "mutate":
        keys = {"obstacles", "mutation", *ARENA}
    elif verb == "gallery":
        keys = {"validation.envs", "validation.name", *ARENA, *STARTS}
        why.update(
            {
                "obstacles": "{job} draws T1-T4 and the suite (validation.envs) and never reads obstacles; "
                "picture one layout with fbcl layouts show obstacles=NAME out=FILE.png",
                "validation": "{job} draws the suite (validation.envs) with its starts and never reads {key}",
            }
        )
    else:  # an unknown verb: run() names it
        keys = {"obstacles", "validation", "mutation", *ARENA}
    return Reads(frozenset(keys), why)


# --------------------------------------------------------------------------------------- helpers
def _kind(layout: Layout) -> str:
    src = layout.source or {}
    gen = src.get("generator") if isinstance(src, dict) else None
    if isinstance(gen, dict):
        return f"{gen.get('kind')} (seed {gen.get('seed')})"
    if isinstance(src, dict) and src.get("kind") == "mutation":
        return f"mutation of {src.get('parent')} (seed {src.get('seed')})"
    return "explicit"


def _stored(path: Path) -> str:
    """Whether a conf/obstacles/ file lists its obstacles or generates them when loaded."""
    import yaml

    data = yaml.safe_load(path.read_text()) or {}
    return "generated" if isinstance(data, dict) and data.get("generator") else "explicit"


def _layout(cfg: DictConfig, check: bool = True) -> Layout:
    return layout_from_config(cfg.obstacles, check=check, **arena_params(cfg))


def _suite_starts(cfg: DictConfig, layout: Layout) -> tuple[np.ndarray, np.ndarray]:
    from fbcl.layouts.suite import moved_starts, validation_starts

    arena = arena_params(cfg)
    starts = validation_starts(cfg.validation, layout, arena["robot_radius"], arena["size"])
    moved = (
        np.empty(0, dtype=int)
        if layout.starts is not None
        else moved_starts(cfg.validation, layout, arena["robot_radius"], arena["size"])
    )
    return starts, moved


def _goal_clearance(layout: Layout, arena: dict[str, Any]) -> float | None:
    """Free distance (m) from the goal point to the nearest obstacle edge."""
    if not layout.obstacles:
        return None
    g = layout.goal if layout.goal is not None else arena["goal"]
    return float(point_distances(np.array([g]), layout.obstacles).min())


# ----------------------------------------------------------------------------------------- verbs
def _list(cfg: DictConfig) -> dict[str, Any]:
    from fbcl.layouts.suite import available_layouts

    rows, records = [], []
    suite = [str(e).upper() for e in cfg.validation.envs]
    for name, path in available_layouts().items():
        try:
            layout = layout_from_config(_read(path), check=False)
            record = {
                "name": name,
                "file": path.name,
                "stored": _stored(path),
                "obstacles": len(layout.obstacles),
                "circles": len(layout.circles),
                "rectangles": len(layout.rectangles),
                "min_gap": layout.min_gap,
                "kind": _kind(layout),
                "suite": suite.index(name) + 1 if name in suite else None,
            }
        except LayoutError as exc:
            record = {"name": name, "file": path.name, "error": str(exc)}
        records.append(record)
        rows.append(
            (
                record["name"],
                record["file"],
                record.get("stored", "ERROR"),
                record.get("obstacles"),
                record.get("circles"),
                record.get("rectangles"),
                record.get("min_gap"),
                record.get("kind", record.get("error")),
                record.get("suite"),
            )
        )
    show(
        format_table(
            rows, ["name", "file", "stored", "obstacles", "circles", "rects", "min_gap m", "source", "suite #"]
        )
    )
    return {"layouts": records}


def _read(path: Path) -> dict[str, Any]:
    import yaml

    data = yaml.safe_load(path.read_text()) or {}
    if not isinstance(data, dict):
        raise LayoutError(f"{path.name}: a layout config must be a mapping")
    data.setdefault("name", path.stem)
    return data


def _check_one(cfg: DictConfig, label: str, load: Callable[[], Layout]) -> dict[str, Any]:
    arena = arena_params(cfg)
    record: dict[str, Any] = {"name": label, "violations": []}
    try:
        layout = load()
    except LayoutError as exc:
        record["violations"] = [f"cannot load: {exc}"]
        return record
    record.update(
        name=layout.name,
        obstacles=len(layout.obstacles),
        min_gap=layout.min_gap,
        measured_gap=min_pair_gap(layout.obstacles),
        goal_clearance=_goal_clearance(layout, arena),
    )
    problems = layout_violations(layout, **arena)
    if not problems:  # start protocol and reachability only mean something for a sound layout
        try:
            starts, moved = _suite_starts(cfg, layout)
            reach = reachable_mask(layout, starts[:, :2], **arena)
            record.update(starts=len(starts), moved=len(moved), reachable=int(reach.sum()))
            if not reach.all():
                bad = np.nonzero(~reach)[0]
                problems.append(
                    f"validation starts {bad[:20].tolist()}{' ...' if len(bad) > 20 else ''} "
                    f"({len(bad)} of {len(starts)}) cannot reach the goal region (flood fill "
                    f"of the robot's free space, 5 mm cells, 2.5 mm clearance)"
                )
        except LayoutError as exc:
            problems.append(str(exc))
    record["violations"] = problems
    return record


def _conf_layout(path: Path) -> Layout:
    """A conf/obstacles/ file's layout, unchecked (``check`` reports its problems itself)."""
    return layout_from_config(_read(path), check=False)


def _check(cfg: DictConfig) -> dict[str, Any]:
    from fbcl.layouts.model import is_layout_file
    from fbcl.layouts.suite import available_layouts

    targets: list[tuple[str, Callable[[], Layout]]] = []
    if cfg.obstacles.file:
        path = str(cfg.obstacles.file)
        targets.append((path, lambda: load_layout_file(path)))
    else:
        for name, conf_file in available_layouts().items():
            targets.append((name, partial(_conf_layout, conf_file)))
        for ref in cfg.validation.envs:  # a user's suite may list layout files too
            if is_layout_file(ref):
                targets.append((str(ref), partial(load_layout_file, str(ref))))
    records = [_check_one(cfg, label, load) for label, load in targets]
    rows = [
        (
            r["name"],
            r.get("obstacles"),
            r.get("min_gap"),
            r.get("measured_gap"),
            r.get("goal_clearance"),
            r.get("starts"),
            r.get("moved"),
            r.get("reachable"),
            "ok" if not r["violations"] else f"{len(r['violations'])} violation(s)",
        )
        for r in records
    ]
    show(
        format_table(
            rows,
            [
                "layout",
                "obstacles",
                "min_gap m",
                "measured gap m",
                "goal clear m",
                "starts",
                "moved",
                "reachable",
                "status",
            ],
        )
    )
    bad = [r for r in records if r["violations"]]
    for r in bad:
        show(f"\n{r['name']}:\n  - " + "\n  - ".join(r["violations"]))
    result = {"layouts": records, "ok": not bad}
    if bad:
        show(f"\n{len(bad)} of {len(records)} layout(s) have violations")
        raise SystemExit(1)
    show(f"\nall {len(records)} layout(s) pass")
    return result


def _export(cfg: DictConfig) -> dict[str, Any]:
    out = output_path(cfg, (".yaml", ".yml"), what="layout file")
    layout = _layout(cfg)
    if out is not None:
        layout.save(out)
        log.info("wrote %s", out)
    else:
        show(layout.to_yaml().rstrip())
    show(
        format_table(
            [(layout.name, len(layout.obstacles), _kind(layout), str(out) if out else "-")],
            ["layout", "obstacles", "source", "out"],
        )
    )
    return {"layout": layout.to_dict(), "out": str(out) if out else None}


def _show(cfg: DictConfig) -> dict[str, Any]:
    from fbcl.layouts.render import render_layout_png

    out = output_path(cfg, (".png",), what="picture", required="layout.png")
    assert out is not None  # required
    layout = _layout(cfg)
    arena = arena_params(cfg)
    starts, moved = _suite_starts(cfg, layout)
    render_layout_png(
        layout,
        out,
        starts=starts,
        moved=moved,
        size=arena["size"],
        goal=arena["goal"],
        goal_radius=arena["goal_radius"],
    )
    show(
        format_table(
            [(layout.name, len(layout.obstacles), len(starts), len(moved), str(out))],
            ["layout", "obstacles", "starts", "moved starts", "out"],
        )
    )
    return {"layout": layout.name, "starts": len(starts), "moved": moved.tolist(), "out": str(out)}


def _mutate(cfg: DictConfig) -> dict[str, Any]:
    from fbcl.layouts.mutate import mutate_layout
    from fbcl.layouts.render import render_layout_png

    out = output_path(cfg, (".yaml", ".yml"), what="layout file")
    parent = _layout(cfg)
    arena = arena_params(cfg)
    seed = int(cfg.seed)
    child = mutate_layout(parent, seed, cfg.mutation, name=f"{parent.name}-M{seed}", **arena)
    png = None
    if out is not None:
        child.save(out)
        png = out.with_suffix(".png")
        render_layout_png(
            child,
            png,
            size=arena["size"],
            goal=arena["goal"],
            goal_radius=arena["goal_radius"],
            title=f"{child.name}: Algorithm 2 from {parent.name}, seed {seed}",
        )
    else:
        show(child.to_yaml().rstrip())
    src = child.source
    assert src is not None  # mutate_layout records how it made the child
    show(
        format_table(
            [
                (
                    parent.name,
                    child.name,
                    src["n_parent"],
                    src["count_change"],
                    src["n"],
                    len(src["duplicated"]),
                    len(src["dropped"]),
                    src["attempts_total"],
                    str(out) if out else "-",
                )
            ],
            ["parent", "layout", "n parent", "round(N(0,σn²))", "n", "duplicated", "dropped", "draws", "out"],
        )
    )
    return {"layout": child.to_dict(), "out": str(out) if out else None, "png": str(png) if png else None}


def _gallery(cfg: DictConfig) -> dict[str, Any]:
    from fbcl.layouts.render import render_gallery, render_layout_png
    from fbcl.layouts.suite import load_suite, resolve_layout_ref

    out = output_path(
        cfg,
        what="directory of PNGs",
        required="docs/img/layouts",
        directory="the gallery writes one PNG per layout plus training.png and validation.png",
    )
    assert out is not None  # required
    suite_envs(cfg.validation)
    arena = arena_params(cfg)
    draw = {"size": arena["size"], "goal": arena["goal"], "goal_radius": arena["goal_radius"]}
    training = [resolve_layout_ref(n, **arena) for n in TRAINING]
    validation = load_suite(cfg.validation, **arena)
    rows: list[tuple[str, str, int, int | str, str, int]] = []  # the "moved starts" column: "-" for training
    files: list[str] = []
    for layout in training:
        path = render_layout_png(layout, out / f"{layout.name.lower()}.png", **draw)
        rows.append((layout.name, "training", len(layout.obstacles), "-", str(path), path.stat().st_size // 1024))
        files.append(str(path))
    val_starts = []
    for layout in validation:
        starts, moved = _suite_starts(cfg, layout)
        val_starts.append(starts)
        path = render_layout_png(layout, out / f"{layout.name.lower()}.png", starts=starts, moved=moved, **draw)
        rows.append(
            (layout.name, "validation", len(layout.obstacles), len(moved), str(path), path.stat().st_size // 1024)
        )
        files.append(str(path))
    for name, layouts, ncols, title in (
        ("training.png", training, 4, "Training layouts T1-T4 (paper Fig. 3)"),
        ("validation.png", validation, 3, f"Validation suite '{cfg.validation.name}' (paper Fig. 4)"),
    ):
        path = render_gallery(
            layouts,
            out / name,
            ncols=min(ncols, len(layouts)),
            suptitle=title,
            starts=val_starts if layouts is validation else None,
            **draw,
        )
        rows.append(
            (name, "gallery", sum(len(x.obstacles) for x in layouts), "-", str(path), path.stat().st_size // 1024)
        )
        files.append(str(path))
    show(format_table(rows, ["layout", "role", "obstacles", "moved starts", "file", "KB"]))
    return {"files": files}


_VERBS = {"list": _list, "check": _check, "export": _export, "show": _show, "mutate": _mutate, "gallery": _gallery}


def run(cfg: DictConfig, verb: str | None = None) -> dict[str, Any]:
    if verb not in _VERBS:
        raise ConfigError(f"layouts: unknown verb {verb!r}; verbs: {list(_VERBS)}")
    log.debug("layouts %s with obstacles=%s", verb, OmegaConf.to_container(cfg.obstacles, resolve=True))
    return _VERBS[verb](cfg)
