"""The import graph: no cycle in the package, the layers of docs/architecture.md hold, and an
import inside a function says why in a ``# lazy:`` comment (docs/architecture.md, "Import
layers"). Every import statement counts, those inside functions included."""

from __future__ import annotations

import ast
import functools
import re
from pathlib import Path

ROOT = Path(__file__).parents[1]
PACKAGE = ROOT / "powdercompact"


def module_name(path: Path) -> str:
    name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
    return name.removesuffix(".__init__")


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")}


@functools.cache
def imports(path: Path) -> list[tuple[str, int, bool]]:
    """(imported powdercompact module, line, inside a function) of each import in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here = module_name(path)
    package = here if path.name == "__init__.py" else here.rpartition(".")[0]
    inner = {id(n) for f in ast.walk(tree) if isinstance(f, ast.FunctionDef | ast.AsyncFunctionDef)
             for n in ast.walk(f)}
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*parts, base] if base else parts)
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base
                       for a in node.names]
        else:
            continue
        for t in targets:
            while t not in MODULES and "." in t:
                t = t.rpartition(".")[0]
            if t in MODULES and t != here:
                found.append((t, node.lineno, id(node) in inner))
    return found


def graph() -> dict[str, set[str]]:
    """Module -> the modules it imports; the package root's lazy shortcuts and a package's
    imports of its own submodules (re-exports) are no dependency."""
    edges = {}
    for name, path in MODULES.items():
        if name == "powdercompact":
            edges[name] = set()
            continue
        edges[name] = {t for t, _, _ in imports(path) if not t.startswith(name + ".")}
    return edges


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan 1972)."""
    index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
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
                found.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def layers() -> dict[str, int]:
    """Package or module (a top-level one, or a submodule named with its package) -> its
    layer, from docs/architecture.md's table."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    table = text.split("<!-- layers: begin -->")[1].split("<!-- layers: end -->")[0]
    out = {"powdercompact": 0}
    for layer, names in re.findall(r"^\| (\d+) \| (.*) \|$", table, flags=re.M):
        for name in re.findall(r"`([a-z_][a-z0-9_.]*)`", names):
            out[f"powdercompact.{name}"] = int(layer)
    return out


def layer_of(module: str, table: dict[str, int]) -> int:
    """The layer of the longest name in ``table`` that ``module`` is or lies inside."""
    parts = module.split(".")
    for n in range(len(parts), 1, -1):
        if ".".join(parts[:n]) in table:
            return table[".".join(parts[:n])]
    raise AssertionError(f"{'.'.join(parts[:2])} is in no layer of docs/architecture.md")


def test_the_package_has_no_import_cycle():
    assert cycles(graph()) == []


def test_the_cycle_check_finds_a_cycle():
    """The check itself: a two-module loop and a three-module loop are found, a chain is not."""
    assert cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}}) == [["a", "b"]]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_every_import_respects_the_layers_of_docs_architecture():
    table = layers()
    wrong = []
    for name, path in sorted(MODULES.items()):
        if name == "powdercompact":
            continue
        mine = layer_of(name, table)
        for target, line, _ in imports(path):
            if target != "powdercompact" and layer_of(target, table) > mine:
                wrong.append(f"{path.relative_to(ROOT)}:{line} (layer {mine}) imports {target} "
                             f"(layer {layer_of(target, table)})")
    assert wrong == []
    assert layer_of("powdercompact.solver.newton", table) < layer_of("powdercompact.runner",
                                                                      table)
    assert layer_of("powdercompact.studies.sweeps", table) < layer_of("powdercompact.paper",
                                                                       table)


def explained(lines: list[str], lineno: int) -> bool:
    """A ``# lazy:`` comment on the import's line or above it in its block of imports."""
    i = lineno - 1
    while i >= 0:
        text = lines[i].strip()
        if re.search(r"#.*\blazy\b", text):
            return True
        if i < lineno - 1 and not (text == "" or text.startswith(("from ", "import ", "#",
                                                                  "matplotlib.use("))):
            return False
        i -= 1
    return False


def test_an_import_inside_a_function_says_why():
    unexplained = []
    for path in sorted(PACKAGE.rglob("*.py")):
        lines = path.read_text(encoding="utf-8").splitlines()
        tree = ast.parse("\n".join(lines))
        for f in ast.walk(tree):
            if not isinstance(f, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            for node in ast.walk(f):
                if isinstance(node, ast.Import | ast.ImportFrom) and not explained(lines,
                                                                                    node.lineno):
                    unexplained.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert unexplained == []
