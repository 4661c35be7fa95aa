"""The package's layers (docs/architecture.md): every module imports alone, no import circles, and
no module imports a higher layer."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "fbcl"

# Lowest first; a module may import its own layer and the layers below (docs/architecture.md).
LAYERS: list[tuple[str, ...]] = [
    ("fbcl.errors", "fbcl.lazy", "fbcl.config", "fbcl.progress", "fbcl.runtime", "fbcl.figures"),  # foundation
    ("fbcl.layouts", "fbcl.curriculum", "fbcl.tracking"),  # pure logic and records: no physics, no torch
    ("fbcl.world",),  # PyBullet
    ("fbcl.envs",),  # TorchRL env over the world
    ("fbcl.agents",),  # policies: APF, the DQN
    ("fbcl.evaluation",),  # validation
    ("fbcl.training",),  # the trainer: Algorithm 1 over all of the above
    ("fbcl.benchmarks", "fbcl.commands", "fbcl.cli", "fbcl.pipeline", "fbcl.reports"),  # entry points
]


def _modules() -> list[str]:
    names = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


MODULES = _modules()


def _layer(module: str) -> int:
    for i, roots in enumerate(LAYERS):
        if module == "fbcl" or any(module == r or module.startswith(r + ".") for r in roots):
            return i if module != "fbcl" else 0
    raise AssertionError(f"{module} is in no layer of LAYERS: add it (and to docs/architecture.md)")


def _source(module: str) -> Path:
    path = PACKAGE.parent.joinpath(*module.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def _imports(module: str) -> set[str]:
    """fbcl modules ``module`` imports anywhere (functions included), resolved to existing modules."""
    tree = ast.parse(_source(module).read_text())
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            # `from fbcl.x import y`: y may be a submodule or a name in fbcl.x
            targets = [
                f"{node.module}.{alias.name}" if f"{node.module}.{alias.name}" in MODULES else node.module
                for alias in node.names
            ]
        else:
            continue
        out.update(t for t in targets if t.startswith("fbcl") and t in MODULES)
    out.discard(module)
    return out


GRAPH = {m: _imports(m) for m in MODULES}


def test_every_module_is_in_a_layer():
    for module in MODULES:
        _layer(module)


@pytest.mark.parametrize("module", MODULES)
def test_no_module_imports_a_higher_layer(module):
    higher = sorted(m for m in GRAPH[module] if _layer(m) > _layer(module))
    assert not higher, f"{module} (layer {_layer(module)}) imports higher layers: {higher}"


def test_no_import_circles():
    """Tarjan's strongly connected components over the module graph, package __init__s included
    (an __init__ that re-exports its submodules depends on them)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))
    for v in MODULES:
        if v not in index:
            visit(v)
    assert not cycles, f"import circles: {cycles}"


_ALONE = r"""
import importlib, os, sys
# the heavy third-party libraries first, so that each child below costs only fbcl's own imports
import numpy, torch, pybullet, omegaconf, hydra, tensordict, torchrl, mlflow, matplotlib  # noqa: F401
failures = []
for name in sys.argv[1:]:
    pid = os.fork()
    if pid == 0:  # a child that has imported no fbcl module: import this one alone
        try:
            importlib.import_module(name)
        except BaseException as exc:
            sys.stderr.write(f"{name}: {type(exc).__name__}: {exc}\n")
            os._exit(1)
        os._exit(0)
    _, status = os.waitpid(pid, 0)
    if status:
        failures.append(name)
print("FAILED", *failures) if failures else print("OK")
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
@pytest.mark.slow
def test_every_module_imports_alone():
    result = subprocess.run(
        [sys.executable, "-c", _ALONE, *MODULES],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONWARNINGS": "ignore"},
    )
    assert result.stdout.strip().endswith("OK"), result.stdout + result.stderr[-4000:]
