"""The procedure tree drawn to be read: the relations in levels from 3d-s down,
one arrow for each pair of relations with the models between them stacked in
one label, and the models that skip levels (3d-s straight to 3d-e) listed at the
relation they reach instead of drawn across the others.
"""

from __future__ import annotations

import math

__all__ = ["tree_figure", "FAMILY_STYLE"]

#: How each family of task models is drawn in the procedure tree.
FAMILY_STYLE = {"planar": ("#4c72b0", "-"), "curved": ("#55a868", "--"), "mechanical": ("#c44e52", "-.")}
#: The step's own path.
HOT = "#d62728"
#: Horizontal and vertical distance of neighbouring relations, in data units
#: (a unit is an inch at the figure's scale).
DX, DY = 2.4, 1.15


def _levels(arcs, root: str) -> dict:
    """Each relation's level: the longest chain of arcs from ``root`` to it."""
    depth = {root: 0}
    for _ in range(len(arcs) + 1):   # a DAG's longest paths settle in as many rounds as it has arcs
        changed = False
        for a in arcs:
            if a.from_ in depth and a.to != root and depth.get(a.to, -1) < depth[a.from_] + 1 <= 12:
                depth[a.to] = depth[a.from_] + 1
                changed = True
        if not changed:
            break
    return depth


def _positions(nodes, depth, drawn) -> dict:
    """x, y of each relation: levels top down; in a level, ordered by the mean
    place of the relations its drawn arrows come from (fewer crossings)."""
    rows: dict[int, list] = {}
    for rel in sorted(nodes):
        rows.setdefault(depth.get(rel, 0), []).append(rel)
    pos = {}
    for level in sorted(rows):
        rels = rows[level]

        def parent_x(rel):
            xs = [pos[a.from_][0] for a in drawn if a.to == rel and a.from_ in pos]
            return sum(xs) / len(xs) if xs else 0.0
        rels.sort(key=lambda r: (parent_x(r), r))
        for i, rel in enumerate(rels):
            pos[rel] = ((i - (len(rels) - 1) / 2) * DX, -level * DY)
    return pos


def _bend(pos, f, t) -> float:
    """arc3's ``rad`` for the arrow from ``f`` to ``t``: 0, or bent away from the
    relations it would pass through."""
    in_way = [pos[r] for r in pos if r not in (f, t) and _near_segment(pos[r], pos[f], pos[t])]
    if not in_way:
        return 0.0
    (x0, y0), (x1, y1) = pos[f], pos[t]

    def room(rad):
        cx, cy = (x0 + x1) / 2 + rad * (y1 - y0), (y0 + y1) / 2 - rad * (x1 - x0)
        return min(math.hypot(cx - x, cy - y) for x, y in in_way)
    return max((0.35, -0.35), key=room)


def _near_segment(p, a, b, within: float = 0.3 * DX) -> bool:
    """Whether point ``p`` lies within ``within`` of the segment from ``a`` to ``b``."""
    (px, py), (ax_, ay), (bx, by) = p, a, b
    dx, dy = bx - ax_, by - ay
    t = max(0.0, min(1.0, ((px - ax_) * dx + (py - ay) * dy) / (dx * dx + dy * dy or 1.0)))
    return math.hypot(px - ax_ - t * dx, py - ay - t * dy) < within


def _label_lines(ax, x, y, arcs, highlight, dx: float = 0.0, ha: str = "center", backed: bool = True):
    """The arcs' model ids stacked at (x, y), ``dx`` points aside, each in its
    family's colour (the step's bold red); ``backed`` on a white ground (a
    label across an arrow)."""
    n, out = len(arcs), []
    for i, a in enumerate(arcs):
        hot = a.model in highlight
        out.append(ax.annotate(a.model, (x, y), xytext=(dx, (n - 1) / 2 * 8.5 - i * 8.5),
                               textcoords="offset points", ha=ha, va="center", fontsize=7.5,
                               color=HOT if hot else FAMILY_STYLE.get(a.family, ("#555",))[0],
                               fontweight="bold" if hot else "normal",
                               bbox=dict(boxstyle="round,pad=0.08", fc="white", ec="none", alpha=0.85)
                               if backed else None))
    return out


