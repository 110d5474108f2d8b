"""Convex pieces of parts with a bore: what a simulated nut, gear or ring relies
on (its bore stays open by the clearance, its pieces fill it), in any pose."""

from __future__ import annotations

from pathlib import Path

import manifold3d as mf
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import apo_kb
from apo_kb.simulation.bodies import simulated_mesh
from apo_kb.simulation.convex import (TORUS_HULL_GAP_MM, _solid, bore_sectors, convex_pieces, shrunk_hull,
                                      surface_planes)

ROOT = Path(__file__).resolve().parents[2]
CLEARANCE = 0.6      # the shipped cell's clearance and margin, mm


def _radial(points, sectors):
    w = np.asarray(points) - sectors.point
    return np.linalg.norm(w - np.outer(w @ sectors.axis, sectors.axis), axis=1)


def _pieces(body):
    v, t = simulated_mesh(body)
    sectors = bore_sectors(body.surfaces, v)
    assert sectors is not None
    pieces = convex_pieces(v, t, sectors=sectors, gap=TORUS_HULL_GAP_MM)
    return v, t, sectors, pieces


def _bore_radius(body):
    return max(s.params["radius"] for s in body.surfaces if s.kind == "cylinder" and not s.convex)


def _hulls_fill(v, t, pieces, rel):
    solid = _solid(v, t)
    hulls = sum(mf.Manifold.hull_points(q.tolist()).volume() for q in pieces)
    assert solid.volume() <= hulls * (1 + 1e-6)
    assert hulls <= solid.volume() * (1 + rel)


@pytest.mark.parametrize("scene, part, bridged", [
    ("nut_m12_waiting.yaml", "nut", 0.001),     # an ISO 4032 nut, chamfered corners: hex and bore are exact
    ("gear_waiting.yaml", "gear", 0.01),        # a gear: the hulls bridge the gaps between its teeth
])
def test_a_cad_parts_bore_stays_open_by_the_clearance(scene, part, bridged):
    # cut along its thousands of facet planes, the nut stopped at the cap of 512
    # pieces after minutes and the hulls of the rest closed its bore
    body = apo_kb.load_scene(ROOT / "scenes/cad" / scene).objects[part].body
    v, t, sectors, pieces = _pieces(body)
    assert len(pieces) <= 512
    _hulls_fill(v, t, pieces, bridged)
    surface = surface_planes(v, t)
    shrunk = np.vstack([shrunk_hull(q, CLEARANCE, surface) for q in pieces])
    # every piece along the bore moves back from it by the clearance, or (a sliver
    # at a chamfered mouth) at least stays out of it
    assert _radial(shrunk, sectors).min() >= _bore_radius(body)


def test_every_piece_along_a_nuts_bore_moves_back_by_the_whole_clearance():
    body = apo_kb.load_scene(ROOT / "scenes/cad/nut_m12_waiting.yaml").objects["nut"].body
    v, t, sectors, pieces = _pieces(body)
    surface = surface_planes(v, t)
    shrunk = np.vstack([shrunk_hull(q, CLEARANCE, surface) for q in pieces])
    assert _radial(shrunk, sectors).min() >= _bore_radius(body) + CLEARANCE * 0.95


def _ring(rpy):
    """A hex nut of CSG (a 64-facet bore, chamfered corners) turned by ``rpy`` (degrees)."""
    hexagon = {"intersection": [{"cylinder": {"radius": 11.5, "height": 10, "segments": 6}},
                                {"cone": {"radius_bottom": 13, "radius_top": 9.5, "height": 10}}]}
    shape = {"difference": [hexagon, {"cylinder": {"radius": 6, "height": 14, "segments": 64}}],
             "pose": {"rpy": list(rpy)}}
    return apo_kb.build_shape(shape)


@settings(max_examples=6, deadline=None, derandomize=True)
@given(st.tuples(*[st.floats(-180, 180)] * 3))
def test_sectors_follow_the_bore_in_any_pose(rpy):
    body = _ring(rpy)
    v, t, sectors, pieces = _pieces(body)
    hole = next(s for s in body.surfaces if s.kind == "cylinder" and not s.convex)
    assert abs(abs(float(np.dot(sectors.axis, hole.params["axis"]))) - 1) < 1e-9
    assert 64 <= len(sectors.angles) <= 256
    _hulls_fill(v, t, pieces, 0.001)
    surface = surface_planes(v, t)
    shrunk = np.vstack([shrunk_hull(q, CLEARANCE, surface) for q in pieces])
    assert _radial(shrunk, sectors).min() >= 6 * np.cos(np.pi / 64) + CLEARANCE * 0.95


def test_no_sectors_for_bores_on_two_axes():
    plate = apo_kb.build_shape({"difference": [
        {"box": {"size": [60, 30, 10]}},
        {"cylinder": {"radius": 4, "height": 20}, "pose": {"position": [-15, 0, 0]}},
        {"cylinder": {"radius": 4, "height": 20}, "pose": {"position": [15, 0, 0]}}]})
    assert bore_sectors(plate.surfaces, plate.vertices) is None
    solid = apo_kb.build_shape({"box": {"size": [10, 10, 10]}})
    assert bore_sectors(solid.surfaces, solid.vertices) is None


def test_a_measured_gear_is_a_hub_and_one_piece_a_tooth_with_its_gaps_open():
    """The bore sectors' hulls bridged the gaps between the teeth: no other gear's
    teeth could enter them. Cut at its teeth's feet, each tooth is its own hull."""
    from scipy.spatial import Delaunay

    from apo_kb.simulation.bodies import _true_bores
    from apo_kb.simulation.gear_pieces import gear_rims, split_gear

    body = apo_kb.load_scene(ROOT / "scenes/cad/gear_waiting.yaml").objects["gear"].body
    (rim,) = gear_rims(body.surfaces)
    v, t = _true_bores(body, *simulated_mesh(body))
    (hv, ht), teeth = split_gear(v, t, rim)
    assert len(teeth) == 24
    hub = convex_pieces(hv, ht, sectors=bore_sectors(body.surfaces, hv), gap=TORUS_HULL_GAP_MM)
    pieces = [Delaunay(q) for q in hub + teeth]

    def inside(points):
        return np.any([p.find_simplex(points) >= 0 for p in pieces], axis=0)

    # the teeth's and the gaps' middles on the pitch circle (r 24), halfway up the rim
    def ring(a, r):
        return np.stack([r * np.cos(a), r * np.sin(a), np.full_like(a, 5.0)], axis=1)

    found = np.sort(np.mod([np.arctan2(q[:, 1].mean(), q[:, 0].mean()) for q in teeth], 2 * np.pi))
    assert np.allclose(np.diff(found), np.radians(15.0), atol=3e-3)   # one tooth each, in order
    tooth = found[0] + np.radians(15.0) * np.arange(24)
    assert inside(ring(tooth, 24.0)).all()
    assert not inside(ring(tooth + np.radians(7.5), 24.0)).any()
    # the hub reaches the root, and the shaft's 6 mm passes the opened bore
    assert inside(ring(tooth + np.radians(7.5), 21.0)).all()
    assert not inside(ring(np.linspace(0, 2 * np.pi, 360), 6.04)).any()
