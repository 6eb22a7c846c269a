"""What is wrong with a configuration, in words: one line per problem, in the schema's order.

The schema is a root model (``root``: :class:`~exo_rl.config.run.RunConfig` for run configs,
:class:`exo_rl.sweeps.config.SweepConfig` for sweeps) whose sections are pydantic models.

Each line names the dotted key (``ppo.net_arch[0]``), the value given in YAML's spelling and
what was expected, and the file or ``--set`` override that set the value when it is not the
file loaded (``(from --set train.n_envs=0)``). The lines come from pydantic's validation
errors (its own wording never reaches the user) and from the one check pydantic does not make:
true or false given for a number, which it would read as 1 or 0. Unknown keys get a difflib
suggestion and the list of the valid keys of their section (:func:`valid_keys`, which knows
that a file's top level may also hold ``extends``). The files themselves:
:mod:`exo_rl.config.loader`.
"""

from __future__ import annotations

import difflib
import re
import types
import typing
from collections.abc import Mapping, Sequence
from typing import Any, Union

from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo
from pydantic_core import ErrorDetails

# The key of a file naming the file it extends (see exo_rl.config.loader); top level only.
EXTENDS_KEY = "extends"

# A path of keys into the nested configuration mapping (list indices for sequences).
KeyPath = tuple[str | int, ...]

# What the configured value was, for each key path set by a file or an override.
Sources = dict[KeyPath, str]

# A problem: the key path it is about (for sorting) and its line.
Problem = tuple[KeyPath, str]

# The schema a configuration is checked against: a model whose sections are models.
Root = type[BaseModel]

# The longest value representation shown in a message, characters.
_MAX_SHOWN = 80

# What a value should have been, by pydantic error type (fields filled from the error's ctx).
_EXPECTED = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "int_parsing": "an integer",
    "int_from_float": "a whole number (this key is an integer)",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "string_type": "a string",
    "finite_number": "a finite number",
    "tuple_type": "a list",
    "list_type": "a list",
    "dict_type": "a mapping of keys",
    "model_type": "a mapping of keys (a section; leave it out for its defaults)",
    "model_attributes_type": "a mapping of keys (a section; leave it out for its defaults)",
    "greater_than": "a number > {gt}",
    "greater_than_equal": "a number >= {ge}",
    "less_than": "a number < {lt}",
    "less_than_equal": "a number <= {le}",
    "literal_error": "one of {expected}",
    "string_pattern_mismatch": "a string matching {pattern}",
    "string_too_long": "at most {max_length} characters",
    "too_short": "at least {min_length} item(s)",
    "too_long": "at most {max_length} item(s)",
}


def bool_problems(data: Mapping[Any, Any], root: Root) -> list[Problem]:
    """true/false given for numeric keys of a merged configuration mapping.

    Args:
        data: the mapping of ``root``'s sections, as read.
        root: the schema.

    Returns:
        One problem per such key, in the order of ``data``.
    """
    return _bool_problems(data, root, ())


def validation_problems(
    error: ValidationError, source: str, sources: Sources, root: Root
) -> list[Problem]:
    """The problems of pydantic's validation of ``root``.

    Args:
        error: the validation error.
        source: the file loaded (values it set get no "from" note).
        sources: what set each key path (a file or ``--set KEY=VALUE``).
        root: the schema validated.

    Returns:
        The problems, one or more lines per error, in pydantic's order.
    """
    details = error.errors(include_url=False)
    item_errors = {
        tuple(d["loc"][:-1]) for d in details if d["loc"] and isinstance(d["loc"][-1], int)
    }
    return [
        (tuple(detail["loc"]), line)
        for detail in details
        # pydantic adds "too short" to a list whose items failed (it counts only valid ones).
        if not (detail["type"] == "too_short" and tuple(detail["loc"]) in item_errors)
        for line in _describe(detail, source, sources, root)
    ]


def in_schema_order(problems: Sequence[Problem], root: Root) -> list[str]:
    """The problems' lines sorted by their keys' positions in the schema (unknown keys last)."""
    return [
        line for _, line in sorted(problems, key=lambda problem: _schema_order(problem[0], root))
    ]


def valid_keys(at: KeyPath, root: Root) -> list[str]:
    """The keys a file may give at ``at`` (the top level: ``extends`` and the sections)."""
    model = _model_at(at, root)
    return [*([] if at else [EXTENDS_KEY]), *(model.model_fields if model else ())]


def is_section(at: KeyPath, root: Root) -> bool:
    """Whether the key path ``at`` names a section of ``root`` (``env.wearer``)."""
    return bool(at) and _model_at(at, root) is not None


def _bool_problems(data: Mapping[Any, Any], model: type[BaseModel], at: KeyPath) -> list[Problem]:
    """true/false given for numeric keys: pydantic would silently read them as 1 and 0."""
    problems = []
    for key, value in data.items():
        field = model.model_fields.get(key) if isinstance(key, str) else None
        if field is None:
            continue
        path, section, scalars = (*at, key), _section_class(field.annotation), _scalars(field)
        if section is not None and isinstance(value, dict):
            problems += _bool_problems(value, section, path)
        elif isinstance(value, bool) and scalars and scalars <= {int, float}:
            expected = "an integer" if scalars == {int} else "a number"
            problems.append((path, f"{_key(path)}: got {show(value)}; expected {expected}"))
    return problems


