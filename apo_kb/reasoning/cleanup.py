"""The parameter clean-up (000 section 4.6): the observed pose made consistent
with the recognised relation, by the twist theory of the contacts.

Every PL-PL pair asks that the vertices of the manipulated face lie on the
environment plane, every coaxial NC-PC pair that the manipulated axis lie on
the environment axis. Each such demand is a set of contact points ``x`` with
a fixed direction ``u`` (the plane's normal; two directions across the axis)
and a gap ``u . x - u . p``. A small twist ``(v, w)`` at the part's centre
``c`` changes a gap by

    u . v + ((x - c) x u) . w,

the row of :mod:`apo_kb.geometry.twists` for that point. The twists every row
allows both ways (within the world's angular tolerance) are the motions the
contacts leave free: the slide along a shaft, the turn about it, the slide
and spin of a block on a table. The clean-up is the least-squares twist in
their complement, iterated (Gauss-Newton) to an exact fit: it turns the part
about the constrained axes and moves it along the constrained directions,
and leaves the rest as observed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.poses import matrix_about_axis, rotation_angle_deg
from ..geometry.twists import twist_freedom
from ..geometry.vectors import plane_basis_from_normal
from .step import Cleanup, Correction

__all__ = ["cleanup", "NO_TURN_DEG", "CLEANUP_STEPS"]

#: A turn below this (degrees) is the rounding of an exact scene and is not applied.
NO_TURN_DEG = 1e-5

#: Gauss-Newton steps at most; a turn of a degree converges in three.
CLEANUP_STEPS = 12


@dataclass(frozen=True)
class _Demand:
    """One contact's demand: ``points`` (k, 3), observed, each to reach the
    plane ``u . x = offset`` of its direction ``dirs`` (k, 3)."""

    contact: int
    kind: str
    points: np.ndarray
    dirs: np.ndarray
    offsets: np.ndarray
    axis_angle_deg: float | None = None

    def gaps(self, points: np.ndarray) -> np.ndarray:
        return np.einsum("ij,ij->i", points, self.dirs) - self.offsets


def cleanup(report, tolerances=None) -> Cleanup:
    """Clean up the observed pose of the report's manipulated object.

    Parameters
    ----------
    report : ContactReport
        The observed end state.
    tolerances : Tolerances, optional
        Default the world's. A twist no demand's point moves by more than
        ``sin(angle_deg)`` of the largest speed is free and is not corrected.

    Returns
    -------
    Cleanup
        A turn about the part's centre, then a translation; ``freedom`` the
        twists left as observed.
    """
    tol = report.world.tolerances if tolerances is None else tolerances
    m = report.world.objects[report.manipulated]
    demands = [d for k, c in enumerate(report.contacts) if (d := _demand(k, c, m)) is not None]
    if not demands:
        return Cleanup(np.zeros(3), 0.0, ())
    centre = m.world_vertices.mean(axis=0)
    points = np.vstack([d.points for d in demands])
    freedom = twist_freedom(points, np.vstack([d.dirs for d in demands]), reference=centre,
                            eps=math.sin(math.radians(tol.angle_deg)), cone=False)
    rot, t = _solve(demands, centre, freedom)
    if rotation_angle_deg(rot) < NO_TURN_DEG:
        rot = np.eye(3)  # an exact scene's rounding, not a turn
    items = tuple(_correction(d) for d in demands)
    return Cleanup(t, float(np.linalg.norm(t)), items, rot, centre, freedom)


def _solve(demands, centre, freedom):
    """The turn (3, 3) about ``centre`` and the translation (3,) that close
    every demand's gaps along the twists ``freedom`` leaves constrained."""
    length = freedom.length
    keep = _complement(freedom.free)
    rot, t = np.eye(3), np.zeros(3)
    if keep.shape[1] == 0:
        return rot, t
    for _ in range(CLEANUP_STEPS):
        rows, rhs = [], []
        for d in demands:
            x = (d.points - centre) @ rot.T + centre + t
            w = 1.0 / math.sqrt(len(x))  # each contact counts once, whatever its vertices
            rows.append(w * np.hstack([d.dirs, np.cross(x - centre - t, d.dirs) / length]))
            rhs.append(-w * d.gaps(x))
        y, *_ = np.linalg.lstsq(np.vstack(rows) @ keep, np.concatenate(rhs), rcond=None)
        twist = keep @ y
        v, spin = twist[:3], twist[3:] / length
        angle = float(np.linalg.norm(spin))
        if angle > 0.0:
            rot = matrix_about_axis(spin / angle, math.degrees(angle)) @ rot
        t = t + v
        if float(np.linalg.norm(v)) + angle * length < 1e-13 * length:
            break
    return rot, t


def _complement(free: np.ndarray) -> np.ndarray:
    """An orthonormal basis (6, 6 - k) of the twists orthogonal to ``free`` (k, 6)."""
    if len(free) == 0:
        return np.eye(6)
    _, _, vt = np.linalg.svd(free, full_matrices=True)
    return vt[len(free):].T


def _demand(k, contact, m) -> _Demand | None:
    es, ms = contact.environment_surface, contact.manipulated_surface
    if contact.kind == "face":
        n, p = np.asarray(es.params["normal"], float), np.asarray(es.params["point"], float)
        verts = np.unique(m.surface_triangles(ms.index).reshape(-1, 3), axis=0)
        return _Demand(k, "PL-PL coplanar", verts, np.tile(n, (len(verts), 1)), np.full(len(verts), float(n @ p)))
    if not _coaxial(contact):
        return None
    am, ae = np.asarray(ms.params["axis"], float), np.asarray(es.params["axis"], float)
    qm, pe = np.asarray(ms.params["point"], float), np.asarray(es.params["point"], float)
    # the shaft's two ends along its own axis: a longer shaft fixes its tilt more firmly
    along = (np.unique(m.surface_triangles(ms.index).reshape(-1, 3), axis=0) - qm) @ am
    ends = qm + np.outer([along.min(), along.max()], am)
    a, b = plane_basis_from_normal(ae)
    pts = np.repeat(ends, 2, axis=0)
    dirs = np.tile(np.vstack([a, b]), (len(ends), 1))
    ang = math.degrees(math.acos(min(1.0, abs(float(am @ ae)))))
    return _Demand(k, f"{contact.pair} coaxial", pts, dirs, dirs @ pe, ang)


def _correction(d: _Demand) -> Correction:
    """What a demand asked of the observed pose: a face's mean gap, an axis's
    mean distance from its environment axis (and their angle)."""
    g = d.gaps(d.points)
    if d.axis_angle_deg is None:
        return Correction(d.contact, d.kind, abs(float(g.mean())))
    off = g.reshape(-1, 2).mean(axis=0)
    return Correction(d.contact, d.kind, float(np.linalg.norm(off)), d.axis_angle_deg)


def _coaxial(contact) -> bool:
    return (contact.kind == "curved" and contact.environment_surface.kind == "cylinder"
            and contact.manipulated_surface.kind == "cylinder")
