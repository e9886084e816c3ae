"""The package's shape: no import cycles among its modules (counting the imports under ``if
TYPE_CHECKING:`` and inside functions: a dependency hidden from the interpreter is still one)
and no module too long to read as one concept. Read from the source with ``ast``; nothing is
imported."""

from __future__ import annotations

import ast
from pathlib import Path

import shycobra_cli

PACKAGE = Path(shycobra_cli.__file__).parent
ROOT = PACKAGE.parent
MAX_LINES = 450
# modules allowed over MAX_LINES (none)
KNOWN_LONG: set[str] = set()


def module_files(package: Path = PACKAGE) -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (its file, whether it is a package's ``__init__``)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return out


def imported(module: str, is_package: bool, node: ast.AST, known: set[str]) -> set[str]:
    """The package modules an import statement names: ``from X import y`` is module ``X.y``
    when that is a module, else ``X`` itself (importing a name from a package's
    ``__init__``); a relative import is resolved against ``module``."""
    if isinstance(node, ast.Import):
        return {a.name for a in node.names if a.name in known}
    assert isinstance(node, ast.ImportFrom)
    if node.level:
        base = module.split(".") if is_package else module.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        prefix = ".".join([*base, *([node.module] if node.module else [])])
    else:
        prefix = node.module or ""
    out = set()
    for alias in node.names:
        if f"{prefix}.{alias.name}" in known:
            out.add(f"{prefix}.{alias.name}")
        elif prefix in known:
            out.add(prefix)
    return out


def import_graph(package: Path = PACKAGE) -> dict[str, set[str]]:
    """Each module of the package -> the package modules it imports, wherever in the file
    (top level, ``if TYPE_CHECKING:``, a function's body)."""
    files = module_files(package)
    known = set(files)
    graph = {}
    for module, (path, is_package) in files.items():
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                deps |= imported(module, is_package, node, known)
        graph[module] = deps - {module}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the graph as its modules in order, the first repeated at the end; None
    when there is none (depth-first, iterative, in sorted order: the same cycle each run)."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    for root in sorted(graph):
        if root in state:
            continue
        path, todo = [root], [iter(sorted(graph[root]))]
        state[root] = 1
        while todo:
            nxt = next(todo[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                todo.pop()
            elif state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            elif nxt not in state:
                state[nxt] = 1
                path.append(nxt)
                todo.append(iter(sorted(graph.get(nxt, ()))))
    return None


def test_the_walk_sees_every_kind_of_import(tmp_path):
    # a hidden cycle (under TYPE_CHECKING, through a function's import, relative and
    # absolute) is found and named; with one edge taken away there is none
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("from .c import C\n")
    (pkg / "a.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .b import B\n"
    )
    (pkg / "b.py").write_text("def f():\n    from pkg.sub import c\n")
    (pkg / "sub" / "c.py").write_text("from .. import a\nimport numpy\nC = 1\n")
    graph = import_graph(pkg)
    assert graph["pkg.a"] == {"pkg.b"} and graph["pkg.b"] == {"pkg.sub.c"}
    assert graph["pkg.sub.c"] == {"pkg.a"} and graph["pkg.sub"] == {"pkg.sub.c"}
    assert find_cycle(graph) == ["pkg.a", "pkg.b", "pkg.sub.c", "pkg.a"]
    graph["pkg.sub.c"] = set()
    assert find_cycle(graph) is None


def test_the_package_has_no_import_cycle():
    graph = import_graph()
    assert len(graph) > 100  # the walk found the package's modules
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_no_module_is_over_the_line_limit():
    long = {
        module: len(path.read_text().splitlines())
        for module, (path, _) in module_files().items()
        if module not in KNOWN_LONG
    }
    over = [f"{module} ({n} lines)" for module, n in sorted(long.items()) if n > MAX_LINES]
    assert not over, f"over {MAX_LINES} lines: " + ", ".join(over)
