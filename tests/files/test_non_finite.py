"""A NaN or an infinity anywhere in an input file is refused where it is: JSON
Schema's bounds let NaN through (every comparison with it is false), and it
reached program.json as "force_n": NaN with exit 0."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "apo_kb.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=600, stdin=subprocess.DEVNULL, cwd=cwd)


@pytest.mark.parametrize("value", [".nan", ".inf", "-.inf"])
def test_a_gripper_file_with_a_non_finite_force_is_refused(tmp_path, value):
    text = (ROOT / "grippers/franka_hand.yaml").read_text()
    line = next(k for k, l in enumerate(text.splitlines(), 1) if "closing_force:" in l)
    (tmp_path / "hand.yaml").write_text(re.sub(r"closing_force: \d+", f"closing_force: {value}", text))
    p = _cli("validate", "hand.yaml", cwd=tmp_path)
    assert p.returncode == 2, p.stdout + p.stderr
    out = p.stdout + p.stderr
    assert f"hand.yaml:{line}:" in out and "expected a finite number at" in out and "closing_force" in out


def test_a_cell_with_nan_friction_is_refused_before_simulating(tmp_path):
    text = (ROOT / "cells/panda.yaml").read_text().replace("  friction: 1.0", "  friction: .nan")
    (tmp_path / "cell.yaml").write_text(text)
    p = _cli("simulate", ROOT / "scenes/papers/001_castle/demonstration.yaml", "--cell", "cell.yaml", cwd=tmp_path)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1
    assert re.search(r"cell.yaml:\d+:\d+: expected a finite number at physics.friction; found nan", p.stderr)


def test_a_scene_with_a_nan_size_is_refused_where_it_is(tmp_path):
    from apo_kb import InputError, load_scene
    (tmp_path / "s.yaml").write_text("kind: scene\nobjects:\n  - id: b\n    shape: {box: {size: [1, .nan, 1]}}\n")
    with pytest.raises(InputError, match=r"s.yaml:4:\d+: expected a finite number at objects\[0\].shape.box.size\[1\]"):
        load_scene(tmp_path / "s.yaml")
