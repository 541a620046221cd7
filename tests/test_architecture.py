"""The layers import one way, no module imports itself round a cycle, modules stay small.

docs/architecture.md describes the layers. Every ``import`` of every module of
``romkit/`` counts: module level, inside functions, and inside ``if TYPE_CHECKING:``
blocks (a type-only import still ties the lower layer to the higher one's names);
so do the submodules a package ``__init__`` exports lazily (its ``_WHERE`` table).
The only exemption: the deprecated old homes of moved names (`romkit._moved` and the
``_MOVED`` tables), which point up the layers by design for one release.
"""

from __future__ import annotations

import ast
import importlib
import warnings
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "romkit"

#: The layers, lowest first; a module may import its own layer and those before it.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("base", ("romkit", "romkit._lazy", "romkit._moved", "romkit.dofs", "romkit.errors")),
    ("io", ("romkit.io",)),
    ("skeleton", ("romkit.skeleton",)),
    ("arm", ("romkit.arm",)),
    ("posture", ("romkit.posture",)),
    ("synth", ("romkit.synth", "romkit.examples")),
    ("rom", ("romkit.rom",)),
    ("grasp", ("romkit.grasp",)),
    ("scene", ("romkit.scene",)),
    ("viz", ("romkit.viz",)),
    (
        "cli",
        (
            "romkit.cli",
            "romkit.cli_args",
            "romkit.cli_commands",
            "romkit.cli_logging",
            "romkit.clidoc",
            "romkit.__main__",
        ),
    ),
)

#: Modules with a ``_MOVED`` table: names that moved out, resolved lazily with a
#: DeprecationWarning (the only imports allowed to point up the layers).
MOVED_NAME_HOMES = ("romkit.grasp", "romkit.arm.take")

#: Largest module, lines.
MAX_LINES = 400
#: Modules still over `MAX_LINES`, with their size when listed: this list may only
#: shrink (a module on it may not grow). Empty: every module is within the limit.
OVER_LIMIT: dict[str, int] = {}


def module_name(path: Path, root: Path = PACKAGE) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def library_modules(root: Path = PACKAGE) -> dict[str, Path]:
    return {module_name(p, root): p for p in sorted(root.rglob("*.py"))}


def imports_of(source: str, name: str, is_package: bool, known: set[str]) -> set[str]:
    """Every romkit module that the module `name` (source `source`) imports.

    Imports anywhere in the file count (functions, ``TYPE_CHECKING`` blocks), and the
    keys of a package's lazy-export table ``_WHERE``. ``from pkg import sub`` counts
    as importing ``pkg.sub`` when that is a module in `known`.
    """
    tree = ast.parse(source)
    package = name if is_package else name.rpartition(".")[0]
    out: set[str] = set()

    def add(target: str) -> None:
        if target == "romkit" or target.startswith("romkit."):
            out.add(target)

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join([*base, *([node.module] if node.module else [])])
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                add(sub if sub in known else target)
        elif (
            is_package
            and isinstance(node, ast.Assign)
            and any(isinstance(t, ast.Name) and t.id == "_WHERE" for t in node.targets)
            and isinstance(node.value, ast.Dict)
        ):
            for key in node.value.keys:
                if isinstance(key, ast.Constant) and isinstance(key.value, str):
                    add(key.value if key.value.startswith("romkit.") else f"{name}.{key.value}")
    out.discard(name)
    return out


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    mods = library_modules(root)
    known = set(mods)
    return {
        m: imports_of(p.read_text(encoding="utf-8"), m, p.name == "__init__.py", known)
        for m, p in mods.items()
    }


def layer_of(module: str) -> int:
    """Index in `LAYERS` of the longest prefix naming `module`'s layer."""
    best, best_len = -1, -1
    for i, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best_len:
                best, best_len = i, len(prefix)
    if best < 0:
        raise LookupError(f"{module} is in no layer of LAYERS (tests/test_architecture.py)")
    return best


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """``"a imports b"`` for each import of a higher layer."""
    bad = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            if layer_of(target) > layer_of(module):
                bad.append(
                    f"{module} ({LAYERS[layer_of(module)][0]}) imports {target} "
                    f"({LAYERS[layer_of(target)][0]})"
                )
    return bad


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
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


# ------------------------------------------------------------------ the checks


def test_every_module_is_in_a_layer():
    for module in library_modules():
        layer_of(module)


