"""Scene files and world models: objects with shapes, poses, features and grasps.

A scene file (``kind: scene``, schema ``apo_kb/kb/schemas/scene.schema.json``)
describes one world state. :func:`load_scene` checks it, builds every object's
solid with its two-level surfaces (:mod:`apo_kb.shapes`), attaches mechanical
properties from the knowledge base to named surfaces, and returns a
:class:`World`. Every problem is one located error, ``file:line:col: message``.
See ``docs/world-model.md``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, KnowledgeError
from .poses import rotation_angle_deg, transform_from_pose
from .shapes import Body, GlobalSurface, build_shape

__all__ = ["SceneObject", "World", "load_scene", "load_demonstration", "manipulated_between",
           "DEFAULT_TOLERANCES", "example_scenes_dir"]

log = logging.getLogger("apo_kb.scene")

#: Default distance tolerance by length unit: 2 mm. An observed pose off by
#: 0.5 mm and 0.5 degrees moves a point 100 mm from the object's origin by up
#: to 0.5 + 0.87 mm; 2 mm absorbs that for parts up to about 150 mm. The angle
#: tolerance defaults to the classifier's 1.5 degrees.
DEFAULT_TOLERANCES = {
    "mm": {"distance": 2.0}, "cm": {"distance": 0.2}, "m": {"distance": 0.002}, "in": {"distance": 0.08},
}


@dataclass
class Grasp:
    """A grasp point in the body frame."""

    position: np.ndarray
    approach: np.ndarray
    closing: np.ndarray | None = None
    opening: float | None = None
    name: str | None = None


@dataclass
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
    grasps : list of Grasp
    """

    id: str
    fixed: bool
    body: Body
    object2world: np.ndarray
    role: str = "part"
    grasps: list = field(default_factory=list)
    where: str = ""

    def __setattr__(self, name, value):
        # A new pose invalidates the cached bounding box (and the world's stack).
        if name == "object2world":
            self.__dict__["_aabb"] = None
            self.__dict__["pose_version"] = self.__dict__.get("pose_version", 0) + 1
        object.__setattr__(self, name, value)

    def world_vertices(self) -> np.ndarray:
        r, t = self.object2world[:3, :3], self.object2world[:3, 3]
        return self.body.vertices @ r.T + t

    def world_surfaces(self) -> list[GlobalSurface]:
        return [s.transformed(self.object2world) for s in self.body.surfaces]

    def aabb(self) -> np.ndarray:
        """World-frame bounding box (2, 3): the body-frame box's eight corners
        transformed, so its cost does not grow with the mesh (a little larger
        than the tight box when rotated; the broad phase only needs a bound).
        Cached until the pose changes."""
        box = self.__dict__.get("_aabb")
        if box is None:
            corners = self.body.corners()
            w = corners @ self.object2world[:3, :3].T + self.object2world[:3, 3]
            box = np.array([w.min(axis=0), w.max(axis=0)])
            self.__dict__["_aabb"] = box
        return box


@dataclass
class World:
    """A world state.

    Attributes
    ----------
    objects : dict
        SceneObject by id, in file order.
    unit : str
        Length unit.
    distance_tol, angle_tol_deg, penetration_tol : float
    manipulated : str or None
        The manipulated object, if the scene names it.
    hand : (3,) float or None
        The observed hand position.
    path : str
    """

    objects: dict
    unit: str = "mm"
    distance_tol: float = 1.0
    angle_tol_deg: float = 1.5
    penetration_tol: float = 2.0
    manipulated: str | None = None
    hand: np.ndarray | None = None
    path: str = "<world>"
    description: str = ""

    def boxes(self) -> tuple[list, np.ndarray]:
        """The objects and their world bounding boxes, stacked (k, 2, 3).

        Kept between calls and rebuilt only when some object's pose changed:
        the world model's broad-phase structure.
        """
        objs = list(self.objects.values())
        versions = [o.pose_version for o in objs]
        cache = self.__dict__.get("_boxes")
        if cache is None or cache[0] != versions or len(cache[1]) != len(objs):
            cache = (versions, objs, np.array([o.aabb() for o in objs]).reshape(-1, 2, 3))
            self.__dict__["_boxes"] = cache
        return cache[1], cache[2]

    def object(self, object_id: str) -> SceneObject:
        try:
            return self.objects[object_id]
        except KeyError:
            raise InputError(f"unknown object {object_id!r} in {self.path}; objects: "
                             f"{', '.join(self.objects)}") from None


