"""The text form folds repeated cycles: what it leaves out is exactly the
progression it states, and nothing else is folded."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from apo_kb import load_kb, recognize_sequence, render_text, step_program
from apo_kb.robot.folding import Fold, folded
from apo_kb.robot.program import Command
from helpers import SCENES

KB = load_kb()


def _cmd(op, z, angle=170.0):
    t = np.eye(4)
    t[:3, 3] = (10.0, 20.0, z)
    return Command(op, "screw-into", t, t.copy(), op != "release", {"angle_deg": angle} if op == "screw" else {})


def _printed(c):
    return {"tcp": c.tcp[:3, 3].copy(), **{k: np.atleast_1d(v) for k, v in c.args.items()}}


def _cycles(n, z0, dz, ops=("release", "approach", "grasp", "screw")):
    return [_cmd(op, z0 + k * dz) for k in range(n) for op in ops]


@settings(max_examples=40, deadline=None, derandomize=True)
@given(n=st.integers(1, 30), dz=st.floats(-2.0, 2.0).filter(lambda x: abs(x) > 1e-3),
       head=st.integers(0, 3), tail=st.integers(0, 3))
def test_a_run_of_cycles_is_its_first_a_fold_and_its_last(n, dz, head, tail):
    cmds = [_cmd("move", 500.0 + k) for k in range(head)] + _cycles(n, 50.0, dz) + \
        [_cmd("move", -100.0 * (k + 1)) for k in range(tail)]
    out = folded(cmds, _printed)
    folds = [x for x in out if isinstance(x, Fold)]
    if n < 4:
        assert folds == [] and out == cmds
        return
    assert len(folds) == 1 and folds[0].period == 4 and folds[0].count == n - 2
    assert folds[0].shift == pytest.approx([0.0, 0.0, dz])
    # what is written out, with the fold's blocks put back, is every command
    i = out.index(folds[0])
    first = out[i - 4:i]
    back = [_cmd(c.op, c.tcp[2, 3] + (k + 1) * dz) for k in range(folds[0].count) for c in first]
    again = out[:i] + back + out[i + 1:]
    assert [(c.op, round(c.tcp[2, 3], 9)) for c in again] == [(c.op, round(c.tcp[2, 3], 9)) for c in cmds]


def test_a_cycle_that_differs_ends_the_run():
    cmds = _cycles(6, 50.0, -0.5)
    cmds[4 * 3 + 3] = _cmd("screw", cmds[4 * 3 + 3].tcp[2, 3], angle=45.0)   # the fourth cycle turns less
    out = folded(cmds, _printed)
    assert not any(isinstance(x, Fold) and x.count + 2 > 3 for x in out[:13])
    assert sum(1 for x in out if isinstance(x, Command)) + sum(x.count * x.period for x in out
                                                                if isinstance(x, Fold)) == len(cmds)


def test_the_bolts_regrasps_are_folded_in_the_text_and_kept_in_the_program():
    steps = recognize_sequence(SCENES / "papers" / "000_bar", kb=KB)
    cmds = step_program(steps[1], KB)
    full, short = render_text(cmds, KB, fold=False), render_text(cmds, KB)
    folds = [ln for ln in short.splitlines() if ln.startswith("-- ") and "more times" in ln]
    assert folds[0] == "-- 16 more times the 6 lines above, each moved by (0.000, 0.000, -0.590); then its last time:"
    left_out = sum(int(f.split()[1]) * int(f.split()[5]) - 1 for f in folds)
    assert len(full.splitlines()) - len(short.splitlines()) == left_out
    assert len(short.splitlines()) < len(full.splitlines()) / 3
    lines = full.splitlines()
    assert all(ln in lines for ln in short.splitlines() if ln not in folds)
