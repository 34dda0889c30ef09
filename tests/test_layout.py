"""The package's shape: no sys.path edits, no import cycle (lazy imports included), modules and sub-packages small."""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "arctic_core"
SOURCE_DIRS = ("arctic_core", "ui", "pages", "benchmarks", "tests", "scripts")


def _py_files() -> list[Path]:
    files = [ROOT / "app.py"]
    for d in SOURCE_DIRS:
        files += sorted((ROOT / d).rglob("*.py"))
    return [f for f in files if f.is_file()]


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in PKG.rglob("*.py")}


def _imports(path: Path, mods: dict[str, Path]) -> set[str]:
    """Every arctic_core module ``path`` imports, at module level or inside functions."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            # ``from pkg import sub`` depends on the submodule; ``from pkg import name`` on pkg itself
            subs = [f"{node.module}.{a.name}" for a in node.names]
            names = [m for m in subs if m in mods] or [node.module]
            if len(names) < len(subs):
                names.append(node.module)
        for name in names:
            if name in mods and name != "arctic_core":
                out.add(name)
    return out


def test_no_sys_path_edits() -> None:
    pattern = re.compile(r"sys\.path\s*(\.\s*(insert|append|extend)|\[.*\]\s*=|\s*\+=|\s*=)")
    offenders = [str(p.relative_to(ROOT)) for p in _py_files() if pattern.search(p.read_text())]
    assert not offenders, f"sys.path is edited in {offenders}"


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles_lazy_imports_included() -> None:
    mods = _modules()
    graph = {name: _imports(path, mods) - {name} for name, path in mods.items()}
    assert not _cycles(graph)


def test_cycle_finder_finds_a_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_module_and_subpackage_sizes() -> None:
    sizes = {p: len(p.read_text().splitlines()) for p in PKG.rglob("*.py")}
    big = {str(p.relative_to(ROOT)): n for p, n in sizes.items() if n > 600}
    assert not big, f"modules over 600 lines: {big}"
    total = sum(sizes.values())
    for sub in (d for d in PKG.iterdir() if d.is_dir() and (d / "__init__.py").is_file()):
        share = sum(n for p, n in sizes.items() if sub in p.parents) / total
        assert share <= 0.30, f"{sub.name}/ holds {share:.0%} of the library's lines (limit 30 %)"


def test_every_module_says_what_it_owns() -> None:
    missing = [str(p.relative_to(ROOT)) for p in PKG.rglob("*.py") if not ast.get_docstring(ast.parse(p.read_text()))]
    assert not missing, f"modules without a docstring: {missing}"
