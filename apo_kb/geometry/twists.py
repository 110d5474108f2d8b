"""Instantaneous motions a contact state allows: the cone of twists in six dimensions.

A contact point ``p`` with unit normal ``n`` (from the environment into the
part) allows the twists ``(v, w)`` (``v`` the velocity of a reference point
``o``, ``w`` the angular velocity) that do not push ``p`` into the environment:

    n . (v + w x (p - o)) = n . v + ((p - o) x n) . w  >=  0.

All points together give the polyhedral cone ``{t : A t >= 0}`` in six
dimensions, the rotational counterpart of the ten relations' cone of
translations (:mod:`apo_kb.geometry.relations`). Two parts of it are computed:

* the **lineality space** ``{t : A t = 0}``, the motions allowed both ways:
  from the singular vectors of ``A``, a twist counting as free when no point's
  normal speed exceeds :data:`TWIST_EPS` of the largest speed a unit twist
  gives. The normals come from the global surfaces' equations (a bore's pass
  through its axis, a socket's through its centre), so the rows are exact
  whatever the observation's error and no angular tolerance is needed: with
  one, a thread's helix (2 to 4 degrees) would not be told from a turn;
* the **dimension of the cone**, by one linear program (scipy's HiGHS, the
  one 001's relations use in :data:`APO_REFERENCE`'s form: maximise the slack
  of every constraint; those that stay at zero are the implicit equalities).
  An LP and not an exact vertex enumeration: contacts of tessellated curved
  surfaces give thousands of constraints, and the LP's cost grows with them
  linearly where a double description's does not.

From the lineality's rotational part follow the rotational freedoms: how many
independent rotations are free, about which axis (its point and the pitch of
a screw) or about which point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .vectors import canonical_sign

__all__ = ["TwistFreedom", "twist_freedom"]

#: A rank below this share of the largest singular value is no rank.
RANK_EPS = 1e-6
#: A normal speed below this share of a unit twist's largest speed is none.
TWIST_EPS = 1e-6


@dataclass(frozen=True)
class TwistFreedom:
    """The twists a set of contact points allows.

    Attributes
    ----------
    free : (k, 6) float
        An orthonormal basis of the twists allowed both ways, each ``(v, w * L)``
        with ``v`` at ``reference`` (mm per unit time) and ``L`` = ``length``.
    rotations : int
        How many independent rotations are free both ways (0 to 3).
    translations : int
        How many independent translations are free both ways.
    axis : (3,) float or None
        With one free rotation: its axis direction.
    point : (3,) float or None
        A point of that axis; None where a free translation across the axis
        lets it be anywhere (a block spinning on a table).
    pitch : float or None
        With one free rotation: the advance per radian along the axis (0 for a
        pure rotation; a thread's pitch / 2 pi for a screw).
    centre : (3,) float or None
        With three free rotations about one point (a ball in its socket): the point.
    cone_dim : int or None
        Dimension of the whole cone (motions allowed at least one way); None
        when it was not asked for (``twist_freedom(..., cone=False)``).
    tips : int or None
        Rotations allowed one way only (a block on a table tips about two axes).
    reference : (3,) float
        The point ``v`` is measured at.
    length : float
        The length that scales rotations to speeds (the contact points' spread).
    """

    free: np.ndarray
    rotations: int
    translations: int
    axis: np.ndarray | None
    point: np.ndarray | None
    pitch: float | None
    centre: np.ndarray | None
    cone_dim: int | None
    tips: int | None
    reference: np.ndarray
    length: float

    @property
    def advance_per_turn(self) -> float | None:
        """With one free rotation: how far it advances a turn (signed: + right-hand)."""
        return None if self.pitch is None else 2 * math.pi * self.pitch

    def summary(self, unit: str = "mm") -> str:
        """One line: what is free both ways, about which axis or point, and one way only."""
        def vec(x):
            return ", ".join(f"{round(float(v), 6) + 0.0:.4g}" for v in x)

        parts = [f"{self.rotations} rotation(s) and {self.translations} translation(s) free both ways"]
        if self.axis is not None:
            parts.append(f"axis ({vec(self.axis)})" + (f" through ({vec(self.point)})" if self.point is not None
                                                       else " anywhere (a free translation crosses it)"))
            if self.pitch and abs(self.pitch) > 1e-6 * max(self.length, 1.0):
                parts.append(f"advancing {abs(self.advance_per_turn):.4g} {unit} a turn "
                             f"({'right' if self.pitch > 0 else 'left'}-hand)")
        if self.centre is not None:
            parts.append(f"about ({vec(self.centre)})")
        if self.cone_dim is not None:
            parts.append(f"{self.tips} rotation(s) one way only; twist cone of dimension {self.cone_dim}")
        return "; ".join(parts)

    def to_dict(self) -> dict:
        def vec(x):
            return None if x is None else [round(float(v), 6) + 0.0 for v in x]

        return {"rotations": self.rotations, "translations": self.translations, "axis": vec(self.axis),
                "point": vec(self.point), "pitch": None if self.pitch is None else round(self.pitch, 6) + 0.0,
                "advance_per_turn": None if self.pitch is None else round(self.advance_per_turn, 6) + 0.0,
                "centre": vec(self.centre), "cone_dim": self.cone_dim, "tips": self.tips,
                "free_twists": len(self.free)}


def _rank(m: np.ndarray) -> int:
    if m.size == 0:
        return 0
    s = np.linalg.svd(m, compute_uv=False)
    return int((s > RANK_EPS * max(1.0, float(s.max()))).sum())


def _free_basis(a: np.ndarray, margin: float) -> np.ndarray:
    """An orthonormal basis of the twists every row of ``a`` allows both ways."""
    if len(a) == 0:
        return np.eye(6)
    # all of V (6 x 6), never U (m x m: a socket's thousands of points)
    _, s, vt = np.linalg.svd(a, full_matrices=len(a) < 6)
    s = np.concatenate([s, np.zeros(6 - len(s))]) if len(s) < 6 else s
    out = []
    for j in np.argsort(s):
        if float(np.abs(a @ vt[j]).max()) > margin:
            break
        out.append(vt[j])
    return np.array(out).reshape(-1, 6)


def _implicit(a: np.ndarray, margin: float) -> np.ndarray:
    """Which rows of ``A t >= 0`` hold with equality on the whole cone (boolean mask).

    One LP maximises the slacks ``s`` of the rows not yet known to open, over
    the cone (``A t >= -margin``, ``|t| <= 1``): a row whose slack comes out
    positive opens, and the LP runs again on the others until none does. One
    LP alone is not enough: its optimum is a vertex, which can close a row that
    another twist opens (a wedge in a groove, thinned to 24 points, kept one
    of its 24 rows shut and read the cone as of dimension 5; it is 6).
    """
    from scipy import sparse  # heavy: only a rotational analysis pays for it
    from scipy.optimize import linprog

    m = len(a)
    shut = np.ones(m, bool)
    cone = sparse.csr_matrix(-a)
    while shut.any():
        rows = np.flatnonzero(shut)
        k = len(rows)
        # variables (t, s): A_rows t >= s - margin for the undecided rows, A t >= -margin
        # for all; sparse, as the slacks' identity is k x k (a socket's thousands of points)
        pick = sparse.csr_matrix((np.ones(k), (np.arange(k), np.arange(k))), shape=(k, k))
        a_ub = sparse.vstack([sparse.hstack([sparse.csr_matrix(-a[rows]), pick]),
                              sparse.hstack([cone, sparse.csr_matrix((m, k))])], format="csr")
        c = np.concatenate([np.zeros(6), -np.ones(k)])
        res = linprog(c, A_ub=a_ub, b_ub=np.full(k + m, margin), bounds=[(-1, 1)] * 6 + [(0, 1)] * k,
                      method="highs")
        if res.status != 0:  # cannot happen for a feasible box; say every undecided row is one
            break
        opened = res.x[6:] > 4.0 * margin
        if not opened.any():
            break
        shut[rows[opened]] = False
    return shut


def twist_freedom(points, normals, reference=None, eps: float = TWIST_EPS, cone: bool = True) -> TwistFreedom:
    """The twists the contact points allow.

    Parameters
    ----------
    points : (m, 3) float
        Contact points, world frame.
    normals : (m, 3) float
        Unit normals at them, from the environment into the part.
    reference : (3,) float, optional
        Where ``v`` is measured (default: the points' centroid).
    eps : float
        A twist is free when no point's normal speed exceeds this share of the
        largest speed a unit twist gives.
    cone : bool
        Also the cone's dimension and the one-way rotations (one LP or more);
        without, only what is free both ways (the clean-up's question).
    """
    p = np.asarray(points, float).reshape(-1, 3)
    n = np.asarray(normals, float).reshape(-1, 3)
    if reference is not None:
        o = np.asarray(reference, float)
    else:
        o = p.mean(axis=0) if len(p) else np.zeros(3)
    length = max(float(np.linalg.norm(p - o, axis=1).max()) if len(p) else 1.0, 1e-9)
    a = np.hstack([n, np.cross(p - o, n) / length])
    free = _free_basis(a, eps)
    w = free[:, 3:] / length
    rotations = _rank(w)
    translations = len(free) - rotations
    axis = point = pitch = centre = None
    if rotations:
        # the free translations, and the rotations with them projected out
        trans = _translation_basis(free)
        rot = _rotation_part(free, trans)
        if rotations == 1:
            axis, point, pitch = _screw_axis(rot[0], trans, o, length)
        elif rotations == 3 and translations == 0:  # with a free translation the point moves along it
            centre = _common_point(rot, o, length)
    if not cone:
        return TwistFreedom(free, rotations, translations, axis, point, pitch, centre, None, None, o, length)
    # the cone's linear span: the twists its implicit equalities allow both ways
    span = _free_basis(a[_implicit(a, eps)], eps) if len(a) else np.eye(6)
    tips = max(0, _rank(span[:, 3:]) - rotations)
    return TwistFreedom(free, rotations, translations, axis, point, pitch, centre, len(span), tips, o, length)


def _translation_basis(free: np.ndarray) -> np.ndarray:
    """An orthonormal basis (k, 3) of the pure translations in span(free)."""
    if len(free) == 0:
        return np.zeros((0, 3))
    # twists of span(free) with w = 0: the null space of free[:, 3:]^T
    _, s, vt = np.linalg.svd(free[:, 3:].T, full_matrices=True)
    k = int((s > RANK_EPS).sum())
    coeffs = vt[k:]
    t = coeffs @ free[:, :3]
    if len(t) == 0:
        return np.zeros((0, 3))
    _, s2, vt2 = np.linalg.svd(t, full_matrices=False)
    return vt2[s2 > RANK_EPS]


def _rotation_part(free: np.ndarray, trans: np.ndarray) -> np.ndarray:
    """The twists of span(free) orthogonal to its pure translations, with w != 0."""
    q = np.hstack([trans, np.zeros((len(trans), 3))])
    rest = free - (free @ q.T) @ q
    _, s, vt = np.linalg.svd(rest, full_matrices=False)
    return vt[s > RANK_EPS]


def _screw_axis(twist, trans, o, length):
    v, w = twist[:3], twist[3:] / length
    ww = float(w @ w)
    a = canonical_sign(w / math.sqrt(ww))
    pitch = float(a @ v) / float(a @ w)
    if len(trans) and float(np.linalg.norm(trans @ a)) > 1 - 1e-6:
        pitch = 0.0  # the axial translation is free: the pure rotation is too
    across = trans - np.outer(trans @ a, a) if len(trans) else np.zeros((0, 3))
    point = None if len(across) and float(np.linalg.norm(across)) > 1e-6 else o + np.cross(w, v) / ww
    return a, point, pitch


def _common_point(rot, o, length):
    """The point ``c`` with ``v_j = (c - o) x w_j`` for every rotation, or None."""
    rows, rhs = [], []
    for t in rot:
        v, w = t[:3], t[3:] / length
        # (c - o) x w = -[w]x (c - o)
        rows.append(-np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]))
        rhs.append(v)
    m, b = np.vstack(rows), np.concatenate(rhs)
    d, *_ = np.linalg.lstsq(m, b, rcond=None)
    if float(np.linalg.norm(m @ d - b)) > 1e-6 * max(1.0, float(np.linalg.norm(b))):
        return None
    return o + d

