"""A screw thread measured from its tessellated flanks.

A modelled thread's flanks are helical surfaces: unwound along the helix
(``u = t - pitch * phi / (2 pi)``, ``t`` along the axis, ``phi`` the angle
around it counted over the turns), each flank is one straight line in the
(radius, u) profile. Fitting those lines with one shared pitch gives the pitch
to the tessellation's accuracy, the flank angle from their slopes, and the
pitch diameter where the ridge and the groove are equally wide (half a pitch).
The axis comes from the crest and root helices' vertices. The nominal
diameter is read at the crest, the toleranced diameter (the root is cut as the
tool leaves it): a bolt's crest diameter, a nut's minor diameter plus
``2 x 5/8 H`` (``H = P / (2 tan 30)``, the ISO and unified basic profile), so a
bolt and a nut of one size measure the same.
"""

from __future__ import annotations

import math

import numpy as np

from .vectors import moved_axis, plane_basis_from_normal

__all__ = ["measure_thread", "ISO_H_PER_PITCH"]

#: The fundamental triangle's height per pitch of ISO metric and unified
#: threads (60 degrees included): H = P / (2 tan 30).
ISO_H_PER_PITCH = 1.0 / (2.0 * math.tan(math.radians(30.0)))
#: The unwound flanks' vertices lie this close to their lines (the median
#: distance along the axis, per pitch), or the region is no thread.
FLANK_RMS = 0.05
#: Rounds of unwinding and refitting the pitch.
ROUNDS = 4


def measure_thread(tm, flanks, motion) -> dict:
    """The thread swept by ``motion`` (a :class:`~apo_kb.geometry.surface_fits.ScrewMotion`)
    through the flank regions ``flanks`` (lists of face indices of ``tm``).

    Returns
    -------
    dict or None
        None when the flanks' vertices do not unwind onto straight lines
        (no thread); else ``axis`` (3,), ``point`` (3,) on the axis at the middle of the thread,
        ``pitch``, ``hand`` (right, left), ``external`` (a bolt's, not a
        nut's), ``major_diameter`` and ``minor_diameter`` (the tessellation's
        extremes), ``diameter`` (nominal), ``pitch_diameter``,
        ``flank_angle_deg`` (half the included angle; None without two
        flanks facing apart), ``length`` (along the axis).
    """
    flanks = [np.asarray(f) for f in flanks if len(f)]
    verts = [tm.vertices[np.unique(tm.faces[f])] for f in flanks]
    axis, point = _axis_from_helices(np.vstack(verts), motion.axis / np.linalg.norm(motion.axis),
                                     motion.point)
    e1, e2 = plane_basis_from_normal(axis)
    local = [v - point for v in verts]
    pitch, lines, rms = motion.pitch, None, math.inf
    for _ in range(ROUNDS):
        fitted = _fit_lines(local, axis, e1, e2, pitch)
        if fitted is None:
            break
        pitch, lines, rms = fitted
    if not rms <= FLANK_RMS * abs(pitch):
        return None
    allv = np.vstack(local)
    t = allv @ axis
    rho = np.linalg.norm(allv - np.outer(t, axis), axis=1)
    faces = np.concatenate(flanks)
    radial = tm.triangles_center[faces] - point
    radial -= np.outer(radial @ axis, axis)
    external = bool(np.sum((radial * tm.face_normals[faces]).sum(axis=1) * tm.area_faces[faces]) > 0)
    facing = [float(tm.area_faces[f] @ (tm.face_normals[f] @ axis)) for f in flanks]
    major, minor = float(rho.max()), float(rho.min())
    p = abs(pitch)
    ridge = _bolt_ridge(lines, facing, pitch, external, (major + minor) / 2.0) if lines else None
    pitch_diameter, angle = None, None
    if ridge is not None and 10.0 <= ridge[1] <= 45.0:   # flanks of a real thread form
        (w0, slope), angle = ridge
        pitch_diameter = 2.0 * (p / 2.0 - w0) / slope   # the bolt's ridge half a pitch wide
    # A thread's crest is its toleranced diameter, the root is cut as the tool
    # leaves it: a bolt's crest is its nominal diameter, a nut's crest its
    # minor one, 2 x 5/8 H below the nominal in the ISO basic profile.
    diameter = 2.0 * major if external else 2.0 * minor + 2.0 * 0.625 * p * ISO_H_PER_PITCH
    return {"axis": axis, "point": point + (t.min() + t.max()) / 2.0 * axis, "pitch": p,
            "hand": "right" if pitch > 0 else "left", "external": external,
            "major_diameter": 2.0 * major, "minor_diameter": 2.0 * minor, "diameter": float(diameter),
            "pitch_diameter": pitch_diameter, "flank_angle_deg": angle, "length": float(np.ptp(t))}


