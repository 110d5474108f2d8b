"""Benchmark: apo_kb.classify against an LP formulation of the same cone.

The reference decides the relation the textbook way (APO_REFERENCE.md section 1):
lin(C) = 3 - rank(N); the implicit equalities I are the constraints that cannot be
made strict, found by one LP (maximise sum t subject to N x >= t, 0 <= t <= 1, x
free, the constraint matrix sparse); dim(C) = 3 - rank(N_I). The LP is solved by
HiGHS twice: through scipy's ``linprog`` wrapper and, when the bench extra
``highspy`` is installed, directly. Both sides get the same sets, the same
repeats and the same clock (CPU time of the process; medians of timings of as
many calls as take a millisecond).

Three tables:

1. Small sets (at most 32 normals, what face contacts give), every one of the
   ten relations: the canonical configurations rotated, scaled, duplicated and
   permuted, without noise, so that the exact LP and the classifier at 0.001
   degrees must agree on every set (checked). Per set the median of the
   repeats (set by set, each side's repeats in turn), per relation the median
   over its sets; the largest peak traced memory of one call.
2. Sizes from 4 to 65,536 normals, every relation but 3d-s, as curved and
   tessellated contacts give them (arcs, rings, caps, spheres; noise 0.5
   degrees, `tests/normal_sets.py:dense_set`): CPU-time median and peak traced
   memory (tracemalloc: numpy's buffers included) of each side. The classifier's
   relation must be the set's; the LP, which has no tolerance, is shown for
   its time (it calls a ring of noisy normals 3d-f or 3d-i where they are
   within the tolerance of a plane).
3. Dense sets at 0.5 degrees, a tolerance as small as their noise (the band
   between a plane and space holds hundreds of groups), beside the same sets at
   the default tolerance.

Run: .venv/bin/pip install -e '.[bench]' && .venv/bin/python bench/bench_classify.py
     [--sets N] [--repeat R] [--max-size S]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from normal_sets import GENERATORS, dense_set, disguise  # noqa: E402

from apo_kb import classify  # noqa: E402
from apo_kb.geometry.relations import relation_from_dims  # noqa: E402

SIZES = [4, 16, 64, 256, 1024, 4096, 16384, 65536]
RANK_TOL = 1e-7


def _lp_parts(u: np.ndarray):
    import scipy.sparse as sp

    n = len(u)
    cost = np.concatenate([np.zeros(3), -np.ones(n)])
    a_ub = sp.hstack([sp.csr_matrix(-u), sp.identity(n, format="csr")], format="csr")  # t_i - N_i x <= 0
    return cost, a_ub


def _relation_from_lp(u: np.ndarray, t: np.ndarray) -> str:
    rank = int(np.linalg.matrix_rank(u, tol=RANK_TOL))
    implicit = t < 0.5
    rank_i = int(np.linalg.matrix_rank(u[implicit], tol=RANK_TOL)) if implicit.any() else 0
    return relation_from_dims(3 - rank_i, 3 - rank)


def _unit(normals) -> np.ndarray:
    u = np.asarray(normals, dtype=float).reshape(-1, 3)
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def lp_scipy(normals) -> str:
    """The relation from scipy's HiGHS wrapper."""
    from scipy.optimize import linprog

    u = _unit(normals)
    if len(u) == 0:
        return "3d-s"
    cost, a_ub = _lp_parts(u)
    res = linprog(cost, A_ub=a_ub, b_ub=np.zeros(len(u)), bounds=[(None, None)] * 3 + [(0.0, 1.0)] * len(u),
                  method="highs")
    if res.status != 0:
        raise RuntimeError(f"LP failed: {res.message}")
    return _relation_from_lp(u, res.x[3:])


