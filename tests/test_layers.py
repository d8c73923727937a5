"""kinkmap's modules import only downward: no import circles, counting the imports inside
functions (docs/design.md, "the layers").

Every ``kinkmap/**/*.py`` is parsed with :mod:`ast`; every import of a kinkmap module, at
the top of a module or inside a function, is an edge of the module graph: relative imports
resolved, ``from . import x`` read as an import of the module ``x`` where ``x`` is a
submodule, and importing ``a.b.c`` counted as importing the package ``a.b`` too (its
``__init__`` runs first), except a module's own packages (they are already importing). A
strongly connected component of more than one module is a circle. The root package's
``__init__`` loads the public API by name (PEP 562), not by import statements: it is at
the top, above everything.
"""

from __future__ import annotations

import ast
import pathlib

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "kinkmap"

def _modules(package: pathlib.Path) -> dict[str, tuple[pathlib.Path, bool]]:
    """{dotted name: (file, whether it is a package's __init__)}."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_package)
    return out


def _resolve(module: str | None, level: int, importer: str, is_package: bool) -> str:
    """The absolute name of ``from <level dots><module> import ...`` in `importer`."""
    if level == 0:
        return module or ""
    base = importer.split(".") if is_package else importer.split(".")[:-1]
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def import_graph(package: pathlib.Path = PACKAGE) -> dict[str, set[str]]:
    """{module: the kinkmap modules it imports anywhere in its code}."""
    modules = _modules(package)
    root = package.name

    def known(name):                 # the module itself, or the package that holds it
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name

    graph = {m: set() for m in modules}
    for importer, (path, is_package) in modules.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(node.module, node.level, importer, is_package)
                subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in modules]
                # `from . import x` of a submodule x imports x; any other name, the base
                targets = subs if len(subs) == len(node.names) else [base, *subs]
            for target in targets:
                target = known(target)
                if not target or target.split(".")[0] != root:
                    continue
                # its packages' __init__ run first, unless they are the importer's own
                parts = target.split(".")
                for i in range(2, len(parts) + 1):
                    name = ".".join(parts[:i])
                    if name in modules and name != importer and \
                            not importer.startswith(name + "."):
                        graph[importer].add(name)
    return graph


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


def test_no_import_circles():
    graph = import_graph()
    assert len(graph) > 20 and "kinkmap.sweep" in graph["kinkmap.budget"]   # it reads
    circles = import_circles(graph)
    text = "; ".join(" <-> ".join(c) for c in circles)
    assert not circles, f"import circles among kinkmap's modules: {text}"


def test_the_checker_finds_a_function_local_circle(tmp_path):
    package = tmp_path / "kinkmap"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "low.py").write_text("def f():\n    from .high import g\n")
    (package / "high.py").write_text("from . import low\n")
    (package / "sub" / "__init__.py").write_text("from .a import x\n")
    (package / "sub" / "a.py").write_text("from .. import top\nx = 1\n")
    (package / "top.py").write_text("from .sub.b import y\n")
    (package / "sub" / "b.py").write_text("y = 2\n")
    assert import_circles(import_graph(package)) == [
        ["kinkmap.high", "kinkmap.low"],
        ["kinkmap.sub", "kinkmap.sub.a", "kinkmap.top"]]


# -- docs/design.md stays true to the tree ---------------------------------------------------

DESIGN = PACKAGE.parent / "docs" / "design.md"


def _design_paths() -> set[str]:
    """Every package path docs/design.md names in backticks (``io/keys.py``, ``salt/``,
    ``sweep.py``), relative to kinkmap/."""
    import re

    text = DESIGN.read_text(encoding="utf-8")
    names = set()
    for quoted in re.findall(r"`([^`\s]+)`", text):
        for part in re.split(r"[ ,()]", quoted):
            if re.fullmatch(r"(_?[a-z_]+/)*_?[a-z_0-9]+\.py|(_?[a-z_]+/)+", part):
                names.add(part)
    return names


def _resolves(name: str) -> bool:
    if name.startswith(("tests/", "benchmarks/", "docs/", "data/", "results/")):
        return (PACKAGE.parent / name).exists() or (PACKAGE / name).exists()
    if (PACKAGE / name).exists():
        return True
    # a file named without its folder: it must exist in exactly one package folder
    return len(list(PACKAGE.rglob(name))) == 1


def test_design_names_only_modules_that_exist():
    missing = sorted(n for n in _design_paths() if not _resolves(n))
    assert not missing, f"docs/design.md names what is not in the tree: {missing}"


def test_design_names_every_module():
    named = _design_paths()
    text = DESIGN.read_text(encoding="utf-8")
    unnamed = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).as_posix()
        if path.name in ("__init__.py", "_version.py") and rel.count("/") == 0:
            continue
        folder = rel.rsplit("/", 1)[0] + "/" if "/" in rel else None
        if rel in named or path.name in named:
            continue
        if path.name == "__init__.py" and folder in named:
            continue
        if folder == "_kernels/" and f"_kernels/{path.name}" in text:
            continue
        unnamed.append(rel)
    assert not unnamed, f"modules docs/design.md does not place: {unnamed}"
