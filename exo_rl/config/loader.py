"""YAML run configurations: loading (with ``extends`` and overrides), checking, dumping.

A configuration file is a YAML mapping of the sections of :class:`exo_rl.config.run.RunConfig`
(``name``, ``env``, ``ppo``, ``train``, ``baselines``, ``evaluation``, ``sizing``). It may
start with ``extends: other.yaml`` (a path relative to the file): the other file is loaded first
and this one merged over it, mappings key by key and any other value replacing the one below.
Overrides ``dotted.key=value`` (``train.py --set ppo.learning_rate=1e-4``) are merged last, the
same way; their values are YAML (``true``, ``[64, 64]``, ``1e-4``).

Files are read as ``yaml.safe_load`` reads them (plain data, no tags), except that a key given
twice in one mapping is an error rather than silently the last. Every problem is reported as one
:class:`ConfigError` naming the file, with one line per problem giving the dotted key, the value
given and what was expected, e.g.::

    configs/mine.yaml: 2 problems
      ppo.learning_rat: unknown key; did you mean 'learning_rate'? Valid keys of ppo: ...
      train.n_envs: got 0; expected a number >= 1 (from --set train.n_envs=0)

``python -m exo_rl.config.loader FILE [--set KEY=VALUE ...]`` prints the resolved configuration,
or the error and exit status 2.
"""

from __future__ import annotations

import argparse
import difflib
import os
import re
import sys
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, Union

import yaml
from pydantic import BaseModel, ValidationError
from pydantic.fields import FieldInfo
from pydantic_core import ErrorDetails

from exo_rl.config.run import RunConfig

EXTENDS_KEY = "extends"

# A path of keys into the nested configuration mapping (list indices for sequences).
KeyPath = tuple[str | int, ...]

# What the configured value was, for each key path set by a file or an override.
_Sources = dict[KeyPath, str]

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
    "model_type": "a mapping of keys (a section)",
    "model_attributes_type": "a mapping of keys (a section)",
    "greater_than": "a number > {gt}",
    "greater_than_equal": "a number >= {ge}",
    "less_than": "a number < {lt}",
    "less_than_equal": "a number <= {le}",
    "literal_error": "one of {expected}",
    "string_pattern_mismatch": "a string matching {pattern}",
    "too_short": "at least {min_length} item(s)",
    "too_long": "at most {max_length} item(s)",
}


class ConfigError(ValueError):
    """A configuration that cannot be used; the message says where and why, one line each.

    Attributes:
        source: the file (or command line) the problems were found in.
        problems: one description per problem, each naming its dotted key.
    """

    def __init__(self, source: str, problems: Sequence[str]) -> None:
        self.source = source
        self.problems = tuple(problems)
        if len(self.problems) == 1:
            message = f"{source}: {self.problems[0]}"
        else:
            lines = "\n".join(f"  {problem}" for problem in self.problems)
            message = f"{source}: {len(self.problems)} problems\n{lines}"
        super().__init__(message)


def load_run_config(path: str | os.PathLike[str], overrides: Iterable[str] = ()) -> RunConfig:
    """Loads, merges and validates a run configuration file.

    Args:
        path: the YAML file.
        overrides: ``dotted.key=value`` strings applied after the file (and what it extends),
            the value parsed as YAML.

    Returns:
        The validated, frozen configuration.

    Raises:
        ConfigError: the file (or one it extends) is missing, unreadable or not a YAML
            mapping, the ``extends`` chain has a cycle, an override is malformed, or any key
            is unknown or any value invalid (all such problems reported together).
    """
    source = os.fspath(path)
    sources: _Sources = {}
    data = _read_with_extends(Path(source), (), sources)
    data = _apply_overrides(data, tuple(overrides), source, sources)
    problems = _bool_problems(data, RunConfig, ())
    try:
        config = RunConfig.model_validate(data)
    except ValidationError as error:
        problems += [
            (tuple(detail["loc"]), line)
            for detail in error.errors(include_url=False)
            for line in _describe(detail, source, sources)
        ]
    if problems:
        problems.sort(key=lambda problem: _schema_order(problem[0]))
        raise ConfigError(source, [line for _, line in problems])
    return config


