"""Locating a model in depth points (000 section 3, 001 section 5.2): a coarse
fit from many starting orientations, then a fine registration.

The fine registration is point-to-plane ICP against dense samples of the
model's surface, each correspondence kept only where the model's surface faces
the camera that saw the point: a depth camera sees one side of a part, and
point-to-point ICP (trimesh's) pulls a partial view toward the unseen side.
Poses that explain the points equally well (a symmetric part) are all kept as
alternatives; the caller decides among them.

Imports inside functions: scipy is heavy, and a knowledge query must not pay for it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..geometry.poses import matrix_about_axis, matrix_from_rotvec, rotation_angle_deg

__all__ = ["SurfaceModel", "surface_model", "Fit", "register", "cube_rotations", "starts_about",
           "symmetry_axes", "least_turn", "pose_error", "symmetries", "symmetric_poses", "same_pose",
           "point_to_plane_icp", "assess_fit", "loose_direction", "finish_fit", "fit_covariance", "add_mm", "adds_mm", "NORMAL_WEIGHT"]

#: How far apart (mm) two unit normals at right angles count, in matching.
NORMAL_WEIGHT = 8.0


@dataclass(frozen=True)
class SurfaceModel:
    """Dense samples of a body's surface in its own frame.

    Attributes
    ----------
    points, normals : (n, 3) float
    centre : (3,) float
        The surface's centroid (exact, from the triangles).
    radius : float
        Largest distance of a sample from ``centre``.
    tree : scipy.spatial.cKDTree
        Of the points.
    tree6 : scipy.spatial.cKDTree
        Of points and normals times NORMAL_WEIGHT: a correspondence of similar
        surfaces (a stick's top is not matched to its side 7 mm away).
    axes : (3, 3) float
        The surface's principal axes (rows), exact.
    """

    points: np.ndarray
    normals: np.ndarray
    centre: np.ndarray
    radius: float
    tree: object
    tree6: object
    axes: np.ndarray


def surface_model(vertices, triangles, spacing: float = 0.8, seed: int = 0, max_points: int = 200_000) -> SurfaceModel:
    """Sample a triangle mesh ((m, 3) vertices, (k, 3) triangles) about one point
    per ``spacing``² of area (at most ``max_points``), seeded: the same model
    gives the same samples."""
    from scipy.spatial import cKDTree
    v, t = np.asarray(vertices, float), np.asarray(triangles)
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    cr = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(cr, axis=1)
    keep = area > 0
    a, b, c, cr, area = a[keep], b[keep], c[keep], cr[keep], area[keep]
    n = int(min(max_points, max(500, area.sum() / spacing ** 2)))
    rng = np.random.default_rng(seed)
    face = rng.choice(len(area), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    pts = (1 - s)[:, None] * a[face] + (s * (1 - r2))[:, None] * b[face] + (s * r2)[:, None] * c[face]
    normals = cr[face] / np.linalg.norm(cr[face], axis=1)[:, None]
    # the surface's exact centroid and second moments (a uniform triangle's are
    # area/12 (sum v v^T + s s^T) about the origin): a symmetric mesh gives its
    # axes to the last bit, where random samples were 2.5 degrees off a bolt's
    total = area.sum()
    centre = ((a + b + c) / 3.0 * area[:, None]).sum(axis=0) / total
    a0, b0, c0 = a - centre, b - centre, c - centre
    s0 = a0 + b0 + c0
    moment = sum(np.einsum("ki,kj,k->ij", x, x, area) for x in (a0, b0, c0)) + np.einsum("ki,kj,k->ij", s0, s0, area)
    _, axes = np.linalg.eigh(moment / 12.0)
    return SurfaceModel(pts, normals, centre, float(np.linalg.norm(pts - centre, axis=1).max()), cKDTree(pts),
                        cKDTree(np.hstack([pts, NORMAL_WEIGHT * normals])), axes.T)


def cube_rotations() -> list[np.ndarray]:
    """The 24 rotations (3, 3) that map the coordinate axes onto themselves."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            m = np.zeros((3, 3))
            for i, (j, s) in enumerate(zip(perm, signs)):
                m[i, j] = s
            if np.linalg.det(m) > 0:
                out.append(m)
    return out


@dataclass(frozen=True)
class Fit:
    """One registration result.

    Attributes
    ----------
    object2world : (4, 4) float
    inliers : float
        Share of the points within the inlier distance of the posed surface.
    rms : float
        Root mean square point-to-plane distance of the inliers.
    conflicts : float
        Share of the posed model's camera-facing samples that would hide a point
        the cameras saw behind them (the pose is in free space where it should not be).
    """

    object2world: np.ndarray
    inliers: float
    rms: float
    conflicts: float

    @property
    def score(self) -> float:
        return self.inliers - 2.0 * self.conflicts


def _correspond(model, pose, q, qn, eyes, gate, six: bool = True):
    """Model samples (world) and normals matched to the points ``q`` (n, 3) with
    normals ``qn`` (n, 3) (zero where unknown), within ``gate``; by position
    alone when ``six`` is false (the cheaper query of the coarse stage)."""
    r, t = pose[:3, :3], pose[:3, 3]
    local = (q - t) @ r
    if six:
        d, idx = model.tree6.query(np.hstack([local, NORMAL_WEIGHT * (qn @ r)]),
                                   distance_upper_bound=float(np.hypot(gate, NORMAL_WEIGHT)))
    else:
        d, idx = model.tree.query(local, distance_upper_bound=gate)
    ok = np.isfinite(d)
    idx = np.where(ok, idx, 0)
    ok &= np.linalg.norm(local - model.points[idx], axis=1) < gate
    n_w = model.normals[idx] @ r.T
    p_w = model.points[idx] @ r.T + t
    facing = np.einsum("ij,ij->i", n_w, eyes - q) > 0
    return ok & facing, p_w, n_w


def point_to_plane_icp(model, pose, q, qn, eyes, gates, iters: int, six: bool = True) -> np.ndarray:
    """Point-to-plane ICP (Gauss-Newton on a small rotation about the points'
    centre and a translation), the rejection gate tightening along ``gates``."""
    pose = pose.copy()
    for gate in gates:
        for _ in range(iters):
            ok, p_w, n_w = _correspond(model, pose, q, qn, eyes, gate, six)
            if ok.sum() < 12:
                return pose
            qq, pp, nn = q[ok], p_w[ok], n_w[ok]
            c = qq.mean(axis=0)
            e = np.einsum("ij,ij->i", pp - qq, nn)
            w = 1.0 / np.maximum(1.0, np.abs(e) / (0.3 * gate))   # Huber: far pairs count less
            a = np.hstack([np.cross(pp - c, nn), nn]) * w[:, None]
            x, *_ = np.linalg.lstsq(a, -e * w, rcond=None)
            # a step longer than the gate (or a turn over 0.2 rad) leaves the
            # linearisation behind: shortened, it converges instead of running off
            x[:3] *= min(1.0, 0.2 / max(float(np.linalg.norm(x[:3])), 1e-12))
            x[3:] *= min(1.0, 0.5 * gate / max(float(np.linalg.norm(x[3:])), 1e-12))
            rot = matrix_from_rotvec(x[:3])
            new = np.eye(4)
            new[:3, :3] = rot @ pose[:3, :3]
            new[:3, 3] = rot @ (pose[:3, 3] - c) + c + x[3:]
            pose = new
            if np.linalg.norm(x[:3]) < 1e-6 and np.linalg.norm(x[3:]) < 1e-5:
                break
    return pose


def finish_fit(model, pose, q, qn, eyes, inlier: float, iters: int = 10) -> np.ndarray:
    """The last refinement of a converged fit: point-to-plane ICP with each
    point matched to the nearest sample by position alone, within ``inlier``.
    Matching by normals too finds the right surface from afar (a stick's top,
    not its side 7 mm away), but a depth normal near an edge leans toward the
    other face and is matched there: a 14 mm square stick seen from one low
    camera came out turned 1.6 degrees about its axis (0.1 finished so)."""
    return point_to_plane_icp(model, pose, q, qn, eyes, (inlier,), iters, six=False)


def assess_fit(model, pose, q, qn, eyes, inlier: float, free_space, six: bool = True) -> Fit:
    """The Fit of ``pose`` to the points ``q`` (n, 3) with normals ``qn`` seen
    from ``eyes`` (n, 3); ``free_space`` as :func:`register` takes it, or None."""
    ok, p_w, n_w = _correspond(model, pose, q, qn, eyes, 3.0 * inlier, six)
    e = np.abs(np.einsum("ij,ij->i", p_w - q, n_w))
    good = ok & (e < inlier)
    conflicts = free_space(pose) if free_space is not None else 0.0
    rms = float(np.sqrt(np.mean(e[good] ** 2))) if good.any() else math.inf
    return Fit(pose, float(good.mean()), rms, conflicts)


def loose_direction(model, pose, q, qn, eyes, inlier: float) -> tuple[np.ndarray, float]:
    """The direction (3,) unit, world, in which sliding the posed model changes
    its point-to-plane fit to the points ``q`` (n, 3) least, and how stiff the
    fit is along it against its stiffest direction (0: not at all, 1: alike):
    the eigenvector and the eigenvalues' ratio of the matched normals'
    scatter. A stick seen from the side leaves its axis; ICP cannot feel a
    slide along it."""
    ok, _, n_w = _correspond(model, pose, q, qn, eyes, 3.0 * inlier)
    n = n_w[ok] if ok.any() else np.eye(3)
    values, vectors = np.linalg.eigh(n.T @ n)
    return vectors[:, 0], float(values[0] / max(values[-1], 1e-12))


def fit_covariance(model, pose, q, qn, eyes, inlier: float) -> np.ndarray:
    """The covariance (6, 6) of a fit's small twist (a turn about the posed
    model's centre, rad, then a shift, scene units) that the points ``q`` (n, 3)
    leave: the inverse of the point-to-plane information matrix, scaled by the
    residuals' variance. A twist the points do not constrain (a turn about
    an axis of continuous symmetry, a tile's turn seen only from above) gets
    a variance about 1e9 times the largest."""
    ok, p_w, n_w = _correspond(model, pose, q, qn, eyes, inlier, six=False)
    if np.count_nonzero(ok) < 6:
        return np.full((6, 6), np.inf)
    centre = pose[:3, :3] @ model.centre + pose[:3, 3]
    jac = np.hstack([np.cross(p_w[ok] - centre, n_w[ok]), n_w[ok]])
    e = np.einsum("ij,ij->i", p_w[ok] - q[ok], n_w[ok])
    info = jac.T @ jac
    info += 1e-9 * float(np.trace(info)) * np.eye(6)
    return np.linalg.inv(info) * float(np.mean(e ** 2))


def _coarse(model, seen, middle, view, start_rotations, inlier, gate0, free_space) -> list[Fit]:
    """The coarse fits of every start (a later round only while no fit explains
    nine points in ten) to the ``seen`` points, normals and eyes."""
    qs, ns, es = seen
    view = view / np.linalg.norm(view)
    coarse = []
    for rotations in start_rotations:
        if coarse and max(f.inliers for f in coarse) >= 0.9:
            break
        for r in rotations:
            pose = np.eye(4)
            pose[:3, :3] = r
            # the visible side is nearer the cameras than the centre: start in front of it
            pose[:3, 3] = middle - r @ model.centre + 0.3 * model.radius * view
            pose = point_to_plane_icp(model, pose, qs, ns, es, (gate0, gate0 / 2, 3 * inlier), 5)
            coarse.append(assess_fit(model, pose, qs, ns, es, inlier, free_space))
    return coarse


def register(model: SurfaceModel, points, normals, eyes, start_rotations, inlier: float = 1.5, free_space=None,
             keep: int = 3, coarse_points: int = 200, fine_points: int = 1500, seed: int = 0,
             rank_free_space: bool = False, centre=None, finish: bool = True) -> list[Fit]:
    """Fit ``model`` to observed points.

    Parameters
    ----------
    model : SurfaceModel
    points : (n, 3) float
        Observed points of the object, world frame.
    normals : (n, 3) float
        Their surface normals (zero where unknown).
    eyes : (n, 3) float
        The centre of the camera that saw each point.
    start_rotations : list of list of (3, 3) float
        Rounds of orientations to start from: a later round is tried only when
        no start of the earlier ones explained nine points in ten.
    inlier : float
        A point is explained within this distance (scene units).
    free_space : callable, optional
        ``free_space(object2world) -> share`` of the posed model that would hide
        what the cameras saw (see :class:`Fit`).
    keep : int
        Distinct coarse results refined fully (a symmetric part's other poses
        follow from its symmetries, :func:`symmetric_poses`).
    rank_free_space : bool
        Rank the coarse results by their score, free space counted, not by
        their inliers alone: in a cluttered view (one real frame, a box round
        the part and the table about it) a pose half in the table explains as
        many points as the true one.
    centre : (3,) float, optional
        Where the starts put the model's centre (default: the points' mean).
    finish : bool
        End each fine fit with :func:`finish_fit` (position-only matching).

    Returns
    -------
    list of Fit
        Best first; distinct poses only.
    """
    q = np.asarray(points, float)
    qn = np.asarray(normals, float)
    eyes = np.asarray(eyes, float)
    rng = np.random.default_rng(seed)
    sub = rng.choice(len(q), size=min(coarse_points, len(q)), replace=False)
    qs, ns, es = q[sub], qn[sub], eyes[sub]
    sub = rng.choice(len(q), size=min(fine_points, len(q)), replace=False)
    qf, nf, ef = q[sub], qn[sub], eyes[sub]
    gate0 = max(4.0 * inlier, 0.5 * model.radius)
    middle = q.mean(axis=0) if centre is None else np.asarray(centre, float)
    coarse = _coarse(model, (qs, ns, es), middle, np.mean(q - eyes, axis=0), start_rotations, inlier, gate0,
                     free_space if rank_free_space else None)
    coarse.sort(key=lambda f: -f.score)
    fine = []
    for f in coarse:
        # a poor best fit (a part seen only in part, its start far off) asks for more candidates
        enough = keep if fine and max(g.score for g in fine) >= 0.8 else 3 * keep
        if len(fine) >= enough:
            break
        if any(same_pose(f.object2world, g.object2world) for g in fine):
            continue
        pose = point_to_plane_icp(model, f.object2world, qf, nf, ef, (gate0 / 2, 3 * inlier, inlier), 10)
        pose = finish_fit(model, pose, qf, nf, ef, inlier) if finish else pose
        fit = assess_fit(model, pose, qf, nf, ef, inlier, free_space)
        if not any(same_pose(fit.object2world, g.object2world) for g in fine):
            fine.append(fit)
    fine.sort(key=lambda f: (-round(f.score, 3), f.rms))
    return fine


def same_pose(a, b, mm: float = 1.0, deg: float = 2.0) -> bool:
    """True when two poses (4, 4) are within ``mm`` and ``deg`` of each other."""
    return bool(np.linalg.norm(a[:3, 3] - b[:3, 3]) < mm
                and rotation_angle_deg(a[:3, :3].T @ b[:3, :3]) < deg)


def starts_about(r_prev, yaw_steps_deg=(30.0, 60.0)) -> list[list[np.ndarray]]:
    """Rounds of starting orientations: the previous one turned by every
    axis-aligned rotation of the world; then each of those also yawed by
    ``yaw_steps_deg`` about world z."""
    cube = [c @ r_prev for c in cube_rotations()]
    return [cube, [matrix_about_axis((0, 0, 1), y) @ c for y in yaw_steps_deg for c in cube]]


def symmetry_axes(model: SurfaceModel, tol: float = 0.05) -> list[np.ndarray]:
    """The model's axes of continuous rotational symmetry (object frame, unit
    (3,), through ``model.centre``): principal axes of its samples about which a
    turn of 10 and of 37 degrees maps the surface onto itself (median
    point-to-plane distance below ``tol``). A body of revolution has one; a
    ball has three."""
    p = model.points - model.centre
    out = []
    for u in model.axes:
        ok = True
        for deg in (10.0, 37.0):
            q = p @ matrix_about_axis(u, deg).T + model.centre
            _, idx = model.tree.query(q)
            e = np.abs(np.einsum("ij,ij->i", q - model.points[idx], model.normals[idx]))
            if np.median(e) > tol or np.percentile(e, 90) > 10 * tol:
                ok = False
                break
        if ok:
            out.append(u)
    return out


def least_turn(model: SurfaceModel, object2world, r_prev, axes) -> np.ndarray:
    """``object2world`` turned about the model's symmetry ``axes`` (the same
    shape in the same place) to the orientation nearest ``r_prev`` (3, 3): the
    turn about a symmetry axis is not observable, and a person turns a part
    the least. With several axes (a ball), ``r_prev`` itself."""
    t = np.asarray(object2world, float).copy()
    r = t[:3, :3]
    c_world = r @ model.centre + t[:3, 3]
    if len(axes) >= 2:
        new = np.asarray(r_prev, float)
    elif len(axes) == 1:
        u = axes[0]
        m = np.asarray(r_prev, float).T @ r
        ux = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
        a = np.trace(m) - u @ m @ u
        b = np.trace(m @ ux)
        new = r @ matrix_about_axis(u, math.degrees(math.atan2(b, a)))
    else:
        return t
    t[:3, :3] = new
    t[:3, 3] = c_world - new @ model.centre
    return t


def pose_error(model: SurfaceModel, observed2world, truth2world, alternatives=(), axes=()) -> tuple[float, float]:
    """Position (of the surface centroid) and angle error of an observed pose,
    modulo the part's symmetry: the least over the poses that fit equally well
    (``alternatives``, each moved as ``observed2world`` was moved from the first
    of them) and over turns about the symmetry ``axes``.

    Returns
    -------
    (float, float)
        Millimetres (scene units) and degrees.
    """
    obs = np.asarray(observed2world, float)
    truth = np.asarray(truth2world, float)
    cands = [obs]
    if len(alternatives):
        fix = obs @ np.linalg.inv(alternatives[0])
        cands += [fix @ a for a in alternatives[1:]]
    best = None
    for c in cands:
        c = least_turn(model, c, truth[:3, :3], axes) if len(axes) else c
        pos = float(np.linalg.norm((c[:3, :3] - truth[:3, :3]) @ model.centre + c[:3, 3] - truth[:3, 3]))
        ang = rotation_angle_deg(c[:3, :3].T @ truth[:3, :3])
        if best is None or (ang, pos) < (best[1], best[0]):
            best = (pos, ang)
    return best


def symmetries(model: SurfaceModel, tol: float = 0.05, samples: int = 1500, axes=None) -> list[np.ndarray]:
    """The model's discrete self-symmetries: rotations (3, 3) about its centre
    (object frame) that map its surface onto itself, the identity first.
    Candidates are the 24 axis-aligned turns of its principal frame and turns
    by 360/n degrees (n = 2, 3, 4, 6, 8) about each principal axis, and their
    products; a hex nut has 12, a square stick 8, a box 4 or 8, an L-shaped
    part 1. Turns about an axis of continuous symmetry (:func:`symmetry_axes`)
    are left to :func:`least_turn`."""
    rng = np.random.default_rng(2)
    pick = rng.choice(len(model.points), min(samples, len(model.points)), replace=False)
    p = model.points[pick] - model.centre

    def maps(r):
        q = p @ r.T + model.centre
        _, idx = model.tree.query(q)
        e = np.abs(np.einsum("ij,ij->i", q - model.points[idx], model.normals[idx]))
        return np.median(e) <= tol and np.percentile(e, 90) <= 10 * tol

    def known(r, found):
        return any(rotation_angle_deg(r.T @ s) < 1.0 for s in found)

    frame = model.axes.T    # columns: the principal axes
    axes = symmetry_axes(model, tol) if axes is None else axes
    continuous = [u for u in model.axes if any(abs(float(u @ a)) > 0.999 for a in axes)]
    cands = [frame @ c @ frame.T for c in cube_rotations()]
    for u in model.axes:
        if any(abs(float(u @ a)) > 0.999 for a in continuous):
            continue
        cands += [matrix_about_axis(u, 360.0 * k / n) for n in (3, 6, 8) for k in range(1, n)]
    out = [np.eye(3)]
    for r in cands:
        if not known(r, out) and maps(r):
            out.append(r)
    for a in list(out):   # products: a flip and a sixth turn give the flip's other turns
        for b in list(out):
            c = a @ b
            if len(out) < 48 and not known(c, out) and maps(c):
                out.append(c)
    return out


def symmetric_poses(model: SurfaceModel, object2world, rotations) -> list[np.ndarray]:
    """``object2world`` composed with each symmetry rotation (about the model's
    centre): the poses that put the same shape in the same place."""
    t = np.asarray(object2world, float)
    out = []
    for r in rotations:
        s = np.eye(4)
        s[:3, :3], s[:3, 3] = r, model.centre - r @ model.centre
        out.append(t @ s)
    return out


def add_mm(points, estimate, truth) -> float:
    """ADD: the mean distance between the model's ``points`` (n, 3) posed by
    ``estimate`` and by ``truth`` (4, 4) (Hinterstoisser et al. 2012)."""
    p = np.asarray(points, float)
    a = p @ estimate[:3, :3].T + estimate[:3, 3]
    b = p @ truth[:3, :3].T + truth[:3, 3]
    return float(np.linalg.norm(a - b, axis=1).mean())


def adds_mm(points, estimate, truth) -> float:
    """ADD-S: the mean distance from each of the ``points`` (n, 3) posed by
    ``truth`` to the nearest of them posed by ``estimate``: ADD for a part
    whose symmetry makes poses equal."""
    from scipy.spatial import cKDTree
    p = np.asarray(points, float)
    a = p @ estimate[:3, :3].T + estimate[:3, 3]
    b = p @ truth[:3, :3].T + truth[:3, 3]
    return float(cKDTree(a).query(b)[0].mean())
