"""World objects as pybullet bodies.

Fixed objects become static concave triangle meshes. A movable object becomes
a compound of convex pieces: its solid is cut along the planes of its own
faces until every piece is convex (a binary space partition, exact for the
polyhedra that scene shapes are), and each piece is pulled in by the cell's
clearance. The clearance is there because the observed fits are exact (a 14 mm
stick in a 14 mm hole) and a rigid-body simulator jams at zero clearance, as a
real peg without a chamfer would. Lengths enter pybullet in metres: this
module and :mod:`apo_kb.simulation.robot` are the only places that convert.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..geometry.vectors import plane_basis_from_normal

__all__ = ["convex_pieces", "shrunk_hull", "BodyMap", "add_world", "simulated_mesh"]

log = logging.getLogger("apo_kb.simulation")

#: A torus's sector counts as a convex piece when its hull adds no more than this
#: on average over its surface, mm (64 sectors of the shipped ring: 62 pieces, their
#: hulls 0.03% more than the ring, in seconds; cut until exactly convex it was
#: 512 pieces, the cap, after four minutes).
TORUS_HULL_GAP_MM = 0.01
#: The collision margin of a movable part's convex pieces, mm (pybullet pads by it).
PART_MARGIN_MM = 0.5
#: A piece counts as convex when its hull is at most this much larger in volume.
_CONVEX_SLACK = 1e-6
#: How far past a modelled thread's extremes its band is cut or filled (mm).
THREAD_SLACK_MM = 0.05
#: A face plane cuts a piece when vertices lie this far (times the mesh's size) on both sides.
_CUT_TOLERANCE = 1e-5
#: Pieces smaller than this share of the solid's volume are numerical slivers of a cut.
_SLIVER = 1e-9


def _solid(vertices, triangles):
    import manifold3d as mf
    return mf.Manifold(mf.Mesh64(np.ascontiguousarray(vertices, dtype=np.float64),
                                 np.ascontiguousarray(triangles, dtype=np.uint64)))


def _cutting_planes(v, t, eps) -> np.ndarray:
    """The distinct planes (m, 4) of the solid's faces that cut the solid (vertices
    farther than ``eps`` on both sides): the planes of its reflex edges, the only
    ones a convex decomposition needs. Taken from the original mesh once, so that
    the pieces' own cut faces and their rounding never propose a plane."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    n = np.cross(b - a, c - a)
    area = np.linalg.norm(n, axis=1)
    keep = area > 1e-12 * max(float(area.max()), 1e-300)
    n = n[keep] / area[keep, None]
    d = np.einsum("ij,ij->i", n, a[keep])
    planes, weights = [], []
    for k in np.argsort(-area[keep]):
        q = np.append(n[k], d[k])
        if any(abs(float(np.dot(q[:3], o[:3]))) > 1 - 1e-9 and abs(q[3] * np.dot(q[:3], o[:3]) - o[3]) < eps
               for o in planes):
            continue
        s = v @ q[:3] - q[3]
        if s.max() > eps and s.min() < -eps:
            planes.append(q)
            weights.append(area[keep][k])
    return np.array(planes).reshape(-1, 4)


def _best_cut(piece, planes, eps, walls=None):
    """The plane that cuts ``piece`` through the fewest of its triangles (so a
    hole's wall is cut off without slicing the rest), or None; with ``walls``
    (the solid's reflex planes, (m, 4)) only a plane that cuts no triangle lying
    in one of them: one that sets features apart without touching any."""
    mesh = piece.to_mesh()
    v = np.asarray(mesh.vert_properties)[:, :3]
    tri = np.asarray(mesh.tri_verts)
    best, fewest = None, None
    for plane in planes:
        s = v @ plane[:3] - plane[3]
        if s.max() <= eps or s.min() >= -eps:
            continue
        st = s[tri]
        cut = (st.max(axis=1) > eps) & (st.min(axis=1) < -eps)
        crossing = int(cut.sum())
        if walls is not None and crossing and _cuts_a_wall(v, tri[cut], walls, eps):
            continue
        if fewest is None or crossing < fewest:
            best, fewest = plane, crossing
    return best