def dump_run_config(config: RunConfig) -> str:
    """The resolved configuration as YAML: every key, defaults included, in declaration order.

    Args:
        config: the configuration.

    Returns:
        YAML text that :func:`load_run_config` reads back into an equal configuration.
    """
    return yaml.dump(
        config.model_dump(mode="python"),
        Dumper=_Dumper,
        sort_keys=False,
        allow_unicode=True,
        width=100,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Prints a configuration file resolved (``python -m exo_rl.config.loader``).

    Args:
        argv: command-line arguments (without the program name); None: ``sys.argv[1:]``.

    Returns:
        The exit status: 0, or 2 for a bad configuration (its message on stderr).
    """
    parser = argparse.ArgumentParser(
        prog="python -m exo_rl.config.loader",
        description="Check a run configuration and print it resolved (every key, as YAML).",
    )
    parser.add_argument("config", help="YAML run configuration, e.g. configs/base.yaml")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one key, e.g. --set ppo.learning_rate=1e-4 (repeatable)",
    )
    args = parser.parse_args(argv)
    try:
        config = load_run_config(args.config, args.overrides)
    except ConfigError as error:
        print(error, file=sys.stderr)
        return 2
    sys.stdout.write(dump_run_config(config))
    return 0


class _Dumper(yaml.SafeDumper):
    """Writes sequences (net_arch, ranges) in flow style, ``[128, 128]``, and tuples as lists."""


def _represent_sequence(dumper: yaml.SafeDumper, value: Sequence[Any]) -> yaml.Node:
    return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True)


_Dumper.add_representer(list, _represent_sequence)
_Dumper.add_representer(tuple, _represent_sequence)


# --- reading files -------------------------------------------------------------------------


def _read_with_extends(path: Path, chain: tuple[Path, ...], sources: _Sources) -> dict[str, Any]:
    """The file's mapping merged over what it extends (recursively); records value sources."""
    data = _read_mapping(path)
    parent = data.pop(EXTENDS_KEY, None)
    merged: dict[str, Any] = {}
    if parent is not None:
        if not isinstance(parent, str) or not parent.strip():
            raise ConfigError(
                str(path), [f"{EXTENDS_KEY}: got {_show(parent)}; expected a file name"]
            )
        parent_path = path.parent / parent
        resolved = parent_path.resolve()
        seen = (*chain, path.resolve())
        if resolved in seen:
            cycle = " -> ".join(str(p) for p in (*seen[seen.index(resolved) :], resolved))
            raise ConfigError(str(path), [f"{EXTENDS_KEY}: {parent!r} makes a cycle: {cycle}"])
        if not parent_path.is_file():
            raise ConfigError(
                str(path), [f"{EXTENDS_KEY}: {parent!r}: file not found ({parent_path})"]
            )
        merged = _read_with_extends(parent_path, seen, sources)
    return _merge(merged, data, str(path), sources, ())


def _read_mapping(path: Path) -> dict[str, Any]:
    """One file's top-level mapping (an empty file is an empty mapping)."""
    if not path.is_file():
        raise ConfigError(str(path), ["file not found"])
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise ConfigError(str(path), [f"cannot read the file: {error}"]) from error
    try:
        data = yaml.load(text, Loader=_Loader)  # a SafeLoader: plain data only, no tags
    except yaml.YAMLError as error:
        raise ConfigError(str(path), [_yaml_problem(error)]) from error
    if data is None:
        return {}
    if not isinstance(data, dict):
        keys = ", ".join([EXTENDS_KEY, *RunConfig.model_fields])
        raise ConfigError(
            str(path),
            [
                f"the top level must be a mapping of keys ({keys}), "
                f"got {_type_name(data)} {_show(data)}"
            ],
        )
    return data


class _Loader(yaml.SafeLoader):
    """``yaml.safe_load``'s loader, refusing duplicate keys (PyYAML keeps the last silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        """The mapping of ``node``; raises ConstructorError on a key given twice."""
        first: dict[Any, int] = {}
        for key_node, _ in node.value:
            # Keys merged in with `<<: *anchor` may be overridden; scalars only are compared.
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag.endswith(":merge"):
                continue
            key = self.construct_object(key_node)
            if key in first:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"duplicate key {key!r} (first given at line {first[key]})",
                    key_node.start_mark,
                )
            first[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


def _yaml_problem(error: yaml.YAMLError) -> str:
    """'YAML syntax error at line L, column C: what' (1-based, as editors count)."""
    mark = getattr(error, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    what = getattr(error, "problem", None) or str(error)
    context = getattr(error, "context", None)
    return f"YAML syntax error{where}: {what}" + (f" ({context})" if context else "")


# --- merging and overrides -----------------------------------------------------------------


def _merge(
    base: Mapping[Any, Any], over: Mapping[Any, Any], label: str, sources: _Sources, at: KeyPath
) -> dict[Any, Any]:
    """``over`` merged onto ``base``: mappings key by key, other values replace; sources noted."""
    out = dict(base)
    for key, value in over.items():
        path = (*at, key)
        if isinstance(out.get(key), dict):
            if value is None:
                # An empty section (`ppo:` with every key commented out) changes nothing.
                continue
            if isinstance(value, dict):
                out[key] = _merge(out[key], value, label, sources, path)
                continue
        for known in [p for p in sources if p[: len(path)] == path]:
            del sources[known]
        out[key] = value
        _note_sources(value, path, label, sources)
    return out


def _note_sources(value: Any, path: KeyPath, label: str, sources: _Sources) -> None:
    if isinstance(value, dict) and value:
        for key, item in value.items():
            _note_sources(item, (*path, key), label, sources)
    else:
        sources[path] = label


def _apply_overrides(
    data: dict[str, Any], overrides: Sequence[str], source: str, sources: _Sources
) -> dict[str, Any]:
    """``data`` with every ``dotted.key=value`` override merged in (all problems at once)."""
    problems = []
    parsed = []
    for text in overrides:
        key, sep, raw = text.partition("=")
        parts = [part.strip() for part in key.split(".")]
        if not sep or not all(parts):
            problems.append(
                f"--set {text!r}: expected dotted.key=value, e.g. ppo.learning_rate=1e-4"
            )
            continue
        if parts[0] == EXTENDS_KEY:
            problems.append(f"--set {text!r}: '{EXTENDS_KEY}' can only be given in a file")
            continue
        try:
            value = yaml.safe_load(raw)
        except yaml.YAMLError as error:
            problems.append(f"--set {text!r}: the value is not valid YAML: {_yaml_problem(error)}")
            continue
        nested: Any = value
        for part in reversed(parts):
            nested = {part: nested}
        parsed.append((text, nested))
    if problems:
        raise ConfigError(source, problems)
    for text, nested in parsed:
        data = _merge(data, nested, f"--set {text}", sources, ())
    return data


# --- checking ------------------------------------------------------------------------------


def _bool_problems(
    data: Mapping[Any, Any], model: type[BaseModel], at: KeyPath
) -> list[tuple[KeyPath, str]]:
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
            problems.append((path, f"{_key(path)}: got {_show(value)}; expected {expected}"))
    return problems


def _describe(detail: ErrorDetails, source: str, sources: _Sources) -> list[str]:
    """The problem lines of one pydantic error: dotted key, value given, what was expected."""
    loc = tuple(detail["loc"])
    kind, ctx = detail["type"], detail.get("ctx", {})
    if kind in ("value_error", "assertion_error"):
        lines = [_rule_line(loc, line) for line in str(ctx.get("error", detail["msg"])).split("\n")]
    elif kind == "extra_forbidden":
        lines = [_unknown_key_line(loc)]
    else:
        template = _EXPECTED.get(kind)
        expected = template.format(**ctx) if template else detail["msg"].lower()
        lines = [f"{_key(loc)}: got {_show(detail['input'])}; expected {expected}"]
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


def _unknown_key_line(loc: KeyPath) -> str:
    """'x.y: unknown key; did you mean 'z'? Valid keys of x: ...'."""
    model = _model_at(loc[:-1])
    valid = [*([] if loc[:-1] else [EXTENDS_KEY]), *(model.model_fields if model else ())]
    close = difflib.get_close_matches(str(loc[-1]), valid, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else "."
    where = _key(loc[:-1]) if loc[:-1] else "the top level"
    return f"{_key(loc)}: unknown key{hint} Valid keys of {where}: {', '.join(valid)}"


def _origin(loc: KeyPath, sources: _Sources) -> str | None:
    """The file or override that set the value at ``loc``, if exactly one did."""
    labels = {
        label
        for path, label in sources.items()
        if path[: len(loc)] == loc or loc[: len(path)] == path
    }
    return labels.pop() if len(labels) == 1 else None


# --- the schema ----------------------------------------------------------------------------


def _model_at(path: KeyPath) -> type[BaseModel] | None:
    """The section model at a key path of :class:`RunConfig` (None below the sections)."""
    model: type[BaseModel] | None = RunConfig
    for key in path:
        field = model.model_fields.get(str(key)) if model is not None else None
        model = _section_class(field.annotation) if field is not None else None
    return model


def _schema_order(loc: KeyPath) -> tuple[int, ...]:
    """Sort key of a problem: its keys' positions in the schema (unknown keys after known)."""
    order: list[int] = []
    model: type[BaseModel] | None = RunConfig
    for key in loc:
        if model is None:
            order.append(key if isinstance(key, int) else 0)
            continue
        names = list(model.model_fields)
        order.append(names.index(key) if key in names else len(names))
        model = _model_at(loc[: len(order)])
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


def _show(value: Any) -> str:
    """A value as given, in YAML's spelling for true, false and null; long ones shortened."""
    if isinstance(value, bool) or value is None:
        text = {True: "true", False: "false", None: "null"}[value]
    else:
        text = repr(value)
    return text if len(text) <= _MAX_SHOWN else text[: _MAX_SHOWN - 3] + "..."


def _type_name(value: Any) -> str:
    """What a YAML value is, in YAML's words."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, list):
        return "a list"
    return "a string" if isinstance(value, str) else f"a {type(value).__name__}"


if __name__ == "__main__":
    raise SystemExit(main())
