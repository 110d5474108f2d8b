"""Contacts between the manipulated object and its environment, and their relation.

The manipulated object is compared only with environmental objects whose
world-frame bounding boxes come within the distance tolerance of its own (a
vectorised bounding-volume broad phase), so clutter costs little. For each near
object, every pair of global surfaces is tested:

* plane against plane: the same plane within the distance tolerance, opposite
  normals within the angle tolerance, and a real overlap of the two faces'
  polygons (computed in the plane with manifold3d's 2-D booleans, so a large
  face covering a small one counts);
* plane against a convex cylinder or sphere: a line or point contact;
* cylinder against cylinder, sphere against sphere, sphere in a cylinder: found
  on the approximate facets (the environment triangles lying on the other
  surface and inside its extent) and confirmed on the global surfaces (axes
  parallel and coincident, radii equal within the tolerance).

For curved pairs the contact normals are the analytic normals at the vertices
of the environment facets in contact, so a half-round cradle contributes the
exact horizontal normals at its rim, not the tilted normals of its last facets.
Each contact carries the surface classes, the mating-table entry, the
mechanical properties of both surfaces and whether they mate.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

__all__ = ["Contact", "ContactReport", "contacts", "relation"]

log = logging.getLogger("apo_kb.contacts")


@dataclass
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
    mates : list of dict
        Mating rules that apply to the two surfaces' properties, each with
        ``id``, ``ok`` and, when not ok, ``why``.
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
    mates: list = field(default_factory=list)

    @property
    def normal(self) -> np.ndarray:
        """The contact's mean normal (unit)."""
        n = self.normals.sum(axis=0)
        return n / np.linalg.norm(n)

    def to_dict(self) -> dict:
        return {
            "environment": self.environment,
            "manipulated_surface": {"index": self.manipulated_surface.index,
                                    "name": self.manipulated_surface.name,
                                    "kind": self.manipulated_surface.kind},
            "environment_surface": {"index": self.environment_surface.index,
                                    "name": self.environment_surface.name,
                                    "kind": self.environment_surface.kind},
            "kind": self.kind,
            "classes": list(self.classes),
            "mating_pair": f"{self.classes[0]}-{self.classes[1]}",
            "mating": self.mating,
            "normal": np.round(self.normal, 9).tolist(),
            "normals": len(self.normals),
            "area": round(float(self.area), 9),
            "properties": self.properties,
            "mates": self.mates,
        }


@dataclass
class ContactReport:
    """All contacts of the manipulated object and the relation they form."""

    manipulated: str
    contacts: list
    relation: object
    examined: list
    world: object = None

    def to_dict(self) -> dict:
        r = self.relation.to_dict()
        return {
            "manipulated": self.manipulated,
            "relation": r["relation"],
            "classification": r,
            "examined": self.examined,
            "contacts": [c.to_dict() for c in self.contacts],
        }


def contacts(world, manipulated: str | None = None, kb=None) -> ContactReport:
    """Find the contacts of the manipulated object and classify their relation.

    Parameters
    ----------
    world : World
    manipulated : str, optional
        The manipulated object's id (default: the scene's ``manipulated``, else
        the only movable object).
    kb : KnowledgeBase, optional
        For the mating table and mates (default: the shipped knowledge).

    Raises
    ------
    InputError
        For an unknown or ambiguous manipulated object, or interpenetration
        deeper than the scene's penetration tolerance.
    """
    from .classifier import classify

    if kb is None:
        from .kb.loader import load_kb

        kb = load_kb()
    mid = _manipulated_id(world, manipulated)
    m = world.object(mid)
    near = _broad_phase(world, m, world.distance_tol)
    found: list[Contact] = []
    for env in near:
        _check_penetration(world, m, env)
        found.extend(_pair_contacts(world, m, env, kb))
    normals = np.vstack([c.normals for c in found]) if found else np.zeros((0, 3))
    rel = classify(normals, tolerance_deg=world.angle_tol_deg)
    log.info("%s: %d contacts with %s -> %s", mid, len(found),
             ", ".join(sorted({c.environment for c in found})) or "nothing", rel.name)
    return ContactReport(mid, found, rel, [o.id for o in near], world)


def relation(world, manipulated: str | None = None, kb=None):
    """The assembly relation (a Classification) of the manipulated object."""
    return contacts(world, manipulated, kb).relation


def _manipulated_id(world, manipulated):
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
    box = m.aabb()
    hit = ((boxes[:, 0] <= box[1] + tol) & (boxes[:, 1] >= box[0] - tol)).all(axis=1)
    return [o for o, h in zip(objs, hit) if h and o.id != m.id]


