"""Readers of OpenSim Storage files (``.mot``, ``.sto``) and plain CSV tables.

An OpenSim Storage file is a text header ended by a line ``endheader``: the first line is the
table's name, ``key=value`` lines (``version=1``, ``nRows=73``, ``nColumns=24``,
``inDegrees=yes``) and free text may follow. Then comes a whitespace-separated table whose first
row holds the column names, ``time`` (s) among them. Angles stay in the file's unit: degrees when
the header says ``inDegrees=yes``, radians when ``no``; :meth:`Storage.column_rad` converts.

All readers validate what they read and raise :class:`StorageFormatError` with the file, the
line number (1-based) and what was expected.
"""

from __future__ import annotations

import csv
import difflib
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

STORAGE_SUFFIXES = (".mot", ".sto")
CSV_SUFFIXES = (".csv",)
_IN_DEGREES = {"yes": True, "no": False}


class StorageFormatError(ValueError):
    """A table file that breaks its format; the message names the file, line and expectation."""


@dataclass(frozen=True)
class Storage:
    """A table of time series read from a file.

    Attributes:
        path: the file read.
        name: the table's name (Storage: first header line; CSV: the file's stem).
        header: the header's ``key=value`` entries, e.g. ``{"inDegrees": "yes", "nRows": "73"}``.
        in_degrees: True for ``inDegrees=yes``, False for ``no``, None when the file does not say
            (always None for CSV). OpenSim sets it per file: it tells the unit of the angle
            columns only, not of translations, forces or moments in the same table.
        time: sample times, shape (n,), s, strictly increasing.
        columns: every column of the file in file order (the time column included), each shape
            (n,), in the file's units; arrays are read-only.
    """

    path: Path
    name: str
    header: dict[str, str]
    in_degrees: bool | None
    time: FloatArray
    columns: dict[str, FloatArray]

    @property
    def column_names(self) -> tuple[str, ...]:
        """Names of all columns, in file order."""
        return tuple(self.columns)

    def column(self, name: str) -> FloatArray:
        """Column ``name``, shape (n,), in the file's unit.

        Raises:
            ValueError: unknown column; the message suggests the closest names.
        """
        if name not in self.columns:
            raise ValueError(f"{self.path}: no column {name!r}{_suggest(name, self.columns)}")
        return self.columns[name]

    def column_rad(self, name: str) -> FloatArray:
        """Angle column ``name`` in rad, shape (n,): converted only when ``in_degrees`` is True.

        Raises:
            ValueError: unknown column, or the header does not state ``inDegrees``.
        """
        values = self.column(name)
        if self.in_degrees is None:
            raise ValueError(
                f"{self.path}: the header does not say inDegrees=yes|no, so the unit of "
                f"{name!r} is unknown; convert it yourself"
            )
        return np.deg2rad(values) if self.in_degrees else values.copy()


def read_storage(path: str | os.PathLike[str]) -> Storage:
    """Reads and validates an OpenSim Storage file (``.mot`` / ``.sto``).

    Args:
        path: the file.

    Returns:
        The table; ``time`` from its ``time`` column, s.

    Raises:
        StorageFormatError: no ``endheader``, bad header values, ragged or non-numeric rows,
            nRows/nColumns disagreeing with the table, no ``time`` column, time not increasing.
        OSError: the file cannot be read.
    """
    p = Path(path)
    lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise StorageFormatError(
            f"{p}: line {len(lines)}: expected a line 'endheader' closing the header, found none"
        )
    name, header, key_lines = _parse_header(p, lines[:end])
    body = [(i + 1, line.split()) for i, line in enumerate(lines) if i > end and line.strip()]
    if not body:
        raise StorageFormatError(f"{p}: line {end + 1}: expected a row of column names after it")
    (names_line, names), rows = body[0], body[1:]
    storage = _build(p, name, header, names_line, names, rows, "time")
    _check_counts(p, header, key_lines, len(names), len(rows))
    return storage


