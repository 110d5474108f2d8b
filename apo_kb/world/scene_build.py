"""World models from scene documents: shapes built, features attached, poses checked.

Pure: the document comes parsed and schema-checked, mesh files come through the
caller's ``mesh_loader``, and mechanical properties and curvature classes from
the knowledge base passed in. Every problem is one located error,
``file:line:col: message``. See ``docs/world-model.md``.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..errors import InputError
from ..geometry.poses import transform_from_pose
from ..geometry.surface_select import radii_of, surfaces_matching
from ..geometry.bodies import Body
from ..geometry.shapes import build_shape, estimate_triangles
from ..knowledge.model import nominal_module, nominal_thread
from ..tolerances import DEFAULT_MAX_TRIANGLES, ZERO_LENGTH, Tolerances, mm_per_unit
from .scene import Flex, Grasp, SceneObject, World

__all__ = ["world_from_document", "world_from_change", "object_from_entry"]


def world_from_document(doc, kb, mesh_loader=None, max_triangles: int = DEFAULT_MAX_TRIANGLES,
                        bodies: dict | None = None) -> World:
    """The :class:`World` of a schema-valid scene document.

    Parameters
    ----------
    doc : Document
        A parsed scene file (``kind: scene``).
    kb : KnowledgeBase
        For mechanical properties and curvature classes.
    mesh_loader : callable, optional
        ``mesh_loader(file, where) -> trimesh.Trimesh`` for mesh shapes.
    max_triangles : int
        The geometry budget: the most triangles all shapes together may have,
        checked on an estimate before any shape is built.
    bodies : dict, optional
        Bodies already built, by their shape and features: the states of a
        demonstration share one, so a shape that does not change between
        states is built once.

    Raises
    ------
    InputError
        Located: a duplicate id, a bad pose, shape, feature, grasp or tolerance,
        a scene over the geometry budget.
    """
    data = doc.data
    tol = _tolerances(doc, data)
    _check_budget(doc, data["objects"], max_triangles)
    objects: dict[str, SceneObject] = {}
    used = 0
    for i, o in enumerate(data["objects"]):
        p = ("objects", i)
        if o["id"] in objects:
            raise doc.error(f"expected each object id once; found {o['id']!r} again", p + ("id",), cls=InputError)
        objects[o["id"]] = obj = object_from_entry(doc, p, o, kb, mesh_loader, bodies)
        used += len(obj.body.triangles)
        if used > max_triangles:  # mesh files are counted once read
            raise doc.error(f"expected at most {max_triangles} triangles in a scene; the shapes up to "
                            f"{o['id']!r} have {used}", p + ("shape",), cls=InputError)
    hand = None
    if "hand" in data and "position" in data["hand"]:
        hand = _finite(doc, ("hand", "position"), data["hand"]["position"], "hand position")
    world = World(objects=objects, tolerances=tol, manipulated=data.get("manipulated"), hand=hand,
                  path=doc.path, description=data.get("description", ""))
    if world.manipulated is not None and world.manipulated not in objects:
        raise doc.error(f"manipulated object {world.manipulated!r} is not among the objects "
                        f"({', '.join(objects)})", ("manipulated",), cls=InputError)
    return world


def object_from_entry(doc, p: tuple, o: dict, kb, mesh_loader=None, bodies: dict | None = None) -> SceneObject:
    """The :class:`SceneObject` of a schema-valid object entry at path ``p`` of
    ``doc``; its body from ``bodies`` when one of the same shape and features
    was built before."""
    t = _pose(doc, p, o.get("pose"), o["id"])
    key = None if bodies is None else json.dumps([o["shape"], o.get("features")], sort_keys=True, default=str)
    body = None if key is None else bodies.get(key)
    if body is None:
        try:
            body = build_shape(o["shape"], kb.curvature, mesh_loader=mesh_loader, where=f"shape of {o['id']!r}")
        except InputError as exc:
            raise doc.error(exc.message, p + ("shape",), cls=InputError) from None
        _attach_measured(body, kb, mm_per_unit(doc.data.get("units", {}).get("length", "mm")))
        _attach_features(doc, p, o, body, kb)
        if key is not None:
            bodies[key] = body
    grasps = [_grasp(doc, p + ("grasps", k), g) for k, g in enumerate(o.get("grasps", []))]
    flex = [_flex(doc, p + ("flex", k), f, o, kb) for k, f in enumerate(o.get("flex", []))]
    return SceneObject(o["id"], bool(o.get("fixed", False)), body, t, o.get("role", "part"), grasps,
                       where=str(doc.error("", p).location), flex=flex)


def _pose(doc, p: tuple, pose, oid: str) -> np.ndarray:
    try:
        return transform_from_pose(pose)
    except InputError as exc:
        raise doc.error(f"pose of {oid!r}: {exc.message}", p + ("pose",), cls=InputError) from None


def world_from_change(before: World, doc, at: tuple, change: dict, kb, mesh_loader=None,
                      max_triangles: int = DEFAULT_MAX_TRIANGLES, bodies: dict | None = None,
                      manipulated: str | None = None) -> World:
    """The world state that a demonstration's ``change`` entry (at path ``at``
    of ``doc``) makes of ``before``: objects removed, moved, then added. Objects
    that do not move keep what was computed from their pose, so a state costs
    what changed, not what it holds.

    Raises
    ------
    InputError
        Located: an id that the state before does not have (to move or remove)
        or already has (to add), a bad pose or shape, the geometry budget.
    """
    objects = {k: o.copy() for k, o in before.objects.items()}
    ids = lambda: ", ".join(objects) or "none"  # noqa: E731
    for k, rid in enumerate(change.get("remove", [])):
        if rid not in objects:
            raise doc.error(f"expected an object of the state before to remove (one of {ids()}); found {rid!r}",
                            at + ("remove", k), cls=InputError)
        del objects[rid]
    moved = []
    for k, m in enumerate(change.get("move", [])):
        p = at + ("move", k)
        if m["id"] not in objects:
            raise doc.error(f"expected an object of the state before to move (one of {ids()}); "
                            f"found {m['id']!r}", p + ("id",), cls=InputError)
        objects[m["id"]] = objects[m["id"]].copy(_pose(doc, p, m["pose"], m["id"]),
                                                 where=str(doc.error("", p).location))
        moved.append(m["id"])
    used = sum(len(o.body.triangles) for o in objects.values())
    for k, o in enumerate(change.get("add", [])):  # estimated before anything is built
        try:
            used += estimate_triangles(o.get("shape"), where=f"shape of {o.get('id')!r}")
        except InputError as exc:
            raise doc.error(exc.message, at + ("add", k, "shape"), cls=InputError) from None
        if used > max_triangles:
            raise doc.error(f"expected at most {max_triangles} triangles in a state (the geometry budget); with "
                            f"{o.get('id')!r} this one would have about {used}: lower its segments, or raise the "
                            f"budget (APO_KB_MAX_TRIANGLES)", at + ("add", k, "shape"), cls=InputError)
    for k, o in enumerate(change.get("add", [])):
        p = at + ("add", k)
        if o["id"] in objects:
            raise doc.error(f"expected a new object id to add; found {o['id']!r}, which the state before has",
                            p + ("id",), cls=InputError)
        objects[o["id"]] = object_from_entry(doc, p, o, kb, mesh_loader, bodies)
    used = sum(len(o.body.triangles) for o in objects.values())
    if used > max_triangles:
        raise doc.error(f"expected at most {max_triangles} triangles in a state; this one has {used}", at,
                        cls=InputError)
    if manipulated is None and len(moved) == 1:
        manipulated = moved[0]
    if manipulated is not None and manipulated not in objects:
        raise doc.error(f"manipulated object {manipulated!r} is not among the objects ({ids()})", at,
                        cls=InputError)
    hand = None
    if "position" in change.get("hand", {}):
        hand = _finite(doc, at + ("hand", "position"), change["hand"]["position"], "hand position")
    where = doc.error("", at).location
    return World(objects=objects, tolerances=before.tolerances, manipulated=manipulated, hand=hand,
                 path=str(where), description=before.description)


def _check_budget(doc, objects, max_triangles) -> None:
    total = 0
    for i, o in enumerate(objects):
        try:
            total += estimate_triangles(o.get("shape"), where=f"shape of {o.get('id')!r}")
        except InputError as exc:
            raise doc.error(exc.message, ("objects", i, "shape"), cls=InputError) from None
        if total > max_triangles:
            raise doc.error(f"expected at most {max_triangles} triangles in a scene (the geometry budget); "
                            f"the shapes up to {o.get('id')!r} would make about {total}: lower their "
                            f"segments, or raise the budget (APO_KB_MAX_TRIANGLES)", ("objects", i, "shape"),
                            cls=InputError)


def _tolerances(doc, data) -> Tolerances:
    unit = data.get("units", {}).get("length", "mm")
    given = dict(data.get("tolerances", {}))
    for key, value in given.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise doc.error(f"tolerance {key} must be a positive finite number; found {value!r}",
                            ("tolerances", key), cls=InputError)
    try:
        return Tolerances.for_unit(unit, **{k: float(v) for k, v in given.items()})
    except InputError as exc:
        raise doc.error(exc.message, ("tolerances",), cls=InputError) from None


def _finite(doc, path, value, what) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape != (3,) or not np.isfinite(a).all():
        raise doc.error(f"expected {what} as 3 finite numbers; found {value!r}", path, cls=InputError)
    return a


def _unit(doc, path, value) -> np.ndarray:
    a = _finite(doc, path, value, "a direction")
    n = float(np.linalg.norm(a))
    if n < ZERO_LENGTH:
        raise doc.error(f"expected a non-zero direction; found {list(value)}", path, cls=InputError)
    return a / n


def _flex(doc, path, f, o, kb) -> Flex:
    """A bending part of object ``o`` (the region's mesh, the hinge, the torque)."""
    if o.get("fixed", False):
        raise doc.error(f"expected flex on a movable object; {o['id']!r} is fixed (its hooks would not bend)",
                        path, cls=InputError)
    try:
        region = build_shape(f["region"], kb.curvature, where=f"flex region of {o['id']!r}")
    except InputError as exc:
        raise doc.error(exc.message, path + ("region",), cls=InputError) from None
    return Flex(region.vertices, region.triangles, _finite(doc, path + ("hinge", "point"), f["hinge"]["point"],
                                                           "a hinge point"),
                _unit(doc, path + ("hinge", "axis"), f["hinge"]["axis"]), float(f["torque_nm"]))


def _grasp(doc, path, g) -> Grasp:
    opening = g.get("opening")
    if opening is not None and (isinstance(opening, bool) or not math.isfinite(opening) or opening <= 0):
        raise doc.error(f"expected a positive finite grasp opening; found {opening!r}",
                        path + ("opening",), cls=InputError)
    return Grasp(_finite(doc, path + ("position",), g["position"], "a grasp position"),
                 _unit(doc, path + ("approach",), g["approach"]),
                 None if "closing" not in g else _unit(doc, path + ("closing",), g["closing"]),
                 None if opening is None else float(opening), g.get("name"))


def _attach_measured(body: Body, kb, mm: float = 1.0) -> None:
    """The properties that surfaces' measured geometry gives them (a thread
    recovered from a mesh is a bolt or a nut, a toothed rim a gear: ``measured``
    in the mechanical properties); a feature of the scene, attached after,
    overrides them."""
    for surf in body.surfaces:
        for kind in MEASUREMENTS:
            values = surf.params.get(kind)
            if values is None:
                continue
            values = surf.params[kind] = _nominal(surf, kind, values, kb, mm)
            for pid, prop in kb.properties.items():
                found = prop.from_measurement(kind, values)
                if found is not None and surf.curvature_class in prop.surface_classes:
                    surf.properties[pid] = {**{n: q["default"] for n, q in prop.parameters.items()
                                               if "default" in q}, **found}


#: The measurements a recovered surface can carry (``params[kind]``).
MEASUREMENTS = ("thread", "gear")


def _nominal(surf, kind: str, values: dict, kb, mm: float) -> dict:
    """A measurement named by its standard size: a bolt and a nut modelled with
    clearance measure a little under and over their thread, a gear's tips are
    cut to a few hundredths; the surface takes the standard radius."""
    if kind == "thread":
        nominal = nominal_thread(values["diameter"], values["pitch"], kb.standard_threads, mm)
        if nominal != values["diameter"]:
            surf.params["radius"] = nominal / 2.0
            return {**values, "measured_diameter": values["diameter"], "diameter": nominal}
    elif kind == "gear":
        module = nominal_module(values["module"], kb.standard_modules, mm)
        if module != values["module"]:
            surf.params["radius"] = module * values["teeth"] / 2.0
            return {**values, "measured_module": values["module"], "module": module,
                    "pitch_diameter": module * values["teeth"]}
    return values


def unknown_property_message(pid: str, kb) -> str:
    """What an unknown property name gets: the known ones, and where a user's
    own property comes from."""
    return (f"unknown mechanical property {pid!r}; expected one of {', '.join(sorted(kb.properties))} "
            "(a property of your own knowledge? load its file: --kb PATH, APO_KB_PATH or load_kb([PATH]))")


def unknown_properties(doc, kb) -> list:
    """Every feature property of a scene document that ``kb`` does not know, located."""
    out = []
    objects = doc.data.get("objects") if isinstance(doc.data, dict) else None
    for i, o in enumerate(objects if isinstance(objects, list) else []):
        for k, feat in enumerate(o.get("features") or [] if isinstance(o, dict) else []):
            props = feat.get("properties") if isinstance(feat, dict) else None
            for pid in props if isinstance(props, dict) else ():
                if pid not in kb.properties:
                    out.append(doc.error(unknown_property_message(pid, kb),
                                         ("objects", i, "features", k, "properties", pid), key=True, cls=InputError))
    return out


def _attach_features(doc, p, o, body: Body, kb) -> None:
    if not o.get("features"):
        return
    for k, feat in enumerate(o["features"]):
        fp = p + ("features", k)
        surf = _feature_surface(doc, fp, o, body, feat)
        label = feat.get("surface", surf.name or f"#{surf.index}")
        for pid, params in feat["properties"].items():
            prop = kb.properties.get(pid)
            if prop is None:
                raise doc.error(unknown_property_message(pid, kb), fp + ("properties", pid), key=True,
                                cls=InputError)
            cls = surf.curvature_class
            if cls not in prop.surface_classes:
                raise doc.error(f"surface {label!r} of {o['id']!r} is {cls}; a {pid} property "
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


def _feature_surface(doc, fp, o, body: Body, feat):
    """The surface a feature names, or the one its ``select`` chooses by geometry."""
    if ("surface" in feat) == ("select" in feat):
        raise doc.error(f"feature of {o['id']!r}: expected either surface (a name) or select (by geometry); "
                        f"found {'both' if 'surface' in feat else 'neither'}", fp, cls=InputError)
    if "surface" in feat:
        try:
            return body.surface(feat["surface"])
        except InputError as exc:
            raise doc.error(f"feature of {o['id']!r}: {exc.message}", fp + ("surface",), cls=InputError) from None
    sel = feat["select"]
    if "along" in sel and "axis" not in sel:
        raise doc.error(f"feature of {o['id']!r}: select.along needs select.axis, the direction it is measured "
                        f"along", fp + ("select", "along"), key=True, cls=InputError)
    for key in ("radius", "along"):
        if key in sel and not sel[key][0] <= sel[key][1]:
            raise doc.error(f"feature of {o['id']!r}: expected select.{key} as [least, most]; found {sel[key]}",
                            fp + ("select", key), cls=InputError)
    if "axis" in sel and not np.linalg.norm(sel["axis"]) > 0:
        raise doc.error(f"feature of {o['id']!r}: expected select.axis to be a direction; found {sel['axis']}",
                        fp + ("select", "axis"), cls=InputError)
    found = surfaces_matching(body, kind=sel.get("kind"), radius=sel.get("radius"), axis=sel.get("axis"),
                              along=sel.get("along"))
    if len(found) == 1:
        return found[0]

    def describe(srf):
        r = "/".join(f"{x:g}" for x in radii_of(srf))
        return f"{srf.name or '#' + str(srf.index)} ({srf.kind}{' r ' + r if r else ''})"
    shown = found if found else [srf for srf in body.surfaces if radii_of(srf)]
    listed = ", ".join(describe(srf) for srf in shown[:12]) + (" ..." if len(shown) > 12 else "")
    raise doc.error(f"feature of {o['id']!r}: expected select to choose one surface; it chooses "
                    f"{len(found)}{': ' + listed if found else '; the curved surfaces are: ' + (listed or 'none')}",
                    fp + ("select",), cls=InputError)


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
    if q["type"] == "count":
        if value != int(value):
            raise doc.error(f"{pid}.{name} must be a whole number; found {value!r}", path, cls=InputError)
        return int(value)
    return float(value)
