"""The points of a contact state and their normals, for the twist cone.

The ten relations need only the contacts' normals; rotations need where they
act. For each contact pair, the points are the vertices of either surface that
lie on the other (within the distance tolerance): the corners of a face's
overlap, the rim of a hole on a peg, the rings of a bore's tessellation. The
normal at a point comes from the global surface's equation (a bore's radial
normal passes through its axis exactly, so a tessellated shaft turns in it),
of the environment's surface for an area contact, and of whichever surface's
normal is nearest the contact's own normals for a line or a point contact.
A thread is a cylinder with a pitch (the two-level representation); where a
bolt and a nut mate, its points get the normals of the thread's two flanks,
so that the nut turns on it only as a screw. Where two gears mesh, the contact
is their pitch cylinders' line; its points are pitch points with the normals of
the two tooth flanks that touch there.
"""

from __future__ import annotations

import numpy as np

from ..geometry.triangles import closest_on_triangles

__all__ = ["contact_points", "rotational_freedom", "surface_normals"]


def surface_normals(surface, points: np.ndarray) -> np.ndarray | None:
    """Outward unit normals (n, 3) of a global surface (world frame) at ``points``
    on it; None for a surface without an equation (a mesh's facet group)."""
    p, kind, sign = surface.params, surface.kind, 1.0 if surface.convex else -1.0
    x = np.asarray(points, float).reshape(-1, 3)
    if kind == "plane":
        return np.tile(np.asarray(p["normal"], float), (len(x), 1))
    if kind == "sphere":
        d = x - np.asarray(p["centre"], float)
        return sign * d / np.linalg.norm(d, axis=1)[:, None]
    if kind in ("cylinder", "cone", "torus"):
        axis = np.asarray(p["axis"], float)
        base = np.asarray(p["point"] if "point" in p else p["centre"], float)
        d = x - base
        radial = d - np.outer(d @ axis, axis)
        r = np.linalg.norm(radial, axis=1)
        ok = r > 1e-9
        radial[ok] /= r[ok, None]
        if kind == "cylinder":
            n = radial
        elif kind == "cone":
            slope = (p["radius_top"] - p["radius_bottom"]) / p["height"]
            n = radial - slope * axis
        else:  # the tube's centre circle, then out from it
            n = d - (radial * p["major"] + np.outer(d @ axis, axis))
        return sign * n / np.maximum(np.linalg.norm(n, axis=1), 1e-12)[:, None]
    return None


#: Point-triangle pairs tested at once (memory: about 200 bytes a pair, 40 MB).
_CHUNK_PAIRS = 200_000
#: Triangles tried for each point, the nearest by their centres.
_NEAREST = 12
#: Contact points kept a contact (a seeded sample of more): the constraints are
#: exact, so a sample of a tessellated socket's thousands allows what all do.
MAX_POINTS = 1500


