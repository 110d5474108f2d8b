"""Benchmark: apo_kb.classify against an LP formulation of the same cone (scipy HiGHS).

The reference decides the relation the textbook way (APO_REFERENCE.md section 1):
lin(C) = 3 - rank(N); the implicit equalities I are the constraints that cannot be
made strict, found by one LP (maximise sum t subject to N x >= t, 0 <= t <= 1, x
free); dim(C) = 3 - rank(N_I). An exact LP has no tolerance, so the sets compared
are noise-free (the ten classes' generators rotated, scaled, duplicated and
permuted, plus unstructured random normals) and the agreement is checked with
classify at 0.001 degrees, where it too is exact for them: both must give the same
relation on every set. Each method is timed in its own loop (best of three), at
0.01 degrees and at the default tolerance.

Run: .venv/bin/pip install -e '.[bench]' && .venv/bin/python bench/bench_classify.py [N]
"""

from __future__ import annotations

import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from normal_sets import GENERATORS, disguise  # noqa: E402

from apo_kb import classify  # noqa: E402
from apo_kb.geometry.relations import relation_from_dims  # noqa: E402


def lp_relation(normals: np.ndarray) -> str:
    from scipy.optimize import linprog

    n = len(normals)
    if n == 0:
        return "3d-s"
    u = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    rank = int(np.linalg.matrix_rank(u, tol=1e-7))
    c = np.concatenate([np.zeros(3), -np.ones(n)])
    a_ub = np.hstack([-u, np.eye(n)])  # t_i - N_i x <= 0
    bounds = [(None, None)] * 3 + [(0.0, 1.0)] * n
    res = linprog(c, A_ub=a_ub, b_ub=np.zeros(n), bounds=bounds, method="highs")
    if res.status != 0:
        raise RuntimeError(f"LP failed: {res.message}")
    implicit = res.x[3:] < 0.5
    rank_i = int(np.linalg.matrix_rank(u[implicit], tol=1e-7)) if implicit.any() else 0
    return relation_from_dims(3 - rank_i, 3 - rank)


def lp_margin(normals: np.ndarray) -> float:
    """The largest t with N x >= t for some x in the unit box: 0 when C has no
    interior, tiny for sets degenerate to numerical precision."""
    from scipy.optimize import linprog

    u = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    n = len(u)
    res = linprog(np.r_[0, 0, 0, -1.0], A_ub=np.hstack([-u, np.ones((n, 1))]), b_ub=np.zeros(n),
                  bounds=[(-1, 1)] * 3 + [(None, None)], method="highs")
    return float(res.x[3])


def random_sets(rng, count):
    names = list(GENERATORS)
    out = []
    for i in range(count):
        if i % 5 == 4:  # unstructured: 1 to 8 random directions
            v = rng.normal(size=(rng.integers(1, 9), 3))
            out.append(("random", v))
        else:
            name = names[i % len(names)]
            out.append((name, disguise(rng, GENERATORS[name](rng), noise_deg=0.0)))
    return out


def _time_per_set(fn, sets, repeat=3):
    """Seconds per call for each set, best of ``repeat`` passes over all sets."""
    best = [float("inf")] * len(sets)
    for _ in range(repeat):
        for i, (_, v) in enumerate(sets):
            t0 = time.perf_counter()
            fn(v)
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def main(count: int = 2000) -> int:
    rng = np.random.default_rng(20261214)
    sets = random_sets(rng, count)
    exact = 0.001
    ours = [classify(v, tolerance_deg=exact).name for _, v in sets]
    refs = [lp_relation(v) for _, v in sets]
    # A set whose admissible region is thinner than the comparison tolerance is
    # degenerate at that resolution: the scale-free LP calls any positive margin
    # 3d-f, the classifier a lower-dimensional region. Count those apart.
    degenerate, disagree = [], []
    for (lab, v), o, r in zip(sets, ours, refs):
        if o != r:
            m = lp_margin(v) if len(v) else 1.0
            (degenerate if 0.0 < m < np.sin(np.radians(exact)) else disagree).append((lab, o, r, v, m))

    t_exact = _time_per_set(lambda v: classify(v, tolerance_deg=exact), sets)
    t_default = _time_per_set(classify, sets)
    t_lp = _time_per_set(lp_relation, sets, repeat=1)

    groups = defaultdict(list)
    for i, ((label, _), ref) in enumerate(zip(sets, refs)):
        groups["random" if label == "random" else ref].append(i)
    print(f"classify vs LP (scipy HiGHS), {count} noise-free sets, seed 20261214")
    print(f"{'relation':<9} {'sets':>5} {'LP us':>9} {'classify us':>12} {'ratio':>7}"
          f" {'default-tol us':>15} {'ratio':>7}")

    def row(name, idx):
        lp = sum(t_lp[i] for i in idx) / len(idx) * 1e6
        ex = sum(t_exact[i] for i in idx) / len(idx) * 1e6
        de = sum(t_default[i] for i in idx) / len(idx) * 1e6
        print(f"{name:<9} {len(idx):>5} {lp:>9.1f} {ex:>12.1f} {lp / ex:>6.1f}x {de:>15.1f} {lp / de:>6.1f}x")

    for k in sorted(groups, key=lambda k: (k == "random", k)):
        row(k, groups[k])
    row("all", list(range(len(sets))))
    print(f"disagreements at {exact} deg: {len(disagree)}; sets degenerate below {exact} deg "
          f"(margin in the LP's box under sin {exact} deg), left out: {len(degenerate)}")
    for label, o, r, v, m in (disagree + degenerate)[:5]:
        print(f"  {label}: classify {o}, LP {r}, box margin {m:.3g}: {np.round(v, 4).tolist()}")
    return 1 if disagree else 0


if __name__ == "__main__":
    raise SystemExit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 2000))