def feature_planes(surfaces, rim: float = 0.0, body=None) -> np.ndarray:
    """Planes (m, 4) that bound each hole (a concave cylinder or cone) without
    cutting it: the four faces of its square prism, ``rim`` beyond its radius.
    Cutting along them first sets a body's holes apart, so that each hole's own
    faces then cut only its slab (000's head, a cradle and two holes: 317 pieces
    instead of 1,168); with a rim, the pieces along the hole's wall are at least
    that thick (touching the hole's square, they were slivers a few hundredths
    of a millimetre thick, too thin to shrink by the clearance).

    Parameters
    ----------
    surfaces : list of GlobalSurface
        A body's global surfaces, in its frame.
    rim : float
        How far beyond the radius the planes lie, body units.
    body : Body, optional
        With it, also the planes through each hole's axis and the edges between
        its wall's facets: cut along them, the ring around a hole falls into
        pieces each with one facet of the wall and the rim's thickness behind it
        (cut along the facets' own planes, it fell into slivers: a facet's plane
        passes within a hundredth of a millimetre of the circle near its
        neighbours).
    """
    out = []
    for srf in surfaces:
        if srf.kind == "torus" and body is not None:
            out.extend(_meridian_planes(srf, body))
            continue
        if srf.kind not in ("cylinder", "cone") or srf.convex:
            continue
        prm = srf.params
        axis = np.asarray(prm["axis"], float)
        r = float(prm.get("radius", max(prm.get("radius_bottom", 0.0), prm.get("radius_top", 0.0))))
        point = np.asarray(prm["point"], float)
        for u in plane_basis_from_normal(axis):
            for sign in (1.0, -1.0):
                n = sign * np.asarray(u, float)
                out.append(np.append(n, float(n @ point) + r + rim))
        if body is not None and srf.kind == "cylinder":
            e1, e2 = plane_basis_from_normal(axis)
            w = body.vertices[body.surface_triangles(srf.index)].reshape(-1, 3) - point
            for a in np.unique(np.round(np.arctan2(w @ e2, w @ e1), 9)):
                n = -math.sin(a) * e1 + math.cos(a) * e2      # the plane holds the axis and the edge at angle a
                out.append(np.append(n, float(n @ point)))
    return np.array(out).reshape(-1, 4)


def _meridian_planes(srf, body) -> list[np.ndarray]:
    """The planes through a torus's axis and the edges between its facets
    (k, 4 each): cut along them the ring falls into sectors, each nearly convex."""
    axis = np.asarray(srf.params["axis"], float)
    centre = np.asarray(srf.params["centre"], float)
    e1, e2 = plane_basis_from_normal(axis)
    w = body.vertices[body.surface_triangles(srf.index)].reshape(-1, 3) - centre
    angles = np.unique(np.round(np.mod(np.arctan2(w @ e2, w @ e1), math.pi), 9))  # a plane holds a and a + pi
    return [np.append(n, float(n @ centre)) for n in (-np.sin(a) * e1 + np.cos(a) * e2 for a in angles)]


def _cuts_a_wall(v, tri, walls, eps) -> bool:
    """Whether any triangle (k, 3) of ``v`` lies in one of the planes ``walls``."""
    if not len(walls):
        return False
    d = np.einsum("kij,mj->kim", v[tri], walls[:, :3]) - walls[:, 3]      # (k, 3, m)
    return bool((np.abs(d).max(axis=1) <= eps).any())


def convex_pieces(vertices, triangles, max_pieces: int = 512, extra_planes=(), gap: float = 0.0) -> list[np.ndarray]:
    """Convex pieces of a closed mesh, as vertex arrays.

    Parameters
    ----------
    vertices : (n, 3) float
    triangles : (m, 3) int
    max_pieces : int
        Beyond this many pieces the remaining ones are replaced by their hulls
        (a mesh file's free-form solid), with a warning.
    extra_planes : (k, 4) float
        Planes (unit normal, offset) to try before the face planes, such as
        :func:`feature_planes`.
    gap : float
        A piece whose hull adds no more than this on average over the hull's
        surface (its excess volume over its area) counts as convex: a sector of
        a torus, whose saddle side its hull bridges by hundredths of a
        millimetre. 0 (the default) takes only pieces convex to rounding.

    Returns
    -------
    list of (k, 3) float
        The vertices of each piece (its hull is the piece); together they fill
        the solid, and pieces thinner than the cut tolerance are left out.
    """
    v0 = np.asarray(vertices, float)
    t0 = np.asarray(triangles)
    eps = _CUT_TOLERANCE * float(np.linalg.norm(v0.max(axis=0) - v0.min(axis=0)))
    solid = _solid(v0, t0)
    total = solid.volume()
    planes = _cutting_planes(v0, t0, eps)
    extra = np.asarray(extra_planes, float).reshape(-1, 4)
    if len(extra):
        s = v0 @ extra[:, :3].T - extra[:, 3]
        extra = extra[(s.max(axis=0) > eps) & (s.min(axis=0) < -eps)]     # only those that cut the solid
    todo, done, capped = [solid], [], False
    while todo:
        piece = todo.pop()
        if piece.is_empty() or piece.volume() <= _SLIVER * total:
            continue
        hull = piece.hull()
        excess = hull.volume() - piece.volume()
        convex = excess <= _CONVEX_SLACK * hull.volume() or excess <= gap * hull.surface_area()
        plane = None
        if not convex and len(done) + len(todo) + 1 < max_pieces:
            # a plane that sets features apart without cutting any first, then the faces'
            plane = _best_cut(piece, extra, eps, walls=planes) if len(extra) else None
            if plane is None:
                plane = _best_cut(piece, planes, eps)
        if plane is None:
            capped = capped or not convex
            done.append(np.asarray(piece.to_mesh().vert_properties)[:, :3].copy())
        else:
            todo.extend(piece.split_by_plane(tuple(plane[:3]), float(plane[3])))
    if capped:
        log.warning("convex decomposition stopped at %d pieces; the rest are replaced by their hulls", max_pieces)
    return done


