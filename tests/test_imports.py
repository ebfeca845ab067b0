"""arkit's modules import each other without circles, lazy imports included (issue 12).

Every module under arkit/ is parsed with ``ast``; every import statement counts, at the top
of the module or inside a function (a lazy import), and so do ``importlib.import_module``
calls and the deprecation shims' ``moved(old, "new.module", ...)`` with literal names.
``from package import name`` is an edge to the submodule ``package.name`` when there is one,
else to the package's ``__init__``. The implicit import of a parent package (Python runs
``arkit/kalman/__init__.py`` before ``arkit/kalman/filter.py``) is not an edge: it is the
package's own choice what its ``__init__`` exposes.

The layers are those of docs/architecture.md: a module may import only from its own layer
or below.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "arkit"

#: docs/architecture.md: the layer of each top-level part of arkit (lower imports nothing higher)
LAYERS = {
    "errors": 1, "_validate": 1, "_wrap": 1, "_moved": 1, "_files": 1, "_index": 1, "_index": 1,
    "io": 2, "datasets": 2,
    "statespace": 3,
    "ar": 4, "var": 4,
    "kalman": 5, "forecast": 5, "smoother": 5,
    "gaps": 6, "gaps_var": 6, "plot": 6,
    "evaluate": 7, "tracking": 7,
    "batch": 8,
    "cli": 9, "__main__": 9,
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _is_package(name: str, modules: dict[str, Path]) -> bool:
    return modules[name].name == "__init__.py"


def _resolve(name: str, level: int, here: str, modules: dict[str, Path]) -> str | None:
    if level == 0:
        return name if name == "arkit" or name.startswith("arkit.") else None
    base = here.split(".") if _is_package(here, modules) else here.split(".")[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def _target(name: str, modules: dict[str, Path]) -> str | None:
    """The module an import of ``name`` runs: itself, else its longest existing prefix."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _literal(node) -> str | None:
    return node.value if isinstance(node, ast.Constant) and isinstance(node.value, str) else None


def imports_of(here: str, modules: dict[str, Path]) -> set[str]:
    """Every arkit module that module ``here`` imports, anywhere in its body."""
    tree = ast.parse(modules[here].read_text(encoding="utf-8"))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if (t := _target(alias.name, modules)) and alias.name.startswith("arkit"):
                    found.add(t)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(node.module or "", node.level, here, modules)
            if base is None:
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in modules else _target(base, modules))
        elif isinstance(node, ast.Call):
            fn = node.func
            fname = fn.attr if isinstance(fn, ast.Attribute) else fn.id if isinstance(fn, ast.Name) else None
            args = [_literal(a) for a in node.args]
            if fname == "import_module" and args and args[0]:
                relative = args[0].startswith(".")
                name = (_resolve(args[0].lstrip("."), len(args[0]) - len(args[0].lstrip(".")), here, modules)
                        if relative else args[0])
                if name and (t := _target(name, modules)):
                    found.add(t)
            elif fname == "moved" and len(args) > 1 and args[1] and (t := _target(args[1], modules)):
                found.add(t)
    found.discard(here)
    found.discard(None)
    return found


def import_graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: imports_of(name, modules) for name in modules}


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.get(parts[1]) if len(parts) > 1 else None


def test_the_parser_sees_lazy_and_relative_imports(tmp_path):
    # a circle that only a lazy import closes, in a throwaway package: the parser must find it
    pkg = tmp_path / "arkit"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .sub import b\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("def f():\n    from .. import a\n    return a\n")
    (pkg / "c.py").write_text("import importlib\n\ndef g():\n    return importlib.import_module('.a', __name__)\n")
    modules = {}
    for path in sorted(pkg.rglob("*.py")):
        parts = list(path.relative_to(tmp_path).with_suffix("").parts)
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {name: imports_of(name, modules) for name in modules}
    assert graph["arkit.a"] == {"arkit.sub.b"}
    assert graph["arkit.sub.b"] == {"arkit.a"}
    assert graph["arkit.c"] == {"arkit.a"}
    assert circles(graph) == [["arkit.a", "arkit.sub.b"]]


def test_no_import_circle_among_arkit_modules():
    found = circles(import_graph())
    assert not found, "import circles (lazy imports included): " + "; ".join(" <-> ".join(c) for c in found)


def test_every_top_level_part_has_a_layer():
    unknown = sorted({m.split(".")[1] for m in _modules() if m != "arkit"} - set(LAYERS))
    assert not unknown, f"add these parts of arkit to LAYERS and docs/architecture.md: {unknown}"


@pytest.mark.parametrize("module", sorted(_modules()))
def test_imports_point_down(module):
    here = _layer(module)
    if here is None:
        pytest.skip("arkit/__init__.py exposes every layer")
    graph = imports_of(module, _modules())
    up = sorted(t for t in graph if (_layer(t) or 0) > here)
    assert not up, f"{module} (layer {here}) imports from a higher layer: {up}"
