"""One Tolerances object with the defaults and units in one place."""

import pytest

from apo_kb import InputError, Tolerances, World, load_kb, load_scene
from apo_kb.tolerances import DEFAULT_ANGLE_DEG, UNIT_MM, mm_per_unit
from helpers import HEAD, SCENES, write


def test_defaults_in_every_unit():
    for unit, mm in UNIT_MM.items():
        t = Tolerances.for_unit(unit)
        assert t.distance * mm == pytest.approx(2.0)
        assert t.penetration == pytest.approx(2 * t.distance)
        assert t.angle_deg == DEFAULT_ANGLE_DEG == 1.5


def test_a_world_and_a_loaded_scene_agree_on_the_defaults():
    w = load_scene(SCENES / "relations" / "3d-a_block_on_table.yaml", load_kb())
    assert w.tolerances == Tolerances.for_unit("mm") == World(objects={}).tolerances


@pytest.mark.parametrize("bad", [{"distance": float("nan")}, {"distance": -1}, {"angle_deg": 40},
                                 {"penetration": float("inf")}])
def test_bad_tolerances_are_refused(bad):
    with pytest.raises(InputError, match="tolerance"):
        Tolerances.for_unit("mm", **bad)


def test_a_scene_tolerance_of_nan_is_a_located_error(tmp_path):
    path = write(tmp_path, "kind: scene\ntolerances: {distance: .nan}\n" + HEAD.split("\n", 1)[1] +
                 "  - {id: block, shape: {box: {size: [40, 40, 40]}}, pose: {position: [0, 0, 20]}}\n")
    with pytest.raises(InputError, match=r"bad.yaml:2:\d+: expected a finite number at tolerances.distance; found nan"):
        load_scene(path, load_kb())


def test_unknown_unit():
    with pytest.raises(InputError, match="expected a length unit, one of mm, cm, m, in; found 'ft'"):
        mm_per_unit("ft")


@pytest.mark.parametrize("unit, sigma, expected", [
    ("mm", 0.5, (2.0, 1.5, 4.0)),      # the defaults already absorb half a millimetre
    ("mm", 2.0, (4.0, 3.0, 8.0)),
    ("m", 2.0, (0.004, 3.0, 0.008)),   # sigma is in millimetres whatever the scene's unit
    ("mm", 20.0, (40.0, 15.0, 80.0)),  # the angle stops where distinct faces would merge
])
def test_tolerances_for_an_observation_of_known_error(unit, sigma, expected):
    t = Tolerances.for_unit(unit).for_noise(sigma, sigma)
    assert (t.distance, t.angle_deg, t.penetration) == pytest.approx(expected)
    assert t.unit == unit
