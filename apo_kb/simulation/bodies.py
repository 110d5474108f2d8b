"""World objects as pybullet bodies.

Fixed objects become static concave triangle meshes. A movable object becomes
a compound of convex pieces (:mod:`apo_kb.simulation.convex`), each pulled in
by the cell's clearance. The clearance is there because the observed fits are exact (a 14 mm
stick in a 14 mm hole) and a rigid-body simulator jams at zero clearance, as a
real peg without a chamfer would. Lengths enter pybullet in metres: this
module and :mod:`apo_kb.simulation.robot` are the only places that convert.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from .piece_cache import cached_pieces, pieces_key
from .flex_bodies import add_flexible
from .gear_pieces import gear_rims, split_gear
from .convex import TORUS_HULL_GAP_MM, _solid, bore_sectors, convex_pieces, feature_planes, shrunk_hull, surface_planes

__all__ = ["BodyMap", "add_world", "simulated_mesh"]

log = logging.getLogger("apo_kb.simulation")

#: The collision margin of a movable part's convex pieces, mm (pybullet pads by it).
PART_MARGIN_MM = 0.5
#: A movable part with more distinct face planes than this is a tessellation (a
#: mesh or STEP file's), cut into sectors about its bore first; scene shapes have
#: tens to a couple of hundred.
TESSELLATED_PLANES = 256
#: A bore opened to its fitted radius lies within this factor of it: at most
#: 1 / cos(22.5 deg) = 1.082, for the 8 facets a bore opened has at least.
BORE_OPENING = 1.09
#: How far past a modelled thread's extremes its band is cut or filled (mm).
THREAD_SLACK_MM = 0.05
#: How far into a bolt's core the cylinder that replaces its thread reaches, mm.
CORE_OVERLAP_MM = 0.25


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
            # the tube overlaps the core: laid on it at the same radius, their two
            # walls were cut into 30,000 slivers, which a finger's box near the
            # shaft was tested against at each physics step (3 ms)
            solid = (solid - band) + (cylinder(r, h) - cylinder(inner - CORE_OVERLAP_MM, 2 * h))
        else:                              # a nut: the band filled, the cylinder bored
            # a pitch past the measured length each way: the run-outs' crests left there
            # made a lip at the nut's faces that its sectors' hulls bridged over the bore
            solid = (solid + band) - cylinder(r, h + 2 * t["pitch"])
    mesh = solid.to_mesh()
    return np.asarray(mesh.vert_properties, dtype=float)[:, :3], np.asarray(mesh.tri_verts, dtype=np.int64)


def _true_bores(body, verts, tris):
    """A tessellated part's plain bores opened to their fitted radius: a bore
    tessellated to 0.1 mm has its chords that far inside its circle, and a
    shaft's vertices, on the circle, met them at some turns of the part and not
    at others (a gear with 0.05 mm of clearance on its shaft jammed 15 mm up it
    when turned 3 degrees). Each bore's vertices are moved out along their
    radius until its widest chord lies on the circle."""
    if verts is not body.vertices:      # a thread was simulated: the bores are its own
        return verts, tris
    out = None
    for srf in body.surfaces:
        if srf.kind != "cylinder" or srf.convex or "thread" in srf.params:
            continue
        tri = body.surface_triangles(srf.index)
        idx = np.unique(tri)
        axis, point = np.asarray(srf.params["axis"], float), np.asarray(srf.params["point"], float)
        d = verts[idx] - point
        radial = d - np.outer(d @ axis, axis)
        rho = np.linalg.norm(radial, axis=1)
        # the widest angle an edge of the bore spans about its axis
        a, b = verts[tri] - point, verts[np.roll(tri, 1, axis=1)] - point
        a -= (a @ axis)[..., None] * axis
        b -= (b @ axis)[..., None] * axis
        cos = np.einsum("ijk,ijk->ij", a, b) / np.maximum(np.linalg.norm(a, axis=2) * np.linalg.norm(b, axis=2), 1e-300)
        half = 0.5 * float(np.arccos(np.clip(cos, -1.0, 1.0)).max())
        if not 0.0 < half < math.pi / 8:
            continue
        out = verts.copy() if out is None else out
        scale = srf.params["radius"] / math.cos(half) / np.maximum(rho, 1e-300)
        out[idx] = point + (d @ axis)[:, None] * axis + radial * np.maximum(scale, 1.0)[:, None]
    return (verts, tris) if out is None else (out, tris)


def _reaching(sectors, verts):
    """``sectors`` with their radius (within which the triangles are the bore's)
    reaching the opened bore's vertices on its axis's side."""
    if sectors is None:
        return None
    w = verts - sectors.point
    r = np.linalg.norm(w - np.outer(w @ sectors.axis, sectors.axis), axis=1)
    near = r[r <= sectors.radius * BORE_OPENING]
    return replace(sectors, radius=max(sectors.radius, float(near.max()) * (1 + 1e-9))) if len(near) else sectors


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
        elif obj.flex:
            body, centre, m = _flexible(p, client, obj, cell, scale, colour, workdir)
        else:
            col, vis, centre, m = _movable(p, client, obj, cell, scale, colour, workdir)
        bodies.com[obj.id], bodies.mass[obj.id] = centre, m
        pos, quat = bodies.body2world(obj.id, obj.object2world)
        if obj.flex and not obj.fixed:
            p.resetBasePositionAndOrientation(body, pos, quat, physicsClientId=client)
        else:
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
        for link in range(p.getNumJoints(body, physicsClientId=client)) if obj.flex else ():
            p.changeDynamics(body, link, lateralFriction=cell.friction, collisionMargin=PART_MARGIN_MM / 1000.0,
                             physicsClientId=client)
        if not obj.fixed:   # a part at rest in its thread went to sleep, and closing fingers passed through it
            p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=client)
        bodies.ids[obj.id] = body
    return bodies


def _movable(p, client, obj, cell, scale, colour, workdir):
    """A movable object's collision and visual shapes, centre of mass (body
    frame) and mass: its convex pieces, shrunk, from the cache when made before."""
    verts, tris = simulated_mesh(obj.body)
    tessellated = len(surface_planes(verts, tris)) > TESSELLATED_PLANES
    # the sectors' edges are the bore's own vertices' angles, which opening it keeps
    sectors = bore_sectors(obj.body.surfaces, verts) if tessellated else None
    if tessellated:
        verts, tris = _true_bores(obj.body, verts, tris)
        sectors = _reaching(sectors, verts)
    solid = _solid(verts, tris)
    volume = solid.volume()
    if volume <= 0:
        raise InputError(f"{obj.where}: expected a closed solid for {obj.id} to simulate; found no volume")
    props = solid.to_mesh()
    centre = _centroid(np.asarray(props.vert_properties)[:, :3], np.asarray(props.tri_verts))
    # each piece is pulled in by the clearance and by the margin pybullet pads it with
    clearance = (cell.clearance_mm + PART_MARGIN_MM) / 1000.0 / scale
    surface = surface_planes(verts - centre, tris)
    # a tessellated part's thousands of facet planes would cut it to the cap and
    # bridge its bore; cut about the bore first (a CAD M12 nut: 138 pieces, 0.5 s)
    extra = feature_planes(obj.body.surfaces, 2.0 * clearance, obj.body) if sectors is None else ()
    # a torus's sectors bridge its saddle side by hundredths of a millimetre, and
    # a tessellated part's its facets' small bends: a gap that small is convex
    curved = sectors is not None or any(srf.kind == "torus" for srf in obj.body.surfaces)
    gap = TORUS_HULL_GAP_MM / 1000.0 / scale if curved else 0.0

    rims = gear_rims(obj.body.surfaces)
    split = split_gear(verts, tris, rims[0]) if len(rims) == 1 else None

    def shrunk_pieces():
        if split is not None:       # the hub cut as any bored part, each tooth its own piece
            (hv, ht), teeth = split
            pieces = convex_pieces(hv, ht, gap=gap, sectors=sectors) + teeth
        else:
            pieces = convex_pieces(verts, tris, gap=gap, sectors=sectors, extra_planes=extra)
        return [shrunk_hull(q - centre, clearance, surface) * scale for q in pieces]

    key = pieces_key(verts, tris, extra, None if sectors is None else sectors.angles,
                     [gap, clearance, scale, float(split is not None)])
    box = np.array([verts.min(axis=0) - centre, verts.max(axis=0) - centre]) * scale + [[-1e-9], [1e-9]]
    pieces = cached_pieces(key, box, shrunk_pieces)
    col = p.createCollisionShape(p.GEOM_MESH, fileName=_pieces_obj(pieces, workdir, obj.id),
                                 physicsClientId=client)
    v = ((verts - centre) * scale).tolist()
    vis = p.createVisualShape(p.GEOM_MESH, vertices=v, indices=tris.reshape(-1).tolist(),
                              rgbaColor=colour, physicsClientId=client)
    # pybullet's solver loses a few grams squeezed by 70 N: a floor on the mass
    m = max(cell.density * volume * scale ** 3, cell.min_mass_kg)
    log.debug("%s: %d convex pieces, %.3f kg", obj.id, len(pieces), m)
    return col, vis, centre, m


def _flexible(p, client, obj, cell, scale, colour, workdir):
    """A movable object with bending parts: its base and links
    (:mod:`apo_kb.simulation.flex_bodies`), each a compound of shrunk convex pieces."""
    clearance = (cell.clearance_mm + PART_MARGIN_MM) / 1000.0 / scale

    # booleans leave coplanar facets a rounding apart, which would cut a plain box
    # to the cap: a gap that small is convex
    gap = TORUS_HULL_GAP_MM / 1000.0 / scale

    def pieces_of(v, t, about):
        surface = surface_planes(v - about, t)
        return [shrunk_hull(q - about, clearance, surface) * scale for q in convex_pieces(v, t, gap=gap)]

    return add_flexible(p, client, obj, cell, scale, colour, pieces_of, _centroid,
                        lambda pieces: _pieces_obj(pieces, workdir, obj.id))


def _centroid(v, t) -> np.ndarray:
    """Centre of volume of a closed triangle mesh (divergence theorem)."""
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    vol = np.einsum("ij,ij->i", a, np.cross(b, c))
    return (vol[:, None] * (a + b + c)).sum(axis=0) / (4.0 * vol.sum())
