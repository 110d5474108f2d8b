"""matplotlib figures of what apo_kb reasons about.

Each function returns a :class:`matplotlib.figure.Figure` (no global pyplot
state), to show, save (SVG or PNG) or embed; :func:`save` writes one by suffix.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["sphere_figure", "tree_figure", "scene_figure", "scene_frame", "save", "FAMILY_STYLE"]

from .tree_drawing import FAMILY_STYLE, tree_figure


def _figure(size=(5, 5), three_d=False):
    from matplotlib.figure import Figure  # heavy; only pictures need it

    fig = Figure(figsize=size, layout="constrained")
    ax = fig.add_subplot(projection="3d" if three_d else None)
    return fig, ax


def _fibonacci(n: int) -> np.ndarray:
    k = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * k / n)
    theta = math.pi * (1 + 5 ** 0.5) * k
    return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)], axis=1)


def _arc(a, b, n=60) -> np.ndarray:
    """Points of the great-circle arc from unit ``a`` to unit ``b`` (not antipodal)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    w = math.acos(max(-1.0, min(1.0, float(a @ b))))
    if w < 1e-9:
        return np.array([a])
    t = np.linspace(0, 1, n)[:, None]
    return (np.sin((1 - t) * w) * a + np.sin(t * w) * b) / math.sin(w)


def _circle(normal, n=120) -> np.ndarray:
    from ..geometry.vectors import plane_basis_from_normal

    e1, e2 = plane_basis_from_normal(np.asarray(normal, float) / np.linalg.norm(normal))
    t = np.linspace(0, 2 * math.pi, n)[:, None]
    return np.cos(t) * e1 + np.sin(t) * e2


def sphere_figure(classification, normals=None, title: str | None = None):
    """The Gaussian sphere: the contact normals and the admissible region, drawn
    as what it is (a cap or polygon of directions, a great circle, a half circle,
    an arc, an axis, a direction, or nothing), titled with the relation."""
    fig, ax = _figure(three_d=True)
    g = _circle([0, 0, 1])
    for normal in ([0, 0, 1], [1, 0, 0], [0, 1, 0]):
        c = _circle(normal)
        ax.plot(c[:, 0], c[:, 1], c[:, 2], color="#cccccc", lw=0.6)
    del g
    r, d = classification, classification.directions
    dirs = np.array([x.direction for x in r.groups]).reshape(-1, 3)
    region = "#dd8452"
    if r.dim == 3:  # a full-dimensional region: the directions inside it
        pts = _fibonacci(4000)
        if len(dirs):
            pts = pts[(pts @ dirs.T).min(axis=1) >= -math.sin(math.radians(r.tolerance_deg))]
        ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=2, color=region, alpha=0.35, label="admissible region")
    elif r.name == "3d-b":
        c = _circle(d["pole"])
        ax.plot(c[:, 0], c[:, 1], c[:, 2], color=region, lw=3, label="admissible great circle")
    elif r.name == "3d-d":
        ends = d["ends"]
        arc = np.vstack([_arc(ends[0], d["centre"]), _arc(d["centre"], ends[1])])
        ax.plot(arc[:, 0], arc[:, 1], arc[:, 2], color=region, lw=3, label="admissible half circle")
    elif r.name == "3d-g":
        ends = d["ends"]
        arc = np.vstack([_arc(ends[0], d["centre"]), _arc(d["centre"], ends[1])])
        ax.plot(arc[:, 0], arc[:, 1], arc[:, 2], color=region, lw=3, label="admissible arc")
    elif r.name == "3d-e":
        a = np.asarray(d["axis"])
        ax.plot(*np.stack([-a, a]).T, color=region, lw=3, label="admissible axis (both senses)")
        ax.scatter(*np.stack([-a, a]).T, s=60, color=region)
    elif r.name == "3d-h":
        a = np.asarray(d["direction"])
        ax.plot(*np.stack([np.zeros(3), a]).T, color=region, lw=3, label="admissible direction")
        ax.scatter(*a, s=80, color=region)
    if normals is not None and len(normals):
        n = np.asarray(normals, float)
        n = n / np.linalg.norm(n, axis=1, keepdims=True)
        ax.scatter(n[:, 0], n[:, 1], n[:, 2], s=10, color="#4c72b0", label="contact normals")
    elif len(dirs):
        ax.scatter(dirs[:, 0], dirs[:, 1], dirs[:, 2], s=30, color="#4c72b0", label="contact directions")
    ax.set(xlim=(-1, 1), ylim=(-1, 1), zlim=(-1, 1), xlabel="x", ylabel="y", zlabel="z")
    ax.set_box_aspect((1, 1, 1))
    ax.set_title(title or f"{r.name}: {r.region}")
    ax.legend(loc="lower left", fontsize="small")
    return fig


#: The view of scene pictures (matplotlib's default 3-D view), degrees.
VIEW_AZIM, VIEW_ELEV = -60.0, 30.0


