"""matplotlib figures of what apo_kb reasons about.

Each function returns a :class:`matplotlib.figure.Figure` (no global pyplot
state), to show, save (SVG or PNG) or embed; :func:`save` writes one by suffix.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["sphere_figure", "tree_figure", "scene_figure", "save", "FAMILY_STYLE"]

#: How each family of task models is drawn in the procedure tree.
FAMILY_STYLE = {"planar": ("#4c72b0", "-"), "curved": ("#55a868", "--"), "mechanical": ("#c44e52", "-.")}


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


def _layout(tree, families):
    """Positions of the relations: depth from 3d-s by the arcs drawn, then spread."""
    arcs = [a for a in tree.arcs if families is None or a.family in families]
    depth = {"3d-s": 0}
    changed = True
    while changed:
        changed = False
        for a in arcs:
            if a.from_ in depth and depth.get(a.to, -1) < depth[a.from_] + 1 and a.to != "3d-s" and depth[a.from_] < 8:
                depth[a.to] = depth[a.from_] + 1
                changed = True
    rows: dict[int, list[str]] = {}
    for rel in tree.relations():
        rows.setdefault(depth.get(rel, 0), []).append(rel)
    pos = {}
    for level, rels in rows.items():
        for i, rel in enumerate(sorted(rels)):
            pos[rel] = (i - (len(rels) - 1) / 2, -level)
    return arcs, pos


def tree_figure(tree, highlight=(), start: str | None = None, goal: str | None = None, families=None,
                title: str | None = None):
    """The procedure tree: relations as nodes, task models as arcs by family;
    the arcs of ``highlight`` (model ids, e.g. a step's path) drawn bold, and
    with ``start`` and ``goal`` only the arcs on some path between them."""
    fig, ax = _figure(size=(8, 5.5))
    arcs, pos = _layout(tree, families)
    if start is not None and goal is not None:
        on = {a.model for p in tree.paths(start, goal, families=families) for a in p}
        arcs = [a for a in arcs if a.model in on]
    shown = set()
    for k, a in enumerate(arcs):
        (x0, y0), (x1, y1) = pos[a.from_], pos[a.to]
        colour, style = FAMILY_STYLE.get(a.family, ("#8c8c8c", ":"))
        hot = a.model in highlight
        bend = 0.15 * ((k % 3) - 1)
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                    arrowprops=dict(arrowstyle="-|>", color="#d62728" if hot else colour, lw=3 if hot else 1.2,
                                    linestyle=style, connectionstyle=f"arc3,rad={bend}", shrinkA=14, shrinkB=14))
        # the middle of matplotlib's arc3 curve: half the control point's offset
        mx, my = (x0 + x1) / 2 - bend * (y1 - y0) / 2, (y0 + y1) / 2 + bend * (x1 - x0) / 2
        ax.text(mx, my, a.model, fontsize=6.5, ha="center", va="center", color="#d62728" if hot else "#444444",
                bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8))
        shown.add(a.family)
    for rel, (x, y) in pos.items():
        ax.text(x, y, rel, ha="center", va="center", fontsize=10,
                bbox=dict(boxstyle="round", fc="#f2f2f2", ec="#888888"))
    from matplotlib.lines import Line2D

    handles = [Line2D([0], [0], color=FAMILY_STYLE[f][0], ls=FAMILY_STYLE[f][1], label=f"{f} models")
               for f in FAMILY_STYLE if f in shown]
    if highlight:
        handles.append(Line2D([0], [0], color="#d62728", lw=3, label="the step's path"))
    ax.legend(handles=handles, loc="lower right", fontsize="small")
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    ax.set(xlim=(min(xs) - 1, max(xs) + 1), ylim=(min(ys) - 0.7, max(ys) + 0.7))
    ax.axis("off")
    ax.set_title(title or ("procedure tree" + (f": {start} to {goal}" if start and goal else "")))
    return fig


def scene_figure(world, manipulated: str | None = None, contacts=None, title: str | None = None):
    """A world state in 3-D: the environment grey, the manipulated object blue,
    its contact surfaces orange."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig, ax = _figure(size=(6, 5), three_d=True)
    hot = set()
    if contacts is not None:
        for c in contacts.contacts:
            hot.add((contacts.manipulated, c.manipulated_surface.index))
            hot.add((c.environment, c.environment_surface.index))
    focus = None
    if manipulated is not None:  # the neighbourhood of the manipulated object
        box = world.objects[manipulated].aabb
        grow = float((box[1] - box[0]).max())
        focus = (box[0] - grow, box[1] + grow)
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for o in world.objects.values():
        if o.role in ("table", "part-table"):
            continue
        if focus is not None and ((o.aabb[0] > focus[1]).any() or (o.aabb[1] < focus[0]).any()):
            continue
        tri = o.world_vertices[o.body.triangles]
        lo, hi = np.minimum(lo, tri.reshape(-1, 3).min(0)), np.maximum(hi, tri.reshape(-1, 3).max(0))
        colours = np.where([(o.id, s) in hot for s in o.body.tri_surface], "#dd8452",
                           "#4c72b0" if o.id == manipulated else "#bbbbbb")
        ax.add_collection3d(Poly3DCollection(tri, facecolors=colours, edgecolors="none", alpha=0.9 if
                                             o.id == manipulated else 0.45))
    centre, half = (lo + hi) / 2, float((hi - lo).max()) / 2 or 1.0
    ax.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half),
           zlim=(centre[2] - half, centre[2] + half), xlabel=f"x ({world.unit})", ylabel="y", zlabel="z")
    ax.set_box_aspect((1, 1, 1))
    import textwrap

    ax.set_title("\n".join(textwrap.wrap(title or world.description or world.path, 60)), fontsize=9)
    return fig


def save(fig, path) -> None:
    """Write a figure; the format comes from the suffix (``.svg``, ``.png``, ``.pdf``)."""
    fig.savefig(str(path))