def _on(points, triangles, tol):
    """Which points lie within ``tol`` of the triangles (k, 3, 3)."""
    from scipy.spatial import cKDTree  # heavy: only a rotational analysis pays for it

    out = np.zeros(len(points), bool)
    if len(points) == 0 or len(triangles) == 0:
        return out
    centres = triangles.mean(axis=1)
    radii = np.linalg.norm(triangles - centres[:, None, :], axis=2).max(axis=1)
    # a CAD face's few long triangles beside many short ones: the long ones are
    # tested against every point, the short ones through a tree of their centres
    small = radii <= 4.0 * float(np.median(radii))
    big = np.flatnonzero(~small)
    if small.any():
        # the short triangles nearest each point by their centres: one of them
        # holds its nearest point, as none is four times the median's size
        idx = np.flatnonzero(small)
        k = min(_NEAREST, len(idx))
        _, near = cKDTree(centres[idx]).query(points, k=k)
        near = near.reshape(len(points), k)
        _mark(out, points, triangles, np.repeat(np.arange(len(points)), k), idx[near.reshape(-1)], tol)
    for start in range(0, len(points), max(1, _CHUNK_PAIRS // max(1, len(big)))):
        if not len(big):
            break
        rows = np.arange(start, min(len(points), start + max(1, _CHUNK_PAIRS // len(big))))
        _mark(out, points, triangles, np.repeat(rows, len(big)), np.tile(big, len(rows)), tol)
    return out


def _mark(out, points, triangles, pi, ti, tol):
    """Set ``out`` where a (point, triangle) pair is within ``tol``, in chunks."""
    for s in range(0, len(pi), _CHUNK_PAIRS):
        p, t = pi[s:s + _CHUNK_PAIRS], ti[s:s + _CHUNK_PAIRS]
        d = np.linalg.norm(points[p] - closest_on_triangles(points[p], triangles[t]), axis=1)
        out[p[d <= tol]] = True


#: A triangle longer than this (mm) is sampled inside too, in cells about this long.
_CELL_MM = 10.0
#: At most this many cells along a triangle's edge.
_MAX_CELLS = 8


def _samples(triangles) -> np.ndarray:
    """The triangles' vertices, and points inside the long ones: two faces that
    overlap crosswise (a lid on a box's top) have no vertex on each other."""
    pts = [triangles.reshape(-1, 3)]
    edge = np.linalg.norm(triangles - np.roll(triangles, 1, axis=1), axis=2).max(axis=1)
    for n in range(2, _MAX_CELLS + 1):
        pick = triangles[np.clip(np.ceil(edge / _CELL_MM), 1, _MAX_CELLS) == n]
        if len(pick):
            i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1))
            keep = (i + j) <= n
            u, v = i[keep] / n, j[keep] / n
            pts.append((pick[:, None, 0] + u[None, :, None] * (pick[:, None, 1] - pick[:, None, 0])
                        + v[None, :, None] * (pick[:, None, 2] - pick[:, None, 0])).reshape(-1, 3))
    return np.unique(np.vstack(pts), axis=0)


def _facet_normals(triangles, points):
    """The normals of the triangles nearest ``points`` (a surface with no equation)."""
    from scipy.spatial import cKDTree  # heavy: only a rotational analysis pays for it

    n = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1), 1e-12)[:, None]
    _, nearest = cKDTree(triangles.mean(axis=1)).query(points)  # not a points x triangles matrix
    return n[nearest]


def _thread(c):
    """(advance per radian, signed by hand) of a contact whose threads mate, else None."""
    if not any(m.holds and m.mate == "bolt-nut" for m in c.mates):
        return None
    props = {**c.properties["environment"], **c.properties["manipulated"]}
    thread = props.get("bolt", props.get("nut", {}))
    if "pitch" not in thread or c.environment_surface.kind != "cylinder":
        return None
    return (float(thread["pitch"]) / (2 * np.pi), 1.0 if thread.get("hand", "right") == "right" else -1.0)


#: Half the thread's flank angle (ISO metric: 60 degrees between the flanks).
_FLANK_HALF_ANGLE = np.radians(30.0)


def _flanks(surface, points, lead, hand):
    """The points twice, with the normals of a thread's two flanks there: the
    flanks of a helix of ``lead`` per radian about the surface's axis allow its
    screw motion both ways, and nothing else along the axis."""
    axis = np.asarray(surface.params["axis"], float)
    d = points - np.asarray(surface.params["point"], float)
    screw = hand * lead * axis + np.cross(axis, d)  # the velocity of each point on the helix
    radial = d - np.outer(d @ axis, axis)
    radial /= np.maximum(np.linalg.norm(radial, axis=1), 1e-12)[:, None]
    inward = -radial if surface.convex else radial
    out_p, out_n = [], []
    for side in (1.0, -1.0):
        n = np.sin(_FLANK_HALF_ANGLE) * inward + np.cos(_FLANK_HALF_ANGLE) * side * axis
        n -= ((n * screw).sum(1) / (screw * screw).sum(1))[:, None] * screw
        out_p.append(points)
        out_n.append(n / np.linalg.norm(n, axis=1)[:, None])
    return np.vstack(out_p), np.vstack(out_n)


def _tooth_flanks(c, points):
    """Pitch points along the mesh's width, each twice, with the normals of the
    two flanks that touch there (a gear's teeth push along the line of action,
    the pressure angle off the line between the axes): the gear turns with the
    other, and not against it, nor (the other fixed) at all."""
    m, e = c.manipulated_surface.params, c.environment_surface.params
    axis = np.asarray(e["axis"], float)
    d = np.asarray(m["point"], float) - np.asarray(e["point"], float)
    u = d - (d @ axis) * axis
    u /= np.linalg.norm(u)
    angle = np.radians(float(c.properties["environment"].get("gear", {}).get("pressure_angle", 20.0)))
    along = (points - np.asarray(e["point"], float)) @ axis
    pitch = np.asarray(e["point"], float) + e["radius"] * u
    at = pitch + np.outer(np.linspace(along.min(), along.max(), 5), axis)
    tangent = np.cross(axis, u)
    flanks = [np.cos(angle) * u + side * np.sin(angle) * tangent for side in (1.0, -1.0)]
    return np.vstack([at, at]), np.vstack([np.tile(n, (len(at), 1)) for n in flanks])


def contact_points(report) -> tuple[np.ndarray, np.ndarray]:
    """Points (m, 3) and normals (m, 3), environment into the part, of every
    contact of a :class:`~apo_kb.world.contact_report.ContactReport`."""
    world, tol = report.world, report.world.tolerances.distance
    part = world.objects[report.manipulated]
    pts, nrm = [], []
    for c in report.contacts:
        mt = part.surface_triangles(c.manipulated_surface.index)
        et = world.objects[c.environment].surface_triangles(c.environment_surface.index)
        mv, ev = _samples(mt), _samples(et)
        p = np.vstack([mv[_on(mv, et, tol)], ev[_on(ev, mt, tol)]])
        if len(p) == 0:
            continue
        if len(p) > MAX_POINTS:
            p = p[np.sort(np.random.default_rng(0).choice(len(p), MAX_POINTS, replace=False))]
        env = surface_normals(c.environment_surface, p)
        env = _facet_normals(et, p) if env is None else env
        own = surface_normals(c.manipulated_surface, p)
        own = -(_facet_normals(mt, p) if own is None else own)
        if c.kind in ("line", "point"):
            # the smooth one of the two surfaces gives the normal: the nearer to the contact's own
            use_own = (own @ c.normals.T).max(axis=1) > (env @ c.normals.T).max(axis=1)
            env = np.where(use_own[:, None], own, env)
        thread = _thread(c)
        if thread is not None:
            p, env = _flanks(c.environment_surface, p, *thread)
        elif any(m.holds and m.mate == "gear-mesh" for m in c.mates):
            p, env = _tooth_flanks(c, p)
        pts.append(p)
        nrm.append(env)
    if not pts:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.vstack(pts), np.vstack(nrm)


def rotational_freedom(report, kb):
    """The twists a contact state allows and the rotational relation that names them.

    Returns
    -------
    freedom : TwistFreedom
        Measured at the manipulated object's origin.
    relation : RotationalRelation or None
        The first of the knowledge's rotational relations that holds (None
        when the knowledge declares none).
    """
    from ..geometry.twists import twist_freedom

    points, normals = contact_points(report)
    origin = report.world.objects[report.manipulated].object2world[:3, 3]
    freedom = twist_freedom(points, normals, reference=origin)
    return freedom, (kb.rotational.name(freedom) if kb.rotational is not None else None)