def load_scene(path, kb=None) -> World:
    """Read a scene file into a :class:`World`.

    Parameters
    ----------
    path : path-like
    kb : KnowledgeBase, optional
        For mechanical properties (default: the shipped knowledge).

    Raises
    ------
    ApoError
        One located error for the first problem: YAML or schema errors, an
        unknown or malformed shape, a missing or open mesh file, a NaN or
        non-orthonormal rotation, a mechanical property the surface cannot carry.
    """
    from .kb.schema import schema_errors
    from .kb.yamlsource import read_document

    doc = read_document(path)
    errors = schema_errors(doc, kinds=("scene",))
    if errors:
        if len(errors) == 1:
            raise errors[0]
        raise KnowledgeError(f"{errors[0].message} (and {len(errors) - 1} more problem(s))",
                             errors[0].file, errors[0].line, errors[0].column)
    data = doc.data
    base = Path(path).resolve().parent
    unit = data.get("units", {}).get("length", "mm")
    tol = dict(DEFAULT_TOLERANCES[unit])
    tol["angle_deg"] = 1.5
    tol.update(data.get("tolerances", {}))
    tol.setdefault("penetration", 2.0 * tol["distance"])
    objects: dict[str, SceneObject] = {}
    for i, o in enumerate(data["objects"]):
        p = ("objects", i)
        if o["id"] in objects:
            raise doc.error(f"expected each object id once; found {o['id']!r} again", p + ("id",), cls=InputError)
        try:
            t = transform_from_pose(o.get("pose"))
        except InputError as exc:
            raise doc.error(f"pose of {o['id']!r}: {exc.message}", p + ("pose",), cls=InputError) from None
        try:
            body = build_shape(o["shape"], base_dir=base, where=f"shape of {o['id']!r}")
        except InputError as exc:
            raise doc.error(exc.message, p + ("shape",), cls=InputError) from None
        _attach_features(doc, p, o, body, kb)
        grasps = [Grasp(np.asarray(g["position"], float), _unit(g["approach"], doc, p + ("grasps", k, "approach")),
                        None if "closing" not in g else _unit(g["closing"], doc, p + ("grasps", k, "closing")),
                        g.get("opening"), g.get("name")) for k, g in enumerate(o.get("grasps", []))]
        objects[o["id"]] = SceneObject(o["id"], bool(o.get("fixed", False)), body, t,
                                       o.get("role", "part"), grasps, where=str(doc.error("", p).location))
    world = World(objects=objects, unit=unit, distance_tol=float(tol["distance"]),
                  angle_tol_deg=float(tol["angle_deg"]), penetration_tol=float(tol["penetration"]),
                  manipulated=data.get("manipulated"),
                  hand=None if "hand" not in data or "position" not in data["hand"]
                  else np.asarray(data["hand"]["position"], float),
                  path=str(path), description=data.get("description", ""))
    if world.manipulated is not None and world.manipulated not in objects:
        raise doc.error(f"manipulated object {world.manipulated!r} is not among the objects "
                        f"({', '.join(objects)})", ("manipulated",), cls=InputError)
    log.debug("scene %s: %d objects", path, len(objects))
    return world


def _unit(v, doc, path):
    a = np.asarray(v, float)
    n = float(np.linalg.norm(a))
    if not np.isfinite(a).all() or n < 1e-12:
        raise doc.error(f"expected a non-zero direction; found {list(v)}", path, cls=InputError)
    return a / n


def _attach_features(doc, p, o, body: Body, kb) -> None:
    if not o.get("features"):
        return
    if kb is None:
        from .kb.loader import load_kb

        kb = load_kb()
    for k, feat in enumerate(o["features"]):
        fp = p + ("features", k)
        try:
            surf = body.surface(feat["surface"])
        except InputError as exc:
            raise doc.error(f"feature of {o['id']!r}: {exc.message}", fp + ("surface",), cls=InputError) from None
        for pid, params in feat["properties"].items():
            prop = kb.properties.get(pid)
            if prop is None:
                raise doc.error(f"unknown mechanical property {pid!r}; expected one of "
                                f"{', '.join(sorted(kb.properties))}", fp + ("properties", pid), key=True,
                                cls=InputError)
            cls = surf.curvature_class
            if cls not in prop.surface_classes:
                raise doc.error(f"surface {feat['surface']!r} of {o['id']!r} is {cls}; a {pid} property "
                                f"needs one of {', '.join(prop.surface_classes)}", fp + ("properties", pid),
                                key=True, cls=InputError)
            values = {}
            for name, q in prop.parameters.items():
                if name in params:
                    values[name] = _check_param(doc, fp + ("properties", pid, name), pid, name, q, params[name])
                elif q.get("required"):
                    raise doc.error(f"{pid} property of {o['id']!r} needs {name!r}", fp + ("properties", pid),
                                    cls=InputError)
                elif "default" in q:
                    values[name] = q["default"]
            for name in params:
                if name not in prop.parameters:
                    raise doc.error(f"unknown parameter {name!r} of {pid}; expected one of "
                                    f"{', '.join(prop.parameters)}", fp + ("properties", pid, name), key=True,
                                    cls=InputError)
            surf.properties[pid] = values


