"""The CPU-independent arithmetic of ``knotgraph._numeric`` against numpy's own functions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from knotgraph._numeric import arctan2, dot, exp, matmul, norm
from knotgraph.exceptions import InvalidArgumentError

finite = st.floats(-1e6, 1e6, allow_nan=False)
vectors = st.integers(1, 6).flatmap(
    lambda n: st.tuples(
        st.lists(finite, min_size=n, max_size=n), st.lists(finite, min_size=n, max_size=n)
    )
)


@given(vectors)
def test_dot_and_norm_agree_with_numpy(pair: tuple[list[float], list[float]]) -> None:
    a, b = np.array(pair[0]), np.array(pair[1])
    scale = float(np.abs(a) @ np.abs(b)) + 1.0
    assert math.isclose(dot(a, b), float(np.dot(a, b)), rel_tol=1e-12, abs_tol=1e-12 * scale)
    assert math.isclose(norm(a), float(np.linalg.norm(a)), rel_tol=1e-12, abs_tol=1e-100)


@given(st.lists(st.tuples(finite, finite), min_size=1, max_size=20))
def test_arctan2_is_numpys_to_a_few_ulps_and_keeps_the_shape(
    points: list[tuple[float, float]],
) -> None:
    y = np.array([p[0] for p in points]).reshape(-1, 1)
    x = np.array([p[1] for p in points]).reshape(-1, 1)
    got = arctan2(y, x)
    assert got.shape == y.shape
    np.testing.assert_allclose(got, np.arctan2(y, x), rtol=1e-14, atol=1e-300)


@given(st.lists(st.floats(-700, 700), min_size=1, max_size=20))
def test_exp_is_numpys_to_a_few_ulps(values: list[float]) -> None:
    np.testing.assert_allclose(exp(values), np.exp(values), rtol=1e-14)


def test_matmul_multiplies_rows_by_a_matrix() -> None:
    rng = np.random.default_rng(0)
    a, m = rng.normal(size=(5, 3)), rng.normal(size=(3, 2))
    np.testing.assert_allclose(matmul(a, m), a @ m, rtol=1e-13)
    assert matmul(a[0], m).shape == (2,)


def test_dot_names_mismatched_lengths() -> None:
    with pytest.raises(InvalidArgumentError, match="lengths 2 and 3"):
        dot([1.0, 2.0], [1.0, 2.0, 3.0])
