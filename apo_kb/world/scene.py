"""World models: objects with shapes, poses, features and grasps.

A :class:`World` is one world state: its objects, their length unit and the
:class:`~apo_kb.tolerances.Tolerances` every comparison on it uses. Worlds are
built from scene documents by :mod:`apo_kb.world.scene_build`; this module reads
no file. Frames appear in names: ``object2world`` maps body coordinates to world
coordinates.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import manifold3d as mf
import numpy as np

from ..errors import InputError, RecognitionError
from ..geometry.poses import rotation_angle_deg
from ..geometry.bodies import Body, GlobalSurface
from ..geometry.bvh import collision_object_of
from ..tolerances import Tolerances

__all__ = ["Flex", "Grasp", "SceneObject", "World", "manipulated_between"]


@dataclass(frozen=True)
class Grasp:
    """A grasp point in the body frame.

    Attributes
    ----------
    position : (3,) float
        The grasp point (between the fingertips).
    approach : (3,) float
        Unit direction the gripper comes from (from the grasp point toward the palm).
    closing : (3,) float or None
        Unit direction the fingers close along.
    opening : float or None
        Finger opening before closing, scene units.
    name : str or None
    """

    position: np.ndarray
    approach: np.ndarray
    closing: np.ndarray | None = None
    opening: float | None = None
    name: str | None = None

    def __repr__(self) -> str:
        p = ", ".join(f"{x:g}" for x in self.position)
        return f"Grasp({self.name or 'unnamed'} at ({p}))"


@dataclass(frozen=True)
class Flex:
    """A part of a movable object that bends in the simulation (a snap fit's
    cantilever hook), about a hinge against a torque; recognition takes the
    object rigid.

    Attributes
    ----------
    vertices : (n, 3) float
    triangles : (m, 3) int
        The region (body frame): the object's solid inside it bends.
    point, axis : (3,) float
        The hinge, body frame; ``axis`` a unit vector.
    torque_nm : float
        The most torque the part resists bending with.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    point: np.ndarray
    axis: np.ndarray
    torque_nm: float


_POSE_CACHES = ("aabb", "world_vertices", "world_surfaces", "solid", "collision_model", "surface_boxes")


