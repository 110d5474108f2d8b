"""Seeded generators of contact-normal sets of known relation, for tests and benchmarks.

Each generator builds a configuration in a canonical frame with every decisive
feature (gaps, margins, separations) at least ``FEATURE_DEG`` clear of its
threshold, so that the tolerance of the classifier and the 0.5 degree noise never
decide the answer. :func:`disguise` then rotates, scales, duplicates, permutes and
perturbs it.
"""

from __future__ import annotations

import numpy as np

FEATURE_DEG = 6.0
NOISE_DEG = 0.5


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _circle(deg):
    r = np.radians(np.atleast_1d(deg))
    return np.stack([np.cos(r), np.sin(r), np.zeros_like(r)], axis=-1)


def _separated_angles(rng, lo, hi, k, sep=FEATURE_DEG):
    """k angles in [lo, hi] including both ends, pairwise at least ``sep`` apart."""
    out = [lo, hi]
    tries = 0
    while len(out) < k and tries < 200:
        a = rng.uniform(lo, hi)
        if min(abs(a - b) for b in out) >= sep:
            out.append(a)
        tries += 1
    return np.array(out)


def _gapped_circle(rng, k, max_gap):
    """k >= 3 angles on the circle whose largest gap is below ``max_gap``."""
    while True:
        a = np.sort(rng.uniform(0, 360, size=k))
        gaps = np.diff(np.append(a, a[0] + 360))
        if gaps.max() < max_gap and gaps.min() >= FEATURE_DEG:
            return a


def _rot_x(v):
    """Map the canonical xy circle to the yz plane (x -> y, y -> z, z -> x)."""
    return v[:, [2, 0, 1]]


def _cap(rng, k, radius_deg):
    """k directions within ``radius_deg`` of +z, not all on one great circle."""
    while True:
        theta = np.radians(rng.uniform(0, radius_deg, size=k))
        phi = rng.uniform(0, 2 * np.pi, size=k)
        v = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
        v[0] = [np.sin(np.radians(radius_deg)), 0, np.cos(np.radians(radius_deg))]
        # Non-coplanarity with margin: the smallest singular value of the unit set.
        if np.linalg.svd(v, compute_uv=False)[-1] > np.sin(np.radians(3 * FEATURE_DEG)):
            g = v @ v.T
            np.fill_diagonal(g, -1)
            if np.degrees(np.arccos(np.clip(g.max(), -1, 1))) >= FEATURE_DEG:
                return v


def gen_s(rng):
    return np.zeros((0, 3))


def gen_a(rng):
    return np.array([[0.0, 0.0, 1.0]])


def gen_b(rng):
    return np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])


def gen_c(rng):
    span = rng.uniform(FEATURE_DEG, 180 - 3 * FEATURE_DEG)
    return _circle(_separated_angles(rng, 0, span, rng.integers(2, 6)))


def gen_d(rng):
    inner = _separated_angles(rng, FEATURE_DEG, 180 - FEATURE_DEG, rng.integers(1, 5))
    return np.vstack([_circle([0.0, 180.0]), _circle(inner[rng.permutation(len(inner))][:max(1, rng.integers(1, len(inner) + 1))])])


def gen_e(rng):
    return _circle(_gapped_circle(rng, rng.integers(3, 8), 180 - 3 * FEATURE_DEG))


def gen_f(rng):
    return _cap(rng, rng.integers(3, 7), rng.uniform(15, 90 - 4 * FEATURE_DEG))


def gen_g(rng):
    # axis +-x; the others' projections on the yz plane span an arc < 180.
    span = rng.uniform(FEATURE_DEG, 180 - 3 * FEATURE_DEG)
    yz = _rot_x(_circle(_separated_angles(rng, 0, span, rng.integers(2, 5))))
    tilt = rng.uniform(-0.6, 0.6, size=len(yz))
    others = _unit(yz + tilt[:, None] * np.array([1.0, 0.0, 0.0]))
    return np.vstack([[1.0, 0, 0], [-1.0, 0, 0], others])


def gen_h(rng):
    kind = rng.integers(0, 3)
    # 1 to 3 directions at least 2 * FEATURE_DEG above the ring's plane
    elev = np.radians(rng.uniform(2 * FEATURE_DEG, 90, size=rng.integers(1, 4)))
    az = rng.uniform(0, 2 * np.pi, size=len(elev))
    up = np.stack([np.cos(elev) * np.cos(az), np.cos(elev) * np.sin(az), np.sin(elev)], -1)
    if kind == 0:  # square blind hole: two antipodal axes and a floor
        ring = _circle([0.0, 90.0, 180.0, 270.0])
    elif kind == 1:  # a ring that positively spans its plane, without antipodes
        while True:
            a = _gapped_circle(rng, rng.integers(3, 6), 180 - 3 * FEATURE_DEG)
            diff = (a[:, None] - a[None, :]) % 360
            if np.all(np.abs(diff - 180) >= FEATURE_DEG):
                break
        ring = _circle(a)
    else:  # one antipodal axis; the others' projections bound a half plane
        ring = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
        s = rng.uniform(-0.5, 0.5, size=2)
        up = np.vstack([up, _unit([[s[0], 1.0, 0.0], [s[1], -1.0, 0.0]])])
    return np.vstack([ring, up])


def gen_i(rng):
    kind = rng.integers(0, 2)
    if kind == 0:
        return np.vstack([np.eye(3), -np.eye(3)])
    tetra = _unit(np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float))
    extra = _unit(rng.normal(size=(rng.integers(0, 4), 3)))
    return np.vstack([tetra, extra])


GENERATORS = {
    "3d-s": gen_s, "3d-a": gen_a, "3d-b": gen_b, "3d-c": gen_c, "3d-d": gen_d,
    "3d-e": gen_e, "3d-f": gen_f, "3d-g": gen_g, "3d-h": gen_h, "3d-i": gen_i,
}