def _largest_shifts(eq, move, clearance, least: float = 0.0):
    """The largest shifts (each from ``least`` to ``clearance``) of the faces
    that the columns of ``move`` (faces, shifts) move, keeping an interior point
    a hundredth of the clearance deep: (point, shifts), or None."""
    from scipy.optimize import linprog
    k = move.shape[1]
    norms = np.linalg.norm(eq[:, :3], axis=1)
    res = linprog(np.r_[0, 0, 0, -np.ones(k), 0.0], A_ub=np.hstack([eq[:, :3], move, norms[:, None]]),
                  b_ub=-eq[:, 3], bounds=[(None, None)] * 3 + [(least, clearance)] * k + [(0.01 * clearance, None)],
                  method="highs")
    return None if res.status != 0 else (res.x[:3], res.x[3:3 + k])


def surface_planes(vertices, triangles) -> np.ndarray:
    """The planes (unit outward normal, offset) of a mesh's triangles, one each
    (k, 4): where a piece's faces lie on the solid's surface."""
    v = np.asarray(vertices, float)[np.asarray(triangles)]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    lens = np.linalg.norm(n, axis=1)
    ok = lens > 0
    n = n[ok] / lens[ok, None]
    planes = np.hstack([n, np.einsum("ij,ij->i", n, v[ok, 0])[:, None]])
    return np.unique(np.round(planes, 9), axis=0)


def shrunk_hull(points, clearance: float, surface=None) -> np.ndarray:
    """Vertices of the convex hull of ``points`` (k, 3) with its faces on the
    solid's surface (``surface``: planes (k, 4) of :func:`surface_planes`; every
    face when None) moved inward by ``clearance``, or by as much as the piece
    allows. The faces where pieces meet stay: moving them too left most pieces
    of a part with holes (slivers between the holes' facet planes) too thin to
    shrink, and their padding closed the holes by half a millimetre."""
    from scipy.spatial import ConvexHull, HalfspaceIntersection
    hull = ConvexHull(points)
    if clearance <= 0:
        return points[hull.vertices]
    eq = hull.equations.copy()                      # n . x + d <= 0 inside
    on = np.ones(len(eq), dtype=bool)
    if surface is not None and len(surface):
        # a face lies on the surface when its outward plane is one of the surface's
        scale = float(np.abs(points).max()) + 1.0
        diff = np.abs(eq[:, None, :3] - surface[None, :, :3]).max(axis=2)
        off = np.abs(-eq[:, None, 3] - surface[None, :, 3])
        on = ((diff <= 1e-4) & (off <= 1e-4 * scale)).any(axis=1)  # pieces come in float32
    if not on.any():
        return points[hull.vertices]
    # first as far as every surface face can go together, then each as far as it can
    together = _largest_shifts(eq, on[:, None].astype(float), clearance)
    least = float(together[1][0]) * (1 - 1e-9) if together is not None else 0.0
    each = np.zeros((len(eq), int(on.sum())))
    each[np.flatnonzero(on), np.arange(each.shape[1])] = 1.0
    found = _largest_shifts(eq, each, clearance, least)
    if found is None:
        log.debug("piece kept unshrunk: no interior point")
        return points[hull.vertices]
    inside, shift = found
    if shift.min() < clearance * (1 - 1e-6):
        log.debug("a piece's surface moved in by %.3g to %.3g of %.3g (too thin)", shift.min(), shift.max(), clearance)
    eq[on, 3] += shift
    try:
        return HalfspaceIntersection(eq, inside).intersections
    except Exception as exc:  # qhull refuses degenerate pieces; the hull is the honest fallback
        log.debug("piece kept unshrunk: %s", exc)
        return points[hull.vertices]


