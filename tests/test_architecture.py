"""The import contract of the package layout, checked on the source with :mod:`ast`.

Layers, highest first: commands (and ``cli``) > pipeline > learn > features > datasets >
rig | signal > dynamics > ground floor (errors, units, _io, _checks, _optional, plots and the
package root, which holds only ``__version__`` and a lazy map of strings). Every import of an
rvfault module, at module level or inside a function, must go to the same or a lower layer; rig
and signal never import each other; nothing below datasets imports pandas, pyarrow or
scikit-learn; and the graph of imports between rvfault modules has no cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "rvfault"

GROUND = ("errors", "units", "_io", "_checks", "_optional", "plots")
#: layer rank of each top-level part of a module name (``rvfault.<part>...``)
RANK = {**{g: 0 for g in GROUND}, "": 0, "dynamics": 1, "rig": 2, "signal": 2, "datasets": 3,
        "features": 4, "learn": 5, "pipeline": 6, "commands": 7, "cli": 7, "__main__": 7}
NO_DATAFRAMES = {"pandas", "pyarrow", "sklearn"}


def module_name(path: Path) -> str:
    parts = ("rvfault",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def layer_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


SOURCES = sorted(PACKAGE.rglob("*.py"))
MODULES = {module_name(p): p for p in SOURCES}


def imports(path: Path):
    """(line, imported name) of every import in ``path``: rvfault modules resolved to the module
    file they load (``from pkg import mod`` -> ``pkg.mod``), others by their top-level name."""
    name = module_name(path)
    package = name if is_package(path) else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for a in node.names:
                sub = f"{target}.{a.name}"
                yield node.lineno, sub if sub in MODULES else target


def internal_edges():
    """(importer, line, imported rvfault module) for every import of an rvfault module."""
    for module, path in MODULES.items():
        for line, target in imports(path):
            if target == "rvfault" or target.startswith("rvfault."):
                while target not in MODULES:           # an attribute import: its module
                    target = target.rpartition(".")[0]
                yield module, line, target


def where(module: str, line: int) -> str:
    return f"{MODULES[module].relative_to(PACKAGE.parent)}:{line}"


def test_every_module_has_a_layer():
    unknown = [str(p.relative_to(PACKAGE.parent)) for m, p in MODULES.items()
               if layer_of(m) not in RANK]
    assert not unknown, f"modules outside every layer (add them to a subpackage): {unknown}"


def test_the_package_root_imports_no_rvfault_module():
    # the root counts as ground floor (``from rvfault import __version__`` from any layer), so
    # it must not import anything above: its public names are resolved lazily from strings
    bad = [where("rvfault", line) for m, line, t in internal_edges() if m == "rvfault"]
    assert not bad, f"rvfault/__init__.py imports rvfault modules: {bad}"


def test_imports_run_downwards_only():
    bad = []
    for module, line, target in internal_edges():
        a, b = layer_of(module), layer_of(target)
        if RANK[b] > RANK[a]:
            bad.append(f"{where(module, line)}: {module} ({a or 'root'}) imports {target} "
                       f"({b}), a higher layer")
        elif {a, b} == {"rig", "signal"}:
            bad.append(f"{where(module, line)}: {module} imports {target}: rig and signal "
                       "must not import each other")
    assert not bad, "\n".join(bad)


def test_no_dataframe_libraries_below_datasets():
    bad = []
    for module, path in MODULES.items():
        if RANK[layer_of(module)] >= RANK["datasets"]:
            continue
        for line, target in imports(path):
            if target.split(".")[0] in NO_DATAFRAMES:
                bad.append(f"{where(module, line)}: {module} imports {target}")
    assert not bad, "pandas/pyarrow/sklearn below datasets/:\n" + "\n".join(bad)


def find_cycle(graph: dict):
    """One cycle of ``graph`` (node -> set of nodes) as a list of nodes, or None."""
    WHITE, GREY, BLACK = 0, 1, 2
    colour = dict.fromkeys(graph, WHITE)
    stack = []

    def visit(n):
        colour[n] = GREY
        stack.append(n)
        for m in sorted(graph[n]):
            if colour[m] == GREY:
                return stack[stack.index(m):] + [m]
            if colour[m] == WHITE:
                found = visit(m)
                if found:
                    return found
        stack.pop()
        colour[n] = BLACK
        return None

    for n in sorted(graph):
        if colour[n] == WHITE:
            found = visit(n)
            if found:
                return found
    return None


def test_no_import_cycles():
    graph = {m: set() for m in MODULES}
    lines = {}
    for module, line, target in internal_edges():
        if target != module:
            graph[module].add(target)
            lines.setdefault((module, target), line)
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(
        f"{a} ({where(a, lines[(a, b)])})" for a, b in zip(cycle, cycle[1:])) + f" -> {cycle[-1]}"


@pytest.mark.parametrize("graph, expected", [
    ({"a": {"b"}, "b": {"c"}, "c": set()}, None),
    ({"a": {"b"}, "b": {"c"}, "c": {"a"}}, ["a", "b", "c", "a"]),
])
def test_the_cycle_finder_finds_cycles(graph, expected):
    # the contract is only as good as the detector: a three-module ring must be reported
    assert find_cycle(graph) == expected


def test_the_import_scanner_sees_function_level_and_relative_imports():
    # rig/record.py imports the solver inside a function, relatively (``..dynamics``): the
    # contract is only as good as the scanner, so it must see such an import
    record = {t for m, _, t in internal_edges() if m == "rvfault.rig.record"}
    assert "rvfault.dynamics.linear.solver" in record
    # and a module-level relative import two levels up (``from .._io import ...``)
    generation = {t for m, _, t in internal_edges() if m == "rvfault.datasets.generation"}
    assert "rvfault._io" in generation


# -- the wings of the dynamics layer ---------------------------------------------------------

#: rank of each wing of ``rvfault.dynamics`` (``presets`` is a module at the wing's root; the
#: root ``__init__`` only maps strings, like the package root)
WING_RANK = {"": 0, "parts": 0, "stiffness": 1, "defects": 2, "assembly": 3, "linear": 4,
             "contact": 4, "drive": 5, "presets": 6, "checks": 7}


def wing_of(module: str) -> str:
    parts = module.split(".")
    return parts[2] if len(parts) > 2 else ""


DYNAMICS = {m for m in MODULES if layer_of(m) == "dynamics"}


def test_every_dynamics_module_is_in_a_wing():
    loose = [m for m in DYNAMICS if wing_of(m) not in WING_RANK]
    assert not loose, f"dynamics modules outside every wing: {loose}"
    # a wing is a subpackage with a docstring naming what each of its modules does
    for wing in WING_RANK:
        init = PACKAGE / "dynamics" / wing / "__init__.py"
        if wing in ("", "presets"):
            continue
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8")))
        assert doc, f"{init} has no docstring"
        for mod in sorted(p.stem for p in init.parent.glob("*.py") if p.stem != "__init__"):
            assert f"``{mod}``" in doc, f"{init}: the docstring does not name ``{mod}``"


def wing_violations(edges):
    """The (importer, line, imported) edges inside rvfault.dynamics that break the wing order."""
    bad = []
    for module, line, target in edges:
        if module not in DYNAMICS or target not in DYNAMICS:
            continue
        a, b = wing_of(module), wing_of(target)
        if a == "" and module == "rvfault.dynamics":
            bad.append(f"{where(module, line)}: the dynamics root imports {target}")
        elif WING_RANK[b] > WING_RANK[a]:
            bad.append(f"{where(module, line)}: {module} ({a}) imports {target} ({b}), a higher "
                       "wing")
        elif {a, b} == {"linear", "contact"}:
            bad.append(f"{where(module, line)}: {module} imports {target}: the linear and the "
                       "contact model must not import each other")
    return bad


def test_dynamics_wings_import_downwards_only():
    bad = wing_violations(internal_edges())
    assert not bad, "\n".join(bad)


def test_the_wing_contract_sees_a_violation():
    # the contract is only as good as its checker: the old layout had the contact solver import
    # the presets (a wing above it), and linear and contact importing each other is refused
    fake = [("rvfault.dynamics.contact.solver", 1, "rvfault.dynamics.presets"),
            ("rvfault.dynamics.linear.solver", 1, "rvfault.dynamics.contact.model"),
            ("rvfault.dynamics.contact.model", 1, "rvfault.dynamics.assembly.matrices")]
    bad = wing_violations(fake)
    assert len(bad) == 2 and "higher wing" in bad[0] and "must not import" in bad[1]