def _describe(detail: ErrorDetails, source: str, sources: Sources, root: Root) -> list[str]:
    """The problem lines of one pydantic error: dotted key, value given, what was expected."""
    loc = tuple(detail["loc"])
    kind, ctx = detail["type"], detail.get("ctx", {})
    if kind in ("value_error", "assertion_error"):
        messages = str(ctx.get("error", detail["msg"])).split("\n")
        model = _model_at(loc, root)
        field = messages[0].split(" ", 1)[0] if len(messages) == 1 else ""
        if model is not None and field in model.model_fields:
            # A section's rule about one of its own keys: name that key, and where it was set.
            loc = (*loc, field)
            lines = [f"{_key(loc)}: {messages[0].split(' ', 1)[1]}"]
        else:
            lines = [_rule_line(loc, line) for line in messages]
    elif kind == "extra_forbidden":
        lines = [_unknown_key_line(loc, root)]
    else:
        template = _EXPECTED.get(kind)
        expected = template.format(**ctx) if template else detail["msg"].lower()
        lines = [f"{_key(loc)}: got {show(detail['input'])}; expected {expected}"]
    origin = _origin(loc, sources)
    if origin is not None and origin != source:
        lines = [f"{line} (from {origin})" for line in lines]
    return lines


def _rule_line(loc: KeyPath, message: str) -> str:
    """A section rule's message, its keys dotted from the top (``sim.x`` → ``env.sim.x``)."""
    message = message.strip()
    if not loc:
        return message
    key = _key(loc)
    message = re.sub(rf"(?<![\w.]){re.escape(str(loc[-1]))}\.(?=\w)", f"{key}.", message)
    return message if message.startswith(f"{key}.") else f"{key}: {message}"


def _unknown_key_line(loc: KeyPath, root: Root) -> str:
    """'x.y: unknown key; did you mean 'z'? Valid keys of x: ...'."""
    valid = valid_keys(loc[:-1], root)
    close = difflib.get_close_matches(str(loc[-1]), valid, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else "."
    where = _key(loc[:-1]) if loc[:-1] else "the top level"
    return f"{_key(loc)}: unknown key{hint} Valid keys of {where}: {', '.join(valid)}"


def _origin(loc: KeyPath, sources: Sources) -> str | None:
    """The file or override that set the value at ``loc``, if exactly one did."""
    labels = {
        label
        for path, label in sources.items()
        if path[: len(loc)] == loc or loc[: len(path)] == path
    }
    return labels.pop() if len(labels) == 1 else None


# --- the schema ----------------------------------------------------------------------------


def _model_at(path: KeyPath, root: Root) -> type[BaseModel] | None:
    """The section model at a key path of ``root`` (None below the sections)."""
    model: type[BaseModel] | None = root
    for key in path:
        field = model.model_fields.get(str(key)) if model is not None else None
        model = _section_class(field.annotation) if field is not None else None
    return model


def _schema_order(loc: KeyPath, root: Root) -> tuple[int, ...]:
    """Sort key of a problem: its keys' positions in the schema (unknown keys after known)."""
    order: list[int] = []
    model: type[BaseModel] | None = root
    for key in loc:
        if model is None:
            order.append(key if isinstance(key, int) else 0)
            continue
        names = list(model.model_fields)
        order.append(names.index(key) if key in names else len(names))
        model = _model_at(loc[: len(order)], root)
    return tuple(order)


def _section_class(annotation: Any) -> type[BaseModel] | None:
    """The section model of a field's annotation (``X`` or ``X | None``), if any."""
    for candidate in _members(annotation):
        if isinstance(candidate, type) and issubclass(candidate, BaseModel):
            return candidate
    return None


def _scalars(field: FieldInfo) -> set[Any]:
    """The types a field admits besides None (``float | None`` → ``{float}``)."""
    return {member for member in _members(field.annotation) if member is not type(None)}


def _members(annotation: Any) -> tuple[Any, ...]:
    is_union = isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is Union
    return typing.get_args(annotation) if is_union else (annotation,)


# --- formatting ----------------------------------------------------------------------------


def _key(path: Sequence[str | int]) -> str:
    """``('ppo', 'net_arch', 0)`` → ``ppo.net_arch[0]``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def show(value: Any) -> str:
    """A value as given, in YAML's spelling for true, false and null; long ones shortened."""
    if isinstance(value, bool) or value is None:
        text = {True: "true", False: "false", None: "null"}[value]
    else:
        text = repr(value)
    return text if len(text) <= _MAX_SHOWN else text[: _MAX_SHOWN - 3] + "..."


def type_name(value: Any) -> str:
    """What a YAML value is, in YAML's words."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, list):
        return "a list"
    return "a string" if isinstance(value, str) else f"a {type(value).__name__}"
