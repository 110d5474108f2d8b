"""A movable part with bending parts (a snap fit's hooks) as a pybullet multibody.

A rigid body's hook cannot bend past its catch: pushed in, the part jams on
the lead-in. The scene says which parts of an object bend (``flex``: a region
of it, a hinge at the beam's root, the torque it resists with,
:class:`~apo_kb.world.scene.Flex`); here the object's solid inside each region
becomes a link on a revolute joint at the hinge, and the rest the base. A
position motor holds each link straight with at most its torque: pressed
harder, the hook gives at that torque, and springs back once its barb is past
the catch. The motor is pybullet's constraint, solved with the contacts each
step, so a stiff hook of a few grams stays stable at the cell's time step
(a spring's torque applied by hand, at the same stiffness, was not).

Imports inside functions: manifold3d and scipy are heavy, and a knowledge
query must not pay for them.
"""

from __future__ import annotations

import logging

import numpy as np

__all__ = ["split_flex", "add_flexible", "FLEX_GAIN"]

log = logging.getLogger("apo_kb.simulation")

#: The holding motors' position gain (pybullet's, per step): a hook pressed
#: below its torque gives a few hundredths of a degree.
FLEX_GAIN = 0.3


def split_flex(vertices, triangles, flex):
    """The object's solid without its bending regions (the base), and each
    region's part of it: ((vertices, triangles) of the base, [(vertices,
    triangles) of each link]); a region that holds none of the solid is refused."""
    from .convex import _solid

    from ..errors import InputError

    solid = _solid(vertices, triangles)
    links = []
    for k, f in enumerate(flex):
        region = _solid(f.vertices, f.triangles)
        part = solid ^ region
        if part.volume() <= 0:
            raise InputError(f"flex {k + 1} of the object holds none of its solid: its region misses the object")
        links.append(part)
        solid = solid - region

    def arrays(s):
        m = s.to_mesh()
        return np.asarray(m.vert_properties, float)[:, :3], np.asarray(m.tri_verts, np.int64)

    return arrays(solid), [arrays(s) for s in links]


def add_flexible(p, client, obj, cell, scale, colour, pieces_of, centroid, pieces_file):
    """The object ``obj`` (with ``obj.flex``) as a multibody: its base from the
    solid outside the regions, a link on a hinge for each region. ``pieces_of(v,
    t, centre)`` gives a solid's shrunk convex pieces in metres about ``centre``
    (scene units); ``centroid(v, t)`` its centre; ``pieces_file(pieces)`` the
    mesh file pybullet reads them from. Returns (body id, base centre (3,) in
    the object frame, mass in kg)."""
    from .convex import _solid

    (bv, bt), links = split_flex(obj.body.vertices, obj.body.triangles, obj.flex)
    centre = centroid(bv, bt)

    def shapes(v, t, about):
        col = p.createCollisionShape(p.GEOM_MESH, fileName=pieces_file(pieces_of(v, t, about)),
                                     physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_MESH, vertices=((v - about) * scale).tolist(),
                                  indices=t.reshape(-1).tolist(), rgbaColor=colour, physicsClientId=client)
        return col, vis

    def mass(v, t):
        return max(cell.density * _solid(v, t).volume() * scale ** 3, cell.min_mass_kg)

    base_col, base_vis = shapes(bv, bt, centre)
    base_mass = mass(bv, bt)
    args = {k: [] for k in ("linkMasses", "linkCollisionShapeIndices", "linkVisualShapeIndices", "linkPositions",
                            "linkOrientations", "linkInertialFramePositions", "linkInertialFrameOrientations",
                            "linkParentIndices", "linkJointTypes", "linkJointAxis")}
    total = base_mass
    for f, (lv, lt) in zip(obj.flex, links):
        col, vis = shapes(lv, lt, f.point)
        m = mass(lv, lt)
        total += m
        args["linkMasses"].append(m)
        args["linkCollisionShapeIndices"].append(col)
        args["linkVisualShapeIndices"].append(vis)
        args["linkPositions"].append(((f.point - centre) * scale).tolist())
        args["linkOrientations"].append([0, 0, 0, 1])
        args["linkInertialFramePositions"].append(((centroid(lv, lt) - f.point) * scale).tolist())
        args["linkInertialFrameOrientations"].append([0, 0, 0, 1])
        args["linkParentIndices"].append(0)
        args["linkJointTypes"].append(p.JOINT_REVOLUTE)
        args["linkJointAxis"].append(np.asarray(f.axis, float).tolist())
    body = p.createMultiBody(baseMass=base_mass, baseCollisionShapeIndex=base_col,
                             baseVisualShapeIndex=base_vis, physicsClientId=client, **args)
    for j, f in enumerate(obj.flex):
        p.setJointMotorControl2(body, j, p.POSITION_CONTROL, targetPosition=0.0, force=f.torque_nm,
                                positionGain=FLEX_GAIN, physicsClientId=client)
    log.debug("%s: %d bending part(s) on their hinges, %.3f kg", obj.id, len(obj.flex), total)
    return body, centre, total
