"""Contacts between the manipulated object and its environment, and their relation.

The manipulated object is compared only with environmental objects whose
world-frame bounding boxes come within the distance tolerance of its own (a
vectorised bounding-volume broad phase), so clutter costs little. For each near
object every pair of global surfaces is tested (:mod:`apo_kb.world.contact_pairs`).
Each contact carries the surface classes, the mating-table entry, the
mechanical properties of both surfaces and whether they mate.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, InterpenetrationError
from ..geometry.classifier import classify
from ..geometry.vectors import json_rounded
from ..tolerances import ZERO_LENGTH
from .contact_pairs import FLAT_KINDS, surface_contact
from .corner_contacts import corners_on_faces, creases, edges_across_edges
from .rim_contacts import creases_on_rounds, measured_round

__all__ = ["Contact", "ContactReport", "find_contacts", "manipulated_id"]

log = logging.getLogger("apo_kb.contacts")

#: A contact whose normals' resultant is shorter than this (relative to their
#: count) surrounds an axis: it has no mean normal.
CLOSED_RESULTANT = 1e-6


@dataclass(frozen=True)
class Contact:
    """One contact between a surface of the manipulated object and one of an
    environmental object.

    Attributes
    ----------
    environment : str
        The environmental object's id.
    manipulated_surface, environment_surface : GlobalSurface
        The two global surfaces (world frame).
    kind : str
        ``face`` (area contact of planes), ``curved`` (area contact of curved
        surfaces of equal curvature), ``line`` or ``point``.
    normals : (k, 3) float
        Contact normals, environment to manipulated object.
    area : float
        Overlap area (0 for line and point contacts).
    classes : tuple of str
        (manipulated class, environment class).
    mating : dict
        The mating-table entry: ``contact``, ``relations``, ``equal_curvature``
        (required), and ``curvature_equal`` (observed).
    properties : dict
        ``{"manipulated": {...}, "environment": {...}}`` mechanical properties.
    mates : tuple of MateResult
        Mating rules that apply to the two surfaces' properties.
    """

    environment: str
    manipulated_surface: object
    environment_surface: object
    kind: str
    normals: np.ndarray
    area: float
    classes: tuple
    mating: dict = field(default_factory=dict)
    properties: dict = field(default_factory=dict)
    mates: tuple = ()

    @property
    def mean_normal(self) -> np.ndarray | None:
        """The unit mean of the normals; None for a contact all around an axis
        (a peg in a hole), whose normals have no resultant."""
        s = self.normals.sum(axis=0)
        n = float(np.linalg.norm(s))
        if n <= CLOSED_RESULTANT * len(self.normals) or n <= ZERO_LENGTH:
            return None
        return s / n

    @property
    def pair(self) -> str:
        """The mating pair, ``manipulated-environment`` classes (``PC-NC``)."""
        return f"{self.classes[0]}-{self.classes[1]}"

    def to_dict(self) -> dict:
        def surface(s):
            return {"index": s.index, "name": s.name, "kind": s.kind}

        return {
            "environment": self.environment,
            "manipulated_surface": surface(self.manipulated_surface),
            "environment_surface": surface(self.environment_surface),
            "kind": self.kind,
            "classes": list(self.classes),
            "mating_pair": self.pair,
            "mating": self.mating,
            "normal": json_rounded(self.mean_normal),
            "normals": len(self.normals),
            "area": json_rounded(self.area),
            "properties": self.properties,
            "mates": [m.to_dict() for m in self.mates],
        }

    def __repr__(self) -> str:
        return (f"Contact({self.kind} {self.pair} with {self.environment!r}, "
                f"{len(self.normals)} normals)")


@dataclass(frozen=True)
class ContactReport:
    """All contacts of the manipulated object and the relation they form."""

    manipulated: str
    contacts: tuple
    relation: object
    examined: tuple
    world: object = None

    def to_dict(self) -> dict:
        r = self.relation.to_dict()
        return {
            "manipulated": self.manipulated,
            "relation": r["relation"],
            "classification": r,
            "examined": list(self.examined),
            "contacts": [c.to_dict() for c in self.contacts],
        }

    def __repr__(self) -> str:
        return (f"ContactReport({self.manipulated!r}: {len(self.contacts)} contacts, "
                f"{self.relation.name})")


def find_contacts(world, kb, manipulated: str | None = None) -> ContactReport:
    """Find the contacts of the manipulated object and classify their relation.

    Parameters
    ----------
    world : World
    kb : KnowledgeBase
        For the mating table and mates.
    manipulated : str, optional
        The manipulated object's id (default: the scene's ``manipulated``, else
        the only movable object).

    Raises
    ------
    InputError
        For an unknown or ambiguous manipulated object.
    InterpenetrationError
        For interpenetration deeper than the world's penetration tolerance.
    """
    mid = manipulated_id(world, manipulated)
    m = world.object(mid)
    near = _broad_phase(world, m, world.tolerances.distance)
    found: list[Contact] = []
    cache: dict = {}  # the manipulated object's creases, found once
    for env in near:
        _check_penetration(world, m, env)
        found.extend(_pair_contacts(world, m, env, kb, cache))
    normals = np.vstack([c.normals for c in found]) if found else np.zeros((0, 3))
    rel = classify(normals, tolerance_deg=world.tolerances.angle_deg)
    log.info("%s: %d contacts with %s -> %s", mid, len(found),
             ", ".join(sorted({c.environment for c in found})) or "nothing", rel.name)
    return ContactReport(mid, tuple(found), rel, tuple(o.id for o in near), world)


def manipulated_id(world, manipulated: str | None) -> str:
    """The manipulated object: the one named, the scene's, else the only movable one."""
    if manipulated is not None:
        world.object(manipulated)
        return manipulated
    if world.manipulated is not None:
        return world.manipulated
    movable = [o.id for o in world.objects.values() if not o.fixed]
    if len(movable) == 1:
        return movable[0]
    raise InputError(f"expected the manipulated object to be named (manipulated: in the scene, or "
                     f"--manipulated); candidates: {', '.join(movable) or 'none movable'}")


