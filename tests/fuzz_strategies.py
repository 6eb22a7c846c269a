"""Hypothesis strategies for the fuzz tests: hostile values for any key, valid values per field.

:func:`hostile_overrides` puts anything a user could type at any key of the run config (the
loader must refuse it with a :class:`~exo_rl.config.loader.ConfigError` or accept it);
:func:`in_range_env` draws every environment key within its declared bounds, boundaries
included, so that what the loader accepts is exercised in the environment itself.
"""

from __future__ import annotations

import math
import types
import typing
from typing import Any, Literal, get_args, get_origin

import annotated_types
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from exo_rl.config.run import RunConfig

KeyPath = tuple[str, ...]

# Settings of the fuzz tests: a config file per example (the tmp_path fixture is reused).
FUZZ = settings(
    deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow]
)
# The suite's fuzz draws the same examples every run (a failure reproduces); the deep one, run on
# demand, draws new ones each time.
SUITE = settings(FUZZ, derandomize=True)

# Tuple fields whose bounds live in a validator, not in the field: (low, high) of each end.
_RANGE_BOUNDS = {
    "strength": (0.0, 1.0),
    "spasticity_nm_s_per_rad": (0.0, 1e3),
    "range_deg": (-90.0, 90.0),
    "rom_deg": (-180.0, 180.0),
}
# Drawn quantities (a number or a range, exo_rl.config.draw) and what every draw must lie in.
_DRAWN_BOUNDS = {
    "height_m": (1.2, 2.2),
    "mass_kg": (30.0, 200.0),
    "bmi_kg_m2": (12.0, 60.0),
    "body_weight_support": (0.0, 1.0),
    "stride_time_s": (0.5, 3.0),
    "latency_s": (0.0, 0.1),
    "motor_time_constant_s": (0.0, 0.1),
    "joint_friction_nm": (0.0, 20.0),
    "torque_rate_limit_nm_per_s": (1.0, 1e6),
}


def _members(annotation: Any) -> tuple[Any, ...]:
    union = isinstance(annotation, types.UnionType) or get_origin(annotation) is typing.Union
    return get_args(annotation) if union else (annotation,)


def _section(annotation: Any) -> type[BaseModel] | None:
    for member in _members(annotation):
        if isinstance(member, type) and issubclass(member, BaseModel):
            return member
    return None


def leaf_paths(model: type[BaseModel] = RunConfig, at: KeyPath = ()) -> list[KeyPath]:
    """Every leaf key of a config model, dotted paths as tuples."""
    out: list[KeyPath] = []
    for name, field in model.model_fields.items():
        section = _section(field.annotation)
        out += leaf_paths(section, (*at, name)) if section else [(*at, name)]
    return out


def section_paths(model: type[BaseModel] = RunConfig, at: KeyPath = ()) -> list[KeyPath]:
    """Every section of a config model (``env``, ``env.wearer``, ...)."""
    out: list[KeyPath] = []
    for name, field in model.model_fields.items():
        section = _section(field.annotation)
        if section:
            out += [(*at, name), *section_paths(section, (*at, name))]
    return out


HOSTILE_SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, -1.0, 1e-300, 1e300, math.inf, -math.inf, math.nan]),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.booleans(),
    st.none(),
    st.text(max_size=20),
    st.sampled_from(["1e6", "inf", ".nan", "null", "", "~", "yes", "0x10", "1_000"]),
)
HOSTILE_VALUES = st.recursive(
    HOSTILE_SCALARS,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)


@st.composite
def hostile_overrides(draw: st.DrawFn) -> dict[KeyPath, Any]:
    """1-4 keys (leaves, sections or unknown ones) set to anything a user could type."""
    known = st.sampled_from(leaf_paths() + section_paths())
    unknown = st.tuples(st.sampled_from(["env", "ppo", "train", "zzz"]), st.text(max_size=6))
    keys = draw(st.lists(st.one_of(known, unknown), min_size=1, max_size=4, unique=True))
    return {key: draw(HOSTILE_VALUES) for key in keys}


