"""Analytic surfaces fitted to triangles of a tessellated part.

A CAD export tessellates each face so that its vertices lie on the face and its
triangles' planes are chords of it. The fits here use both: the facet normals
decide the kind and the axis, the vertices the size, and a fit is kept only
when every vertex lies on the fitted surface within a tolerance.

* plane: the normals agree;
* cylinder and cone: the normals lie on one circle of the unit sphere (a great
  circle for a cylinder); every triangle with an edge along a generatrix has
  its plane through a cone's apex, so the apex is the least-squares point of
  those planes;
* sphere: algebraic least squares, the normals along the radius;
* surfaces of revolution and helical surfaces: every normal line of a surface
  swept by a screw motion (axis ``a`` through ``p``, pitch parameter ``h``:
  ``h = 0`` a revolution) meets the motion's velocity at right angles, which
  is linear in the motion's six Plücker coordinates (Pottmann and Randrup,
  "Rotational and helical surface approximation for reverse engineering",
  Computing 60, 1998): a rotation's regions are cut along their profile
  (:mod:`apo_kb.geometry.profiles`), a helical motion of pitch ``2 pi h``
  sweeps a thread (:mod:`apo_kb.geometry.threads`).

Arrays: ``vertices : (n, 3) float`` (a patch's distinct vertices), ``normals :
(m, 3) float`` unit facet normals, ``centres : (m, 3) float`` facet centroids,
``areas : (m,) float``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .bodies import GlobalSurface
from .vectors import plane_basis_from_normal

__all__ = ["FitTolerance", "Patch", "ScrewMotion", "fit_plane", "fit_round", "fit_screw_motion", "circle_2d"]


#: Normals this close to the plane across the axis on average make a
#: cylinder worth trying before a cone (degrees).
CYLINDER_SLOPE_DEG = 3.0
#: A curved fit whose radius exceeds this many times the patch's extent is
#: not determined by it (a nearly flat face fits a cylinder of any large radius).
MAX_RADIUS_PER_EXTENT = 20.0


@dataclass(frozen=True)
class FitTolerance:
    """How close a tessellation must lie to a fitted surface.

    Attributes
    ----------
    rtol : float
        Vertex residual allowed, relative to the fitted radius (0.2 percent;
        a CAD tessellation's vertices lie on its faces).
    atol : float
        Vertex residual always allowed, in the mesh's unit (the float rounding
        of an STL and a chordal error of a few micrometres).
    flat_deg : float
        Normals within this of each other are one plane.
    circle_deg : float
        Normals within this of one circle of the unit sphere may be a
        cylinder or a cone (its vertices then decide: a chamfer's triangles
        between two rings of unequal counts tilt their normals by degrees).
    """

    rtol: float = 0.002
    atol: float = 1e-3
    flat_deg: float = 1.0
    circle_deg: float = 10.0

    def limit(self, radius: float, extent: float = math.inf) -> float:
        """The residual allowed on a surface of ``radius`` over a patch of
        ``extent`` (a nearly flat face is no cylinder of a huge radius)."""
        return max(self.rtol * min(radius, extent), self.atol)


class Patch(NamedTuple):
    """Triangles of one region: distinct ``vertices`` and per-facet ``normals``,
    ``centres``, ``areas``."""

    vertices: np.ndarray
    normals: np.ndarray
    centres: np.ndarray
    areas: np.ndarray

    @classmethod
    def of(cls, tm, faces) -> "Patch":
        """The patch of triangles ``faces`` (indices) of trimesh ``tm``."""
        faces = np.asarray(faces)
        return cls(tm.vertices[np.unique(tm.faces[faces])], tm.face_normals[faces],
                   tm.triangles_center[faces], tm.area_faces[faces])


class ScrewMotion(NamedTuple):
    """A screw motion fitted to a patch's normal lines.

    Attributes
    ----------
    axis : (3,) float
    point : (3,) float
        The axis' point nearest the patch's centroid.
    pitch : float
        Advance per turn along ``axis`` (``2 pi h``), 0 for a revolution;
        positive is right-handed.
    residual : float
        RMS of the normals' component along the motion's velocity, in units
        of the patch's size (radians, near enough).
    unique : bool
        Whether no other motion fits nearly as well (a plane, a cylinder, a
        sphere are swept by many).
    """

    axis: np.ndarray
    point: np.ndarray
    pitch: float
    residual: float
    unique: bool


def fit_plane(patch: Patch, tol: FitTolerance) -> GlobalSurface | None:
    """A plane when every facet normal is within ``tol.flat_deg`` of the mean."""
    mean = (patch.normals * patch.areas[:, None]).sum(axis=0)
    norm = float(np.linalg.norm(mean))
    if norm == 0:
        return None
    mean /= norm
    if (patch.normals @ mean).min() < math.cos(math.radians(tol.flat_deg)):
        return None
    point = patch.vertices.mean(axis=0)
    if np.abs((patch.vertices - point) @ mean).max() > tol.atol + tol.rtol * 1e-2 * _size(patch):
        return None
    return GlobalSurface(0, "plane", {"normal": mean, "point": point})


def fit_round(patch: Patch, tol: FitTolerance) -> GlobalSurface | None:
    """A cylinder, a cone or a sphere through the patch, or None.

    The cylinder and the cone come first: a short cylinder's two rings of
    vertices lie on a sphere as well, but its normals lie on a great circle,
    which a sphere's do not.
    """
    if len(patch.normals) < 3:
        return None
    axis, c = _normal_circle(patch, tol)
    if axis is not None:
        fit = _cylinder(patch, axis, tol) if abs(c) <= math.sin(math.radians(CYLINDER_SLOPE_DEG)) else None
        fit = fit or _cone(patch, axis, tol)
        if fit is not None:
            return fit
    return _sphere(patch, tol)


def _size(patch: Patch) -> float:
    return float(np.linalg.norm(np.ptp(patch.vertices, axis=0)))


def _normal_circle(patch: Patch, tol: FitTolerance):
    """(axis, c) when the normals lie on the circle ``n . axis = c`` of the
    unit sphere within ``tol.circle_deg``, else (None, None). Normals of fewer
    than three directions lie on every circle and give None."""
    n, w = patch.normals, patch.areas / patch.areas.sum()
    mean = w @ n
    d = n - mean
    cov = (d * w[:, None]).T @ d
    vals, vecs = np.linalg.eigh(cov)
    if vals[1] < 1e-10:  # the normals span a line at most
        return None, None
    axis = vecs[:, 0]
    dots = n @ axis
    c = float(w @ dots)
    if np.abs(dots - c).max() > math.sin(math.radians(tol.circle_deg)):
        return None, None
    if c < 0:
        axis, c = -axis, -c
    return axis, c


def _cylinder(patch: Patch, axis, tol: FitTolerance) -> GlobalSurface | None:
    verts = patch.vertices
    e1, e2 = plane_basis_from_normal(axis)
    p2 = np.stack([verts @ e1, verts @ e2], axis=1)
    circle = circle_2d(p2)
    if circle is None:
        return None
    c2, r = circle
    if r > MAX_RADIUS_PER_EXTENT * _size(patch):  # nearly flat: a plane or nothing
        return None
    if np.abs(np.linalg.norm(p2 - c2, axis=1) - r).max() > tol.limit(r, _size(patch)):
        return None
    t = verts @ axis
    point = c2[0] * e1 + c2[1] * e2 + (t.min() + t.max()) / 2.0 * axis
    radial = patch.centres - point
    radial -= np.outer(radial @ axis, axis)
    convex = bool(np.sum((radial * patch.normals).sum(axis=1) * patch.areas) > 0)
    return GlobalSurface(0, "cylinder", {"point": point, "axis": axis, "radius": r,
                                         "height": float(np.ptp(t))}, convex=convex)


def _cone(patch: Patch, axis, tol: FitTolerance) -> GlobalSurface | None:
    """A cone about an axis near ``axis`` (from the normals) through the
    vertices: the centre from a circle across the axis, the generatrix as a
    line in the (height, radius) profile, then the axis again as the normal of
    the circle that the directions from the apex to the vertices draw on the
    unit sphere; three rounds."""
    verts = patch.vertices
    for _ in range(3):
        e1, e2 = plane_basis_from_normal(axis)
        circle = circle_2d(np.stack([verts @ e1, verts @ e2], axis=1))
        if circle is None:
            return None
        base = circle[0][0] * e1 + circle[0][1] * e2
        d = verts - base
        t = d @ axis
        rho = np.linalg.norm(d - np.outer(t, axis), axis=1)
        (slope, rho0), *_ = np.linalg.lstsq(np.stack([t, np.ones_like(t)], axis=1), rho, rcond=None)
        if abs(slope) < 1e-9:
            return None
        apex = base - rho0 / slope * axis
        u = verts - apex
        u /= np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-300)
        cov = np.cov(u.T)
        new = np.linalg.eigh(cov)[1][:, 0]
        axis = new if float(new @ axis) >= 0 else -new
    d = verts - apex
    t = d @ axis
    rho = np.linalg.norm(d - np.outer(t, axis), axis=1)
    if t.min() * t.max() < 0 and min(-t.min(), t.max()) > tol.atol:  # vertices on both nappes
        return None
    k = float(rho @ np.abs(t) / (t @ t))                   # rho = k |t|
    r_mid = k * float(np.abs(t).mean())
    if r_mid > MAX_RADIUS_PER_EXTENT * _size(patch):
        return None
    if np.abs((rho - k * np.abs(t)) * math.cos(math.atan(k))).max() > tol.limit(r_mid, _size(patch)):
        return None
    lo, hi = float(t.min()), float(t.max())
    radial = patch.centres - apex
    radial -= np.outer(radial @ axis, axis)
    convex = bool(np.sum((radial * patch.normals).sum(axis=1) * patch.areas) > 0)
    return GlobalSurface(0, "cone", {"point": apex + (lo + hi) / 2.0 * axis, "axis": axis,
                                     "radius_bottom": k * abs(lo), "radius_top": k * abs(hi),
                                     "height": hi - lo}, convex=convex)


def _sphere(patch: Patch, tol: FitTolerance) -> GlobalSurface | None:
    verts = patch.vertices
    if len(verts) < 4:
        return None
    a = np.hstack([2 * verts, np.ones((len(verts), 1))])
    sol, *_ = np.linalg.lstsq(a, (verts ** 2).sum(axis=1), rcond=None)
    c, k = sol[:3], sol[3]
    r2 = k + c @ c
    if r2 <= 0:
        return None
    r = math.sqrt(r2)
    if r > MAX_RADIUS_PER_EXTENT * _size(patch):
        return None
    radial = patch.centres - c
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    along = (radial * patch.normals).sum(axis=1)
    # Vertices on two circles also lie on a sphere: the normals must point along the radius.
    if np.abs(np.linalg.norm(verts - c, axis=1) - r).max() > tol.limit(r, _size(patch)) or np.abs(along).min() < math.cos(math.radians(15)):
        return None
    return GlobalSurface(0, "sphere", {"centre": c, "radius": r}, convex=bool(np.median(along) > 0))


def circle_2d(p2):
    """(centre (2,), radius) of the algebraic least-squares circle through 2-D points, or None."""
    a = np.hstack([2 * p2, np.ones((len(p2), 1))])
    sol, *_ = np.linalg.lstsq(a, (p2 ** 2).sum(axis=1), rcond=None)
    r2 = sol[2] + sol[:2] @ sol[:2]
    if r2 <= 0:
        return None
    return sol[:2], math.sqrt(r2)


def fit_screw_motion(points, normals, weights=None) -> ScrewMotion | None:
    """The screw motion whose velocity is most nearly normal to the given
    normal lines (points (m, 3) on them, unit normals (m, 3)): the surface it
    sweeps fits them best. None when the best is a translation (every
    surface along a straight line: a prism, a cylinder's strip) or no axis
    is determined."""
    points = np.asarray(points, float)
    normals = np.asarray(normals, float)
    w = np.ones(len(points)) if weights is None else np.asarray(weights, float)
    centre = (w @ points) / w.sum()
    scale = float(np.sqrt(w @ ((points - centre) ** 2).sum(axis=1) / w.sum())) or 1.0
    x = (points - centre) / scale
    # Velocity of (a, abar) at x is a x x + abar; normal . velocity = (x x n) . a + n . abar.
    rows = np.hstack([np.cross(x, normals), normals])
    m = (rows * w[:, None]).T @ rows / w.sum()
    vals, vecs = np.linalg.eigh(m)
    q = vecs[:, 0]
    a, abar = q[:3], q[3:]
    na = float(np.linalg.norm(a))
    if na < 0.1:  # a translation sweeps it best
        return None
    a, abar = a / na, abar / na
    h = float(a @ abar)                  # abar = p x a + h a
    p = np.cross(a, abar - h * a)        # the axis' point nearest the centroid (in scaled units)
    residual = math.sqrt(max(vals[0], 0.0))
    unique = bool(vals[1] > 4.0 * max(vals[0], 0.0) + 1e-10)
    return ScrewMotion(a, centre + p * scale, 2 * math.pi * h * scale, residual, unique)
