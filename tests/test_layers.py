"""The package's import graph follows its layers: a module imports only its own layer or lower
ones, and no modules import each other in a cycle.

Every import counts, deferred ones inside functions included; only imports under ``if
TYPE_CHECKING:`` are left out (types only, no code runs: the front door of config names the
model's Ruleset as its return type).  Checks written in the table of kinds are not imports:
they are resolved by name, from the layer that owns them (``fuzzyengine/config/kinds.py``).
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "fuzzyengine"

LAYERS = [
    ["errors", "limits", "arrays", "atomic", "progress", "cluster"],
    ["config"],
    ["dsl"],
    ["model"],
    ["fuzzy"],
    ["semantics"],
    ["compiler"],
    ["inference"],
    ["expressions"],
    ["control"],
    ["learning"],
    ["world"],
    ["plants"],
    ["training"],
    ["runs"],
    ["plots"],
    ["interop"],
    ["reproduction"],
    ["sweeps"],
    ["commands"],
    ["cli"],
]
"""Lowest first: the pipeline parse -> validate -> model -> compile -> infer / learn -> select
-> simulate -> cli.  Names are the first part of a module's path inside the package."""

RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}


def _module(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module(path): path for path in sorted(PACKAGE.rglob("*.py"))}


def _type_checking_only(tree: ast.Module) -> set[int]:
    """Line numbers of the statements under ``if TYPE_CHECKING:``."""
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING",
                                                                   "typing.TYPE_CHECKING"):
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def imports(module: str) -> set[str]:
    """The package's modules that ``module`` imports (a name imported from a package that is a
    module of its own counts as that module)."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skipped = _type_checking_only(tree)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        if getattr(node, "lineno", 0) in skipped:
            continue
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name in MODULES)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[:len(package.split(".")) - node.level + 1] if node.level else []
            target = ".".join([*base, node.module] if node.module else base)
            if target not in MODULES:
                continue
            submodules = {f"{target}.{a.name}" for a in node.names} & MODULES.keys()
            found.update(submodules or {target})
            if len(submodules) < len(node.names):
                found.add(target)
    return found - {module}


def layer(module: str) -> str:
    return module.split(".")[1] if "." in module else "__init__"


def test_every_module_is_in_a_layer() -> None:
    unplaced = {layer(m) for m in MODULES} - RANK.keys() - {"__init__"}
    assert not unplaced, f"add these to LAYERS: {sorted(unplaced)}"


def test_no_module_imports_a_higher_layer() -> None:
    upward = sorted(f"{module} -> {target}" for module in MODULES if module != "fuzzyengine"
                    for target in imports(module)
                    if target != "fuzzyengine" and RANK[layer(target)] > RANK[layer(module)])
    assert not upward, "\n".join(upward)


def test_no_import_cycles() -> None:
    graph = {module: imports(module) for module in MODULES}
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for target in sorted(graph[node]):
            if state.get(target) == 1:
                cycles.append([*trail[trail.index(target):], target])
            elif target not in state:
                visit(target, [*trail, target])
        state[node] = 2

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert not cycles, "\n".join(" -> ".join(cycle) for cycle in cycles)


def test_the_checker_sees_deferred_imports() -> None:
    # commands import most of the engine inside their handlers, to start fast.
    assert "fuzzyengine.inference.explain" in imports("fuzzyengine.commands.inference_cmds")
