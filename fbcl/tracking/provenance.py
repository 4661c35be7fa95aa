"""Code provenance: which code a process runs, for the ``fbcl.code_version`` and ``fbcl.git_commit``
tags of every run.

The code version is a digest of what computes: the contents of the ``fbcl`` package's Python files
and of the config files under conf/ (``fbcl.config.loader.conf_dir()``). It needs no git, so an
installed wheel (conf/ inside the package) has one too, and a change to the README, docs/, tests/,
pipelines/ or benchmarks/ leaves it as it was: a pipeline finds its finished jobs done after such
a commit. The git commit is a tag beside it, for a person looking at a run.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import subprocess
from collections.abc import Iterable
from pathlib import Path

log = logging.getLogger(__name__)

_PACKAGE = Path(__file__).resolve().parents[1]  # the fbcl package directory
_REPO = _PACKAGE.parent  # the fbcl checkout, when run from one
VERSION_PREFIX = "sha256:"
VERSION_HEX = 16  # hex digits of the digest a code version keeps
# What computes, per root: the package's Python files, the config files under conf/
PACKAGE_FILES = "*.py"
CONF_FILES = "*.yaml"


@functools.lru_cache(maxsize=1)
def git_commit() -> str:
    """HEAD of the fbcl checkout this code runs from, or "unknown" (an installed wheel, no git)."""
    try:
        top = subprocess.run(
            ["git", "-C", str(_REPO), "rev-parse", "--show-toplevel", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    lines = top.stdout.split()
    # only fbcl's own checkout counts, not some repository that happens to contain site-packages
    if top.returncode != 0 or len(lines) != 2 or Path(lines[0]).resolve() != _REPO:
        return "unknown"
    return lines[1]


def _files(root: Path, pattern: str) -> list[Path]:
    return sorted(
        (p for p in root.rglob(pattern) if p.is_file() and "__pycache__" not in p.relative_to(root).parts),
        key=lambda p: p.relative_to(root).as_posix(),
    )


def tree_version(roots: Iterable[tuple[str, Path | None, str]]) -> str:
    """``sha256:<16 hex>`` over each ``(label, root, pattern)``: the sorted relative paths of the
    files under ``root`` matching ``pattern`` and their bytes. A missing root counts as empty."""
    digest = hashlib.sha256()
    for label, root, pattern in roots:
        digest.update(f"\0root {label} {pattern}\0".encode())
        if root is None or not root.is_dir():
            continue
        for path in _files(root, pattern):
            data = path.read_bytes()
            name = f"{label}/{path.relative_to(root).as_posix()}".encode()
            digest.update(len(name).to_bytes(8, "big") + name + len(data).to_bytes(8, "big") + data)
    return VERSION_PREFIX + digest.hexdigest()[:VERSION_HEX]


def code_roots(package: Path | None = None, conf: Path | None = None) -> list[tuple[str, Path | None, str]]:
    """The roots of the code version: the package's ``*.py`` and conf/'s ``*.yaml`` (by default the
    package this module is in and ``conf_dir()``)."""
    if conf is None:
        from fbcl.config.loader import conf_dir
        from fbcl.errors import ConfigError

        try:
            conf = conf_dir()
        except ConfigError as exc:  # no conf/: the package alone
            log.warning("code version without conf/: %s", exc)
    return [("fbcl", package or _PACKAGE, PACKAGE_FILES), ("conf", conf, CONF_FILES)]


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """The code this process runs: ``sha256:<16 hex>`` of the ``fbcl`` package's Python files and
    conf/'s config files (paths and contents), whatever else the checkout holds, with or without
    git. Taken once per process (the code a process imported does not change under it)."""
    return tree_version(code_roots())