def lp_highspy(normals) -> str:
    """The relation from HiGHS called directly (highspy)."""
    import highspy

    u = _unit(normals)
    n = len(u)
    if n == 0:
        return "3d-s"
    cost, a_ub = _lp_parts(u)
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n + 3, n
    lp.col_cost_ = cost
    lp.col_lower_ = np.concatenate([np.full(3, -inf), np.zeros(n)])
    lp.col_upper_ = np.concatenate([np.full(3, inf), np.ones(n)])
    lp.row_lower_, lp.row_upper_ = np.full(n, -inf), np.zeros(n)
    csc = a_ub.tocsc()
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.num_col_, lp.a_matrix_.num_row_ = n + 3, n
    lp.a_matrix_.start_, lp.a_matrix_.index_, lp.a_matrix_.value_ = csc.indptr, csc.indices, csc.data
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.passModel(lp)
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        raise RuntimeError(f"LP failed: {h.modelStatusToString(h.getModelStatus())}")
    return _relation_from_lp(u, np.asarray(h.getSolution().col_value)[3:])


def _have_highspy() -> bool:
    try:
        import highspy  # noqa: F401
    except ImportError:
        return False
    return True


def cpu_median(fn, v, repeat: int) -> float:
    """Median CPU seconds a call over ``repeat`` timings, each of as many calls
    as take a millisecond (one for slow calls): a single call of some
    microseconds is near the clock's resolution and, right after another
    side's calls, pays for the caches that side emptied. A call of more than a
    second is timed once."""
    t0 = time.process_time()
    fn(v)
    first = time.process_time() - t0
    if first > 1.0:  # seconds a call (the LP at tens of thousands): that one timing
        return first
    number = max(1, min(1000, int(1e-3 / max(first, 1e-7))))
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(number):
            fn(v)
        times.append((time.process_time() - t0) / number)
    return statistics.median(times)


