"""The procedure tree from the task models: arcs, paths, renderings."""

import pytest

from apo_kb.errors import UnknownNameError
from apo_kb.knowledge.criteria import derived_arcs
from apo_kb import load_kb


@pytest.fixture(scope="module")
def tree():
    return load_kb().tree


#: The thirteen arcs of the planar procedure tree (001, Tables 2-3).
PAPER_PLANAR_ARCS = (
    ("3d-s", "3d-a"), ("3d-s", "3d-b"), ("3d-a", "3d-b"), ("3d-a", "3d-c"),
    ("3d-b", "3d-d"), ("3d-c", "3d-f"), ("3d-d", "3d-g"), ("3d-s", "3d-e"),
    ("3d-a", "3d-e"), ("3d-b", "3d-e"), ("3d-c", "3d-e"), ("3d-d", "3d-e"),
    ("3d-e", "3d-h"),
)


def test_planar_arcs_are_the_papers_thirteen_and_the_criteria_derive_them(tree):
    planar = {(a.from_, a.to) for a in tree.arcs if a.family == "planar"}
    derived = [(a.from_, a.to) for a in derived_arcs()]
    assert len(derived) == len(set(derived)) == 13
    assert planar == set(PAPER_PLANAR_ARCS) == set(derived)
    assert not any(a.family == "global" for a in tree.arcs)


def test_paths_s_to_e(tree):
    paths = tree.paths("3d-s", "3d-e", families=["planar"])
    names = [[a.model for a in p] for p in paths]
    assert names[0] == ["s-to-e"] and paths[0][0].macro == "insert-into"
    # the paper's five (direct, via b, via a and b, via a, via a and c) and two through d
    for want in (["s-to-b", "b-to-e"], ["s-to-a", "a-to-b", "b-to-e"], ["s-to-a", "a-to-e"],
                 ["s-to-a", "a-to-c", "c-to-e"], ["s-to-b", "b-to-d", "d-to-e"],
                 ["s-to-a", "a-to-b", "b-to-d", "d-to-e"]):
        assert want in names
    assert len(names) == 7


def test_paths_include_specialised_models(tree):
    models = {a.model for p in tree.paths("s", "e") for a in p}
    assert "s-to-e-bolt-nut" in models
    direct_h = [p[0].model for p in tree.paths("3d-s", "3d-h") if len(p) == 1]
    assert direct_h == ["s-to-h-at-once", "s-to-h-curved", "s-to-h-bolt-nut", "s-to-h-gear-mesh",
                        "s-to-h-nut-on-bolt"]


def test_paths_are_simple_and_connected(tree):
    for start in ("3d-s", "3d-a", "3d-b"):
        for goal in ("3d-e", "3d-g", "3d-h", "3d-f"):
            for p in tree.paths(start, goal):
                assert p[0].from_ == start and p[-1].to == goal
                nodes = [p[0].from_] + [a.to for a in p]
                assert len(nodes) == len(set(nodes))
                assert all(x.to == y.from_ for x, y in zip(p, p[1:]))


def test_no_path_and_unknown_relation(tree):
    assert tree.paths("3d-h", "3d-s") == []
    with pytest.raises(UnknownNameError, match="unknown relation '3d-q'"):
        tree.paths("3d-q", "3d-e")


def test_text_and_dot(tree):
    text = tree.render_text(families=["planar"])
    assert text.splitlines()[0] == "3d-s"
    assert "3d-g  d-to-g (slide-to-contact)" in text
    dot = tree.render_dot()
    assert dot.startswith("digraph procedure_tree {")
    assert '"3d-s" -> "3d-d" [label="s-to-d-curved\\nmove-to-contact", style=dashed];' in dot
