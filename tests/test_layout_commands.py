"""``fbcl layouts`` verbs: run(cfg, verb) directly, and the CLI once end to end."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from fbcl.commands import layouts as cmd
from fbcl.config.loader import load_config
from fbcl.errors import ConfigError
from fbcl.layouts.model import LayoutError
from fbcl.layouts.resolve import load_layout_file

FBCL = str(Path(sys.executable).with_name("fbcl"))


def test_list(capsys):
    result = cmd.run(load_config([]), "list")
    names = [r["name"] for r in result["layouts"]]
    assert {"T1", "V9", "SCATTERED_EXAMPLE"} <= set(names)
    v8 = next(r for r in result["layouts"] if r["name"] == "V8")
    assert v8["stored"] == "explicit" and v8["circles"] and v8["rectangles"] and v8["suite"] == 8
    assert next(r for r in result["layouts"] if r["name"] == "GRID_EXAMPLE")["stored"] == "generated"
    out = capsys.readouterr().out
    assert "mixed (seed 8)" in out and "min_gap m" in out


def test_check_all_pass(capsys):
    result = cmd.run(load_config([]), "check")
    assert result["ok"] and len(result["layouts"]) >= 17
    v6 = next(r for r in result["layouts"] if r["name"] == "V6")
    assert v6["reachable"] == 400 and v6["moved"] == 0 and v6["measured_gap"] == pytest.approx(0.09)
    assert "pass" in capsys.readouterr().out


def test_check_one_bad_file_exits_1(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "obstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: 0.05}\n"
        "  - {type: circle, x: 0.55, y: 0.5, radius: 0.05}\n  - {type: circle, x: 1.0, y: 1.1, radius: 0.02}\n"
    )
    with pytest.raises(SystemExit) as info:
        cmd.run(load_config([f"obstacles.file={bad}"]), "check")
    assert info.value.code == 1
    out = capsys.readouterr().out
    assert "obstacles[0] and obstacles[1] overlap" in out and "goal region blocked" in out
    broken = tmp_path / "broken.yaml"
    broken.write_text("obstacles:\n  - {type: circle, x: 0.5, y: 0.5, radius: -1}\n")
    with pytest.raises(SystemExit):
        cmd.run(load_config([f"obstacles.file={broken}"]), "check")
    assert "cannot load" in capsys.readouterr().out


def test_check_flags_unreachable_starts(tmp_path, capsys):
    sealed = tmp_path / "sealed.yaml"  # four touching bars close the goal in
    sealed.write_text(
        "obstacles:\n"
        "  - {type: rectangle, x: 1.0, y: 1.3, width: 0.65, height: 0.05}\n"
        "  - {type: rectangle, x: 1.0, y: 0.7, width: 0.65, height: 0.05}\n"
        "  - {type: rectangle, x: 0.7, y: 1.0, width: 0.05, height: 0.55}\n"
        "  - {type: rectangle, x: 1.3, y: 1.0, width: 0.05, height: 0.55}\n"
    )
    with pytest.raises(SystemExit):
        cmd.run(load_config([f"obstacles.file={sealed}"]), "check")
    assert "(400 of 400) cannot reach the goal region" in capsys.readouterr().out


def test_export_generated_and_explicit(tmp_path):
    out = tmp_path / "grid.yaml"
    result = cmd.run(load_config(["obstacles=grid_example", f"out={out}"]), "export")
    layout = load_layout_file(out)
    assert layout.name == "GRID_EXAMPLE" and len(layout.obstacles) == result["layout"]["obstacles"].__len__()
    assert yaml.safe_load(out.read_text())["source"]["generator"]["kind"] == "grid"
    cmd.run(load_config(["obstacles=v2", f"out={tmp_path / 'v2.yml'}"]), "export")
    assert (
        load_layout_file(tmp_path / "v2.yml").obstacles
        == load_layout_file(Path(cmd.__file__).resolve().parents[2] / "conf" / "obstacles" / "v2.yaml").obstacles
    )


def test_show_writes_png_with_starts(tmp_path):
    out = tmp_path / "v6.png"
    result = cmd.run(load_config(["obstacles=v6", f"out={out}", "validation.max_starts=40"]), "show")
    assert result["starts"] == 40 and out.stat().st_size > 5000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_mutate_writes_yaml_and_png(tmp_path):
    out = tmp_path / "t_v1.yaml"
    result = cmd.run(load_config(["obstacles=v1", "seed=3", f"out={out}"]), "mutate")
    child = load_layout_file(out)
    assert child.source["parent"] == "V1" and child.source["seed"] == 3
    assert (tmp_path / "t_v1.png").stat().st_size > 5000 and result["png"].endswith("t_v1.png")
    again = cmd.run(load_config(["obstacles=v1", "seed=3"]), "mutate")
    assert again["layout"]["obstacles"] == result["layout"]["obstacles"]
    sigma = cmd.run(load_config(["obstacles=v1", "seed=3", "mutation.sigma_n=0"]), "mutate")
    assert len(sigma["layout"]["obstacles"]) == 17


def test_gallery(tmp_path):
    result = cmd.run(load_config([f"out={tmp_path / 'gal'}", "validation.envs=[v1,v4]"]), "gallery")
    names = sorted(Path(f).name for f in result["files"])
    assert names == ["t1.png", "t2.png", "t3.png", "t4.png", "training.png", "v1.png", "v4.png", "validation.png"]
    assert all(Path(f).stat().st_size < 200_000 for f in result["files"])


@pytest.mark.parametrize(
    "verb, overrides, fragment",
    [
        ("show", ["obstacles=v1", "out=x.jpg"], "must end in one of ['.png']"),
        ("show", ["obstacles=v1"], "out: give the picture"),
        ("export", ["obstacles=v1", "out=x.json"], "must end in one of ['.yaml', '.yml']"),
        ("mutate", ["obstacles=v1", "out=x.png"], "must end in one of ['.yaml', '.yml']"),
        ("gallery", ["out=pics.png"], "must be a directory"),
        ("gallery", [], "out: give the directory"),
    ],
)
def test_bad_out_fails_before_work(tmp_path, verb, overrides, fragment):
    with pytest.raises(ConfigError) as info:
        cmd.run(load_config(overrides), verb)
    assert fragment in str(info.value)


def test_mutate_t1_is_a_clear_error():
    with pytest.raises(LayoutError, match="has none"):
        cmd.run(load_config(["obstacles=t1"]), "mutate")


def test_cli_check_and_bad_file(tmp_path):
    ok = subprocess.run(
        [FBCL, "layouts", "check", f"hydra.run.dir={tmp_path / 'run'}"], capture_output=True, text=True, timeout=120
    )
    assert ok.returncode == 0, ok.stderr
    assert "V9" in ok.stdout and "layout(s) pass" in ok.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("obstacles:\n  - {type: circle, x: 1.0, y: 1.0, radius: 0.05}\n")
    res = subprocess.run(
        [FBCL, "layouts", "check", f"obstacles.file={bad}", f"hydra.run.dir={tmp_path / 'run2'}"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 1 and "goal region blocked" in res.stdout