def random_rotation(rng) -> np.ndarray:
    """A uniformly random rotation matrix (3, 3)."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def perturb(rng, normals, max_deg=NOISE_DEG, exact=False):
    """Tilt each unit normal by an angle up to ``max_deg`` (exactly ``max_deg``
    with ``exact``) toward a random direction."""
    out = []
    for n in normals:
        a = rng.normal(size=3)
        a -= (a @ n) * n
        a /= np.linalg.norm(a)
        t = np.radians(max_deg if exact else rng.uniform(0, max_deg))
        out.append(np.cos(t) * n + np.sin(t) * a)
    return np.array(out).reshape(-1, 3)


def disguise(rng, normals, noise_deg=NOISE_DEG, duplicate=True, scale=True):
    """Rotate, duplicate, perturb, scale and permute a canonical normal set."""
    v = _unit(np.asarray(normals, float).reshape(-1, 3)) if len(normals) else np.zeros((0, 3))
    v = v @ random_rotation(rng).T
    if duplicate and len(v):
        reps = rng.integers(1, 4, size=len(v))
        v = np.repeat(v, reps, axis=0)
    if noise_deg and len(v):
        v = perturb(rng, v, noise_deg)
    if scale and len(v):
        v = v * np.exp(rng.uniform(np.log(1e-3), np.log(1e3), size=(len(v), 1)))
    return v[rng.permutation(len(v))]


def random_case(rng, name=None):
    """A (name, normals) pair: a disguised configuration of the named relation."""
    if name is None:
        name = list(GENERATORS)[rng.integers(0, len(GENERATORS))]
    return name, disguise(rng, GENERATORS[name](rng))


def _sphere_points(rng, n, lo_deg, hi_deg):
    """n directions uniform on the zone of polar angle [lo_deg, hi_deg] about +z."""
    n = max(0, n)
    c = rng.uniform(np.cos(np.radians(hi_deg)), np.cos(np.radians(lo_deg)), size=n)
    phi = rng.uniform(0, 2 * np.pi, size=n)
    s = np.sqrt(1 - c * c)
    return np.stack([s * np.cos(phi), s * np.sin(phi), c], axis=-1)


def _arc(rng, n, lo_deg, hi_deg):
    """The arc's two ends and n - 2 directions between (n >= 2)."""
    return _circle(np.concatenate([[lo_deg, hi_deg], rng.uniform(lo_deg, hi_deg, size=max(0, n - 2))]))[:max(n, 2)]


def dense_set(rng, name, n):
    """``n`` normals of the named relation, as curved and tessellated contacts
    hand them over: many, close together, covering arcs, rings, caps and
    spheres (a bar in a cradle, a peg in a hole, a ball in a socket), in the
    canonical frame; :func:`disguise` (without duplication) rotates and
    perturbs them. The decisive directions (an arc's ends, three directions
    around a ring, the corners of an octahedron on a sphere) come first, so that
    even a few normals keep every feature at least ``FEATURE_DEG`` clear."""
    if name == "3d-s":
        return np.zeros((0, 3))
    if name == "3d-a":  # a face on a face: one normal, many times
        return np.tile([[0.0, 0.0, 1.0]], (n, 1))
    if name == "3d-b":  # between two parallel faces
        return np.repeat([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], [n - n // 2, n // 2], axis=0)
    if name == "3d-c":  # a bar against a rounded corner: an arc under 180 degrees
        return _arc(rng, n, 0.0, rng.uniform(30, 180 - 3 * FEATURE_DEG))
    if name == "3d-d":  # a bar in a half-round cradle: a half circle
        return _arc(rng, n, 0.0, 180.0)
    if name == "3d-e":  # a peg in a hole: the whole circle
        return _ring(rng, n)
    if name == "3d-f":  # a ball in a conical seat: a cap
        radius = rng.uniform(15, 90 - 4 * FEATURE_DEG)
        rim = _circle([0.0, 120.0, 240.0]) * np.sin(np.radians(radius)) + [0, 0, np.cos(np.radians(radius))]
        return np.vstack([rim, _sphere_points(rng, n - 3, 0.0, radius)])[:n]
    if name == "3d-g":  # a bar between two walls on a rounded floor: +-x and an arc in yz
        k = max(1, n // 4)
        arc = _rot_x(_arc(rng, n - 2 * k, 0.0, rng.uniform(30, 180 - 3 * FEATURE_DEG)))
        return np.vstack([[[1.0, 0, 0], [-1.0, 0, 0]], arc, np.tile([[1.0, 0, 0]], (k - 1, 1)),
                          np.tile([[-1.0, 0, 0]], (k - 1, 1))])
    if name == "3d-h":  # a ball in a hemispherical socket, or a peg in a blind hole
        if rng.integers(0, 2):
            return np.vstack([_circle([0.0, 120.0, 240.0]), [[0, 0, 1.0]],
                              _sphere_points(rng, n - 4, 0.0, 90.0)])[:n]
        ring = _ring(rng, n - max(1, n // 4))
        return np.vstack([ring, [[0, 0, 1.0]], _sphere_points(rng, max(1, n // 4) - 1, 0.0, 60.0)])
    if name == "3d-i":  # a ball held all round
        return np.vstack([np.eye(3), -np.eye(3), _sphere_points(rng, n - 6, 0.0, 180.0)])[:max(n, 6)]
    raise KeyError(name)


def _ring(rng, n):
    """n >= 3 directions around the xy circle, three of them 120 degrees apart."""
    return np.vstack([_circle([0.0, 120.0, 240.0]), _arc(rng, n - 3, 0.0, 360.0)])[:max(n, 3)]