def _check_penetration(world, m, env):
    import manifold3d as mf

    def solid(o):
        v = np.ascontiguousarray(o.world_vertices(), dtype=np.float64)
        return mf.Manifold(mf.Mesh64(v, np.ascontiguousarray(o.body.triangles, dtype=np.uint64)))

    inter = solid(m) ^ solid(env)
    if inter.is_empty():
        return
    # Depth: the volume over the largest face of the overlap's bounding box,
    # exact for a slab; touching solids give a sliver of no volume, depth 0.
    volume = float(inter.volume())
    lo, hi = np.asarray(inter.bounding_box()).reshape(2, 3)
    ext = np.maximum(hi - lo, 1e-12)
    depth = volume / max(ext[0] * ext[1], ext[1] * ext[2], ext[0] * ext[2])
    if depth > world.penetration_tol:
        raise InputError(f"{m.id} and {env.id} interpenetrate by {depth:.3g} {world.unit} "
                         f"(volume {inter.volume():.3g} {world.unit}^3), more than the penetration "
                         f"tolerance {world.penetration_tol:g}: usually an observation error in a pose")


# ----------------------------------------------------------------------------- pairs


def _pair_contacts(world, m, env, kb) -> list[Contact]:
    ms_all = m.world_surfaces()
    es_all = env.world_surfaces()
    mv, ev = m.world_vertices(), env.world_vertices()
    out = []
    for ms in ms_all:
        mtri = mv[m.body.triangles[m.body.tri_surface == ms.index]]
        for es in es_all:
            etri = ev[env.body.triangles[env.body.tri_surface == es.index]]
            c = _surface_contact(world, ms, es, mtri, etri)
            if c is None:
                continue
            kind, normals, area = c
            out.append(_describe(env.id, ms, es, kind, normals, area, world, kb))
    return out


def _surface_contact(world, ms, es, mtri, etri):
    flat = ("plane", "facet")
    dt, at = world.distance_tol, world.angle_tol_deg
    if ms.kind in flat and es.kind in flat:
        return _plane_plane(ms, es, mtri, etri, dt, at)
    if es.kind in flat and ms.kind in ("cylinder", "sphere") and ms.convex:
        return _plane_round(es, ms, etri, mtri, dt, at, flip=False)
    if ms.kind in flat and es.kind in ("cylinder", "sphere") and es.convex:
        return _plane_round(ms, es, mtri, etri, dt, at, flip=True)
    if ms.kind == "cylinder" and es.kind == "cylinder":
        return _cyl_cyl(ms, es, mtri, etri, dt, at)
    if ms.kind == "sphere" and es.kind == "sphere":
        return _sph_sph(ms, es, mtri, etri, dt)
    if ms.kind == "sphere" and es.kind == "cylinder" and ms.convex and not es.convex:
        return _ball_in_pipe(ms, es, etri, dt)
    return None


def _basis(n):
    a = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(n, a)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1)


def _polygon(tri2d):
    """The union of 2-D triangles (k, 3, 2) as a manifold3d CrossSection."""
    import manifold3d as mf

    polys = []
    for t in tri2d:
        area = (t[1, 0] - t[0, 0]) * (t[2, 1] - t[0, 1]) - (t[2, 0] - t[0, 0]) * (t[1, 1] - t[0, 1])
        polys.append(t.tolist() if area > 0 else t[::-1].tolist())
    return mf.CrossSection(polys, mf.FillRule.NonZero)


def _plane_plane(ms, es, mtri, etri, dt, at):
    nm, ne = ms.params["normal"], es.params["normal"]
    if float(nm @ ne) > -math.cos(math.radians(at)):
        return None
    # Both faces' vertices must lie within the tolerance of the environment plane.
    if np.abs((mtri.reshape(-1, 3) - es.params["point"]) @ ne).max() > dt:
        return None
    if np.abs((etri.reshape(-1, 3) - es.params["point"]) @ ne).max() > dt:
        return None
    e1, e2 = _basis(ne)
    to2d = np.stack([e1, e2], axis=1)
    a = _polygon(mtri @ to2d)
    b = _polygon(etri @ to2d)
    area = float((a ^ b).area())
    if area <= dt * dt:
        return None
    return "face", ne[None, :].copy(), area


