"""The package's layers: systems/ never imports the application layer, no
function-level imports, no import cycles between modules."""

import ast
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _modules():
    """{module name: path} of every module of drake_wmr (systems/ included)."""
    found = {}
    for folder, prefix in (
        ("drake_wmr", "drake_wmr"),
        ("systems", "drake_wmr.systems"),
    ):
        base = os.path.join(ROOT, folder)
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames[:] = [d for d in dirnames if d not in ("systems", "urdf")]
            for filename in filenames:
                if filename.endswith(".py"):
                    rel = os.path.relpath(os.path.join(dirpath, filename), base)
                    parts = rel[:-3].split(os.sep)
                    if parts[-1] == "__init__":
                        parts = parts[:-1]
                    found[".".join([prefix, *parts])] = os.path.join(dirpath, filename)
    return found


MODULES = _modules()


def _imports(path):
    """(top-level imported module names, function-level import line numbers)."""
    with open(path, encoding="utf-8") as handle:
        tree = ast.parse(handle.read())
    top, nested = set(), []
    # A module-level ``try: import x / except ImportError`` (an optional
    # compiled module) is a top-level import too.
    module_level = list(tree.body)
    for node in tree.body:
        if isinstance(node, ast.Try):
            module_level += node.body
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            names = (
                [alias.name for alias in node.names]
                if isinstance(node, ast.Import)
                else [node.module or ""]
            )
            if any(node is statement for statement in module_level):
                top.update(names)
            else:
                nested += [(node.lineno, name) for name in names]
    return top, nested


def test_the_walk_finds_the_package():
    assert {"drake_wmr.scenario", "drake_wmr.systems.tracking"} <= set(MODULES)
    assert "drake_wmr.controllers.tsmc" in MODULES


@pytest.mark.parametrize("module", sorted(m for m in MODULES if ".systems" in m))
def test_systems_import_nothing_of_the_application_layer(module):
    top, _ = _imports(MODULES[module])
    outside = sorted(
        name
        for name in top
        if name.startswith("drake_wmr") and not name.startswith("drake_wmr.systems")
    )
    assert not outside, f"{module} imports {outside}"


#: Imports deliberately inside a function: (module, imported) -> why.
LAZY_IMPORTS = {
    ("drake_wmr.results", "pandas"): "to_dataframe only: a process that only "
    "simulates does without pandas' 39 MB (the per-run memory target)",
} | {
    ("drake_wmr.cli", imported): "each subcommand imports what it uses, so "
    "--help, --version, argument errors and show start fast (test_cli_imports.py)"
    for imported in (
        "drake_wmr.bench",
        "drake_wmr.claims",
        "drake_wmr.feasibility",
        "drake_wmr.limits",
        "drake_wmr.report",
        "drake_wmr.scenario",
        "drake_wmr.simulation",
        "drake_wmr.status",
        "drake_wmr.study",
        "drake_wmr.sweep",
        "drake_wmr.sweep_bench",
        "drake_wmr.systems.validation",
        "drake_wmr.tune",
        "drake_wmr.watch",
    )
}


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_function_level_imports(module):
    _, nested = _imports(MODULES[module])
    allowed = {imported for (where, imported) in LAZY_IMPORTS if where == module}
    nested = [(line, name) for line, name in nested if name not in allowed]
    assert not nested, f"{module}: imports inside functions at lines {nested}"


def test_the_simulation_path_does_not_import_pandas():
    code = "import sys, drake_wmr.simulation; print('pandas' in sys.modules)"
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert done.stdout.strip() == "False"


def test_no_import_cycles():
    graph = {}
    for module, path in MODULES.items():
        top, _ = _imports(path)
        graph[module] = {name for name in top if name in MODULES and name != module}
    # A module's package __init__ imports are part of importing it: only
    # count edges between modules, and find any cycle by depth-first search.
    state, cycle = {}, []

    def visit(node, stack):
        state[node] = "active"
        for child in sorted(graph[node]):
            if state.get(child) == "active":
                cycle.append(stack[stack.index(child) :] + [child])
            elif child not in state:
                visit(child, [*stack, child])
        state[node] = "done"

    for module in sorted(graph):
        if module not in state:
            visit(module, [module])
    assert not cycle, f"import cycles: {cycle}"
