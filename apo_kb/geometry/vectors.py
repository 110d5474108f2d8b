"""Vector helpers: the one home of small 3-D conventions.

Plain-float versions (``dot3``, ``cross3``) exist beside the numpy ones because
the classifier calls them on single vectors, where numpy's per-call overhead is
larger than the arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from ..tolerances import ZERO_LENGTH

__all__ = ["snapped", "norm_vector", "plane_basis_from_normal", "moved_axis", "perpendicular_to_vector", "cross_rows",
           "row_norms", "canonical_sign", "canonical_sign_plain", "plane_basis_plain", "dot3", "cross3", "sub3", "json_rounded", "JSON_DIGITS",
           "PLAIN_LIMIT"]

#: Decimal places of every vector and number written to JSON output: well below
#: any tolerance (micrometres in millimetre scenes), and no float noise.
JSON_DIGITS = 6

#: Up to this many vectors, a loop over them runs on plain floats: numpy's cost
#: per call (a microsecond or two) is more than the arithmetic. The sets a
#: recognised step hands the classifier are this small.
PLAIN_LIMIT = 32


def fan_coordinates(w, n1, n2) -> tuple[float, float]:
    """Coordinates ``(a, b)`` of vector ``w`` (3,) projected into the plane of
    unit vectors ``n1``, ``n2`` (3,), not parallel: its part there is
    ``a n1 + b n2``, so it lies between them where both are at least 0."""
    c, p1, p2 = float(n1 @ n2), float(w @ n1), float(w @ n2)
    return (p1 - c * p2) / (1.0 - c * c), (p2 - c * p1) / (1.0 - c * c)


def norm_vector(v) -> np.ndarray:
    """``v`` scaled to unit length (3,); a zero vector is returned unchanged."""
    a = np.asarray(v, dtype=float)
    n = math.sqrt(float(a @ a))
    return a if n <= ZERO_LENGTH else a / n


def perpendicular_to_vector(v) -> np.ndarray:
    """A unit vector (3,) perpendicular to unit ``v``: ``v x e_x``, or ``v x e_y``
    when ``v`` is near the x axis."""
    return plane_basis_from_normal(v)[0]


def plane_basis_from_normal(n) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors ``(e1, e2)`` spanning the plane normal to unit ``n``,
    right-handed with it (``e1 x e2 = n``)."""
    e1, e2 = plane_basis_plain(np.asarray(n, dtype=float).tolist())
    return np.array(e1), np.array(e2)


def moved_axis(axis, point, x) -> tuple[np.ndarray, np.ndarray]:
    """An axis (unit ``axis`` (3,) through ``point`` (3,)) tilted by ``x[0]``,
    ``x[1]`` and shifted by ``x[2]``, ``x[3]`` along the basis of its normal
    plane: the four parameters of a least-squares fit of an axis."""
    e1, e2 = plane_basis_from_normal(axis)
    a = axis + x[0] * e1 + x[1] * e2
    return a / np.linalg.norm(a), point + x[2] * e1 + x[3] * e2


def plane_basis_plain(n) -> tuple[tuple, tuple]:
    """:func:`plane_basis_from_normal` on a sequence of three floats, as tuples."""
    x, y, z = n
    e1 = cross3((x, y, z), (1.0, 0.0, 0.0) if abs(x) < 0.9 else (0.0, 1.0, 0.0))
    k = 1.0 / math.sqrt(dot3(e1, e1))
    e1 = (e1[0] * k, e1[1] * k, e1[2] * k)
    return e1, cross3((x, y, z), e1)


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (np.cross costs ~40 us a call)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
                     a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def row_norms(a: np.ndarray) -> np.ndarray:
    """Euclidean lengths (n,) of the rows of an (n, 3) array."""
    return np.sqrt(np.einsum("ij,ij->i", a, a))


def unit_rows(a: np.ndarray) -> np.ndarray:
    """The rows of an (n, 3) array scaled to unit length (none may be zero)."""
    return a / row_norms(a)[:, None]


def canonical_sign(v) -> np.ndarray:
    """``v`` or ``-v``, unit, whichever has its largest-magnitude component positive:
    the one representative of an axis."""
    return np.array(canonical_sign_plain(np.asarray(v, dtype=float).tolist()))


def canonical_sign_plain(c) -> tuple:
    """:func:`canonical_sign` on a sequence of three floats, as a tuple."""
    k = 1.0 / math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
    if max(c, key=abs) < 0:
        k = -k
    return (c[0] * k, c[1] * k, c[2] * k)


def dot3(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross3(a, b) -> tuple[float, float, float]:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def sub3(a, b) -> tuple[float, float, float]:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


#: Components of a unit direction smaller than this are float noise (a cosine of
#: 90 degrees is 6e-17): written as exact zeros.
NOISE = 1e-12


def snapped(v) -> np.ndarray:
    """``v`` (any shape) with components below :data:`NOISE` set to 0 and no -0:
    the direction a person reads, unchanged for any tolerance."""
    a = np.asarray(v, float)
    return np.where(np.abs(a) < NOISE, 0.0, a) + 0.0


def json_rounded(value, digits: int = JSON_DIGITS):
    """``value`` (a number, an array or a nested list) as JSON-ready Python
    numbers rounded to ``digits`` places, with ``-0.0`` written as ``0.0``;
    ``None`` stays ``None``."""
    if value is None:
        return None
    a = np.round(np.asarray(value, dtype=float), digits) + 0.0  # + 0.0 turns -0.0 into 0.0
    return a.tolist()
