"""Vector helpers: one convention each."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from apo_kb.geometry.vectors import canonical_sign, json_rounded, norm_vector, perpendicular_to_vector, plane_basis_from_normal

vectors = arrays(np.float64, 3, elements=st.floats(-10, 10)).filter(lambda v: np.linalg.norm(v) > 1e-3)


@given(vectors)
def test_plane_basis_is_orthonormal_and_right_handed(v):
    n = norm_vector(v)
    e1, e2 = plane_basis_from_normal(n)
    np.testing.assert_allclose([e1 @ e1, e2 @ e2, e1 @ e2, e1 @ n, e2 @ n], [1, 1, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(np.cross(e1, e2), n, atol=1e-12)
    np.testing.assert_allclose(perpendicular_to_vector(n), e1)


@given(vectors)
def test_canonical_sign_is_one_representative_of_an_axis(v):
    np.testing.assert_allclose(canonical_sign(v), canonical_sign(-v), atol=1e-12)
    assert abs(np.linalg.norm(canonical_sign(v)) - 1) < 1e-12


def test_json_rounding_has_no_negative_zero_or_noise():
    assert json_rounded([2.449e-16, -0.0, 1.0000000004]) == [0.0, 0.0, 1.0]
    assert str(json_rounded(-1e-9)) == "0.0"
    assert json_rounded(None) is None