@dataclass
class BodyMap:
    """pybullet bodies of a world's objects.

    Attributes
    ----------
    ids : dict
        Object id -> pybullet body id.
    com : dict
        Object id -> (3,) centre of mass in the object frame (scene units);
        the pybullet base frame is the object frame moved there.
    mass : dict
        Object id -> mass in kg (0 for fixed objects).
    scale : float
        Metres per scene unit.
    """

    ids: dict
    com: dict
    mass: dict
    scale: float

    def body2world(self, oid: str, object2world) -> tuple[list, list]:
        """pybullet base position (m) and quaternion (x, y, z, w) for an object pose."""
        from scipy.spatial.transform import Rotation
        t = np.asarray(object2world, float)
        pos = (t[:3, :3] @ self.com[oid] + t[:3, 3]) * self.scale
        return pos.tolist(), Rotation.from_matrix(t[:3, :3]).as_quat().tolist()

    def object2world(self, p, client, oid: str) -> np.ndarray:
        """The object's pose (4, 4), scene units, read from the simulation."""
        from scipy.spatial.transform import Rotation
        pos, quat = p.getBasePositionAndOrientation(self.ids[oid], physicsClientId=client)
        t = np.eye(4)
        t[:3, :3] = Rotation.from_quat(quat).as_matrix()
        t[:3, 3] = np.asarray(pos) / self.scale - t[:3, :3] @ self.com[oid]
        return t


def simulated_mesh(body) -> tuple[np.ndarray, np.ndarray]:
    """The body's vertices (n, 3) and triangles (m, 3) as the simulation takes
    them: a modelled thread (a surface with ``params['thread']``) is simulated
    as what it is, a plain cylinder of its nominal radius that the screw's
    regrasps drive along the helix, as for a stated thread. A bolt's thread
    is cut back and filled to that cylinder; a nut's is filled and bored to
    it. Bodies without a thread come back as they are."""
    threads = [s for s in body.surfaces if "thread" in s.params]
    if not threads:
        return body.vertices, body.triangles
    import manifold3d as mf

    solid = _solid(body.vertices, body.triangles)
    for srf in threads:
        t = srf.params["thread"]
        place = np.eye(4)
        place[:3, :3] = _frame_of(srf.params["axis"])
        place[:3, 3] = srf.params["point"]
        inner = max(t["minor_diameter"] / 2.0 - THREAD_SLACK_MM, 1e-3)
        outer = t["major_diameter"] / 2.0 + THREAD_SLACK_MM
        r, h = srf.params["radius"], t["length"]

        def cylinder(radius, height):
            return mf.Manifold.cylinder(height, radius, radius, 128, True).transform(place[:3, :])

        band = cylinder(outer, h) - cylinder(inner, 2 * h)
        if srf.convex:                     # a bolt: the thread's band becomes the cylinder
            solid = (solid - band) + (cylinder(r, h) - cylinder(inner, 2 * h))
        else:                              # a nut: the band filled, the cylinder bored
            solid = (solid + band) - cylinder(r, h + 2 * THREAD_SLACK_MM)
    mesh = solid.to_mesh()
    return np.asarray(mesh.vert_properties, dtype=float)[:, :3], np.asarray(mesh.tri_verts, dtype=np.int64)


def _frame_of(axis) -> np.ndarray:
    """A rotation (3, 3) taking +z to ``axis``."""
    from ..geometry.vectors import plane_basis_from_normal
    e1, e2 = plane_basis_from_normal(axis)
    return np.stack([e1, e2, np.asarray(axis, float)], axis=1)


def _placed(solid, t):
    """A manifold3d solid moved by the 4x4 transform ``t``."""
    return solid.transform(t[:3, :].tolist())


def _static(p, client, obj, scale, colour):
    vertices, triangles = simulated_mesh(obj.body)
    v = (vertices * scale).tolist()
    idx = triangles.reshape(-1).tolist()
    col = p.createCollisionShape(p.GEOM_MESH, vertices=v, indices=idx,
                                 flags=p.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_MESH, vertices=v, indices=idx, rgbaColor=colour, physicsClientId=client)
    return col, vis


