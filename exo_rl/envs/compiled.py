"""How the environment's step functions are compiled: numba's ``njit``, cached on disk.

Every computation of a step of :class:`exo_rl.envs.exo_assist.ExoAssistEnv` is one function
decorated with :func:`compiled`, in the module named for it (the reward terms in
:mod:`exo_rl.envs.rewards`, the observation in :mod:`exo_rl.envs.observations`, ...), and the
kernels of :mod:`exo_rl.envs.kernels` call them; numba compiles a call of one compiled function
from another into the caller, where LLVM inlines it.

Numba's disk cache keys a function on its own source file only: a kernel cached before an edit
of a function it calls in another module would go on running the old code (numba's cache
notes). :func:`compiled` therefore also keys every function on :func:`source_digest`, a hash
of the sources the step is compiled from (``exo_rl/envs/*.py``, ``exo_rl/names.py``): editing
one of them recompiles the step once.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba
from numba.core.caching import FunctionCache

_F = TypeVar("_F", bound=Callable[..., Any])
Record = Any  # one record of a structured array inside a compiled function (numba types it)

_ENVS = Path(__file__).resolve().parent
# The modules whose functions and constants the compiled step is built from.
STEP_SOURCES = (*sorted(_ENVS.glob("*.py")), _ENVS.parent / "names.py")


@functools.cache
def source_digest() -> str:
    """SHA-256 of the sources in :data:`STEP_SOURCES` (names and contents)."""
    hasher = hashlib.sha256()
    for path in STEP_SOURCES:
        hasher.update(path.name.encode())
        hasher.update(path.read_bytes())
    return hasher.hexdigest()


class _StepCache(FunctionCache):
    """Numba's function cache, its index keyed on :func:`source_digest` as well."""

    def _index_key(self, sig: Any, codegen: Any) -> tuple[Any, ...]:
        key: tuple[Any, ...] = super()._index_key(sig, codegen)  # type: ignore[no-untyped-call]
        return (*key, source_digest())


def compiled(fn: _F) -> _F:
    """Numba's ``njit`` (cached on disk, see the module doc), typed for mypy as ``fn``.

    ``nogil=True``: a call releases the GIL while it runs, so that the envs of
    :class:`exo_rl.training.threaded_vec_env.ThreadedVecEnv` step on several threads at once.
    """
    dispatcher: Any = numba.njit(cache=True, nogil=True)(fn)
    dispatcher._cache = _StepCache(fn)  # type: ignore[no-untyped-call]
    return cast(_F, dispatcher)
