"""A user's config directories beside fbcl's conf/ (Hydra's search path): presets and layouts found,
layout names unique, the config hash moved only by the values they change."""

from __future__ import annotations

import pytest

from fbcl.config.loader import load_config, user_conf_dirs
from fbcl.layouts.model import LayoutError
from fbcl.layouts.suite import load_suite
from fbcl.tracking.params import config_hash

ROOM = "name: MY_ROOM\nobstacles:\n- {type: circle, x: 0.5, y: 0.5, radius: 0.05}\n"


def _user_dir(tmp_path, **files: str):
    for name, text in files.items():
        path = tmp_path / "conf" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return f"hydra.searchpath=[file://{tmp_path}/conf]"


def test_a_user_preset_and_layout_are_found_beside_fbcl_s(tmp_path):
    search = _user_dir(
        tmp_path,
        **{
            "obstacles/my_room.yaml": ROOM,
            "experiment/mine.yaml": "# @package _global_\ncurriculum:\n  max_rounds: 2\n",
        },
    )
    cfg = load_config([search, "experiment=mine", "validation.envs=[my_room,v1]"])
    assert cfg.curriculum.max_rounds == 2
    assert user_conf_dirs() == [(tmp_path / "conf").resolve()]
    assert [layout.name for layout in load_suite(cfg.validation)] == ["MY_ROOM", "V1"]


def test_without_a_user_directory_only_fbcl_s_layouts_resolve(tmp_path):
    _user_dir(tmp_path, **{"obstacles/my_room.yaml": ROOM})
    cfg = load_config(["validation.envs=[my_room]"])
    assert user_conf_dirs() == []
    with pytest.raises(LayoutError, match="'my_room' is not in"):
        load_suite(cfg.validation)


def test_a_user_layout_may_not_take_the_name_of_one_of_fbcl_s(tmp_path):
    search = _user_dir(tmp_path, **{"obstacles/v1.yaml": ROOM.replace("MY_ROOM", "V1")})
    cfg = load_config([search])
    with pytest.raises(LayoutError, match="layout V1: .* both define it"):
        load_suite(cfg.validation)


def test_the_search_path_enters_the_config_hash_only_through_the_values_it_changes(tmp_path):
    search = _user_dir(tmp_path, **{"experiment/same.yaml": "# @package _global_\ncurriculum:\n  max_rounds: 7\n"})
    assert config_hash(load_config([search, "experiment=same"])) == config_hash(
        load_config(["curriculum.max_rounds=7"])
    )
    assert config_hash(load_config([search])) == config_hash(load_config([]))


def test_a_pipeline_job_resolves_a_layout_of_the_user_s_folder(tmp_path, store):
    from conftest import write_pipeline

    from fbcl.commands.pipeline import run

    _user_dir(tmp_path, **{"obstacles/my_room.yaml": ROOM})
    path = write_pipeline(
        tmp_path,
        f"""
        name: user_layouts
        overrides: ["hydra.searchpath=[file://{tmp_path}/conf]", experiment=smoke]
        stages:
          apf:
            command: validate
            overrides: [policy=apf, "validation.envs=[my_room]"]
        """,
    )
    load_config([])  # a composition without the user's folder happened before the pipeline ran
    result = run(str(path), [])
    assert [job["status"] for job in result["stages"]["apf"]] == ["ran"]