class SceneObject:
    """One object of a world state.

    Attributes
    ----------
    id : str
    fixed : bool
        Environment that never moves.
    body : Body
        Mesh and global surfaces in the body frame.
    object2world : (4, 4) float
        The pose; assigning a new one drops what was computed from the old.
    role : str
        ``part``, ``table`` or ``part-table``.
    grasps : tuple of Grasp
    where : str
        ``file:line:col`` of the object in its scene file.
    flex : tuple of Flex
        Parts that bend in the simulation (a snap fit's hooks); none for the rest.
    """

    def __init__(self, id: str, fixed: bool, body: Body, object2world, role: str = "part",
                 grasps=(), where: str = "", flex=()):
        self.id = id
        self.fixed = fixed
        self.body = body
        self.role = role
        self.grasps = tuple(grasps)
        self.where = where
        self.flex = tuple(flex)
        self.pose_version = 0
        self._object2world = np.asarray(object2world, dtype=float)
        self._origin = None

    @property
    def object2world(self) -> np.ndarray:
        return self._object2world

    @object2world.setter
    def object2world(self, value) -> None:
        # Everything cached below depends on the pose: drop it.
        self._object2world = np.asarray(value, dtype=float)
        self.pose_version += 1
        for name in _POSE_CACHES:
            self.__dict__.pop(name, None)

    def copy(self, object2world=None, where: str | None = None) -> "SceneObject":
        """The same object in another world state: at ``object2world``, or at
        its pose, sharing what is computed from it (vertices, surfaces, solid,
        box) with this object whichever of the two computes it first."""
        pose = self._object2world if object2world is None else object2world
        out = SceneObject(self.id, self.fixed, self.body, pose, self.role, self.grasps,
                          self.where if where is None else where, self.flex)
        if object2world is None:
            origin = self._same_pose_origin() or self
            out._origin = (origin, origin.pose_version)
        return out

    def _same_pose_origin(self) -> "SceneObject | None":
        """The object this one was copied from at the same pose, while neither moved."""
        if self._origin is None or self.pose_version:
            return None
        origin, version = self._origin
        return origin if origin.pose_version == version else None

    @functools.cached_property
    def world_vertices(self) -> np.ndarray:
        """Vertices (n, 3) in the world frame."""
        if (origin := self._same_pose_origin()) is not None:
            return origin.world_vertices
        r, t = self._object2world[:3, :3], self._object2world[:3, 3]
        return self.body.vertices @ r.T + t

    @functools.cached_property
    def world_surfaces(self) -> list[GlobalSurface]:
        """The global surfaces with their equations in the world frame."""
        if (origin := self._same_pose_origin()) is not None:
            return origin.world_surfaces
        return [s.transformed(self._object2world) for s in self.body.surfaces]

    def surface_triangles(self, index: int) -> np.ndarray:
        """World-frame triangles (k, 3, 3) of global surface ``index``."""
        return self.world_vertices[self.body.surface_triangles(index)]

    @functools.cached_property
    def aabb(self) -> np.ndarray:
        """World-frame bounding box (2, 3): the body-frame box's eight corners
        transformed, so its cost does not grow with the mesh (a little larger
        than the tight box when rotated; the broad phase only needs a bound)."""
        if (origin := self._same_pose_origin()) is not None:
            return origin.aabb
        w = self.body.corners @ self._object2world[:3, :3].T + self._object2world[:3, 3]
        return np.array([w.min(axis=0), w.max(axis=0)])

    @functools.cached_property
    def surface_boxes(self) -> np.ndarray:
        """World-frame bounding box (s, 2, 3) of each global surface's
        triangles (a surface of none: an empty box, from +inf to -inf)."""
        if (origin := self._same_pose_origin()) is not None:
            return origin.surface_boxes
        order, starts = self.body.triangles_by_surface
        tri = self.world_vertices[self.body.triangles[order]]            # (m, 3, 3)
        out = np.empty((len(self.body.surfaces), 2, 3))
        out[:, 0], out[:, 1] = np.inf, -np.inf
        full = np.flatnonzero(starts[1:] > starts[:-1])
        if len(full):
            out[full, 0] = np.minimum.reduceat(tri.min(axis=1), starts[full], axis=0)
            out[full, 1] = np.maximum.reduceat(tri.max(axis=1), starts[full], axis=0)
        return out

    @functools.cached_property
    def collision_model(self):
        """The object as a python-fcl collision object in the world frame (a
        bounding-volume tree of its triangles), for quick rejections."""
        if (origin := self._same_pose_origin()) is not None:
            return origin.collision_model
        return collision_object_of(self.world_vertices, self.body.triangles)

    @functools.cached_property
    def solid(self):
        """The object as a manifold3d solid in the world frame."""
        if (origin := self._same_pose_origin()) is not None:
            return origin.solid
        v = np.ascontiguousarray(self.world_vertices, dtype=np.float64)
        return mf.Manifold(mf.Mesh64(v, np.ascontiguousarray(self.body.triangles, dtype=np.uint64)))

    def __repr__(self) -> str:
        p = ", ".join(f"{x:g}" for x in np.round(self._object2world[:3, 3], 6) + 0.0)
        return (f"SceneObject({self.id!r}, {'fixed' if self.fixed else 'movable'}, at ({p}), "
                f"{len(self.body.triangles)} triangles, {len(self.grasps)} grasps)")


