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