def _plane_round(plane, rnd, ptri, rtri, dt, at, flip):
    """A plane face against a convex cylinder (line) or sphere (point)."""
    n = plane.params["normal"]
    p0 = plane.params["point"]
    r = rnd.params["radius"]
    if rnd.kind == "cylinder":
        axis = rnd.params["axis"]
        if abs(float(axis @ n)) > math.sin(math.radians(at)):
            return None
        if abs(float((rnd.params["point"] - p0) @ n) - r) > dt:
            return None
        # The contact line: the cylinder's vertices nearest the plane, inside the face.
        pts = rtri.reshape(-1, 3)
    else:
        if abs(float((rnd.params["centre"] - p0) @ n) - r) > dt:
            return None
        pts = (rnd.params["centre"] - r * n)[None, :]
    touching = pts[np.abs((pts - p0) @ n) <= dt]
    if len(touching) == 0:
        return None
    e1, e2 = _basis(n)
    to2d = np.stack([e1, e2], axis=1)
    if not _in_triangles(ptri @ to2d, touching @ to2d).any():
        return None
    normal = -n if flip else n  # from the environment into the manipulated object
    return ("line" if rnd.kind == "cylinder" else "point"), normal[None, :].copy(), 0.0


def _in_triangles(tri2d: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Which points q (p, 2) lie in some 2-D triangle of tri2d (k, 3, 2)."""
    a, b, c = tri2d[:, 0], tri2d[:, 1], tri2d[:, 2]
    v0, v1 = b - a, c - a
    den = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]                # (k,)
    ok = np.abs(den) > 1e-18
    d = q[:, None, :] - a[None, :, :]                               # (p, k, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (d[..., 0] * v1[:, 1] - d[..., 1] * v1[:, 0]) / den
        v = (v0[:, 0] * d[..., 1] - v0[:, 1] * d[..., 0]) / den
    eps = 1e-9
    inside = ok & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps)
    return inside.any(axis=1)


def _axial(points, p0, axis):
    return (points - p0) @ axis


def _cyl_cyl(ms, es, mtri, etri, dt, at):
    am, ae = ms.params["axis"], es.params["axis"]
    if abs(float(am @ ae)) < math.cos(math.radians(at)):
        return None
    # Coaxial: the other axis' point lies on this axis within the tolerance.
    d = es.params["point"] - ms.params["point"]
    off = d - (d @ am) * am
    if np.linalg.norm(off) > dt:
        return None
    if ms.convex == es.convex or not _equal_radius(ms, es):
        return None
    return _coaxial_overlap(ms, es, mtri, etri, dt)


def _coaxial_overlap(ms, es, mtri, etri, dt):
    """Two coaxial cylinders of one radius: the common patch is the product of
    their common angular coverage around the axis and their common axial
    range. Normals: the environment's analytic normals across the common
    coverage, at its exact ends and every degree between."""
    axis, p = es.params["axis"], es.params["point"]
    e1, e2 = _basis(axis)
    tm, te = _axial(mtri.reshape(-1, 3), p, axis), _axial(etri.reshape(-1, 3), p, axis)
    lo, hi = max(tm.min(), te.min()), min(tm.max(), te.max())
    if hi - lo <= dt:
        return None
    common = _intersect(_coverage(mtri, p, e1, e2), _coverage(etri, p, e1, e2))
    common = [(a, b) for a, b in common if b - a > 1e-9]
    if not common:
        return None
    angles = []
    for a, b in common:
        inner = np.arange(math.ceil(a), math.floor(b) + 1.0)
        angles.extend([a, *inner[(inner > a) & (inner < b)], b])
    theta = np.radians(np.array(angles))
    radial = np.outer(np.cos(theta), e1) + np.outer(np.sin(theta), e2)
    normals = radial if es.convex else -radial
    span = sum(b - a for a, b in common)
    area = es.params["radius"] * math.radians(span) * (hi - lo)
    return "curved", normals, float(area)


def _coverage(tri, p, e1, e2) -> list[tuple[float, float]]:
    """The angles around the axis (degrees, in [-180, 180]) that the triangles
    (k, 3, 3) cover, as sorted disjoint intervals."""
    d = tri - p
    ang = np.degrees(np.arctan2(d @ e2, d @ e1))                       # (k, 3)
    ang = ang[:, :1] + (ang - ang[:, :1] + 180.0) % 360.0 - 180.0       # unwrap per triangle
    spans = []
    for a, b in zip(ang.min(axis=1).tolist(), ang.max(axis=1).tolist()):
        # Shift into [-180, 180) and split an interval that crosses the seam.
        shift = math.floor((a + 180.0) / 360.0) * 360.0
        a, b = a - shift, b - shift
        if b > 180.0:
            spans += [(a, 180.0), (-180.0, b - 360.0)]
        else:
            spans.append((a, b))
    spans.sort()
    merged: list[list[float]] = []
    for a, b in spans:
        if merged and a <= merged[-1][1] + 1e-9:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    return [(a, b) for a, b in merged]


def _intersect(xs, ys) -> list[tuple[float, float]]:
    """Intersection of two sorted lists of disjoint intervals."""
    out, i, j = [], 0, 0
    while i < len(xs) and j < len(ys):
        a, b = max(xs[i][0], ys[j][0]), min(xs[i][1], ys[j][1])
        if a <= b:
            out.append((a, b))
        if xs[i][1] < ys[j][1]:
            i += 1
        else:
            j += 1
    return out


#: Radii come from the part models, not from the observed poses, so they are
#: compared relatively: equal curvature within 2 percent (a sliding fit).
RADIUS_RTOL = 0.02


def _equal_radius(a, b) -> bool:
    ra, rb = a.params["radius"], b.params["radius"]
    return abs(ra - rb) <= RADIUS_RTOL * max(ra, rb)


def _cyl_normal(es, v):
    axis, p = es.params["axis"], es.params["point"]
    d = v - p
    radial = d - np.outer(d @ axis, axis)
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    return radial if es.convex else -radial  # outward of the environment's solid


def _sph_sph(ms, es, mtri, etri, dt):
    if np.linalg.norm(ms.params["centre"] - es.params["centre"]) > dt:
        return None
    if ms.convex == es.convex or not _equal_radius(ms, es):
        return None

    def normal(v):
        d = v - es.params["centre"]
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return d if es.convex else -d

    return _curved_overlap(es, etri, mtri, dt, normal)


def _ball_in_pipe(ms, es, etri, dt):
    axis, p = es.params["axis"], es.params["point"]
    c = ms.params["centre"]
    d = c - p
    if np.linalg.norm(d - (d @ axis) * axis) > dt or not _equal_radius(ms, es):
        return None
    t = float(d @ axis)
    # Environment facets spanning the ball's cross-section touch it along a circle.
    ax = _axial(etri, p, axis)  # (k, 3)
    hit = (ax.min(axis=1) <= t + dt) & (ax.max(axis=1) >= t - dt)
    if not hit.any():
        return None
    verts = etri[hit].reshape(-1, 3)
    verts = verts - np.outer(_axial(verts, p, axis) - t, axis)  # onto the contact circle
    return "curved", _cyl_normal(es, verts), 0.0


def _curved_overlap(es, etri, mtri, dt, normal_at):
    """Environment facets lying on the manipulated surface's extent, and the
    analytic environment normals at their vertices."""
    # Keep environment triangles whose centre lies within the manipulated
    # surface's extent: near one of its triangles (within its size).
    centres = etri.mean(axis=1)
    mc = mtri.mean(axis=1)
    msize = np.linalg.norm(mtri[:, 1] - mtri[:, 0], axis=1).max()
    esize = np.linalg.norm(etri[:, 1] - etri[:, 0], axis=1).max()
    reach = max(msize, esize) + dt
    d2 = ((centres[:, None, :] - mc[None, :, :]) ** 2).sum(-1)
    hit = d2.min(axis=1) <= reach * reach
    if not hit.any():
        return None
    tri = etri[hit]
    area = float(0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum())
    if area <= dt * dt:
        return None
    return "curved", normal_at(tri.reshape(-1, 3)), area


def _describe(env_id, ms, es, kind, normals, area, world, kb) -> Contact:
    classes = (ms.curvature_class, es.curvature_class)
    mating = {}
    if kb.mating is not None and classes in kb.mating.entries:
        e = kb.mating.entries[classes]
        mating = {"contact": e.contact, "relations": list(e.relations),
                  "equal_curvature": e.equal_curvature}
    if kind == "curved":
        mating["curvature_equal"] = True
    elif ms.kind not in ("plane", "facet") and es.kind not in ("plane", "facet"):
        mating["curvature_equal"] = False
    props = {"manipulated": ms.properties, "environment": es.properties}
    mates = _mates(ms.properties, es.properties, kb)
    return Contact(env_id, ms, es, kind, np.asarray(normals, float), area, classes, mating, props, mates)


def _mates(pm: dict, pe: dict, kb) -> list[dict]:
    out = []
    for mate in kb.mates.values():
        a, b = mate.between
        if a in pm and b in pe:
            x, y = pm[a], pe[b]
        elif b in pm and a in pe:
            x, y = pm[b], pe[a]
        else:
            # One side carries half of the rule (a bolt in an unthreaded hole).
            for side, mine, other in (("manipulated", pm, pe), ("environment", pe, pm)):
                for have, want in ((a, b), (b, a)):
                    if have in mine and want not in other:
                        where = "environment" if side == "manipulated" else "manipulated"
                        out.append({"id": mate.id, "ok": False,
                                    "why": f"the {side} surface is a {have} but the {where} "
                                           f"surface has no {want} property"})
            continue
        from .engine import mate_verdict

        why = mate_verdict(mate, x, y)
        out.append({"id": mate.id, "ok": not why, **({"why": "; ".join(why)} if why else {})})
    return out
