"""The Table 4 comparison: fits of gait columns beside the paper's values (one row per fit).

Shared by ``python -m exo_rl.gait fit`` and the paper analysis (:mod:`exo_rl.studies.paper`),
each of which lays the rows out where it shows them (a console table, a Markdown table).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from exo_rl.gait.fitting import (
    KINDS,
    PAPER_TABLE4,
    PAPER_TABLE4_ORDER,
    FitResult,
    fit,
    fit_fourier_shared,
)
from exo_rl.gait.storage import Storage

DEFAULT_ORDER = 8


@dataclass(frozen=True)
class TableRow:
    """One line of the fit table.

    Attributes:
        column: fitted column name.
        kind: model kind ("fourier", "gauss", "sin").
        order: N of the model.
        adjusted_r2: adjusted R² of the fit.
        rmse: RMSE, in ``unit``.
        unit: unit of the column ("deg" / "rad" from the file's inDegrees; "" if unknown).
        omega: ω in rad/s for fourier fits, else None.
        paper: the paper's (adjusted R², RMSE in deg) for this column/kind/order, else None.
    """

    column: str
    kind: str
    order: int
    adjusted_r2: float
    rmse: float
    unit: str
    omega: float | None
    paper: tuple[float, float] | None


def fit_rows(
    storage: Storage,
    columns: Sequence[str],
    kinds: Sequence[str] = KINDS,
    order: int = DEFAULT_ORDER,
    shared_omega: bool = False,
) -> list[TableRow]:
    """Fits every column with every kind; one row per (column, kind), columns outermost.

    Args:
        storage: the table (time in s).
        columns: names of the columns to fit.
        kinds: model kinds, see :data:`exo_rl.gait.fitting.KINDS`.
        order: N of every model.
        shared_omega: fit all fourier models with one shared ω (:func:`fit_fourier_shared`).

    Raises:
        ValueError: unknown column or kind, or data the fits reject.
    """
    data = {name: storage.column(name) for name in columns}
    results = _fit_all(storage.time, data, kinds, order, shared_omega)
    unit = {True: "deg", False: "rad", None: ""}[storage.in_degrees]
    # The paper's values are in degrees, of order-8 fits.
    in_paper = order == PAPER_TABLE4_ORDER and storage.in_degrees is not False
    return [
        TableRow(
            column=name,
            kind=kind,
            order=order,
            adjusted_r2=results[name, kind].adjusted_r2,
            rmse=results[name, kind].rmse,
            unit=unit,
            omega=results[name, kind].params["w"] if kind == "fourier" else None,
            paper=PAPER_TABLE4.get((name, kind)) if in_paper else None,
        )
        for name in data
        for kind in kinds
    ]


def _fit_all(
    time: NDArray[np.float64],
    data: dict[str, NDArray[np.float64]],
    kinds: Sequence[str],
    order: int,
    shared_omega: bool,
) -> dict[tuple[str, str], FitResult]:
    """Fits of every (column, kind); fourier ones with one shared ω if asked."""
    results: dict[tuple[str, str], FitResult] = {}
    if shared_omega and "fourier" in kinds:
        shared = fit_fourier_shared(time, list(data.values()), order)
        results.update({(name, "fourier"): r for name, r in zip(data, shared, strict=True)})
    for name, y in data.items():
        for kind in kinds:
            if (name, kind) not in results:
                try:
                    results[name, kind] = fit(time, y, kind, order)
                except ValueError as exc:
                    raise ValueError(f"column {name!r}: {exc}") from exc
    return results