def _bounds(field: Any) -> tuple[float, float, bool, bool]:
    """(low, high, low excluded, high excluded) of a numeric field's declared constraints."""
    low, high, open_low, open_high = -1e6, 1e6, False, False
    for item in field.metadata:
        if isinstance(item, annotated_types.Ge):
            low = float(item.ge)  # type: ignore[arg-type]
        elif isinstance(item, annotated_types.Gt):
            low, open_low = float(item.gt), True  # type: ignore[arg-type]
        elif isinstance(item, annotated_types.Le):
            high = float(item.le)  # type: ignore[arg-type]
        elif isinstance(item, annotated_types.Lt):
            high, open_high = float(item.lt), True  # type: ignore[arg-type]
    return low, high, open_low, open_high


def _in_range_value(name: str, field: Any) -> st.SearchStrategy[Any]:
    annotation = field.annotation
    members = [m for m in _members(annotation) if m is not type(None)]
    nullable = len(members) < len(_members(annotation))
    kind = members[0]
    if name in _DRAWN_BOUNDS:
        low, high = _DRAWN_BOUNDS[name]
        strategy: st.SearchStrategy[Any] = st.one_of(
            st.floats(low, high), st.lists(st.floats(low, high), min_size=2, max_size=2).map(sorted)
        )
    elif get_origin(kind) is Literal and len(members) > 1:  # a choice, or a list of choices
        choices = get_args(kind)
        strategy = st.one_of(
            st.sampled_from(choices),
            st.lists(st.sampled_from(choices), min_size=1, max_size=3, unique=True),
        )
    elif get_origin(kind) is Literal:
        strategy = st.sampled_from(get_args(kind))
    elif kind is bool:
        strategy = st.booleans()
    elif kind is float or kind is int:
        low, high, open_low, open_high = _bounds(field)
        edges = [v for v, is_open in ((low, open_low), (high, open_high)) if not is_open]
        strategy = st.one_of(
            st.sampled_from(edges) if edges else st.nothing(),
            st.floats(low, high, exclude_min=open_low, exclude_max=open_high),
        )
        if kind is int:
            strategy = strategy.map(lambda v: max(int(low) + open_low, min(int(v), int(high))))
    elif name in _RANGE_BOUNDS:
        low, high = _RANGE_BOUNDS[name]
        strategy = st.lists(st.floats(low, high), min_size=2, max_size=2).map(sorted)
    elif name == "do_no_harm_band_deg":  # (hip, knee), each in (0, 90] deg: not a range
        joint = st.floats(0.0, 90.0, exclude_min=True)
        strategy = st.tuples(joint, joint)
    elif name == "lookahead_s":
        strategy = st.lists(st.floats(0.0, 2.0, exclude_min=True), max_size=4)
    else:
        raise AssertionError(f"no strategy for {name}: {annotation}")
    return st.one_of(st.none(), strategy) if nullable else strategy


@st.composite
def in_range_env(draw: st.DrawFn, keys: int = 6) -> dict[KeyPath, Any]:
    """Up to ``keys`` environment keys, each drawn within its declared bounds."""
    from exo_rl.config.env import EnvConfig

    paths = draw(st.lists(st.sampled_from(leaf_paths(EnvConfig)), max_size=keys, unique=True))
    out = {}
    for path in paths:
        model: type[BaseModel] = EnvConfig
        for part in path[:-1]:
            section = _section(model.model_fields[part].annotation)
            assert section is not None
            model = section
        out[("env", *path)] = draw(_in_range_value(path[-1], model.model_fields[path[-1]]))
    return out


def as_yaml_mapping(overrides: dict[KeyPath, Any]) -> dict[str, Any]:
    """Nested mapping of dotted overrides (later keys below earlier values are dropped)."""
    root: dict[str, Any] = {}
    for path, value in overrides.items():
        node = root
        for part in path[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                break
            node = child
        else:
            node[path[-1]] = value
    return root