def test_layers_import_one_way():
    assert layer_violations(import_graph()) == []


def test_no_import_cycles():
    assert find_cycles(import_graph()) == []


def test_no_module_over_the_line_limit():
    sizes = {
        m: len(p.read_text(encoding="utf-8").splitlines()) for m, p in library_modules().items()
    }
    over = {m: n for m, n in sizes.items() if n > MAX_LINES and m not in OVER_LIMIT}
    assert over == {}
    grown = {m: (sizes.get(m), n) for m, n in OVER_LIMIT.items() if sizes.get(m, 0) > n}
    assert grown == {}


def test_no_library_module_uses_an_old_home():
    from romkit._moved import MOVED_MODULES

    graph = import_graph()
    users = {m: sorted(t & set(MOVED_MODULES)) for m, t in graph.items() if t & set(MOVED_MODULES)}
    assert users == {}
    for old, new in MOVED_MODULES.items():
        assert old not in graph, f"{old} is still a file"
        assert new in graph, f"{new} (new home of {old}) is not a module"
    # names that moved out of a module still on disk
    moved_names = {home: importlib.import_module(home)._MOVED for home in MOVED_NAME_HOMES}
    bad = []
    for module, path in library_modules().items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module in moved_names:
                bad += [
                    f"{module}: {node.module}.{a.name}"
                    for a in node.names
                    if a.name in moved_names[node.module]
                ]
    assert bad == []


def test_old_homes_still_provide_their_names_and_warn():
    from romkit._moved import MOVED_MODULES

    for old, new in MOVED_MODULES.items():
        new_mod = importlib.import_module(new)
        old_mod = importlib.import_module(old)
        for name in new_mod.__all__:
            with pytest.warns(DeprecationWarning, match=rf"{old}\.{name} moved to {new}\."):
                value = getattr(old_mod, name)
            assert value is getattr(new_mod, name)
    for home in MOVED_NAME_HOMES:
        mod = importlib.import_module(home)
        for name, new in mod._MOVED.items():
            with pytest.warns(DeprecationWarning, match=rf"{home}\.{name} moved to {new}\."):
                value = getattr(mod, name)
            assert value is getattr(importlib.import_module(new), name)
    # the usual spelling works too
    with pytest.warns(DeprecationWarning, match="romkit.posture.swivel.search_swivel"):
        from romkit.grasp.solver import search_swivel
    from romkit.posture.swivel import search_swivel as new_search

    assert search_swivel is new_search
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.import_module("romkit.grasp.solver")  # importing alone does not warn


def test_old_home_has_no_attribute_the_new_home_lacks():
    with pytest.raises(AttributeError):
        importlib.import_module("romkit.grasp.solver").no_such_name  # noqa: B018


# ------------------------------------------------------ the checks can fail


def test_checker_sees_every_kind_of_import():
    source = """
from __future__ import annotations
from typing import TYPE_CHECKING
import romkit.io.bvh
from romkit.io import motion
from . import costs
if TYPE_CHECKING:
    from romkit.rom.model import RomModel
def f():
    from romkit.scene.model import Scene
    import numpy
"""
    known = {"romkit.io.motion", "romkit.arm.costs"}
    got = imports_of(source, "romkit.arm.x", False, known)
    assert got == {
        "romkit.io.bvh",
        "romkit.io.motion",
        "romkit.arm.costs",
        "romkit.rom.model",
        "romkit.scene.model",
    }
    init = '_WHERE = {"model": ("A",), "romkit.arm.joint_limits": ("B",)}\n'
    assert imports_of(init, "romkit.rom", True, set()) == {
        "romkit.rom.model",
        "romkit.arm.joint_limits",
    }


def test_checker_fails_on_a_synthetic_violation_and_cycle():
    graph = {
        "romkit.arm.costs": {"romkit.rom.model", "romkit.io.motion"},
        "romkit.rom.model": {"romkit.arm.costs"},
        "romkit.io.motion": set(),
    }
    assert layer_violations(graph) == ["romkit.arm.costs (arm) imports romkit.rom.model (rom)"]
    assert find_cycles(graph) == [["romkit.arm.costs", "romkit.rom.model"]]
    assert find_cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []
    with pytest.raises(LookupError, match="romkit_extra"):
        layer_of("romkit_extra.thing")
