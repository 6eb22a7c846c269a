"""Gait reference: Fourier series, the paper's and the refit gait, fitting and trial readers.

Public API: :class:`FourierSeries`; :class:`GaitReference`, :func:`load_gait` (presets
``"opensim_refit"``, the default, and ``"paper"``); :func:`fit`, :func:`fit_fourier_shared`,
:class:`FitResult` (Table 4); :func:`read_storage`, :func:`read_csv`, :func:`read_table`
(OpenSim ``.mot``/``.sto`` and CSV); :func:`detect_gait_events`.
"""

from exo_rl.gait.events import GaitEvents, detect_gait_events
from exo_rl.gait.fitting import FitResult, fit, fit_fourier_shared
from exo_rl.gait.reference import (
    DEFAULT_PRESET,
    PRESETS,
    GaitReference,
    GaitState,
    load_gait,
    paper_gait,
    refit_gait,
)
from exo_rl.gait.series import FourierSeries
from exo_rl.gait.storage import Storage, StorageFormatError, read_csv, read_storage, read_table

__all__ = [
    "DEFAULT_PRESET",
    "PRESETS",
    "FitResult",
    "FourierSeries",
    "GaitEvents",
    "GaitReference",
    "GaitState",
    "Storage",
    "StorageFormatError",
    "detect_gait_events",
    "fit",
    "fit_fourier_shared",
    "load_gait",
    "paper_gait",
    "read_csv",
    "read_storage",
    "read_table",
    "refit_gait",
]
