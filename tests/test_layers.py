"""The package's layers (docs/architecture.md): every module imports alone, no import circles, and
no module imports a higher layer. An import is an ``import`` statement anywhere in a module
(functions included) or an ``importlib.import_module`` of a literal module name or of a registry
of literal names (``fbcl.commands.registry.COMMANDS``); Hydra's private API is used in one module."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
import textwrap
from collections.abc import Iterable
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "fbcl"

# Lowest first; a module may import its own layer and the layers below (docs/architecture.md).
LAYERS: list[tuple[str, ...]] = [
    # foundation
    ("fbcl.errors", "fbcl.lazy", "fbcl.config", "fbcl.progress", "fbcl.runtime", "fbcl.figures", "fbcl.console"),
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


def _registry_of(node: ast.expr, known: dict[str, set[str]]) -> set[str] | None:
    """The fbcl modules a dict, list, tuple or set literal names (its values; ``**NAME`` of a known
    registry included), or None when it names none."""
    if isinstance(node, ast.Dict):
        items: list[ast.expr] = []
        for key, value in zip(node.keys, node.values):
            if key is None and isinstance(value, ast.Name) and value.id in known:  # {**OTHER, ...}
                items.append(value)
            elif key is not None:
                items.append(value)
    elif isinstance(node, (ast.List, ast.Tuple, ast.Set)):
        items = list(node.elts)
    else:
        return None
    names: set[str] = set()
    for item in items:
        if isinstance(item, ast.Constant) and isinstance(item.value, str) and item.value in MODULES:
            names.add(item.value)
        elif isinstance(item, ast.Name) and item.id in known:
            names |= known[item.id]
    return names or None


def _own_registries(tree: ast.Module) -> dict[str, set[str]]:
    """A module's top-level names bound to a literal registry of fbcl module names."""
    found: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets, value = [node.target], node.value
        else:
            continue
        names = _registry_of(value, found)
        for target in targets:
            if names and isinstance(target, ast.Name):
                found[target.id] = names
    return found


def _static_imports(tree: ast.Module) -> set[str]:
    """fbcl modules a module's ``import`` statements name anywhere, resolved to existing modules."""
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
    return out


def _visible_registries(tree: ast.Module, registries: dict[str, dict[str, set[str]]]) -> dict[str, set[str]]:
    """The registries a module can name: its own, the ones it imports by name (``from m import R``,
    anywhere), and ``alias.R`` of a module it imports (``import m as alias``)."""
    visible = dict(_own_registries(tree))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module in registries and node.level == 0:
            for alias in node.names:
                if alias.name in registries[node.module]:
                    visible[alias.asname or alias.name] = registries[node.module][alias.name]
        elif isinstance(node, ast.Import):
            for alias in node.names:
                for name, names in registries.get(alias.name, {}).items():
                    visible[f"{alias.asname or alias.name}.{name}"] = names
    return visible


def _dotted(node: ast.expr) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute) and (base := _dotted(node.value)) is not None:
        return f"{base}.{node.attr}"
    return None


def _loads(tree: ast.Module, registries: dict[str, dict[str, set[str]]]) -> tuple[set[str], list[str]]:
    """(fbcl modules a module loads with ``importlib.import_module``, the calls it cannot tell).

    The argument is a literal; ``R[...]`` or ``R.get(...)`` of a registry ``R``; or a name bound in
    the same function by ``for ... in R``, ``R.items()`` or ``R.values()``, or by ``= R[...]``."""
    visible = _visible_registries(tree, registries)

    def registry(node: ast.expr) -> set[str] | None:
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and not node.args:
            if node.func.attr in ("items", "values", "keys"):
                node = node.func.value
        name = _dotted(node)
        return visible.get(name) if name is not None else None

    def names_of(target: ast.expr) -> set[str]:
        return {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}

    loads: set[str] = set()
    unknown: list[str] = []
    scopes = [tree, *(n for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)))]
    for scope in scopes:
        bound: dict[str, set[str]] = {}  # local name -> the registry its values come from
        for node in ast.walk(scope):
            if isinstance(node, (ast.For, ast.comprehension)) and (names := registry(node.iter)) is not None:
                bound.update(dict.fromkeys(names_of(node.target), names))
            elif isinstance(node, ast.Assign) and isinstance(node.value, ast.Subscript):
                if (names := registry(node.value.value)) is not None:
                    for target in node.targets:
                        bound.update(dict.fromkeys(names_of(target), names))
        for node in ast.walk(scope):
            if not isinstance(node, ast.Call) or _dotted(node.func) not in ("importlib.import_module", "import_module"):
                continue
            if scope is tree and any(node in ast.walk(f) for f in scopes[1:]):
                continue  # seen with its function
            arg = node.args[0] if node.args else None
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                loads.update({arg.value} & set(MODULES))
                continue
            if isinstance(arg, ast.Subscript):
                names = registry(arg.value)
            elif isinstance(arg, ast.Call) and isinstance(arg.func, ast.Attribute) and arg.func.attr == "get":
                names = registry(arg.func.value)
            elif isinstance(arg, ast.Name):
                names = bound.get(arg.id)
            else:
                names = None
            if names is None:
                unknown.append(ast.unparse(node))
            else:
                loads |= names
    return loads, unknown