def _axis_from_helices(verts, axis, point):
    """The axis refined on the thread's outermost and innermost vertices (the
    crest and root helices of a tessellated thread): least squares of their
    distances to the axis against one radius each."""
    from scipy.optimize import least_squares  # heavy to import (0.2 s); only threads need it

    d = verts - point
    rho = np.linalg.norm(d - np.outer(d @ axis, axis), axis=1)
    span = float(np.ptp(rho))
    outer = verts[rho >= rho.max() - 0.05 * span]
    inner = verts[rho <= rho.min() + 0.05 * span]

    def residuals(x):
        a, p = moved_axis(axis, point, x)
        out = []
        for pts, r in ((outer, x[4]), (inner, x[5])):
            q = pts - p
            out.append(np.linalg.norm(q - np.outer(q @ a, a), axis=1) - r)
        return np.concatenate(out)

    sol = least_squares(residuals, [0.0, 0.0, 0.0, 0.0, rho.max(), rho.min()], method="lm", max_nfev=400)
    return moved_axis(axis, point, sol.x)


def _fit_lines(verts, axis, e1, e2, pitch):
    """One round: each flank's vertices unwound with ``pitch``, their turn
    counted from the flank's line, then ``t = c_i + b_i rho + pitch phi / 2 pi``
    solved by least squares for the shared pitch and each flank's line.
    Returns (pitch, [(c_i, b_i)]) or None."""
    rows, rhs, cols = [], [], 2 * len(verts) + 1
    for i, v in enumerate(verts):
        t = v @ axis
        theta = np.arctan2(v @ e2, v @ e1)
        rho = np.linalg.norm(v - np.outer(t, axis), axis=1)
        u = t - pitch * theta / (2 * math.pi)
        # The flank's line in (rho, u mod pitch): shift so the values cluster, then fit.
        ref = _circular_mean(u, abs(pitch))
        w = (u - ref + abs(pitch) / 2) % abs(pitch) - abs(pitch) / 2
        if np.ptp(rho) <= 0:
            return None
        b, c = np.polyfit(rho, w, 1)
        for _ in range(2):
            res = np.abs(w - (c + b * rho))
            near = res <= max(3.0 * float(np.median(res)), 1e-9)
            if near.sum() >= 3 and np.ptp(rho[near]) > 0:
                b, c = np.polyfit(rho[near], w[near], 1)
        turns = np.round((u - (ref + c + b * rho)) / pitch)
        phi = theta + 2 * math.pi * turns
        block = np.zeros((len(v), cols))
        block[:, 0] = phi / (2 * math.pi)
        block[:, 1 + 2 * i] = 1.0
        block[:, 2 + 2 * i] = rho
        rows.append(block)
        rhs.append(t)
    a, b = np.vstack(rows), np.concatenate(rhs)
    keep = np.ones(len(b), dtype=bool)
    for _ in range(3):
        # A thread's run-out at either end leaves the helix: those vertices
        # are left out of the next solution, and the median judges the fit.
        sol, *_ = np.linalg.lstsq(a[keep], b[keep], rcond=None)
        res = np.abs(a @ sol - b)
        keep = res <= max(3.0 * float(np.median(res)), 1e-9 * abs(pitch))
    rms = float(np.median(res))
    return float(sol[0]), [(float(sol[1 + 2 * i]), float(sol[2 + 2 * i])) for i in range(len(verts))], rms


def _circular_mean(u, period):
    ang = 2 * math.pi * u / period
    return math.atan2(np.sin(ang).mean(), np.cos(ang).mean()) * period / (2 * math.pi)


def _bolt_ridge(lines, facing, pitch, external, mid_radius):
    """The axial width of the bolt's ridge against the radius, ``w0 + slope *
    rho``, and the flanks' half-angle (degrees), from two flanks facing apart
    along the axis; None without such a pair. The material lies below a flank
    facing up the axis: a bolt's ridge runs from a flank facing down to the
    next facing up, a nut's groove (where the bolt's ridge goes) the other way."""
    ups = [line for line, f in zip(lines, facing) if f > 0]
    downs = [line for line, f in zip(lines, facing) if f < 0]
    if not ups or not downs:
        return None
    (cu, bu), (cd, bd) = ups[0], downs[0]
    p = abs(pitch)
    w0, slope = cu - cd, bu - bd
    if not external:
        w0, slope = -w0, -slope
    # The width is known modulo a pitch: take it within (0, P) mid-thread.
    w0 -= math.floor((w0 + slope * mid_radius) / p) * p
    angle = math.degrees((math.atan(abs(bu)) + math.atan(abs(bd))) / 2.0)
    if slope == 0:
        return None
    return (w0, slope), angle