def _broad_phase(world, m, tol):
    """The objects whose world bounding boxes come within ``tol`` of ``m``'s:
    one vectorised test against the world's stacked boxes."""
    objs, boxes = world.boxes()
    box = m.aabb
    hit = ((boxes[:, 0] <= box[1] + tol) & (boxes[:, 1] >= box[0] - tol)).all(axis=1)
    return [o for o, h in zip(objs, hit) if h and o.id != m.id]


def _check_penetration(world, m, env):
    tol = world.tolerances
    depth, volume = _overlap_depth(m.solid, env.solid, tol.penetration)
    if depth > tol.penetration:
        raise InterpenetrationError(
            f"{m.id} and {env.id} interpenetrate by {depth:.3g} {world.unit} (volume {volume:.3g} "
            f"{world.unit}^3), more than the penetration tolerance {tol.penetration:g}: usually an "
            f"observation error in a pose")


def _overlap_depth(a, b, limit: float) -> tuple[float, float]:
    """(depth, volume) of the overlap of two manifold solids; the depth is the
    volume over the largest face of the overlap's bounding box, exact for a
    slab; touching solids give a sliver of no volume, depth 0. Of many
    triangles, copies simplified to within a twentieth of ``limit`` decide
    first (coincident curved surfaces make the boolean slow: a ball seated in
    its socket, 25,000 triangles, took 0.7 s); only an overlap of the copies
    deeper than half the limit is measured again on the solids themselves."""
    if a.num_tri() + b.num_tri() > _SIMPLIFY_FROM and limit > 0:
        depth, volume = _depth(a.simplify(limit / 20) ^ b.simplify(limit / 20))
        if depth <= limit / 2:
            return depth, volume
    return _depth(a ^ b)


def _depth(inter) -> tuple[float, float]:
    if inter.is_empty():
        return 0.0, 0.0
    volume = float(inter.volume())
    lo, hi = np.asarray(inter.bounding_box()).reshape(2, 3)
    ext = np.maximum(hi - lo, ZERO_LENGTH)
    return volume / max(ext[0] * ext[1], ext[1] * ext[2], ext[0] * ext[2]), volume


#: Two solids of more triangles than this are compared simplified first.
_SIMPLIFY_FROM = 4096