def _check_param(doc, path, pid, name, q, value):
    if q["type"] == "choice":
        if value not in q.get("choices", []):
            raise doc.error(f"{pid}.{name} must be one of {', '.join(q['choices'])}; found {value!r}",
                            path, cls=InputError)
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise doc.error(f"{pid}.{name} must be a number; found {value!r}", path, cls=InputError)
    if q["type"] in ("length", "count") and value <= 0:
        raise doc.error(f"{pid}.{name} must be positive; found {value!r}", path, cls=InputError)
    return float(value)


def manipulated_between(before: World, after: World) -> str:
    """The one movable object whose pose changed between two world states.

    An object counts as moved when its position changed by more than the
    distance tolerance or its orientation by more than the angle tolerance, or
    when it appears in only one of the states.

    Raises
    ------
    InputError
        When none moved, or several did (listing them and by how much).
    """
    moved = []
    ids = list(dict.fromkeys(list(before.objects) + list(after.objects)))
    for oid in ids:
        a, b = before.objects.get(oid), after.objects.get(oid)
        if a is None or b is None:
            obj = a or b
            if not obj.fixed:
                moved.append((oid, "appears" if a is None else "disappears"))
            continue
        if a.fixed and b.fixed:
            continue
        d = float(np.linalg.norm(a.object2world[:3, 3] - b.object2world[:3, 3]))
        ang = rotation_angle_deg(a.object2world[:3, :3].T @ b.object2world[:3, :3])
        if d > after.distance_tol or ang > after.angle_tol_deg:
            moved.append((oid, f"moved {d:.3g} {after.unit}, turned {ang:.3g} deg"))
    if len(moved) == 1:
        return moved[0][0]
    if not moved:
        raise InputError(f"no movable object moved between {before.path} and {after.path}")
    raise InputError("expected one manipulated object; found several that moved: "
                     + "; ".join(f"{oid} ({how})" for oid, how in moved)
                     + " (name it with 'manipulated:' in the scene or --manipulated)")


def load_demonstration(path, kb=None) -> list[World]:
    """The world states of a demonstration, in order.

    ``path`` is a demonstration file (``kind: demonstration``, listing scene
    files relative to it) or a folder of scene files, taken in name order.
    Each state's ``manipulated`` (if given) names the object moved in the step
    that ends in it.

    Raises
    ------
    ApoError
        For a malformed file, a missing or malformed scene, or fewer than two states.
    """
    from .kb.schema import schema_errors
    from .kb.yamlsource import read_document

    p = Path(path)
    if p.is_dir():
        kinds = {f: read_document(f).data for f in sorted(p.iterdir()) if f.suffix in (".yaml", ".yml")}
        files = [f for f, d in kinds.items() if isinstance(d, dict) and d.get("kind") == "scene"]
        if len(files) < 2:
            raise InputError(f"{p}: expected a demonstration folder with at least two scene files; "
                             f"found {len(files)}")
        return [load_scene(f, kb=kb) for f in files]
    doc = read_document(p)
    errors = schema_errors(doc, kinds=("demonstration",))
    if errors:
        raise errors[0]
    worlds = []
    for i, st in enumerate(doc.data["states"]):
        scene = (p.parent / st["scene"])
        if not scene.is_file():
            raise doc.error(f"expected a scene file; found no file {scene}", ("states", i, "scene"),
                            cls=InputError)
        w = load_scene(scene, kb=kb)
        if "manipulated" in st:
            w.object(st["manipulated"])
            w.manipulated = st["manipulated"]
        worlds.append(w)
    return worlds


def example_scenes_dir() -> Path:
    """The shipped example scenes: package data in a wheel, ``scenes/`` in a checkout."""
    package = Path(__file__).resolve().parent
    for base in (package, package.parent):
        if (base / "scenes" / "papers").is_dir():
            return base / "scenes"
    raise InputError(f"the shipped example scenes are missing next to {package}; reinstall apo-kb")