def peak_mb(fn, v) -> float:
    """Peak traced memory of one call, in MB."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    try:
        fn(v)
        return tracemalloc.get_traced_memory()[1] / 1e6
    finally:
        tracemalloc.stop()


def small_sets(rng, per_relation: int) -> list[tuple[str, np.ndarray]]:
    out = []
    for name, gen in GENERATORS.items():
        while sum(1 for k, _ in out if k == name) < per_relation:
            v = disguise(rng, gen(rng), noise_deg=0.0)
            if len(v) <= 32:
                out.append((name, v))
    return out


def table_small(rng, per_relation: int, repeat: int, refs: dict) -> int:
    exact = lambda v: classify(v, tolerance_deg=0.001)  # noqa: E731
    sets = small_sets(rng, per_relation)
    wrong = [(k, exact(v).name, refs["scipy LP"](v)) for k, v in sets]
    wrong = [w for w in wrong if not (w[0] == w[1] == w[2])]
    fns = {"classify": classify, "classify exact": exact, **refs}
    per_set = {name: [] for name in fns}
    for _, v in sets:  # set by set, every side in turn: a machine's speed drifts alike for all
        for name, fn in fns.items():
            per_set[name].append(cpu_median(fn, v, repeat))
    peaks = {name: [peak_mb(fns[name], v) * 1e3 for _, v in sets] for name in ("classify", *refs)}
    cols = list(fns)
    print(f"\nSmall sets (at most 32 normals, no noise), {per_relation} sets a relation, {repeat} repeats a set;"
          " CPU-time medians in microseconds, the largest peak traced memory of a call in kB")
    print("| relation | sets | normals | " + " | ".join(cols) + " | " +
          " | ".join(f"{r} / classify" for r in refs) + " | " + " | ".join(f"{c} kB" for c in peaks) + " |")
    print("| --- " * (3 + len(cols) + len(refs) + len(peaks)) + "|")
    for rel in list(GENERATORS) + ["all"]:
        idx = [i for i, (k, _) in enumerate(sets) if rel in (k, "all")]
        med = {c: statistics.median(per_set[c][i] for i in idx) * 1e6 for c in cols}
        normals = statistics.median(len(sets[i][1]) for i in idx)
        print(f"| {rel} | {len(idx)} | {normals:g} | " + " | ".join(f"{med[c]:.1f}" for c in cols) + " | " +
              " | ".join(f"{med[r] / med['classify']:.1f}x" for r in refs) + " | " +
              " | ".join(f"{max(peaks[c][i] for i in idx):.1f}" for c in peaks) + " |")
    print(f"relation of classify at 0.001 deg, the scipy LP and the generator differ on {len(wrong)} of "
          f"{len(sets)} sets")
    for w in wrong[:5]:
        print("  ", w)
    return len(wrong)


def table_sizes(rng, max_size: int, repeat: int, refs: dict) -> int:
    print(f"\nSizes (dense sets with 0.5 degree noise; {repeat} repeats); CPU-time medians in ms, "
          "peak traced memory in MB")
    head = ["classify ms", "classify MB"] + [f"{r} {u}" for r in refs for u in ("ms", "MB")]
    print("| relation | normals | groups | " + " | ".join(head) + " | LP says |")
    print("| --- " * (4 + len(head)) + "|")
    wrong = 0
    for name in GENERATORS:
        if name == "3d-s":
            continue
        for n in [s for s in SIZES if s <= max_size]:
            v = disguise(rng, dense_set(rng, name, n), duplicate=False)
            r = classify(v)
            wrong += r.name != name
            cells = [f"{cpu_median(classify, v, repeat) * 1e3:.2f}", f"{peak_mb(classify, v):.1f}"]
            said = set()
            for fn in refs.values():
                cells += [f"{cpu_median(fn, v, repeat) * 1e3:.2f}", f"{peak_mb(fn, v):.1f}"]
                said.add(fn(v))
            mark = "" if r.name == name else f" (classify: {r.name})"
            print(f"| {name}{mark} | {len(v)} | {len(r.groups)} | " + " | ".join(cells) +
                  f" | {', '.join(sorted(said))} |", flush=True)
    print(f"classify's relation differs from the set's on {wrong} sets")
    return wrong


def table_tolerances(rng, repeat: int) -> int:
    """Dense sets at a tolerance as small as their noise (0.5 degrees), where
    hundreds of groups fall in the band between a plane and space; the same
    sets at the default tolerance are the reference."""
    print(f"\nTolerance 0.5 degrees on dense sets with 0.5 degree noise ({repeat} repeats); CPU-time medians in ms, "
          "peak traced memory in MB; the same sets at 1.5 degrees beside")
    print("| relation | normals | groups at 0.5 | ms at 0.5 | MB at 0.5 | relation at 0.5 | ms at 1.5 | MB at 1.5 |")
    print("| --- " * 8 + "|")
    wrong = 0
    for name in GENERATORS:
        if name == "3d-s":
            continue
        for n in (700, 3000):
            v = disguise(rng, dense_set(rng, name, n), duplicate=False)
            fine, r = (lambda x: classify(x, 0.5)), classify(v, 0.5)
            wrong += r.name != name
            print(f"| {name} | {n} | {len(r.grouping.counts)} | {cpu_median(fine, v, repeat) * 1e3:.2f} | "
                  f"{peak_mb(fine, v):.1f} | {r.name} | {cpu_median(classify, v, repeat) * 1e3:.2f} | "
                  f"{peak_mb(classify, v):.1f} |", flush=True)
    print(f"at 0.5 degrees the relation differs from the set's on {wrong} sets (noise as large as the tolerance)")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", type=int, default=40, help="small sets a relation (default 40)")
    ap.add_argument("--repeat", type=int, default=5, help="repeats of every call, both sides (default 5)")
    ap.add_argument("--max-size", type=int, default=SIZES[-1], help="largest set in table 2 (default 65536)")
    args = ap.parse_args(argv)
    refs = {"scipy LP": lp_scipy}
    if _have_highspy():
        refs["highspy LP"] = lp_highspy
    else:
        print("highspy is not installed (pip install -e '.[bench]'): the direct HiGHS column is left out")
    print(f"machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"numpy {np.__version__}; seed 20261214")
    rng = np.random.default_rng(20261214)
    bad = table_small(rng, args.sets, args.repeat, refs)
    bad += table_sizes(rng, args.max_size, args.repeat, refs)
    bad += table_tolerances(rng, args.repeat)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