def scene_frame(worlds, manipulated: str):
    """The box (lo, hi) (3,) that frames the manipulated object's place in every
    one of ``worlds``: its box at the last, grown by its size, and the earlier
    ones where they lie near; one frame for a step's before and after."""
    boxes = [w.objects[manipulated].aabb for w in worlds if manipulated in w.objects]
    last = boxes[-1]
    grow = float((last[1] - last[0]).max())
    lo, hi = last[0] - grow, last[1] + grow
    for b in boxes[:-1]:
        if (b[0] > hi + 2 * grow).any() or (b[1] < lo - 2 * grow).any():
            continue   # waits far away (a part table): the frame stays on where it goes
        lo, hi = np.minimum(lo, b[0] - grow / 2), np.maximum(hi, b[1] + grow / 2)
    return lo, hi


def _far_half(tri, centre) -> np.ndarray:
    """Which of the triangles (n, 3, 3) lie on the far side of the vertical
    plane through ``centre`` that faces the viewer: (n,) bool. The rest, what
    stood in front of a bore, is cut away."""
    toward = np.array([math.cos(math.radians(VIEW_AZIM)), math.sin(math.radians(VIEW_AZIM)), 0.0])
    return (tri.mean(axis=1) - centre) @ toward <= 0.0


def scene_figure(world, manipulated: str | None = None, contacts=None, title: str | None = None, frame=None):
    """A world state in 3-D: the environment grey, the manipulated object blue,
    its contact surfaces orange. ``frame`` (lo, hi) is the box shown (default:
    the manipulated object's neighbourhood, :func:`scene_frame`); ``title`` ""
    draws none (a report's caption says it). A fixed object
    that encloses or surrounds the manipulated one (a plate with its bore, a
    nut's bolt) is drawn in section: its half toward the viewer cut away."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig, ax = _figure(size=(6, 5), three_d=True)
    hot = set()
    if contacts is not None:
        for c in contacts.contacts:
            hot.add((contacts.manipulated, c.manipulated_surface.index))
            hot.add((c.environment, c.environment_surface.index))
    if frame is None and manipulated is not None:
        frame = scene_frame([world], manipulated)
    part = world.objects[manipulated].aabb if manipulated is not None else None
    cut = False
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    drawn = []
    tables = []
    for o in world.objects.values():
        if frame is not None and ((o.aabb[0] > frame[1]).any() or (o.aabb[1] < frame[0]).any()):
            continue
        if o.role in ("table", "part-table"):   # its top in the frame, not its whole slab
            tables.append(o)
            continue
        tri = o.world_vertices[o.body.triangles]
        colours = np.where([(o.id, s) in hot for s in o.body.tri_surface], "#dd8452",
                           "#4c72b0" if o.id == manipulated else "#a8a8a8")
        mid = None if part is None else (part[0] + part[1]) / 2
        if mid is not None and o.id != manipulated and (o.aabb[0][:2] < mid[:2]).all() \
                and (mid[:2] < o.aabb[1][:2]).all() and o.aabb[0][2] < part[1][2] and part[0][2] < o.aabb[1][2]:
            keep = _far_half(tri, (part[0] + part[1]) / 2)
            tri, colours, cut = tri[keep], colours[keep], True
        if not len(tri):
            continue
        lo, hi = np.minimum(lo, tri.reshape(-1, 3).min(0)), np.maximum(hi, tri.reshape(-1, 3).max(0))
        drawn.append((o.id == manipulated, tri, colours))
    for mine, tri, colours in drawn:
        # in section the part is seen through, so that the bore behind it shows
        ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="none",
                                             alpha=(0.5 if cut else 0.9) if mine else 0.55))
    if frame is not None:
        lo, hi = np.asarray(frame[0], float), np.asarray(frame[1], float)
    for t in tables:
        x0, y0 = np.maximum(t.aabb[0][:2], lo[:2] if np.isfinite(lo).all() else t.aabb[0][:2])
        x1, y1 = np.minimum(t.aabb[1][:2], hi[:2] if np.isfinite(hi).all() else t.aabb[1][:2])
        z = t.aabb[1][2]
        ax.add_collection3d(Poly3DCollection([[(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]],
                                             facecolors="#e6dccb", edgecolors="#c8bca8", alpha=0.5))
    centre, half = (lo + hi) / 2, float((hi - lo).max()) / 2 or 1.0
    ax.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half),
           zlim=(centre[2] - half, centre[2] + half), xlabel=f"x ({world.unit})", ylabel="y", zlabel="z")
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=VIEW_ELEV, azim=VIEW_AZIM)
    import textwrap

    text = world.description or world.path if title is None else title
    if cut:
        text += " (in section: the near half of what surrounds the part cut away)"
    if text:
        ax.set_title("\n".join(textwrap.wrap(text, 60)), fontsize=9)
    return fig


def save(fig, path) -> None:
    """Write a figure; the format comes from the suffix (``.svg``, ``.png``, ``.pdf``)."""
    fig.savefig(str(path))
