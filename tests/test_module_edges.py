"""Module edges, read from the source: no two modules of the project import each other, directly
or around a circle of several, and no module imports or reads another's private name.

Every import counts: at the top, inside a function (a lazy import) and under
``TYPE_CHECKING``. A lazy import of a third-party package (pinocchio, pandas, daqp, ...) keeps an
optional dependency optional and is no edge between the project's modules. Where a lower module
must call one built on it, it offers a hook that the higher module fills (see
``docs/architecture.md``). A package's ``__init__`` re-exporting its submodules' names is no
edge back to it.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from tests.source_modules import source_modules


def _package(module: str, file: Path) -> str:
    return module if file.name == "__init__.py" else module.rpartition(".")[0]


def _edges(module: str, file: Path, modules: dict[str, Path]) -> tuple[set[str], list[str]]:
    """The project modules ``module`` imports, and the private names it takes from them
    (``from m import _x``, or ``m._x`` read through an imported module ``m``)."""
    tree = ast.parse(file.read_text(), str(file))
    imported: set[str] = set()
    private: list[str] = []
    aliases: dict[str, str] = {}  # a local name bound to a project module
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name in modules:
                    imported.add(alias.name)
                    if alias.asname:
                        aliases[alias.asname] = alias.name
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = _package(module, file).split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join([*parts, *([node.module] if node.module else [])])
            for alias in node.names:
                full = f"{base}.{alias.name}"
                if full in modules:  # a submodule
                    imported.add(full)
                    aliases[alias.asname or alias.name] = full
                elif base in modules:
                    imported.add(base)
                    if alias.name.startswith("_") and not alias.name.startswith("__"):
                        private.append(f"from {base} import {alias.name}")
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in aliases
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
        ):
            private.append(f"{aliases[node.value.id]}.{node.attr}")
    imported.discard(module)
    if file.name == "__init__.py":  # a package re-exporting its own submodules
        imported = {m for m in imported if not m.startswith(f"{module}.")}
    return imported, private


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The circles of the import graph: its strongly connected components of two or more
    modules (Tarjan's algorithm, iterative), each sorted, in sorted order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return sorted(found)


@pytest.fixture(scope="module")
def edges() -> tuple[dict[str, set[str]], dict[str, list[str]]]:
    modules = source_modules()
    graph, private = {}, {}
    for module, file in modules.items():
        graph[module], private[module] = _edges(module, file, modules)
    return graph, private


def test_no_two_modules_import_each_other(
    edges: tuple[dict[str, set[str]], dict[str, list[str]]],
) -> None:
    graph, _ = edges
    assert {"cgactl.chain.serial_chain", "cgactl.studies.runner"} <= set(graph)  # all read
    assert _cycles(graph) == []


def test_no_module_takes_another_modules_private_name(
    edges: tuple[dict[str, set[str]], dict[str, list[str]]],
) -> None:
    _, private = edges
    assert {m: names for m, names in private.items() if names} == {}


def test_the_cycle_finder_finds_direct_and_longer_circles() -> None:
    graph = {"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"e"}, "e": {"c", "f"}, "f": set()}
    assert _cycles(graph) == [["a", "b"], ["c", "d", "e"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_the_reader_sees_lazy_typing_and_private_imports(tmp_path: Path) -> None:
    file = tmp_path / "m.py"
    file.write_text(
        "from typing import TYPE_CHECKING\n"
        "import cgactl.kernels as k\n"
        "if TYPE_CHECKING:\n    from cgactl.basis import N_BLADES\n"
        "def f():\n    from cgactl.multivector import _left_matrix\n    return k._hidden\n"
    )
    modules = {"cgactl.kernels": file, "cgactl.basis": file, "cgactl.multivector": file}
    imported, private = _edges("cgactl.m", file, modules)
    assert imported == {"cgactl.kernels", "cgactl.basis", "cgactl.multivector"}
    assert private == ["from cgactl.multivector import _left_matrix", "cgactl.kernels._hidden"]
