"""Mesh files closed and recovered once: the second load reads the cache and
gives the same body; an entry that is not this mesh's is made afresh."""

from __future__ import annotations

import numpy as np
import pytest

from apo_kb import load_scene
from apo_kb.files import mesh_cache
from helpers import SCENES

NUT = SCENES / "cad" / "nut_m8_waiting.yaml"


# every test here reads and writes a disk cache of its own (conftest.py)
pytestmark = pytest.mark.usefixtures("disk_cache")


def _bodies():
    world = load_scene(NUT)
    return {k: o.body for k, o in world.objects.items()}


def _same(a, b):
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.triangles, b.triangles)
    assert np.array_equal(a.tri_surface, b.tri_surface)
    assert [(s.kind, s.name, s.convex, s.curvature_class) for s in a.surfaces] == \
        [(s.kind, s.name, s.convex, s.curvature_class) for s in b.surfaces]
    for s, t in zip(a.surfaces, b.surfaces):
        assert s.params.keys() == t.params.keys()
        for k in s.params:
            if isinstance(s.params[k], dict):
                assert s.params[k] == t.params[k]
            else:
                assert np.array_equal(np.asarray(s.params[k]), np.asarray(t.params[k]))


def test_a_mesh_is_recovered_once_and_read_back_the_same(disk_cache, monkeypatch):
    first = _bodies()
    assert len(list(disk_cache.glob("mesh-*.npz"))) == 2          # the bolt and the nut; the rest are boxes
    monkeypatch.setattr(mesh_cache, "prepared_mesh", lambda *a: pytest.fail("recovered again"))
    again = _bodies()
    for k in first:
        _same(first[k], again[k])
    thread = next(s for s in again["nut"].surfaces if "thread" in s.params)
    assert thread.params["thread"]["pitch"] == pytest.approx(1.25, abs=1e-3)
    assert again["nut"].surface("nut.thread").properties["nut"]["pitch"] == pytest.approx(1.25, abs=1e-3)


@pytest.mark.parametrize("tamper", ["garbage", "key", "index", "nan"])
def test_an_entry_that_is_not_this_meshs_is_made_afresh(disk_cache, tamper):
    first = _bodies()
    for entry in disk_cache.glob("mesh-*.npz"):
        _tamper(entry, tamper)
    again = _bodies()
    _same(first["nut"], again["nut"])
    _same(first["bolt"], again["bolt"])


def _tamper(entry, how):
    with np.load(entry, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files}
    if how == "garbage":
        entry.write_bytes(b"PK\x03\x04 not a zip")
        return
    if how == "key":
        data["key"] = np.array("0" * 64)
    elif how == "index":
        data["faces"] = data["faces"].copy()
        data["faces"][0, 0] = len(data["vertices"]) + 5
    else:
        data["vertices"] = data["vertices"].copy()
        data["vertices"][0, 0] = np.nan
    with entry.open("wb") as f:
        np.savez(f, **data)


def test_no_cache_keeps_nothing(disk_cache, monkeypatch):
    monkeypatch.setenv("APO_KB_NO_CACHE", "1")
    _bodies()
    assert not disk_cache.exists()


def test_a_step_part_is_read_once(disk_cache, monkeypatch):
    from apo_kb.files import step_files

    scene = SCENES / "cad" / "dowel_in_blind_hole_step.yaml"
    first = load_scene(scene).objects
    monkeypatch.setattr(step_files, "read_step", lambda *a, **k: pytest.fail("read with OpenCASCADE again"))
    again = load_scene(scene).objects
    for k in ("block", "dowel"):
        _same(first[k].body, again[k].body)
    assert again["dowel"].body.surface("dowel").params["radius"] == pytest.approx(4.99, abs=1e-12)


def test_a_kept_step_part_still_keeps_to_the_budget(disk_cache, monkeypatch):
    from apo_kb import InputError

    scene = SCENES / "cad" / "dowel_in_blind_hole_step.yaml"
    load_scene(scene)
    monkeypatch.setenv("APO_KB_MAX_TRIANGLES", "100")
    with pytest.raises(InputError, match=r"expected at most 100 triangles .* tessellates to \d+"):
        load_scene(scene)
