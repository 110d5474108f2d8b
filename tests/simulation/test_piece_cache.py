"""The convex pieces' disk cache: a part cut once is read back the same, and an
entry someone else put there is used only when it is this part's."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet
import pytest

import apo_kb
from apo_kb.simulation import bodies
from apo_kb.simulation.piece_cache import cached_pieces, pieces_key

ROOT = Path(__file__).resolve().parents[2]
BOX = np.array([[-1.0, -1.0, -1.0], [2.0, 2.0, 2.0]])


def _cube(offset=0.0):
    return [np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) + offset]


# every test here reads and writes a disk cache of its own (conftest.py)
pytestmark = pytest.mark.usefixtures("disk_cache")


def _never():
    raise AssertionError("computed again")


def test_pieces_are_read_back_as_they_were_made(disk_cache):
    key = pieces_key(np.eye(3), [0.5])
    made = cached_pieces(key, BOX, _cube)
    again = cached_pieces(key, BOX, _never)
    assert len(again) == 1 and np.array_equal(again[0], made[0])
    assert len(list(disk_cache.iterdir())) == 1


def test_other_settings_are_another_entry():
    cached_pieces(pieces_key(np.eye(3), [0.5]), BOX, _cube)
    assert cached_pieces(pieces_key(np.eye(3), [0.6]), BOX, lambda: _cube(0.5))[0].min() == 0.5


@pytest.mark.parametrize("tamper", ["outside", "nan", "key", "garbage", "zip"])
def test_an_entry_that_is_not_this_parts_is_made_afresh(disk_cache, tamper):
    key = pieces_key(np.eye(3), [0.5])
    cached_pieces(key, BOX, _cube)
    (entry,) = disk_cache.iterdir()
    if tamper == "garbage":
        entry.write_bytes(b"not a numpy file")
    elif tamper == "zip":
        entry.write_bytes(b"PK\x03\x04 not a zip")
    else:
        points = np.vstack(_cube())
        points[0] = {"outside": [50.0, 0, 0], "nan": [np.nan, 0, 0]}.get(tamper, points[0])
        np.savez(entry.open("wb"), key=np.array("0" * 64 if tamper == "key" else key), points=points,
                 counts=np.array([8]))
    fresh = cached_pieces(key, BOX, lambda: _cube(0.25))
    assert fresh[0].min() == 0.25


def test_no_cache_writes_nothing(disk_cache, monkeypatch):
    monkeypatch.setenv("APO_KB_NO_CACHE", "1")
    cached_pieces(pieces_key(np.eye(3)), BOX, _cube)
    assert not disk_cache.exists()


def test_a_simulated_part_is_cut_once(monkeypatch, tmp_path):
    world = apo_kb.load_scene(ROOT / "scenes/cad/nut_m12_waiting.yaml")
    cell = apo_kb.load_cell()
    client = pybullet.connect(pybullet.DIRECT)
    try:
        first = bodies.add_world(pybullet, client, world, cell, str(tmp_path))
        monkeypatch.setattr(bodies, "convex_pieces", lambda *a, **k: _never())
        again = bodies.add_world(pybullet, client, world, cell, str(tmp_path))
    finally:
        pybullet.disconnect(client)
    assert np.allclose(first.com["nut"], again.com["nut"]) and first.mass == again.mass
