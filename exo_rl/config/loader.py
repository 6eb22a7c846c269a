"""YAML run configurations: loading (with ``extends`` and overrides), checking, dumping.

A configuration file is a YAML mapping of the sections of :class:`exo_rl.config.run.RunConfig`
(``name``, ``env``, ``ppo``, ``train``, ``baselines``, ``evaluation``, ``sizing``). It may
start with ``extends: other.yaml`` (a path relative to the file): the other file is loaded first
and this one merged over it, mappings key by key and any other value replacing the one below.
Overrides ``dotted.key=value`` (``train.py --set ppo.learning_rate=1e-4``) are merged last, the
same way; their values are YAML (``true``, ``[64, 64]``, ``1e-4``).

Files are read as ``yaml.safe_load`` reads them (plain data, no tags), except that a key given
twice in one mapping is an error rather than silently the last, and that a file must hold a
setting (an empty file is refused rather than read as every default). A section left empty
(``ppo:`` with its keys commented out) changes nothing; a section set to ``null`` is an error.
A file is read only if it is a plain configuration: at most :data:`MAX_DEPTH` levels of
nesting, at most :data:`MAX_VALUES` values with every alias expanded (no "billion laughs"), and
no alias inside the value it names. Every problem is reported as one
:class:`ConfigError` naming the file, with one line per problem giving the dotted key, the value
given and what was expected, e.g.::

    configs/mine.yaml: 2 problems
      ppo.learning_rat: unknown key; did you mean 'learning_rate'? Valid keys of ppo: ...
      train.n_envs: got 0; expected a number >= 1 (from --set train.n_envs=0)

The problem lines are written by :mod:`exo_rl.config.problems`;
``python -m exo_rl.config FILE [--set KEY=VALUE ...]`` (:mod:`exo_rl.config.__main__`) prints
the resolved configuration, or the error and exit status 2.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from exo_rl.config.problems import (
    EXTENDS_KEY,
    KeyPath,
    Root,
    Sources,
    bool_problems,
    in_schema_order,
    is_section,
    show,
    type_name,
    valid_keys,
    validation_problems,
)
from exo_rl.config.run import RunConfig

MAX_DEPTH = 32  # nesting levels a file may have (the schema needs 5)
MAX_VALUES = 100_000  # values a file may expand to, each alias counted as what it names

Model = TypeVar("Model", bound=BaseModel)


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
    """Loads, merges and validates a run configuration file (:func:`load_config`)."""
    return load_config(path, RunConfig, overrides)


def load_config(
    path: str | os.PathLike[str], root: type[Model], overrides: Iterable[str] = ()
) -> Model:
    """Loads, merges and validates a configuration file of the schema ``root``.

    Args:
        path: the YAML file.
        root: the schema (:class:`~exo_rl.config.run.RunConfig`, or a sweep's).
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
    sources: Sources = {}
    data = _read_with_extends(Path(source), (), sources, root)
    data = _apply_overrides(data, tuple(overrides), source, sources, root)
    problems = bool_problems(data, root)
    try:
        config = root.model_validate(data)
    except ValidationError as error:
        problems += validation_problems(error, source, sources, root)
    if problems:
        raise ConfigError(source, in_schema_order(problems, root))
    return config


def yaml_text(value: Any) -> str:
    """A value in YAML's flow spelling, as a ``key=value`` override takes it (a string as it is)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(yaml_text(v) for v in value) + "]"
    return repr(value) if isinstance(value, float) else str(value)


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


class _Dumper(yaml.SafeDumper):
    """Writes sequences (net_arch, ranges) in flow style, ``[128, 128]``, and tuples as lists."""


def _represent_sequence(dumper: yaml.SafeDumper, value: Sequence[Any]) -> yaml.Node:
    return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True)


_Dumper.add_representer(list, _represent_sequence)
_Dumper.add_representer(tuple, _represent_sequence)


# --- reading files -------------------------------------------------------------------------


def _read_with_extends(
    path: Path, chain: tuple[Path, ...], sources: Sources, root: Root
) -> dict[str, Any]:
    """The file's mapping merged over what it extends (recursively); records value sources."""
    data = _read_mapping(path, root)
    parent = data.pop(EXTENDS_KEY, None)
    merged: dict[str, Any] = {}
    if parent is not None:
        if not isinstance(parent, str) or not parent.strip():
            raise ConfigError(
                str(path), [f"{EXTENDS_KEY}: got {show(parent)}; expected a file name"]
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
        merged = _read_with_extends(parent_path, seen, sources, root)
    return _merge(merged, data, str(path), sources, ())


def _read_mapping(path: Path, root: Root) -> dict[str, Any]:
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
        raise ConfigError(
            str(path),
            [
                "the file holds no settings; to train with every default, extend the base "
                "config ('extends: base.yaml' in configs/) or give at least a 'name'"
            ],
        )
    if not isinstance(data, dict):
        keys = ", ".join(valid_keys((), root))
        raise ConfigError(
            str(path),
            [
                f"the top level must be a mapping of keys ({keys}), "
                f"got {type_name(data)} {show(data)}"
            ],
        )
    odd = _non_text_key(data, ())
    if odd is not None:
        at, key = odd
        where = f" in {'.'.join(map(str, at))}" if at else ""
        raise ConfigError(
            str(path), [f"the key {show(key)}{where} is not a name (keys are words; quote it)"]
        )
    kept: dict[str, Any] = _without_empty(data, (), root)
    return kept


def _non_text_key(data: Any, at: KeyPath) -> tuple[KeyPath, Any] | None:
    """The first key that is not a string (YAML reads ``true:`` or ``1:`` as others), if any."""
    if isinstance(data, dict):
        for key, value in data.items():
            if not isinstance(key, str):
                return at, key
            found = _non_text_key(value, (*at, key))
            if found is not None:
                return found
    elif isinstance(data, list):
        for i, item in enumerate(data):
            found = _non_text_key(item, (*at, i))
            if found is not None:
                return found
    return None


class _Empty:
    """A value left empty in a file (``key:`` with nothing after it), as opposed to ``null``."""


_EMPTY = _Empty()


def _without_empty(data: Any, at: KeyPath, root: Root) -> Any:
    """``data`` with empty sections dropped and every other empty value None (YAML's null)."""
    if isinstance(data, dict):
        return {
            key: _without_empty(value, (*at, key), root)
            for key, value in data.items()
            if not (value is _EMPTY and is_section((*at, key), root))
        }
    if isinstance(data, list):
        return [_without_empty(item, (*at, i), root) for i, item in enumerate(data)]
    return None if data is _EMPTY else data


class _Loader(yaml.SafeLoader):
    """``yaml.safe_load``'s loader for configs: no duplicate keys, bounded, empty kept apart.

    PyYAML keeps the last of duplicate keys silently; it follows a recursive alias into an
    endless structure and nests as deep as Python's stack; and it reads ``key:`` and
    ``key: null`` alike. This loader refuses the first three with a mark (file, line) and reads
    an empty value as :data:`_EMPTY`.
    """

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._depth = 0
        self._open_anchors: list[str] = []

    def compose_node(self, parent: Any, index: Any) -> Any:
        """Composes a node, refusing deep nesting and an alias to a value still open.

        Typed ``Any``: types-PyYAML's stubs changed this method's signature (``index`` may be a
        node, the result never None since 6.0.12.20261223), and both must check.
        """
        event = self.peek_event()  # type: ignore[no-untyped-call]
        mark: Any = event.start_mark
        if isinstance(event, yaml.AliasEvent):
            if event.anchor in self._open_anchors:
                raise yaml.composer.ComposerError(
                    None,
                    None,
                    f"the alias *{event.anchor} lies inside the value it names (a recursive alias)",
                    mark,
                )
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise yaml.composer.ComposerError(
                None, None, f"values nested more than {MAX_DEPTH} levels deep", mark
            )
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self._open_anchors.append(anchor)
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1
            if anchor is not None:
                self._open_anchors.pop()

    def construct_document(self, node: yaml.Node) -> Any:
        """The document's data, once its size with every alias expanded is known to be sane."""
        size = _expanded_size(node, {})
        if size > MAX_VALUES:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"the file expands to {size:,} values with its aliases, more than {MAX_VALUES:,}",
                node.start_mark,
            )
        return super().construct_document(node)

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


def _construct_null(loader: _Loader, node: yaml.ScalarNode) -> object:
    return _EMPTY if node.value == "" else None


_Loader.add_constructor("tag:yaml.org,2002:null", _construct_null)


def _expanded_size(node: yaml.Node, memo: dict[int, int]) -> int:
    """Values under ``node`` counting an aliased node once per use (memoised by identity)."""
    key = id(node)
    if key not in memo:
        memo[key] = 1
        if isinstance(node, yaml.SequenceNode):
            memo[key] += sum(_expanded_size(item, memo) for item in node.value)
        elif isinstance(node, yaml.MappingNode):
            memo[key] += sum(
                _expanded_size(k, memo) + _expanded_size(v, memo) for k, v in node.value
            )
    return memo[key]


def _yaml_problem(error: yaml.YAMLError) -> str:
    """'YAML syntax error at line L, column C: what' (1-based, as editors count)."""
    mark = getattr(error, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    if isinstance(error, yaml.reader.ReaderError):  # a character YAML does not allow
        where = f" at character {error.position + 1}"
        code = error.character if isinstance(error.character, int) else ord(error.character)
        what = f"the character U+{code:04X} is not allowed ({error.reason})"
    else:
        what = getattr(error, "problem", None) or str(error).splitlines()[0]
    context = getattr(error, "context", None)
    return f"YAML syntax error{where}: {what}" + (f" ({context})" if context else "")


# --- merging and overrides -----------------------------------------------------------------


def _merge(
    base: Mapping[Any, Any], over: Mapping[Any, Any], label: str, sources: Sources, at: KeyPath
) -> dict[Any, Any]:
    """``over`` merged onto ``base``: mappings key by key, other values replace; sources noted."""
    out = dict(base)
    for key, value in over.items():
        path = (*at, key)
        if isinstance(out.get(key), dict) and isinstance(value, dict):
            out[key] = _merge(out[key], value, label, sources, path)
            continue
        for known in [p for p in sources if p[: len(path)] == path]:
            del sources[known]
        out[key] = value
        _note_sources(value, path, label, sources)
    return out


def _note_sources(value: Any, path: KeyPath, label: str, sources: Sources) -> None:
    if isinstance(value, dict) and value:
        for key, item in value.items():
            _note_sources(item, (*path, key), label, sources)
    else:
        sources[path] = label


def _apply_overrides(
    data: dict[str, Any], overrides: Sequence[str], source: str, sources: Sources, root: Root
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
            value = _without_empty(yaml.load(raw, Loader=_Loader), tuple(parts), root)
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
