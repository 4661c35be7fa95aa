"""conf/curriculum/*.yaml against the CurriculumConfig schema, its defaults, and the validator's errors
(the composed config's refusals: tests/test_config_refusals.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf

from fbcl.config.curriculum import KINDS, CurriculumConfig, canonical_layout_name, validate_curriculum_config
from fbcl.config.loader import conf_dir, load_config
from fbcl.errors import ConfigError

SUITE = ["v1", "v2", "v3"]
FILES = {kind: conf_dir() / "curriculum" / f"{kind}.yaml" for kind in KINDS}


def schema_merge(path: Path):
    node = OmegaConf.merge(OmegaConf.structured(CurriculumConfig), OmegaConf.load(path))
    # p_success interpolates the suite's threshold, as it does inside the full config
    root = OmegaConf.create({"validation": {"p_success": 0.99}, "curriculum": node})
    return root.curriculum


@pytest.mark.parametrize("kind", KINDS)
def test_yaml_matches_schema_and_validates(kind):
    node = schema_merge(FILES[kind])
    assert node.kind == kind
    # live knobs only: every key is the schema's, and the schema's defaults cover the rest
    assert set(yaml.safe_load(FILES[kind].read_text())) <= {f.name for f in dataclasses.fields(CurriculumConfig)}
    known = {"t1", "t2", "t3", "t4", "mixed_example", "warehouse_vertical"}
    checked = validate_curriculum_config(node, SUITE, known_layouts=known)
    assert isinstance(checked, CurriculumConfig)


@pytest.mark.parametrize("kind", KINDS)
def test_every_yaml_value_is_commented(kind):
    lines = FILES[kind].read_text().splitlines()
    for i, line in enumerate(lines):
        if line and not line.startswith((" ", "#")):  # a top-level key
            assert "#" in line or lines[i - 1].startswith("#"), f"{FILES[kind].name}: {line!r} has no comment"


# The defaults' rectangles in training and restarts, set in feedback.yaml only: the schema keeps the
# paper's values (off), so that kinds fixed and single compose without them and stored runs keep
# their config hashes.
FEEDBACK_ONLY = {"restart_after": 5, "extra_layouts": ["mixed_example", "warehouse_vertical"], "extra_fraction": 0.5}


def test_feedback_is_the_dataclass_default_but_for_its_two_levers():
    feedback = OmegaConf.to_object(schema_merge(FILES["feedback"]))
    assert dataclasses.replace(CurriculumConfig(), **FEEDBACK_ONLY) == feedback
    for key in FEEDBACK_ONLY:
        assert getattr(CurriculumConfig(), key) in (None, [], 0.0)


def test_the_default_restarts_after_5_rounds_and_the_paper_never():
    """curriculum.restart_after: a feedback run that has not passed every validation layout after
    so many rounds starts over in T1 with a fresh network (tests/test_train.py runs one)."""
    assert load_config([]).curriculum.restart_after == 5
    assert load_config(["experiment=paper"]).curriculum.restart_after is None
    assert load_config(["curriculum=fixed"]).curriculum.restart_after is None  # the schema's value


def test_composed_with_hydra_overrides():
    # Before conf/config.yaml lists the curriculum group, it is appended with "+".
    plus = "" if load_config().get("curriculum") is not None else "+"
    cfg = load_config([f"{plus}curriculum=fixed", "curriculum.p_success=0.95", "curriculum.rounds_per_layout=2"])
    checked = validate_curriculum_config(cfg.curriculum, cfg.validation.envs)
    assert (checked.kind, checked.p_success, checked.rounds_per_layout) == ("fixed", 0.95, 2)
    assert checked.layouts == ["t1", "t2", "t3", "t4"] and isinstance(checked.layouts, list)


def cfg(**kw):
    return CurriculumConfig(**kw)


@pytest.mark.parametrize(
    "kw, suite, known, words",
    [
        (dict(p_success=0.0), SUITE, None, ["curriculum.p_success", "0.0", "(0, 1]"]),
        (dict(p_success=1.01), SUITE, None, ["curriculum.p_success", "1.01", "(0, 1]"]),
        (dict(p_success=-0.5), SUITE, None, ["curriculum.p_success", "(0, 1]"]),
        (dict(p_success=True), SUITE, None, ["curriculum.p_success", "True"]),
        (dict(p_success=float("nan")), SUITE, None, ["curriculum.p_success"]),
        (dict(n_train=0), SUITE, None, ["curriculum.n_train", "0", ">= 1"]),
        (dict(n_train=2.5), SUITE, None, ["curriculum.n_train", "2.5"]),
        (dict(kind="curious"), SUITE, None, ["curriculum.kind", "'curious'", "feedback", "fixed", "single"]),
        (dict(max_rounds=0), SUITE, None, ["curriculum.max_rounds", "0", ">= 1", "null"]),
        (dict(max_frames=-10), SUITE, None, ["curriculum.max_frames", "-10"]),
        (dict(max_wall_s=0.0), SUITE, None, ["curriculum.max_wall_s", "0.0", "> 0"]),
        (dict(), [], None, ["validation.envs", "empty"]),
        (dict(), None, None, ["validation.envs", "empty"]),
        (dict(), ["v1", "V1"], None, ["validation.envs", "V1", "more than once"]),
        (dict(), "v1", None, ["validation.envs", "list"]),
        (dict(kind="fixed"), SUITE, None, ["curriculum.layouts", "kind=fixed", "[t1,t2,t3,t4]"]),
        (
            dict(kind="fixed", layouts=["t1", "t9"]),
            SUITE,
            {"t1", "t2"},
            ["curriculum.layouts[1]", "'t9'", "does not exist", "t1", "t2"],
        ),
        (
            dict(kind="fixed", layouts=["t1", "runs/nowhere/T2.yaml"]),
            SUITE,
            {"t1"},
            ["curriculum.layouts[1]", "runs/nowhere/T2.yaml"],
        ),
        (dict(kind="fixed", layouts=["t1", ""]), SUITE, None, ["curriculum.layouts[1]"]),
        (dict(initial="t7"), SUITE, {"t1"}, ["curriculum.initial", "'t7'", "does not exist"]),
        (dict(kind="single", layouts=["t1", "t2"]), SUITE, None, ["curriculum.layouts", "kind=single", "one layout"]),
        (dict(layouts=["t2"]), SUITE, None, ["curriculum.layouts", "kind=fixed or single"]),
        (dict(rounds_per_layout=3), SUITE, None, ["curriculum.rounds_per_layout", "kind=fixed", "'feedback'"]),
        (
            dict(kind="fixed", layouts=["t1"], rounds_per_layout=0),
            SUITE,
            None,
            ["curriculum.rounds_per_layout", "0", ">= 1"],
        ),
        (dict(restart_exploration="yes"), SUITE, None, ["curriculum.restart_exploration", "'yes'"]),
        (dict(restart_after=0), SUITE, None, ["curriculum.restart_after", "0", ">= 1"]),
        (
            dict(kind="fixed", layouts=["t1"], restart_after=5),
            SUITE,
            None,
            ["curriculum.restart_after", "kind=feedback", "'fixed'"],
        ),
        (dict(initial=""), SUITE, None, ["curriculum.initial"]),
    ],
)
def test_bad_config(kw, suite, known, words):
    with pytest.raises(ConfigError) as err:
        validate_curriculum_config(cfg(**kw), suite, known_layouts=known)
    for word in words:
        assert word in str(err.value), str(err.value)


def test_mapping_input_unknown_key_and_missing_node():
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['p_sucess'\].*allowed"):
        validate_curriculum_config({"kind": "feedback", "p_sucess": 0.9}, SUITE)
    with pytest.raises(ConfigError, match="curriculum=feedback"):
        validate_curriculum_config(None, SUITE)


def test_known_layouts_case_insensitive_and_files(tmp_path):
    f = tmp_path / "T2.yaml"
    f.write_text("name: T2\nobstacles: []\n")
    ok = validate_curriculum_config(cfg(kind="fixed", layouts=["T1", str(f), "t3"]), SUITE, known_layouts={"t1", "T3"})
    assert ok.layouts == ["T1", str(f), "t3"]
    validate_curriculum_config({"kind": "feedback", "initial": "T1"}, ["V1"], known_layouts=["t1"])


def test_defaults_from_partial_mapping():
    ok = validate_curriculum_config({"kind": "single"}, SUITE)
    assert ok == CurriculumConfig(kind="single")


@pytest.mark.parametrize(
    "ref, name", [("v3", "V3"), ("T2", "T2"), ("out/run/t2.yaml", "T2"), ("x.yml", "X"), (" v1 ", "V1")]
)
def test_canonical_layout_name(ref, name):
    assert canonical_layout_name(ref) == name
