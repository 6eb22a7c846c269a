"""The README's references to the code are live: every module, object, class attribute and
repository path it names in backticks or a command exists.

The figures' own numbers are checked by rerunning the README's commands; these checks catch a
name left behind when the code moves (a README that points at a function that is gone).
"""

from __future__ import annotations

import ast
import importlib
import re
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")

DOTTED = sorted(set(re.findall(r"`(exo_rl(?:\.[A-Za-z_]\w*)+)`", README)))
CLASS_ATTRIBUTES = sorted(set(re.findall(r"`([A-Z]\w*)\.([A-Za-z_]\w*)`", README)))
# Paths in the repository (not the outputs under runs/ and reports/ that commands write);
# NAME is the README's placeholder and exo_rl/ExoAssist-v3 the environment's registered id.
PATHS = sorted(
    p.rstrip(".")
    for p in set(
        re.findall(
            r"(?<![\w/.])((?:configs|policies|scripts|tests|exo_rl|benchmarks)/[\w./-]+)", README
        )
    )
    if "NAME" not in p and not p.startswith("exo_rl/ExoAssist-v")
)


def _resolve(dotted: str) -> object:
    """The object ``dotted`` names: its longest importable module prefix, then attributes."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for part in parts[i:]:
            obj = getattr(obj, part)
        return obj
    raise ModuleNotFoundError(dotted)


@cache
def _classes() -> dict[str, list[set[str]]]:
    """Each class the package defines at a module's top level, by name: for each definition the
    names it gives its instances (methods, class-level fields, ``self.x = ...`` in its methods)."""
    found: dict[str, list[set[str]]] = {}
    for path in sorted((ROOT / "exo_rl").rglob("*.py")):
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.ClassDef):
                found.setdefault(node.name, []).append(_members(node))
    return found


def _members(cls: ast.ClassDef) -> set[str]:
    """What ``cls`` defines in its body (methods, nested classes, fields) and on ``self``."""
    names: set[str] = set()
    for node in cls.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        targets = node.targets if isinstance(node, ast.Assign) else []
        if isinstance(node, ast.AnnAssign):
            targets = [node.target]
        names.update(t.id for t in targets if isinstance(t, ast.Name))
    for node in ast.walk(cls):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.ctx, ast.Store)
            and isinstance(node.value, ast.Name)
            and node.value.id == "self"
        ):
            names.add(node.attr)
    return names


def test_the_readme_names_code():
    assert len(DOTTED) >= 10 and len(CLASS_ATTRIBUTES) >= 3 and len(PATHS) >= 100


@pytest.mark.parametrize("dotted", DOTTED)
def test_a_dotted_name_resolves(dotted):
    try:
        _resolve(dotted)
    except (ModuleNotFoundError, AttributeError) as error:
        pytest.fail(f"README.md names `{dotted}`, which does not resolve: {error}")


@pytest.mark.parametrize(("cls", "attribute"), CLASS_ATTRIBUTES)
def test_a_class_attribute_exists(cls, attribute):
    definitions = _classes().get(cls)
    assert definitions, f"README.md names `{cls}.{attribute}`: no class {cls} in exo_rl"
    assert any(attribute in members for members in definitions), (
        f"README.md names `{cls}.{attribute}`: {cls} has no {attribute}"
    )


@pytest.mark.parametrize("path", PATHS)
def test_a_path_exists(path):
    assert (ROOT / path).exists(), f"README.md names {path}, which is not in the repository"


def test_a_stale_name_is_caught():
    with pytest.raises(AttributeError):
        _resolve("exo_rl.envs.actuation.CommandNoise._gone")
    with pytest.raises(ModuleNotFoundError):
        _resolve("exo_rl_gone.module")
    (observation,) = _classes()["SensorObservation"]
    assert "simulator_view" in observation and "next" in observation
    assert "gone" not in observation
