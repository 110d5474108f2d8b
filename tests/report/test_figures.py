"""Pictures: the Gaussian sphere draws each kind of region, the tree its paths."""

import pytest
from matplotlib.figure import Figure

from apo_kb import classify, load_kb, load_scene
from apo_kb.cli import main
from apo_kb.report.figures import scene_figure, sphere_figure, tree_figure
from helpers import SCENES
from normal_sets import GENERATORS

import numpy as np

LABELS = {"3d-s": "admissible region", "3d-a": "admissible region", "3d-c": "admissible region",
          "3d-f": "admissible region", "3d-b": "admissible great circle", "3d-d": "admissible half circle",
          "3d-g": "admissible arc", "3d-e": "admissible axis", "3d-h": "admissible direction"}


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_the_region_is_drawn_as_what_it_is(name):
    normals = GENERATORS[name](np.random.default_rng(1))
    fig = sphere_figure(classify(normals), normals)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert ax.get_title().startswith(name)
    if name in LABELS:
        assert any(lbl.startswith(LABELS[name]) for lbl in labels), labels
    else:  # 3d-i: no admissible direction
        assert not any(lbl.startswith("admissible") for lbl in labels)


def test_tree_highlights_the_path_and_a_query_keeps_its_arcs():
    kb = load_kb()
    full = tree_figure(kb.tree, highlight=("s-to-a", "a-to-c"))
    part = tree_figure(kb.tree, start="3d-s", goal="3d-e")
    assert "the step's path" in [t.get_text() for t in full.axes[0].get_legend().get_texts()]
    assert 0 < len(part.axes[0].texts) < len(full.axes[0].texts)


def test_scene_figure_and_cli(tmp_path):
    kb = load_kb()
    w = load_scene(SCENES / "curved/bar_across_cradles.yaml", kb)
    assert isinstance(scene_figure(w, "bar"), Figure)
    for argv, out in ((["plot", "sphere", "1,0,0", "-1,0,0", "0,0,1"], "s.svg"),
                      (["plot", "tree", "--from", "3d-s", "--to", "3d-e"], "t.png"),
                      (["plot", "scene", str(SCENES / "curved/bar_across_cradles.yaml")], "c.svg")):
        assert main(argv + ["--out", str(tmp_path / out)]) == 0
        data = (tmp_path / out).read_bytes()
        assert data.startswith(b"\x89PNG") if out.endswith(".png") else b"<svg" in data[:500]
    assert main(["plot", "tree", "--out", str(tmp_path / "x.txt")]) == 2


def _labels_overlap(fig):
    """Pairs of words in the figure whose boxes overlap, once drawn, and words
    the figure's edge cuts."""
    import itertools

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    renderer = fig.canvas.get_renderer()
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in fig.axes[0].texts if t.get_text()]
    page = fig.bbox
    clipped = [(a, "the figure's edge") for a, b in boxes
               if b.x0 < page.x0 or b.y0 < page.y0 or b.x1 > page.x1 or b.y1 > page.y1]
    return clipped + [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2) if ba.overlaps(bb)]


@pytest.mark.parametrize("kb_paths", [[], [str(SCENES.parent / "docs" / "tutorial" / "my_kb")]])
@pytest.mark.parametrize("goal", [None, "3d-c", "3d-d", "3d-e", "3d-g", "3d-h"])
def test_tree_labels_do_not_collide_and_a_query_shows_only_its_relations(kb_paths, goal):
    kb = load_kb(kb_paths)
    fig = tree_figure(kb.tree, start=None if goal is None else "3d-s", goal=goal, highlight=("s-to-a",))
    assert _labels_overlap(fig) == []
    shown = {t.get_text() for t in fig.axes[0].texts if t.get_text().startswith("3d-")}
    if goal is None:
        assert shown == set(kb.tree.relations())
    else:
        on = {r for p in kb.tree.paths("3d-s", goal) for a in p for r in (a.from_, a.to)}
        assert shown == on
    # every model on the query's paths is named once in the picture
    named = [t.get_text() for t in fig.axes[0].texts]
    models = {a.model for p in kb.tree.paths("3d-s", goal) for a in p} if goal else {a.model for a in kb.tree.arcs}
    assert sorted(m for m in named if m in models) == sorted(models)


def test_a_steps_before_and_after_share_their_frame_and_a_bore_is_shown_in_section():
    from apo_kb import recognize_sequence
    from apo_kb.report.figures import scene_frame

    step = recognize_sequence(SCENES / "cad" / "peg_through_plate.demonstration.yaml", kb=load_kb())[0]
    frame = scene_frame([step.before, step.after], step.manipulated)
    figs = [scene_figure(w, step.manipulated, frame=frame, title="") for w in (step.before, step.after)]
    limits = [(f.axes[0].get_xlim(), f.axes[0].get_ylim(), f.axes[0].get_zlim()) for f in figs]
    assert limits[0] == limits[1]
    # the plate around the peg: only its far half is drawn
    plate = step.after.objects["plate"]
    drawn = sum(len(c.get_paths()) for c in figs[1].axes[0].collections)
    total = len(plate.body.triangles) + len(step.after.objects["peg"].body.triangles)
    assert drawn < total - len(plate.body.triangles) // 3
    assert "in section" in figs[1].axes[0].get_title()