def _pair_contacts(world, m, env, kb, cache: dict) -> list[Contact]:
    out = []
    fit = None if kb.mating is None else kb.mating.fit
    # Only surfaces whose boxes come within the distance tolerance can touch:
    # one vectorised test a manipulated surface, not a test a pair.
    dt = world.tolerances.distance
    mbox, ebox = m.surface_boxes, env.surface_boxes
    for ms in m.world_surfaces:
        lo, hi = mbox[ms.index]
        near = np.flatnonzero(((ebox[:, 0] <= hi + dt) & (ebox[:, 1] >= lo - dt)).all(axis=1))
        if not len(near):
            continue
        mtri = m.surface_triangles(ms.index)
        for k in near:
            es = env.world_surfaces[k]
            c = surface_contact(ms, es, mtri, env.surface_triangles(es.index), world.tolerances, fit)
            if c is not None:
                kind, normals, area = c
                out.append(_describe(env.id, ms, es, kind, normals, area, kb))
    out += _corner_contacts(world, m, env, kb, out, cache)
    out = _within_mated_threads(m, env, out + _rim_contacts(world, m, env, kb, out))
    return _one_plane_if_convex(m, env, out, world.tolerances.angle_deg)


def _within_mated_threads(m, env, found: list[Contact]) -> list[Contact]:
    """Where two measured threads mate (a curved contact of two surfaces with
    ``params['thread']``), the other contacts of the two objects made by a
    surface lying wholly in the threads' band (within a pitch of their crest
    and root, along their length: a facet the recovery left of a thread, a
    chamfer at its mouth) are the threads' own, and go."""
    mated = [c for c in found if c.kind == "curved" and "thread" in c.manipulated_surface.params
             and "thread" in c.environment_surface.params]
    if not mated:
        return found
    bands = []
    for c in mated:
        for srf in (c.manipulated_surface, c.environment_surface):
            t = srf.params["thread"]
            slack = t["pitch"]
            bands.append((srf.params["axis"], srf.params["point"], t["minor_diameter"] / 2.0 - slack,
                          max(t["major_diameter"], t["diameter"]) / 2.0 + slack, t["length"] / 2.0 + slack))

    def inside(obj, srf) -> bool:
        pts = obj.surface_triangles(srf.index).reshape(-1, 3)
        for axis, point, lo, hi, half in bands:
            d = pts - point
            along = d @ axis
            rho = np.linalg.norm(d - np.outer(along, axis), axis=1)
            if ((rho >= lo) & (rho <= hi) & (np.abs(along) <= half)).all():
                return True
        return False

    keep = [c for c in found if c in mated or not (
        ("thread" not in c.manipulated_surface.params and inside(m, c.manipulated_surface))
        or ("thread" not in c.environment_surface.params and inside(env, c.environment_surface))
        or ("thread" in c.manipulated_surface.params and "thread" in c.environment_surface.params))]
    if len(keep) < len(found):
        log.debug("%s and %s: %d contacts within their mated threads dropped", m.id, env.id, len(found) - len(keep))
    return keep


def _one_plane_if_convex(m, env, found: list[Contact], angle_deg: float) -> list[Contact]:
    """Two convex solids touch across one plane: of contacts whose normals
    differ by more than the angle, those within it of the normal along which
    the solids lie farthest apart (least deep in each other) are kept.

    At parts not much larger than the distance tolerance several features
    come within it of the other solid (a small block's two edges and a corner
    near a ridge's crest), each with its own normal; the solids themselves
    still touch at one place, where the separating axis is.
    """
    if len(found) < 2 or not (m.body.is_convex and env.body.is_convex):
        return found
    normals = [c.mean_normal for c in found]
    if any(n is None for n in normals):
        return found
    n = np.array(normals)
    cos = np.cos(np.radians(angle_deg))
    if (n @ n[0] >= cos).all():
        return found
    apart = (m.world_vertices @ n.T).min(axis=0) - (env.world_vertices @ n.T).max(axis=0)  # (k,)
    keep = n @ n[int(np.argmax(apart))] >= cos
    log.debug("%s and %s are convex: %d of %d contacts off their separating plane dropped",
              m.id, env.id, int((~keep).sum()), len(found))
    return [c for c, k in zip(found, keep.tolist()) if k]


