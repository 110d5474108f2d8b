"""Curvature classes from (K, M) and from analytic surfaces."""

import pytest

from apo_kb import Cylinder, InputError, Plane, Sphere, TorusPatch, curvature_class, curvature_class_of


@pytest.mark.parametrize("k, m, cls", [
    (0.0, 0.0, "PL"), (0.0, 0.1, "PC"), (0.0, -0.1, "NC"), (0.01, 0.1, "PE"),
    (0.01, -0.1, "NE"), (-0.01, 0.0, "HY"), (-0.01, 0.3, "HY"), (1e-12, 1e-7, "PL"),
])
def test_class_from_curvatures(k, m, cls):
    assert curvature_class(k, m) == cls


@pytest.mark.parametrize("surface, cls", [
    (Plane(), "PL"), (Cylinder(5.0), "PC"), (Cylinder(5.0, convex=False), "NC"),
    (Sphere(2.0), "PE"), (Sphere(2.0, convex=False), "NE"),
    (TorusPatch(30.0, 5.0, side="outer"), "PE"), (TorusPatch(30.0, 5.0, side="inner"), "HY"),
    (TorusPatch(30.0, 5.0, side="inner", convex=False), "HY"),
    (TorusPatch(30.0, 5.0, side="outer", convex=False), "NE"),
])
def test_class_of_analytic_surfaces(surface, cls):
    assert curvature_class_of(surface) == cls


def test_scale_invariance_of_the_class():
    for r in (1e-2, 1.0, 1e3):
        assert curvature_class_of(Cylinder(r)) == "PC"
        assert curvature_class_of(Sphere(r, convex=False)) == "NE"


@pytest.mark.parametrize("args, match", [
    ((float("nan"), 0.0), "finite"), ((1.0, 0.0), r"K=1 > M\^2=0"), (("x", 0), "numbers"),
])
def test_bad_curvatures(args, match):
    with pytest.raises(InputError, match=match):
        curvature_class(*args)


def test_bad_surfaces():
    with pytest.raises(InputError, match="cylinder radius must be a positive number; found -1"):
        Cylinder(-1)
    with pytest.raises(InputError, match="major > minor"):
        TorusPatch(2.0, 5.0)
    with pytest.raises(InputError, match="expected an analytic surface"):
        curvature_class_of("plane")
