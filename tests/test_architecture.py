"""The package's shape: layers that import one way, no cycles, small modules, one import path.

The layers, bottom up (README, Development): the MJCF names and the typed config; the gait; the
wearer's body; the leg as a robot; the MuJoCo model; the device (its model of the wearer, its
sensors, its phase estimator); the environment; the controllers;
training; evaluation; the export; the sweeps; the studies. A module may import its own package
and the layers below it, never one above; command-line entry points (``__main__`` modules) sit
on top of all.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "exo_rl"
LAYERS = (
    "exo_rl.names",
    "exo_rl.config",
    "exo_rl.gait",
    "exo_rl.body",
    "exo_rl.robot",
    "exo_rl.sim",
    "exo_rl.device",
    "exo_rl.envs",
    "exo_rl.control",
    "exo_rl.training",
    "exo_rl.evaluation",
    "exo_rl.export",
    "exo_rl.sweeps",
    "exo_rl.studies",
)
MAX_MODULE_LINES = 450
TOP_LEVEL_MODULES = {"__init__.py", "names.py"}
# Package faces that import on purpose: registering the Gymnasium environment.
FACES_THAT_IMPORT = {"exo_rl", "exo_rl.envs"}


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


MODULES = _modules()
assert len(MODULES) > 50 and "exo_rl.envs.kernels" in MODULES, f"package not found at {PACKAGE}"


def _imports(path: Path, top_level_only: bool = False) -> set[str]:
    """exo_rl modules that ``path`` imports (anywhere, or at module level only)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.level:
            raise AssertionError(f"{path}: relative import (line {node.lineno}); write it absolute")
        if isinstance(node, ast.ImportFrom) and node.module:
            for alias in node.names:
                candidate = f"{node.module}.{alias.name}"
                found.add(candidate if candidate in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return {name for name in found if name == "exo_rl" or name.startswith("exo_rl.")}


def _layer(module: str) -> int:
    if module == "exo_rl":  # the package face registers the environment: a top-layer import
        return len(LAYERS) - 1
    for rank, layer in enumerate(LAYERS):
        if module == layer or module.startswith(layer + "."):
            return rank
    raise AssertionError(f"{module} belongs to no layer: add it to LAYERS")


def test_every_module_belongs_to_a_layer():
    for module in MODULES:
        if module != "exo_rl":
            _layer(module)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m != "exo_rl"))
def test_imports_point_down(module):
    if module.endswith(".__main__"):
        return  # command-line entry points may use any layer
    rank = _layer(module)
    upward = sorted(m for m in _imports(MODULES[module]) if _layer(m) > rank)
    assert not upward, f"{module} (layer {LAYERS[rank]}) imports from above it: {upward}"


def test_config_imports_only_names_and_itself():
    for module, path in MODULES.items():
        if _layer(module) == LAYERS.index("exo_rl.config"):
            others = {
                m for m in _imports(path) if not m.startswith(("exo_rl.config", "exo_rl.names"))
            }
            assert not others, f"{module} imports {sorted(others)}"


def test_no_import_cycles():
    graph = {
        m: {i for i in _imports(p, top_level_only=True) if i in MODULES} for m, p in MODULES.items()
    }
    done: set[str] = set()

    def visit(module: str, stack: list[str]) -> None:
        if module in stack:
            cycle = [*stack[stack.index(module) :], module]
            raise AssertionError(f"import cycle: {' -> '.join(cycle)}")
        if module in done:
            return
        for target in graph[module]:
            visit(target, [*stack, module])
        done.add(module)

    for module in graph:
        visit(module, [])


def test_modules_are_small():
    long = {
        m: n
        for m, p in MODULES.items()
        if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES
    }
    assert not long, f"modules over {MAX_MODULE_LINES} lines: {long}"


def test_few_modules_at_the_top():
    top = {p.name for p in PACKAGE.glob("*.py")}
    assert top <= TOP_LEVEL_MODULES, f"modules directly under exo_rl/: {sorted(top)}"


def test_package_faces_re_export_nothing():
    """One import path per name: a package's __init__ defines and imports nothing."""
    for module, path in MODULES.items():
        if path.name != "__init__.py" or module in FACES_THAT_IMPORT:
            continue
        tree = ast.parse(path.read_text())
        statements = [n for n in tree.body if not isinstance(n, ast.Expr)]  # the docstring
        assert not statements, f"{module}/__init__.py has code: {ast.unparse(statements[0])}"


def _module_level_imports(path: Path) -> dict[str, tuple[str, str]]:
    """Names a module binds by ``from exo_rl... import name``: name -> (module, original)."""
    bound = {}
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("exo_rl"):
            for alias in node.names:
                bound[alias.asname or alias.name] = (node.module, alias.name)
    return bound


def test_every_name_is_imported_from_where_it_is_defined():
    """No module serves as a second import path for a name it imports itself."""
    bound = {module: _module_level_imports(path) for module, path in MODULES.items()}
    paths = [*MODULES.values(), *sorted(PACKAGE.parent.glob("tests/**/*.py"))]
    paths += [PACKAGE.parent / "train.py", PACKAGE.parent / "evaluate.py"]
    second_paths = []
    for path in paths:
        for module, original in _module_level_imports(path).values():
            if f"{module}.{original}" in MODULES:
                continue  # a submodule
            if original in bound.get(module, {}):
                origin = bound[module][original][0]
                second_paths.append(f"{path.name}: {original} from {module} (defined in {origin})")
    assert not second_paths, second_paths
