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

:func:`settle` runs the same correction before the relation is classified. An
observed pose is off by the camera's error: a head 1 degree tilted on its
body meets it along an edge, its holes 1 mm off their studs cut them at
points, its cradle sunk 1 mm into a bar wraps more than half of it, and the
normals of those contacts leave no direction free (3d-i, where the truth is
3d-h). Settling finds the contacts again with a wider angle
(``SETTLE_ANGLE_FACTOR`` times the world's) and, for coaxial pairs, a wider
distance (``SETTLE_AXIS_FACTOR`` times); it corrects the pose onto the faces
whose middle is within the world's distance and the axes within the wider one,
then finds the contacts again at the settled pose with the world's own
tolerances, and settles again while they change (``SETTLE_ROUNDS`` at most).
A face that the observation puts further away than the distance tolerance is
not pulled in: that is a gap, not an error.
"""

from __future__ import annotations

import math
import logging
from dataclasses import dataclass, replace

import numpy as np

from ..geometry.poses import matrix_about_axis, rotation_angle_deg
from ..geometry.twists import twist_freedom
from ..geometry.vectors import plane_basis_from_normal
from ..tolerances import MAX_ANGLE_DEG
from ..errors import InterpenetrationError
from .step import Cleanup, Correction

__all__ = ["cleanup", "settle", "NO_TURN_DEG", "CLEANUP_STEPS", "SETTLE_ANGLE_FACTOR", "SETTLE_AXIS_FACTOR",
           "SETTLE_ROUNDS"]

log = logging.getLogger("apo_kb.engine")

#: A turn below this (degrees) is the rounding of an exact scene and is not applied.
NO_TURN_DEG = 1e-5

#: Settling looks for faces and axes this many times the world's angle
#: tolerance apart: an observation 1 degree off tilts a face by up to 3 (3 sigma
#: of the turn's part across the face), twice 1.5 covers it.
SETTLE_ANGLE_FACTOR = 2.0
#: ... and for axes of equal radius this many times its distance tolerance: a
#: hole 2.4 mm off its stud (2.4 sigma at 1 mm) interpenetrates it, which no
#: assembly does, so the pair is an axis to settle onto, not a gap.
SETTLE_AXIS_FACTOR = 2.0
#: Rounds of settling at most: a round that brings in a contact is followed by
#: one that settles onto it; measured, two suffice on the built-in steps.
SETTLE_ROUNDS = 3

#: A settling move below this fraction of the part's size is the rounding of a
#: fitted surface (a tessellated CAD bore's axis, 1e-7 mm off) and is not made.
NO_SETTLE = 1e-6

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


def cleanup(report, tolerances=None, near=None) -> Cleanup:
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
    near : callable, optional
        ``near(gap, coaxial) -> bool``: only the contacts whose observed gap
        (a face's mean gap, negative inside the environment; an axis's
        distance from its environment axis) it accepts are cleaned up to.
    """
    tol = report.world.tolerances if tolerances is None else tolerances
    m = report.world.objects[report.manipulated]
    demands = [d for k, c in enumerate(report.contacts)
               if (d := _demand(k, c, m)) is not None and (near is None or near(*_gap(d)))]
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


def _gap(d: _Demand) -> tuple[float, bool]:
    """(a face's mean gap, or an axis's mean distance from its environment axis; whether it is an axis)."""
    if d.axis_angle_deg is None:
        return float(d.gaps(d.points).mean()), False
    return _correction(d).offset, True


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


def settle(report, find) -> tuple[Cleanup, object]:
    """Settle the observed pose of the report's manipulated object onto the
    faces and axes it nearly meets (module docstring).

    Parameters
    ----------
    report : ContactReport
        The contacts at the observed pose.
    find : callable
        ``find(world) -> ContactReport`` of the same manipulated object.

    Returns
    -------
    fix : Cleanup
        From the observed pose to the settled one; its items name the
        contacts of ``settled``.
    settled : ContactReport
        The contacts at the settled pose, with the world's tolerances
        (``report`` itself when nothing needed settling).
    """
    world, mid = report.world, report.manipulated
    tol = world.tolerances
    wide = replace(tol, angle_deg=min(SETTLE_ANGLE_FACTOR * tol.angle_deg, MAX_ANGLE_DEG),
                   distance=SETTLE_AXIS_FACTOR * tol.distance)

    def near(gap: float, coaxial: bool) -> bool:   # a face sunk into its neighbour is settled out of it
        return gap <= wide.distance if coaxial else -wide.distance <= gap <= tol.distance

    scale = _scale(world, mid)

    def still(fix: Cleanup) -> bool:
        return fix.freedom is None or (fix.size <= NO_SETTLE * scale and fix.angle_deg < NO_TURN_DEG)

    nothing = Cleanup(np.zeros(3), 0.0, ())
    # every contact an exact face or shaft: nothing to settle (an exact scene skips the wider search)
    if report.contacts and all(c.kind in ("face", "curved") for c in report.contacts) and still(cleanup(report, tol)):
        return nothing, report
    total, first, settled = None, None, report
    for _ in range(SETTLE_ROUNDS):
        seen = find(replace(settled.world, tolerances=wide))
        fix = cleanup(seen, tol, near)
        if still(fix):
            break
        moved = fix.cleaned_from_observed(settled.world.objects[mid].object2world)
        try:
            found = find(settled.world.with_poses({mid: moved}, manipulated=world.manipulated, path=world.path))
        except InterpenetrationError as e:   # the settled pose cuts deeper into a neighbour: keep the last
            log.info("%s not settled further: %s", mid, e)
            break
        first = first or (fix, seen)
        total, settled = fix if total is None else total.then(fix), found
    if total is None:
        return nothing, report
    log.info("%s settled %.3g %s and %.3g degrees before its relation was classified: %s", mid, total.size,
             world.unit, total.angle_deg, settled.relation.name)
    return replace(total, items=_items(*first, settled)), settled


def _scale(world, mid) -> float:
    """The part's bounding-box diagonal, from its cached corners."""
    return float(np.linalg.norm(np.ptp(world.objects[mid].body.corners, axis=0)))


def _items(first: Cleanup, seen, settled) -> tuple:
    """``first``'s corrections of the observed pose, renumbered to the settled
    report's contacts (a contact that settling did not keep is left out)."""
    wide = seen.contacts
    where = {(c.environment, c.manipulated_surface.index, c.environment_surface.index): k
             for k, c in enumerate(settled.contacts)}
    out = []
    for item in first.items:
        c = wide[item.contact]
        k = where.get((c.environment, c.manipulated_surface.index, c.environment_surface.index))
        if k is not None:
            out.append(replace(item, contact=k))
    return tuple(out)