@dataclass
class World:
    """A world state.

    Attributes
    ----------
    objects : dict
        SceneObject by id, in file order.
    tolerances : Tolerances
        Distance, angle and penetration tolerances, in the world's unit.
    manipulated : str or None
        The manipulated object, if the scene names it.
    hand : (3,) float or None
        The observed hand position.
    path : str
        Where the world came from (a file, or ``<world>``).
    description : str
    """

    objects: dict
    tolerances: Tolerances = field(default_factory=Tolerances)
    manipulated: str | None = None
    hand: np.ndarray | None = None
    path: str = "<world>"
    description: str = ""
    # (object ids and pose versions, objects, stacked boxes): rebuilt when a pose changes
    _boxes: tuple | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def unit(self) -> str:
        return self.tolerances.unit

    def boxes(self) -> tuple[list, np.ndarray]:
        """The objects and their world bounding boxes, stacked (k, 2, 3).

        Kept between calls and rebuilt only when some object's pose changed:
        the world model's broad-phase structure.
        """
        objs = list(self.objects.values())
        versions = [(id(o), o.pose_version) for o in objs]
        if self._boxes is None or self._boxes[0] != versions:
            if objs:  # every object's eight corners moved at once: one vectorised step
                corners = np.stack([o.body.corners for o in objs])                  # (k, 8, 3)
                poses = np.stack([o.object2world for o in objs])                     # (k, 4, 4)
                w = np.einsum("kij,kcj->kci", poses[:, :3, :3], corners) + poses[:, None, :3, 3]
                boxes = np.stack([w.min(axis=1), w.max(axis=1)], axis=1)            # (k, 2, 3)
            else:
                boxes = np.zeros((0, 2, 3))
            self._boxes = (versions, objs, boxes)
        return self._boxes[1], self._boxes[2]

    def with_poses(self, poses: dict, manipulated: str | None = None, hand=None, path: str | None = None) -> "World":
        """A new world state: these objects moved (id -> (4, 4) object2world), the
        others where they are; shapes shared, not rebuilt."""
        objs = {oid: SceneObject(o.id, o.fixed, o.body, poses.get(oid, o.object2world), o.role, o.grasps, o.where,
                                 o.flex)
                for oid, o in self.objects.items()}
        return World(objs, self.tolerances, manipulated, self.hand if hand is None else np.asarray(hand, float),
                     self.path if path is None else path, self.description)

    def object(self, object_id: str) -> SceneObject:
        try:
            return self.objects[object_id]
        except (KeyError, TypeError):
            raise InputError(f"unknown object {object_id!r} in {self.path}; objects: "
                             f"{', '.join(self.objects)}") from None

    def __repr__(self) -> str:
        return (f"World({self.path!r}, {len(self.objects)} objects, unit {self.unit}"
                + (f", manipulated {self.manipulated!r}" if self.manipulated else "") + ")")


def manipulated_between(before: World, after: World, named: str | None = None) -> str:
    """The one movable object whose pose changed between two world states.

    An object counts as moved when its position changed by more than the
    distance tolerance or its orientation by more than the angle tolerance, or
    when it appears in only one of the states; but when the step's object is
    ``named``, other objects that appear or disappear are parts brought in or
    taken away, not moved by the step.

    Raises
    ------
    RecognitionError
        When none moved, or several did (listing them and by how much).
    """
    tol = after.tolerances
    moved = []
    for oid in dict.fromkeys(list(before.objects) + list(after.objects)):
        a, b = before.objects.get(oid), after.objects.get(oid)
        if a is None or b is None:
            obj = a or b
            if not obj.fixed and (named is None or oid == named):
                moved.append((oid, "appears" if a is None else "disappears"))
            continue
        if a.fixed and b.fixed:
            continue
        d = float(np.linalg.norm(a.object2world[:3, 3] - b.object2world[:3, 3]))
        ang = rotation_angle_deg(a.object2world[:3, :3].T @ b.object2world[:3, :3])
        if d > tol.distance or ang > tol.angle_deg:
            moved.append((oid, f"moved {d:.3g} {after.unit}, turned {ang:.3g} deg"))
    if len(moved) == 1:
        return moved[0][0]
    if not moved:
        raise RecognitionError(f"no movable object moved between {before.path} and {after.path}")
    raise RecognitionError("expected one manipulated object; found several that moved: "
                           + "; ".join(f"{oid} ({how})" for oid, how in moved)
                           + " (name it with 'manipulated:' in the scene or --manipulated)")