def _trees(modules: Iterable[str]) -> dict[str, ast.Module]:
    return {m: ast.parse(_source(m).read_text()) for m in modules}


def _registries(trees: dict[str, ast.Module]) -> dict[str, dict[str, set[str]]]:
    """Each module's registries: its own and those it imports by name (a re-export is one too)."""
    found = {m: _own_registries(tree) for m, tree in trees.items()}
    while (more := {m: _visible_registries(tree, found) for m, tree in trees.items()}) != found:
        found = more
    return found


TREES = _trees(MODULES)
REGISTRIES = _registries(TREES)
LOADS = {m: _loads(tree, REGISTRIES) for m, tree in TREES.items()}
# fbcl.lazy loads what its callers name (a package's own submodules, re-exported on first use)
LOADS_ANYTHING = {"fbcl.lazy"}


def _imports(module: str, tree: ast.Module | None = None) -> set[str]:
    """fbcl modules ``module`` imports anywhere (functions included) or loads by name."""
    tree = TREES[module] if tree is None else tree
    out = _static_imports(tree) | _loads(tree, REGISTRIES)[0]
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


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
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
    for v in graph:
        if v not in index:
            visit(v)
    return cycles


def _reachable(graph: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for w in graph[todo.pop()] - seen:
            seen.add(w)
            todo.append(w)
    return seen


def test_no_import_circles():
    """Over the module graph, package __init__s included (an __init__ that re-exports its
    submodules depends on them)."""
    assert not _cycles(GRAPH), f"import circles: {_cycles(GRAPH)}"


@pytest.mark.parametrize("module", sorted(set(MODULES) - LOADS_ANYTHING))
def test_every_import_module_call_is_followed(module):
    """A module loaded by name is an import like any other: name it so the graph sees it."""
    unknown = LOADS[module][1]
    assert not unknown, (
        f"{module}: cannot tell what {unknown} loads; pass a literal module name or index a registry of "
        f"literal names (as fbcl.commands.registry)"
    )


def test_command_registries_are_followed():
    from fbcl.commands.registry import COMMANDS, STAGE_COMMANDS
    from fbcl.pipeline.spec import OUTPUTS

    assert set(COMMANDS.values()) <= GRAPH["fbcl.cli"]  # `fbcl --help` loads every command
    assert set(STAGE_COMMANDS.values()) <= GRAPH["fbcl.pipeline.runner"]
    assert set(STAGE_COMMANDS) == set(OUTPUTS)  # what a stage can run, and what each exposes


def test_the_pipeline_never_imports_the_console_script():
    for module in (m for m in MODULES if m == "fbcl.pipeline" or m.startswith("fbcl.pipeline.")):
        assert "fbcl.cli" not in _reachable(GRAPH, module), f"{module} reaches fbcl.cli"
        assert "fbcl.commands.pipeline" not in _reachable(GRAPH, module), f"{module} reaches its own command"


def test_a_load_through_the_console_scripts_registry_is_a_circle():
    """A pipeline runner that took the command registry from fbcl.cli would close the circle
    cli -> commands.pipeline -> pipeline.runner -> cli, through that import and its loads by name."""
    runner = ast.parse(
        textwrap.dedent(
            """
            import importlib

            def composer(command):
                from fbcl.cli import COMMANDS

                return importlib.import_module(COMMANDS[command])
            """
        )
    )
    assert "COMMANDS" in REGISTRIES["fbcl.cli"]  # the console script's import of the registry re-exports it
    loads, unknown = _loads(runner, REGISTRIES)
    assert not unknown and "fbcl.commands.pipeline" in loads
    graph = {**GRAPH, "fbcl.pipeline.runner": _static_imports(runner) | loads}
    assert "fbcl.cli" in _reachable(graph, "fbcl.pipeline.runner")
    assert any({"fbcl.cli", "fbcl.pipeline.runner", "fbcl.commands.pipeline"} <= set(c) for c in _cycles(graph))


HYDRA_INTERNALS = "fbcl/commands/hydra_internals.py"


def test_hydra_private_api_in_one_module():
    private = re.compile(r"hydra\._internal|from\s+hydra\s+import\s+_internal")
    users = sorted(
        str(path.relative_to(PACKAGE.parent)) for path in PACKAGE.rglob("*.py") if private.search(path.read_text())
    )
    assert users == [HYDRA_INTERNALS], f"Hydra's private API outside {HYDRA_INTERNALS}: {users}"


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
