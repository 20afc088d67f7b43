"""Array arithmetic that gives the same bits on every CPU.

numpy picks its inner loops by the CPU it runs on: with AVX-512, ``np.arctan2``, ``np.exp``,
``np.log``, ``np.arccos`` and float powers use other approximations than without (they differ
in the last bit), and ``np.dot``, ``@`` and ``np.linalg.norm`` of a whole array call the BLAS
library, whose kernels (chosen by CPU, ``OPENBLAS_CORETYPE``) sum in different orders. The
catalogue's layouts and the simulated cables are chaotic in their inputs: one such bit grew into
a different knot drawing, and into a different benchmark episode (``benchmarks/SIM_RESULTS.md``).
These helpers use only what is the same everywhere: element-wise ``+ - * /`` and ``sqrt``
(correctly rounded in every loop), numpy's reductions (a fixed order), ``einsum`` (its own loops)
and the C library's scalar functions through :mod:`math`.
``tests/test_numeric.py`` checks them against numpy; ``tests/test_determinism.py`` and
``tests/sim/test_cpu_paths.py`` compare results with numpy's
optional CPU features and BLAS kernels switched off.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeAlias

import numpy as np
import numpy.typing as npt

from knotgraph.exceptions import InvalidArgumentError

__all__ = ["arctan2", "dot", "exp", "matmul", "norm"]

FloatArray: TypeAlias = npt.NDArray[np.float64]


def norm(vector: npt.ArrayLike) -> float:
    """The Euclidean length of one vector (``np.linalg.norm`` of a 1-D array calls BLAS).

    Examples
    --------
    >>> norm([3.0, 4.0])
    5.0
    """
    return math.hypot(*np.asarray(vector, dtype=float).ravel().tolist())


def dot(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """The dot product of two vectors, summed in order (``np.dot`` and ``@`` call BLAS).

    Examples
    --------
    >>> dot([1.0, 2.0], [3.0, 4.0])
    11.0
    """
    x = np.asarray(a, dtype=float).ravel().tolist()
    y = np.asarray(b, dtype=float).ravel().tolist()
    if len(x) != len(y):
        raise InvalidArgumentError(f"dot of vectors of lengths {len(x)} and {len(y)}")
    total = 0.0
    for u, v in zip(x, y, strict=True):
        total += u * v
    return total


def matmul(a: npt.ArrayLike, b: npt.ArrayLike) -> FloatArray:
    """``a @ b`` for a (..., k) array and a (k, m) matrix, through ``einsum``'s own loops.

    Examples
    --------
    >>> matmul([[1.0, 2.0]], [[0.0, 1.0], [1.0, 0.0]]).tolist()
    [[2.0, 1.0]]
    """
    out: FloatArray = np.einsum(
        "...j,jk->...k", np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    )
    return out


def _elementwise(function: Callable[..., float], *arrays: npt.ArrayLike) -> FloatArray:
    """`function` of the broadcast `arrays`, element by element, as a float array."""
    parts = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in arrays))
    values = list(map(function, *(x.ravel().tolist() for x in parts)))
    return np.asarray(values, dtype=float).reshape(parts[0].shape)


def arctan2(y: npt.ArrayLike, x: npt.ArrayLike) -> FloatArray:
    """``np.arctan2``, element by element through :func:`math.atan2`.

    Examples
    --------
    >>> arctan2([1.0, 0.0], [0.0, -1.0]).round(6).tolist()
    [1.570796, 3.141593]
    """
    return _elementwise(math.atan2, y, x)


def exp(x: npt.ArrayLike) -> FloatArray:
    """``np.exp``, element by element through :func:`math.exp`.

    Examples
    --------
    >>> exp([0.0, 1.0]).round(6).tolist()
    [1.0, 2.718282]
    """
    return _elementwise(math.exp, x)