def _corner_contacts(world, m, env, kb, found, cache: dict) -> list[Contact]:
    """Edges and corners of one object's flat faces on a flat face of the other
    that no surface contact covers (world/corner_contacts.py): the normal is
    the face's, the environment's, or the manipulated object's reversed; then
    creases crossing creases, among the faces in no contact so far."""
    tol = world.tolerances
    out = []
    for obj, other, sign in ((env, m, 1.0), (m, env, -1.0)):
        taken = {id(c.environment_surface if sign > 0 else c.manipulated_surface) for c in found}
        touched = {id(c.manipulated_surface if sign > 0 else c.environment_surface) for c in found}
        faces = [(s, obj.surface_triangles(s.index)) for s in obj.world_surfaces
                 if s.kind in FLAT_KINDS and id(s) not in taken]
        flat = [s for s in other.world_surfaces if s.kind in FLAT_KINDS and id(s) not in touched]
        for face, mine, kind in corners_on_faces(faces, other, flat, tol.distance, tol.angle_deg):
            ms, es = (mine, face) if sign > 0 else (face, mine)
            out.append(_describe(env.id, ms, es, kind, sign * face.params["normal"][None, :], 0.0, kb))
    busy = {id(x) for c in found + out for x in (c.manipulated_surface, c.environment_surface)}
    mine, theirs = (_creases_of(o, tol.angle_deg, cache).without(busy) for o in (m, env))
    for ms, es, normal in edges_across_edges(mine, theirs, tol.distance, tol.angle_deg):
        out.append(_describe(env.id, ms, es, "point", normal[None, :], 0.0, kb))
    return out


def _rim_contacts(world, m, env, kb, found) -> list[Contact]:
    """Creases of either object on a sphere, cylinder or cone of the other
    (world/rim_contacts.py: a ball on a hole's rim, a square key in a round
    bore), where the round surface touches neither of the crease's faces
    already."""
    tol = world.tolerances
    busy = {pair for c in found for pair in ((id(c.manipulated_surface), id(c.environment_surface)),
                                              (id(c.environment_surface), id(c.manipulated_surface)))}
    out = []
    for crease_obj, round_obj, into_round in ((env, m, True), (m, env, False)):
        rounds = [s for s in round_obj.world_surfaces if measured_round(s)]
        for r, faces, kind, normals in creases_on_rounds(crease_obj, round_obj, rounds, busy, tol.distance,
                                                         tol.angle_deg, into_round):
            ms, es = (r, faces[0]) if into_round else (faces[0], r)
            out.append(_describe(env.id, ms, es, kind, normals, 0.0, kb, crease=True))
            # The round surface touches both faces of the crease: the other
            # object's creases beside it are not looked at against them (a
            # bar on a groove's rims: its own end rims pass the rims too).
            busy.update(pair for f in faces for pair in ((id(r), id(f)), (id(f), id(r))))
    return out


def _creases_of(obj, angle_deg: float, cache: dict):
    """An object's creases in the world, moved once a call of :func:`find_contacts`."""
    if obj.id not in cache:
        cache[obj.id] = creases(obj, FLAT_KINDS, angle_deg)
    return cache[obj.id]


def _describe(env_id, ms, es, kind, normals, area, kb, crease: bool = False) -> Contact:
    classes = (ms.curvature_class, es.curvature_class)
    mating = {}
    if kb.mating is not None and classes in kb.mating.entries:
        e = kb.mating.entries[classes]
        mating = {"contact": e.contact, "relations": list(e.relations),
                  "equal_curvature": e.equal_curvature}
    if crease:  # an edge of the named surface touches, not the surface: the table's area contact does not apply
        mating["crease"] = True
    if kind == "curved":
        mating["curvature_equal"] = True
    elif ms.kind not in ("plane", "facet") and es.kind not in ("plane", "facet"):
        mating["curvature_equal"] = False
    props = {"manipulated": ms.properties, "environment": es.properties}
    mates = tuple(r for r in (mate.verdict(ms.properties, es.properties, (ms.params, es.params))
                              for mate in kb.mates.values())
                  if r is not None)
    return Contact(env_id, ms, es, kind, np.asarray(normals, float), area, classes, mating, props, mates)
