"""The package's shape, read from its own import statements (../shared/DESIGN.md, "Who may
import whom"): every import of a workbench module points down the layers, no two modules import
each other in a circle, and the workbench's own modules are imported at module top (function
level only for the heavy optional third-party modules)."""

import ast
import functools
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "workbench"

#: top to bottom; an import may point only to a lower layer, or within its own package. The
#: utilities may import each other (no circle).
LAYERS = (
    ("cli",),
    ("commands",),
    ("pipeline",),
    ("stages", "synthetic"),
    ("report",),
    ("uncertainty",),
    ("validation",),
    ("tire", "coupon"),
    ("fe",),
    ("materials", "dic", "metrics"),
    ("catalogue",),
    ("io",),
    ("records", "units", "errors", "cache", "parallel", "tomlfile", "textfile", "__init__"),
)
UTILITIES = LAYERS[-1]
#: third-party modules heavy enough to import only where used (seconds, or memory, or a GUI stack)
HEAVY = {"matplotlib", "sfepy", "cv2", "SALib", "dask", "distributed", "pypardiso", "numba"}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


@functools.lru_cache(maxsize=None)
def imports(name: str):
    """(imported module, line, inside a function) of every import statement in module ``name``;
    ``from X import y`` names the module X.y when that is a module."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(), str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import):
                out.extend((a.name, child.lineno, in_function) for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")[: len(package.split(".")) - child.level + 1]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module
                for a in child.names:
                    full = f"{target}.{a.name}"
                    out.append((full if full in MODULES else target, child.lineno, in_function))
            visit(child, inner)

    visit(tree, False)
    return tuple(out)


def top(name: str) -> str:
    parts = name.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def layer(name: str) -> int:
    t = top(name)
    found = [i for i, group in enumerate(LAYERS) if t in group]
    assert found, f"{name}: package '{t}' has no place in LAYERS (add it, and to DESIGN.md)"
    return found[0]


@functools.lru_cache(maxsize=1)
def own_edges():
    return [(m, t, line, f) for m in MODULES for t, line, f in imports(m) if t.split(".")[0] == "workbench"]


def test_every_import_of_the_workbench_points_down():
    up = []
    for m, t, line, _ in own_edges():
        if top(m) == top(t) or (top(m) in UTILITIES and top(t) in UTILITIES):
            continue
        if layer(t) <= layer(m):
            up.append(f"{MODULES[m].relative_to(PACKAGE.parent)}:{line}: {m} imports {t}")
    assert not up, "imports that point up or sideways:\n" + "\n".join(up)


def test_no_import_circles():
    graph = {m: set() for m in MODULES}
    for m, t, _, _ in own_edges():
        if t in MODULES and t != m:
            graph[m].add(t)
    index, low, stack, on, circles = {}, {}, [], set(), []

    def strongly_connected(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                strongly_connected(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                circles.append(sorted(group))

    for v in graph:
        if v not in index:
            strongly_connected(v)
    # a package's __init__ importing its own submodules is its curated face, not a circle
    circles = [c for c in circles if not all(c[0].startswith(m.rpartition(".")[0]) for m in c)]
    assert not circles, f"import circles: {circles}"


def test_own_and_light_modules_are_imported_at_module_top():
    late = [f"{MODULES[m].relative_to(PACKAGE.parent)}:{line}: {t}"
            for m in MODULES for t, line, in_function in imports(m)
            if in_function and t.split(".")[0] not in HEAVY]
    assert not late, "imports inside functions (only heavy optional modules may be):\n" + "\n".join(late)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_over_500_lines(name):
    n = len(MODULES[name].read_text().splitlines())
    assert n <= 500, f"{MODULES[name].relative_to(PACKAGE.parent)} has {n} lines"


def test_each_late_import_says_why():
    """A heavy module imported inside a function carries its reason in a comment (on its line,
    the line above, or the first of a run of such imports of the same library a few lines up)."""
    silent = []
    for m, path in MODULES.items():
        lines = path.read_text().splitlines()
        said: dict[str, int] = {}
        for t, line, in_function in imports(m):
            lib = t.split(".")[0]
            if not in_function or lib not in HEAVY:
                continue
            text, above = lines[line - 1], lines[line - 2] if line > 1 else ""
            if "#" in text or above.strip().startswith("#"):
                said[lib] = line
            elif not (lib in said and line - said[lib] <= 4):
                silent.append(f"{path.relative_to(PACKAGE.parent)}:{line}: {t}")
    assert not silent, "heavy imports inside functions without a reason:\n" + "\n".join(silent)