def _pieces_obj(pieces, workdir, name) -> str:
    """An OBJ file with one object per convex piece: pybullet makes a mesh file
    of several objects a compound of their convex hulls (as for V-HACD's output),
    which is the only way it takes a compound of convex meshes."""
    import os
    from scipy.spatial import ConvexHull
    lines, base = [], 1
    for k, q in enumerate(pieces):
        hull = ConvexHull(q)
        lines.append(f"o piece{k}")
        lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in q]
        lines += [f"f {a + base} {b + base} {c + base}" for a, b, c in hull.simplices]
        base += len(q)
    path = os.path.join(workdir, f"part{abs(hash(name)) % 10**8}_{len(os.listdir(workdir))}.obj")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    return path


def add_world(p, client, world, cell, workdir) -> BodyMap:
    """Every object of ``world`` as a body: fixed ones static, movable ones
    dynamic compounds of convex pieces (see the module docstring); ``workdir``
    is a folder for the pieces' mesh files."""
    from ..tolerances import mm_per_unit
    scale = mm_per_unit(world.unit) / 1000.0
    bodies = BodyMap({}, {}, {}, scale)
    for k, obj in enumerate(world.objects.values()):
        colour = list(cell.colour(obj.role, k))
        if obj.fixed:
            col, vis = _static(p, client, obj, scale, colour)
            centre, m = np.zeros(3), 0.0
        else:
            verts, tris = simulated_mesh(obj.body)
            solid = _solid(verts, tris)
            volume = solid.volume()
            if volume <= 0:
                raise InputError(f"{obj.where}: expected a closed solid for {obj.id} to simulate; found no volume")
            props = solid.to_mesh()
            centre = _centroid(np.asarray(props.vert_properties)[:, :3], np.asarray(props.tri_verts))
            # each piece is pulled in by the clearance and by the margin pybullet pads it with
            clearance = (cell.clearance_mm + PART_MARGIN_MM) / 1000.0 / scale
            surface = surface_planes(verts - centre, tris)
            # a torus is cut into sectors whose hulls bridge its saddle side by hundredths of a millimetre
            gap = TORUS_HULL_GAP_MM / 1000.0 / scale if any(srf.kind == "torus" for srf in obj.body.surfaces) else 0.0
            pieces = [shrunk_hull(q - centre, clearance, surface) * scale
                      for q in convex_pieces(verts, tris, gap=gap,
                                             extra_planes=feature_planes(obj.body.surfaces, 2.0 * clearance, obj.body))]
            col = p.createCollisionShape(p.GEOM_MESH, fileName=_pieces_obj(pieces, workdir, obj.id),
                                         physicsClientId=client)
            v = ((verts - centre) * scale).tolist()
            vis = p.createVisualShape(p.GEOM_MESH, vertices=v, indices=tris.reshape(-1).tolist(),
                                      rgbaColor=colour, physicsClientId=client)
            # pybullet's solver loses a few grams squeezed by 70 N: a floor on the mass
            m = max(cell.density * volume * scale ** 3, cell.min_mass_kg)
            log.debug("%s: %d convex pieces, %.3f kg", obj.id, len(pieces), m)
        bodies.com[obj.id], bodies.mass[obj.id] = centre, m
        pos, quat = bodies.body2world(obj.id, obj.object2world)
        body = p.createMultiBody(baseMass=m, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                                 basePosition=pos, baseOrientation=quat, physicsClientId=client)
        # pybullet pads a mesh by a 1 mm margin (two pads made a part float 2 mm high):
        # none on the static meshes, PART_MARGIN_MM on the parts' hulls, which are
        # shrunk by as much; with no margin at all, box fingers passed through hulls
        # pybullet's solver set a bar resting on a table rolling on its own, rocking
        # ever wider (0.8 rad/s within a second); a real bar has rolling resistance.
        # pybullet adds each body's rolling friction times the other's friction: on
        # the fixed objects only, it acts between them and the parts, not in the
        # fingers, where it made a held block creep about the fingers' axis.
        # pybullet multiplies the two bodies' friction coefficients: a part slides on a
        # fixed object with cell.friction * cell.fixed_friction (see the cell file)
        p.changeDynamics(body, -1, lateralFriction=cell.fixed_friction if obj.fixed else cell.friction,
                         spinningFriction=0.001,
                         rollingFriction=cell.rolling_friction_mm / 1000.0 if obj.fixed else 0.0,
                         collisionMargin=0.0 if obj.fixed else PART_MARGIN_MM / 1000.0,
                         physicsClientId=client)
        if not obj.fixed:   # a part at rest in its thread went to sleep, and closing fingers passed through it
            p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=client)
        bodies.ids[obj.id] = body
    return bodies


def _centroid(v, t) -> np.ndarray:
    """Centre of volume of a closed triangle mesh (divergence theorem)."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c))
    return (vol[:, None] * (a + b + c)).sum(axis=0) / (4.0 * vol.sum())
