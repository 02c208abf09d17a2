"""Cheaper spellings of small numpy operations, with bit-identical results.

On arrays of a few dozen elements the cost of a numpy call is its dispatch, not its
arithmetic (0.4–1 µs per call on the benchmark machine). These helpers do the same IEEE
operations as their plain spellings, with less of that overhead:

* :func:`scalar`: ``array * s`` with a 0-d float64 array ``s`` is the same product as
  with the Python float, but skips numpy's per-call promotion of Python scalars
  (~0.3 µs per operation);
* :func:`count_nonzero`, :func:`any_true`, :func:`all_true`: numpy's C
  ``count_nonzero`` without the Python wrappers of ``np.count_nonzero``,
  ``ndarray.any`` and ``ndarray.all`` (~0.3–0.6 µs per call);
* :data:`solve`: the gufunc behind ``np.linalg.solve`` without its Python wrapping.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "MINUS_ONE",
    "NAN",
    "ONE",
    "TINY",
    "ZERO",
    "all_true",
    "any_true",
    "count_nonzero",
    "scalar",
    "solve",
]

try:  # the C function behind np.count_nonzero, without its Python wrapper
    from numpy._core._multiarray_umath import count_nonzero as _count_nonzero
except ImportError:  # pragma: no cover - other numpy versions
    _count_nonzero = np.count_nonzero

count_nonzero: Any = _count_nonzero

try:  # the gufunc behind np.linalg.solve, without its ~2 µs of Python wrapping
    from numpy.linalg import _umath_linalg

    solve: Any = _umath_linalg.solve1
    solve(np.eye(2), np.ones(2))
except (ImportError, AttributeError, TypeError):  # pragma: no cover - other numpy versions
    solve = np.linalg.solve


def scalar(x: float) -> np.ndarray:
    """A read-only 0-d float64 array holding ``x`` (see the module docstring)."""
    out = np.array(float(x))
    out.flags.writeable = False
    return out


ZERO = scalar(0.0)
ONE = scalar(1.0)
MINUS_ONE = scalar(-1.0)
TINY = scalar(1e-300)
NAN = scalar(np.nan)


def any_true(x: np.ndarray) -> bool:
    """``bool(x.any())`` (any element non-zero; NaN counts as non-zero, as in numpy)."""
    return bool(_count_nonzero(x))


def all_true(x: np.ndarray) -> bool:
    """``bool(x.all())`` (every element non-zero)."""
    return bool(_count_nonzero(x) == x.size)
