"""Pinhole depth cameras in the BOP convention, and where to put them.

A camera's frame is OpenCV's: x right, y down, z forward; pixel (u, v) has its
centre at integer coordinates, u along a row. ``world2camera`` maps world
coordinates (scene units, mm) to camera coordinates, as BOP's ``cam_R_w2c`` and
``cam_t_w2c`` do; depth is the z coordinate, in mm, stored in units of
``depth_scale`` mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from ..geometry.vectors import norm_vector

__all__ = ["Camera", "check_camera", "look_at", "cameras_around", "facing_pixels"]


@dataclass(frozen=True)
class Camera:
    """One depth camera.

    Attributes
    ----------
    id : str
    K : (3, 3) float
        Intrinsics (``cam_K``), pixels.
    world2camera : (4, 4) float
        World (mm) to camera (mm), OpenCV axes.
    size : (2,) int
        Width and height, pixels.
    depth_scale : float
        Millimetres per unit of the stored 16-bit depth; 0 marks a missing pixel.
    """

    id: str
    K: np.ndarray
    world2camera: np.ndarray
    size: tuple
    depth_scale: float = 0.1

    @property
    def camera2world(self) -> np.ndarray:
        """The inverse of ``world2camera`` (4, 4)."""
        r, t = self.world2camera[:3, :3], self.world2camera[:3, 3]
        out = np.eye(4)
        out[:3, :3], out[:3, 3] = r.T, -r.T @ t
        return out

    @property
    def eye(self) -> np.ndarray:
        """The centre of projection in the world (3,)."""
        return self.camera2world[:3, 3]

    def points_from_depth(self, depth_mm: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
        """World points (n, 3) of the valid pixels of ``depth_mm`` (h, w), in row-major
        order of the pixels where ``mask`` (h, w) is true and the depth is positive."""
        d = np.asarray(depth_mm, float)
        keep = d > 0 if mask is None else (d > 0) & mask
        v, u = np.nonzero(keep)
        z = d[v, u]
        x = (u - self.K[0, 2]) * z / self.K[0, 0]
        y = (v - self.K[1, 2]) * z / self.K[1, 1]
        cam = np.stack([x, y, z], axis=1)
        c2w = self.camera2world
        return cam @ c2w[:3, :3].T + c2w[:3, 3]

    def normals_from_depth(self, depth_mm: np.ndarray, mask: np.ndarray | None = None, step: int = 2,
                           steepness: float = 3.0) -> np.ndarray:
        """Unit surface normals (n, 3), world frame, toward the camera, of the same
        pixels as :meth:`points_from_depth`: from the neighbours ``step`` pixels
        away; zero where a neighbour is missing or the depth jumps (changes by
        more than ``steepness`` times the neighbours' distance across the view)."""
        full = np.asarray(depth_mm, float)
        keep = full > 0 if mask is None else (full > 0) & mask
        if not keep.any():
            return np.zeros((0, 3))
        # only the box around the pixels asked for (and ``step`` beyond it) is worked on
        rows, cols = np.nonzero(keep)
        r0, c0 = max(0, rows.min() - step), max(0, cols.min() - step)
        r1, c1 = min(full.shape[0], rows.max() + step + 1), min(full.shape[1], cols.max() + step + 1)
        d = full[r0:r1, c0:c1]
        h, w = d.shape
        if h <= 2 * step or w <= 2 * step:
            return np.zeros((int(keep.sum()), 3))
        v, u = np.mgrid[r0:r1, c0:c1]
        cam = np.stack([(u - self.K[0, 2]) * d / self.K[0, 0], (v - self.K[1, 2]) * d / self.K[1, 1], d], axis=2)
        s = step
        du = np.zeros_like(cam)
        dv = np.zeros_like(cam)
        du[:, s:-s] = cam[:, 2 * s:] - cam[:, :-2 * s]
        dv[s:-s, :] = cam[2 * s:, :] - cam[:-2 * s, :]
        ok = np.zeros((h, w), bool)
        ok[s:-s, s:-s] = True
        for a, b in ((d[:, 2 * s:], d[:, :-2 * s]), (d[2 * s:, :], d[:-2 * s, :])):
            across = 2 * s * np.maximum(a, b) / self.K[0, 0]
            bad = (a <= 0) | (b <= 0) | (np.abs(a - b) > steepness * across)
            if a.shape[1] != w:
                ok[:, s:-s] &= ~bad
            else:
                ok[s:-s, :] &= ~bad
        n = np.cross(du, dv)
        length = np.linalg.norm(n, axis=2)
        ok &= length > 0
        n = n / np.where(length > 0, length, 1.0)[:, :, None]
        n[np.einsum("hwi,hwi->hw", n, cam) > 0] *= -1.0   # toward the camera
        n[~ok] = 0.0
        return n[keep[r0:r1, c0:c1]] @ self.camera2world[:3, :3].T

    def pixels_from_points(self, points) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (n, 2) (u, v) and depths (n,) mm of world points (n, 3)."""
        p = np.asarray(points, float) @ self.world2camera[:3, :3].T + self.world2camera[:3, 3]
        z = p[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.stack([self.K[0, 0] * p[:, 0] / z + self.K[0, 2], self.K[1, 1] * p[:, 1] / z + self.K[1, 2]],
                          axis=1)
        return uv, z

    def to_bop(self) -> dict:
        """The camera as one entry of BOP's ``scene_camera.json``."""
        return {"cam_K": [float(x) for x in self.K.reshape(-1)],
                "cam_R_w2c": [float(x) for x in self.world2camera[:3, :3].reshape(-1)],
                "cam_t_w2c": [float(x) for x in self.world2camera[:3, 3]],
                "depth_scale": float(self.depth_scale)}


def check_camera(cid: str, entry: dict, size, where: str) -> Camera:
    """A Camera from a BOP ``scene_camera.json`` entry, checked: a positive focal
    length, a rotation matrix, a positive depth scale."""
    try:
        k = np.asarray(entry["cam_K"], float).reshape(3, 3)
        r = np.asarray(entry["cam_R_w2c"], float).reshape(3, 3)
        t = np.asarray(entry["cam_t_w2c"], float).reshape(3)
        scale = float(entry.get("depth_scale", 1.0))
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(f"{where}: expected cam_K (9 numbers), cam_R_w2c (9), cam_t_w2c (3) and depth_scale; "
                         f"found {type(e).__name__}: {e}") from None
    if not (np.all(np.isfinite(k)) and k[0, 0] > 0 and k[1, 1] > 0):
        raise InputError(f"{where}: expected positive focal lengths in cam_K; found {k[0, 0]:g}, {k[1, 1]:g}")
    if not np.all(np.isfinite(r)) or abs(np.linalg.det(r) - 1) > 1e-3 or np.abs(r @ r.T - np.eye(3)).max() > 1e-3:
        raise InputError(f"{where}: expected cam_R_w2c to be a rotation matrix; found determinant "
                         f"{np.linalg.det(r):.4g}")
    if not (math.isfinite(scale) and scale > 0) or not np.all(np.isfinite(t)):
        raise InputError(f"{where}: expected a positive depth_scale and a finite cam_t_w2c; found {scale:g}")
    u, s, vt = np.linalg.svd(r)
    w2c = np.eye(4)
    w2c[:3, :3], w2c[:3, 3] = u @ vt, t
    return Camera(cid, k, w2c, (int(size[0]), int(size[1])), scale)


def look_at(cid: str, eye, target, size=(640, 480), fov_y_deg: float = 45.0, depth_scale: float = 0.1) -> Camera:
    """A camera at ``eye`` looking at ``target`` (world, mm), world z up in the image."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    z = norm_vector(target - eye)
    up = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    x = norm_vector(np.cross(z, up))
    y = np.cross(z, x)
    r = np.stack([x, y, z])
    w2c = np.eye(4)
    w2c[:3, :3], w2c[:3, 3] = r, -r @ eye
    w, h = int(size[0]), int(size[1])
    f = (h / 2.0) / math.tan(math.radians(fov_y_deg) / 2.0)
    k = np.array([[f, 0.0, (w - 1) / 2.0], [0.0, f, (h - 1) / 2.0], [0.0, 0.0, 1.0]])
    return Camera(cid, k, w2c, (w, h), depth_scale)


def cameras_around(lo, hi, n: int = 2, size=(640, 480), fov_y_deg: float = 45.0, elevation_deg: float = 50.0,
                   azimuth_deg: float = -60.0, depth_scale: float = 0.1) -> list[Camera]:
    """``n`` cameras spread evenly around the box ``lo``..``hi`` (3,) (world, mm),
    ``elevation_deg`` above it, each far enough to see all of the box."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    centre = (lo + hi) / 2.0
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    aspect = size[0] / size[1]
    half = math.radians(fov_y_deg) / 2.0
    half = min(half, math.atan(math.tan(half) * aspect))
    dist = 1.05 * radius / math.sin(half)
    out = []
    for k in range(n):
        az = math.radians(azimuth_deg + 360.0 * k / n)
        el = math.radians(elevation_deg)
        eye = centre + dist * np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
        out.append(look_at(f"cam{k}", eye, centre, size, fov_y_deg, depth_scale))
    return out


def demonstration_cameras(parts_box, arrived_box, n: int, size=(640, 480), elevation_deg=None) -> list[Camera]:
    """A recording's ``n`` cameras: one over the box (lo, hi) of every part's
    places, 60 degrees up; the others closer round the box where the parts
    arrive, where small parts (a nut on a stud) need the pixels, 45 degrees
    up; all at ``elevation_deg`` where it is given."""
    cams = cameras_around(*parts_box, 1, size=size, azimuth_deg=-90.0,
                          elevation_deg=60.0 if elevation_deg is None else elevation_deg)
    if n > 1:
        near = cameras_around(*arrived_box, n - 1, size=size, azimuth_deg=-30.0,
                              elevation_deg=45.0 if elevation_deg is None else elevation_deg)
        cams += [replace(c, id=f"cam{k + 1}") for k, c in enumerate(near)]
    return cams


def facing_pixels(points, normals, pose, cam):
    """The pixels (u, v) (k,) int and depths (k,) of the model samples (object
    frame) that, posed, face ``cam`` and fall inside its image."""
    p = points @ pose[:3, :3].T + pose[:3, 3]
    n = normals @ pose[:3, :3].T
    uv, z = cam.pixels_from_points(p[np.einsum("ij,ij->i", n, cam.eye - p) > 0])
    u, v = np.round(uv[:, 0]).astype(int), np.round(uv[:, 1]).astype(int)
    w, h = cam.size
    ok = (z > 0) & (u >= 0) & (u < w) & (v >= 0) & (v < h)
    return u[ok], v[ok], z[ok]