def read_csv(path: str | os.PathLike[str], time_column: str = "time") -> Storage:
    """Reads and validates a comma-separated table with a header row of column names.

    Lines starting with ``#`` and blank lines are skipped anywhere in the file.

    Args:
        path: the file.
        time_column: name of the column holding the sample times, s.

    Returns:
        The table, with ``in_degrees`` None and an empty ``header``.

    Raises:
        StorageFormatError: no header row, ragged or non-numeric rows, no time column, time
            not strictly increasing.
        OSError: the file cannot be read.
    """
    p = Path(path)
    lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
    body = [
        (i + 1, [field.strip() for field in next(csv.reader([line]))])
        for i, line in enumerate(lines)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not body:
        raise StorageFormatError(f"{p}: line {len(lines)}: expected a header row, found none")
    (names_line, names), rows = body[0], body[1:]
    return _build(p, p.stem, {}, names_line, names, rows, time_column)


def read_table(path: str | os.PathLike[str]) -> Storage:
    """Reads a ``.mot`` / ``.sto`` (OpenSim Storage) or ``.csv`` file, chosen by the suffix.

    Raises:
        StorageFormatError: unsupported suffix, or the file breaks its format.
        OSError: the file cannot be read.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in STORAGE_SUFFIXES:
        return read_storage(p)
    if suffix in CSV_SUFFIXES:
        return read_csv(p)
    raise StorageFormatError(
        f"{p}: unsupported file type {p.suffix!r}; expected one of "
        f"{', '.join(STORAGE_SUFFIXES + CSV_SUFFIXES)}"
    )


def _parse_header(p: Path, lines: list[str]) -> tuple[str, dict[str, str], dict[str, int]]:
    """Name, key=value entries and each key's line number of a Storage header."""
    # OpenSim writes the name first; a file starting with key=value is named by its stem.
    has_name = bool(lines) and "=" not in lines[0]
    name = lines[0].strip() if has_name else p.stem
    header: dict[str, str] = {}
    key_lines: dict[str, int] = {}
    for number, line in enumerate(lines[1:] if has_name else lines, start=2 if has_name else 1):
        key, sep, value = line.partition("=")
        if sep and key.strip():
            header[key.strip()] = value.strip()
            key_lines[key.strip()] = number
    if "inDegrees" in header and header["inDegrees"].lower() not in _IN_DEGREES:
        raise StorageFormatError(
            f"{p}: line {key_lines['inDegrees']}: expected inDegrees=yes or inDegrees=no, "
            f"found inDegrees={header['inDegrees']}"
        )
    return name, header, key_lines


def _check_counts(
    p: Path, header: dict[str, str], key_lines: dict[str, int], n_columns: int, n_rows: int
) -> None:
    """Checks the header's nRows / nColumns, when given, against the table."""
    for key, actual in (("nRows", n_rows), ("nColumns", n_columns)):
        if key not in header:
            continue
        try:
            expected = int(header[key])
        except ValueError:
            raise StorageFormatError(
                f"{p}: line {key_lines[key]}: expected an integer {key}, found {header[key]!r}"
            ) from None
        if expected != actual:
            raise StorageFormatError(
                f"{p}: line {key_lines[key]}: header says {key}={expected} but the table has "
                f"{actual}"
            )


def _build(
    p: Path,
    name: str,
    header: dict[str, str],
    names_line: int,
    names: Sequence[str],
    rows: Sequence[tuple[int, Sequence[str]]],
    time_column: str,
) -> Storage:
    """Validates column names and rows and assembles the Storage."""
    duplicates = sorted({n for n in names if list(names).count(n) > 1})
    if duplicates:
        raise StorageFormatError(f"{p}: line {names_line}: duplicate column names {duplicates}")
    if time_column not in names:
        raise StorageFormatError(
            f"{p}: line {names_line}: expected a column {time_column!r} among the column names"
            f"{_suggest(time_column, names)}"
        )
    if not rows:
        raise StorageFormatError(f"{p}: line {names_line}: expected data rows after the names")
    table = np.array([_parse_row(p, number, fields, names) for number, fields in rows])
    table.setflags(write=False)
    columns = {n: table[:, j] for j, n in enumerate(names)}
    time = columns[time_column]
    steps = np.flatnonzero(np.diff(time) <= 0.0)
    if steps.size:
        k = int(steps[0]) + 1
        raise StorageFormatError(
            f"{p}: line {rows[k][0]}: expected {time_column} strictly increasing, found "
            f"{time[k]:g} after {time[k - 1]:g}"
        )
    in_degrees = _IN_DEGREES.get(header["inDegrees"].lower()) if "inDegrees" in header else None
    return Storage(p, name, header, in_degrees, time, columns)


def _parse_row(p: Path, number: int, fields: Sequence[str], names: Sequence[str]) -> list[float]:
    """The finite numbers of one table row, one per column name."""
    if len(fields) != len(names):
        raise StorageFormatError(
            f"{p}: line {number}: expected {len(names)} values (one per column), "
            f"found {len(fields)}"
        )
    values = []
    for field, column in zip(fields, names, strict=True):
        try:
            value = float(field)
        except ValueError:
            value = float("nan")
        if not np.isfinite(value):
            raise StorageFormatError(
                f"{p}: line {number}: expected a finite number in column {column!r}, "
                f"found {field!r}"
            )
        values.append(value)
    return values


def _suggest(name: str, choices: Sequence[str] | dict[str, FloatArray]) -> str:
    """A '; did you mean ...?' hint with the closest names, or an empty string."""
    close = difflib.get_close_matches(name, list(choices), n=3)
    return f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""


# Signs of OpenSim's gait-model coordinates relative to the clinical angles (Gait2354,
# ``subject01_walk1``): ``hip_flexion`` is flexion positive, ``knee_angle`` is negative in flexion.
OPENSIM_HIP_SIGN = 1.0
OPENSIM_KNEE_SIGN = -1.0


def clinical_from_opensim(hip_flexion: ArrayLike, knee_angle: ArrayLike) -> FloatArray:
    """Clinical (hip flexion, knee flexion) from OpenSim's ``hip_flexion`` and ``knee_angle``.

    Any unit in, the same unit out; shape broadcast(inputs) + (2,).
    """
    hip, knee = np.broadcast_arrays(
        np.asarray(hip_flexion, dtype=np.float64), np.asarray(knee_angle, dtype=np.float64)
    )
    return np.stack([OPENSIM_HIP_SIGN * hip, OPENSIM_KNEE_SIGN * knee], axis=-1)
