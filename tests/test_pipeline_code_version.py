"""What "done" means: a FINISHED run of the job's config hash and code version, the code version a
digest of what computes (the fbcl package's Python files and conf/'s YAML files), not of the
checkout: a change to docs/, tests/, the README or pipelines/ re-queues nothing."""

from __future__ import annotations

import re
import shutil
import textwrap
from pathlib import Path

import pytest

from fbcl.tracking import provenance
from fbcl.tracking.provenance import code_roots, code_version, tree_version

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """A copy of the checkout's parts that matter here: the package, conf/, and what does not compute."""
    root = tmp_path / "checkout"
    shutil.copytree(REPO / "fbcl", root / "fbcl", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(REPO / "conf", root / "conf")
    for name in ("docs", "tests", "pipelines"):
        (root / name).mkdir()
        (root / name / "a.md").write_text("text\n")
    (root / "README.md").write_text("# fbcl\n")
    return root


def version(root: Path) -> str:
    return tree_version(code_roots(root / "fbcl", root / "conf"))


def test_the_code_version_is_a_digest_of_the_package_and_conf() -> None:
    from fbcl.config.loader import conf_dir

    assert re.fullmatch(r"sha256:[0-9a-f]{16}", code_version())
    (_, package, py), (_, conf, yaml) = code_roots()  # by default: this package and conf_dir()
    assert (package, py, conf, yaml) == (REPO / "fbcl", "*.py", conf_dir(), "*.yaml")


def test_docs_tests_readme_and_pipelines_do_not_change_it(tree: Path) -> None:
    before = version(tree)
    (tree / "docs" / "a.md").write_text("edited\n")
    (tree / "docs" / "new.md").write_text("a new page\n")
    (tree / "tests" / "test_x.py").write_text("def test_x():\n    pass\n")
    (tree / "README.md").write_text("# fbcl, edited\n")
    (tree / "pipelines" / "p.yaml").write_text("name: p\n")
    (tree / "fbcl" / "notes.txt").write_text("not code\n")  # only *.py of the package counts
    (tree / "conf" / "notes.md").write_text("not config\n")  # only *.yaml of conf/ counts
    pycache = tree / "fbcl" / "__pycache__"
    pycache.mkdir()
    (pycache / "x.py").write_text("cached = 1\n")
    assert version(tree) == before


@pytest.mark.parametrize(
    "edit",
    [
        lambda t: (t / "fbcl" / "errors.py").write_text((t / "fbcl" / "errors.py").read_text() + "\n# edited\n"),
        lambda t: (t / "fbcl" / "new_module.py").write_text("x = 1\n"),
        lambda t: (t / "conf" / "config.yaml").write_text((t / "conf" / "config.yaml").read_text() + "\n# edited\n"),
        lambda t: (t / "conf" / "experiment" / "new.yaml").write_text("# @package _global_\nseed: 3\n"),
        lambda t: (t / "fbcl" / "errors.py").rename(t / "fbcl" / "errors2.py"),
    ],
    ids=["edit-py", "new-py", "edit-yaml", "new-yaml", "rename-py"],
)
def test_a_py_of_fbcl_or_a_yaml_of_conf_changes_it(tree: Path, edit) -> None:
    before = version(tree)
    edit(tree)
    after = version(tree)
    assert after != before and re.fullmatch(r"sha256:[0-9a-f]{16}", after)


def test_it_needs_no_git(tree: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """An installed wheel: no checkout, conf/ shipped inside the package (fbcl/conf)."""
    wheel = tree.parent / "site-packages"
    shutil.copytree(tree / "fbcl", wheel / "fbcl")
    shutil.copytree(tree / "conf", wheel / "fbcl" / "conf")
    monkeypatch.setattr(provenance, "_REPO", wheel / "nowhere")
    provenance.git_commit.cache_clear()
    try:
        assert provenance.git_commit() == "unknown"
        shipped = tree_version(code_roots(wheel / "fbcl", wheel / "fbcl" / "conf"))
        assert shipped == version(tree)  # the same files, wherever they lie
    finally:
        provenance.git_commit.cache_clear()


def test_the_same_files_give_the_same_version_in_two_trees(tree: Path, tmp_path: Path) -> None:
    other = tmp_path / "other"
    shutil.copytree(tree, other)
    assert version(other) == version(tree)
    (other / "conf" / "config.yaml").write_text(textwrap.dedent("x: 1\n"))
    assert version(other) != version(tree)