def tree_figure(tree, highlight=(), start: str | None = None, goal: str | None = None, families=None,
                title: str | None = None):
    """The procedure tree: relations as nodes, task models as arcs by family;
    the models of ``highlight`` (a step's path) in bold red; with ``start`` and
    ``goal`` only the relations and models on some path between them."""
    from matplotlib.figure import Figure   # heavy; only pictures need it
    from matplotlib.lines import Line2D

    arcs = [a for a in tree.arcs if families is None or a.family in families]
    if start is not None and goal is not None:
        on = {a.model for p in tree.paths(start, goal, families=families) for a in p}
        arcs = [a for a in arcs if a.model in on]
    root = "3d-s"
    depth = _levels(arcs, root)
    drawn = [a for a in arcs if depth.get(a.to, 0) - depth.get(a.from_, 0) == 1 or a.from_ != root]
    skipping = [a for a in arcs if a not in drawn]
    nodes = {a.from_ for a in arcs} | {a.to for a in arcs} | ({start, goal} - {None})
    pos = _positions(nodes, depth, drawn)
    per_level = max(sum(1 for r in nodes if depth.get(r, 0) == lv) for lv in set(depth.get(r, 0) for r in nodes))
    levels = max(depth.get(r, 0) for r in nodes) + 1
    # a small tree is a small figure: shown at a report's width its words stay readable
    fig = Figure(figsize=(max(3.6, DX * per_level + 2.5), max(2.6, DY * levels + 1.6)), layout="constrained")
    ax = fig.add_subplot()
    xs, ys = [p[0] for p in pos.values()], [p[1] for p in pos.values()]
    ax.set(xlim=(min(xs) - DX * 0.9, max(xs) + DX * 0.9), ylim=(min(ys) - DY * 0.9, max(ys) + DY * 0.5))
    ax.set_aspect("equal")
    _draw_relations(ax, pos, skipping, root, goal, highlight)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    placed = [t.get_window_extent(renderer) for t in ax.texts]
    pairs: dict = {}
    for a in drawn:
        pairs.setdefault((a.from_, a.to), []).append(a)
    for (f, t), group in pairs.items():
        (x0, y0), (x1, y1) = pos[f], pos[t]
        hot = any(a.model in highlight for a in group)
        fams = {a.family for a in group}
        colour, style = FAMILY_STYLE.get(next(iter(fams)), ("#555555", "-")) if len(fams) == 1 else ("#555555", "-")
        # an arrow straight through another relation would read as two: bent round it
        rad = _bend(pos, f, t)
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                    arrowprops=dict(arrowstyle="-|>", color=HOT if hot else colour, lw=2.6 if hot else 1.2,
                                    linestyle=style, shrinkA=13, shrinkB=13, connectionstyle=f"arc3,rad={rad}"))
        # the label on matplotlib's arc3 curve (a quadratic Bezier whose control
        # point is the middle moved by rad times (dy, -dx); the aspect is equal),
        # 0.4 of the way along (where two arrows cross, their middles meet), or
        # further where that would cover another label
        cx, cy = (x0 + x1) / 2 + rad * (y1 - y0), (y0 + y1) / 2 - rad * (x1 - x0)
        for along in (0.4, 0.3, 0.55, 0.22, 0.65):
            mx = (1 - along) ** 2 * x0 + 2 * (1 - along) * along * cx + along ** 2 * x1
            my = (1 - along) ** 2 * y0 + 2 * (1 - along) * along * cy + along ** 2 * y1
            label = _label_lines(ax, mx, my, group, highlight)
            boxes = [x.get_window_extent(renderer) for x in label]
            if not any(b.overlaps(o) for b in boxes for o in placed):
                break
            for x in label:
                x.remove()
        placed += boxes
    shown = {a.family for a in arcs}
    handles = [Line2D([0], [0], color=FAMILY_STYLE[f][0], ls=FAMILY_STYLE[f][1], label=f"{f} models")
               for f in FAMILY_STYLE if f in shown]
    if highlight:
        handles.append(Line2D([0], [0], color=HOT, lw=2.6, label="the step's path"))
    if handles:
        ax.legend(handles=handles, loc="lower left", fontsize="small", frameon=False)
    ax.axis("off")
    ax.set_title(title or ("procedure tree" + (f": {start} to {goal}" if start and goal else "")))
    return fig


def _draw_relations(ax, pos, skipping, root, goal, highlight) -> None:
    """The relations' boxes, and beside each the models that reach it straight from ``root``."""
    into: dict = {}
    for a in skipping:
        into.setdefault(a.to, []).append(a)
    for rel, (x, y) in pos.items():
        ax.text(x, y, rel, ha="center", va="center", fontsize=11,
                bbox=dict(boxstyle="round", fc="#f2f2f2", ec=HOT if rel == goal and highlight else "#888888"))
        if rel in into:   # listed on the outer side, away from the arrows between the relations
            group, side = into[rel], (-1 if x < 0 else 1)
            ax.annotate(f"straight from {root}:", (x, y), xytext=(26 * side, (len(group) - 1) / 2 * 8.5 + 9),
                        textcoords="offset points", ha="left" if side > 0 else "right", va="center", fontsize=7,
                        color="#555555", style="italic")
            _label_lines(ax, x, y, group, highlight, dx=26 * side, ha="left" if side > 0 else "right",
                         backed=False)
