"""Reading one real depth frame and what goes with it, as the BOP benchmark
lays them out: a 16-bit depth PNG, the camera's intrinsics (a
``scene_camera.json`` entry, or a dataset's ``camera.json``), a mask PNG and a
model mesh in mm (``models/obj_000005.ply``).

Imports inside functions: Pillow and trimesh are heavy, and a knowledge query
must not pay for them.
"""

from __future__ import annotations

import io
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .reading import read_bytes, read_json_document
from .recording_files import MAX_IMAGE_PIXELS

__all__ = ["DepthCamera", "read_depth_png", "read_mask_png", "read_camera_file", "read_model_mesh",
           "image_id_of"]


@dataclass(frozen=True)
class DepthCamera:
    """A depth image's camera.

    Attributes
    ----------
    K : (3, 3) float
    depth_scale : float
        Millimetres per unit of the 16-bit depth.
    camera2world : (4, 4) float or None
        From ``cam_R_w2c`` / ``cam_t_w2c`` where the file gives them.
    size : (2,) int or None
        Width and height where the file gives them.
    """

    K: np.ndarray
    depth_scale: float = 1.0
    camera2world: np.ndarray | None = None
    size: tuple | None = None


def _png(path, what: str):
    from PIL import Image
    Image.MAX_IMAGE_PIXELS = MAX_IMAGE_PIXELS
    raw = read_bytes(path, what)
    try:
        img = Image.open(io.BytesIO(raw))
        img.load()
    except Exception as exc:  # Pillow raises many kinds for a damaged file
        raise InputError(f"expected a {what}; found a file Pillow cannot read ({type(exc).__name__})",
                         file=str(path)) from None
    return img


def read_depth_png(path) -> np.ndarray:
    """The raw values (h, w) uint16 of a one-channel 16-bit depth PNG."""
    img = _png(path, "16-bit depth PNG")
    if img.mode not in ("I;16", "I;16B", "I;16L", "I"):
        raise InputError(f"expected a one-channel 16-bit depth PNG; found Pillow mode {img.mode} "
                         f"({len(img.getbands())} channel(s))", file=str(path))
    arr = np.asarray(img)
    if arr.ndim != 2 or arr.min(initial=0) < 0 or arr.max(initial=0) > 65535:
        raise InputError(f"expected 16-bit depth values (0 to 65535) in one channel; found shape {arr.shape}",
                         file=str(path))
    return arr.astype(np.uint16)


def read_mask_png(path, size) -> np.ndarray:
    """A mask PNG as (h, w) bool (nonzero: the object), of the image ``size`` (w, h)."""
    arr = np.asarray(_png(path, "mask PNG").convert("L"))
    if arr.shape != (size[1], size[0]):
        raise InputError(f"expected a mask of {size[0]}x{size[1]} pixels (the depth image's); found "
                         f"{arr.shape[1]}x{arr.shape[0]}", file=str(path))
    return arr > 0


def image_id_of(depth_path) -> str | None:
    """BOP's image id of a depth file named by it (``depth/000003.png``: ``"3"``)."""
    m = re.fullmatch(r"0*(\d+)", Path(str(depth_path)).stem)
    return m.group(1) if m else None


def _numbers(doc, entry, key, n, path):
    value = entry.get(key)
    ok = (isinstance(value, list) and len(value) == n
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value))
    if not ok:
        raise doc.error(f"expected {key} as {n} finite numbers; found {value!r}"[:240], path + (key,),
                        cls=InputError)
    return np.asarray(value, float)


def _number(doc, entry, key, path, default=None) -> float:
    value = entry.get(key, default)
    if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)):
        raise doc.error(f"expected {key} as a finite number; found {value!r}"[:240], path + (key,), cls=InputError)
    return float(value)


def _entry(doc, image: str | None):
    """The camera entry of ``doc`` and its path in the file."""
    data = doc.data
    if not isinstance(data, dict) or not data:
        raise doc.error(f"expected a camera: a mapping with cam_K, or BOP's scene_camera.json (image ids to such "
                        f"mappings), or camera.json (fx, fy, cx, cy); found {type(data).__name__}", (),
                        cls=InputError)
    if "cam_K" in data or "fx" in data:
        return data, ()
    if image is None:
        if len(data) != 1:
            raise doc.error(f"expected --image ID to choose one of {len(data)} images of this scene_camera.json "
                            "(or a depth file named by its id, like 000003.png); found neither", (),
                            cls=InputError)
        image = next(iter(data))
    key = next((k for k in data if k.lstrip("0") == image.lstrip("0") or (k.strip("0") == "" == image.strip("0"))),
               None)
    if key is None:
        some = ", ".join(list(data)[:5])
        raise doc.error(f"expected image {image} among the entries ({some}{', ...' if len(data) > 5 else ''}); "
                        "found none", (), cls=InputError)
    if not isinstance(data[key], dict):
        raise doc.error(f"expected a mapping with cam_K; found {type(data[key]).__name__}", (key,), cls=InputError)
    return data[key], (key,)


def read_camera_file(path, image: str | None = None) -> DepthCamera:
    """A camera from BOP's ``scene_camera.json`` (the entry of ``image``), one
    such entry alone, or a dataset's ``camera.json`` (fx, fy, cx, cy, width,
    height, depth_scale)."""
    doc = read_json_document(path, "camera file (JSON)")
    entry, at = _entry(doc, None if image is None else str(image))
    if "cam_K" in entry:
        k = _numbers(doc, entry, "cam_K", 9, at).reshape(3, 3)
    else:
        f = [_number(doc, entry, c, at) for c in ("fx", "fy", "cx", "cy")]
        k = np.array([[f[0], 0.0, f[2]], [0.0, f[1], f[3]], [0.0, 0.0, 1.0]])
    if not (k[0, 0] > 0 and k[1, 1] > 0) or abs(k[2, 2] - 1.0) > 1e-9 or np.abs(k[2, :2]).max() > 0:
        raise doc.error(f"expected intrinsics with positive focal lengths and a last row 0 0 1; found "
                        f"{k.reshape(-1).tolist()}", at + ("cam_K",), cls=InputError)
    scale = _number(doc, entry, "depth_scale", at, 1.0)
    if scale <= 0:
        raise doc.error(f"expected a positive depth_scale (mm per unit); found {scale:g}", at + ("depth_scale",),
                        cls=InputError)
    c2w = None
    if "cam_R_w2c" in entry or "cam_t_w2c" in entry:
        r = _numbers(doc, entry, "cam_R_w2c", 9, at).reshape(3, 3)
        t = _numbers(doc, entry, "cam_t_w2c", 3, at)
        if abs(np.linalg.det(r) - 1) > 1e-3 or np.abs(r @ r.T - np.eye(3)).max() > 1e-3:
            raise doc.error("expected cam_R_w2c to be a rotation matrix; found determinant "
                            f"{np.linalg.det(r):.4g}", at + ("cam_R_w2c",), cls=InputError)
        c2w = np.eye(4)
        c2w[:3, :3], c2w[:3, 3] = r.T, -r.T @ t
    size = None
    if "width" in entry and "height" in entry:
        wh = [entry["width"], entry["height"]]
        if not all(type(v) is int and 1 <= v <= 16384 for v in wh):
            raise doc.error(f"expected width and height as whole numbers of pixels; found {wh!r}", at,
                            cls=InputError)
        size = (wh[0], wh[1])
    return DepthCamera(k, scale, c2w, size)


def read_model_mesh(path, limit: int):
    """A model mesh file (PLY, STL, OBJ, OFF, GLB) as vertices (n, 3) and
    triangles (m, 3), in the file's units (BOP's models are in mm)."""
    import trimesh  # heavy; only a model file needs it

    p = Path(str(path))
    raw = read_bytes(p, "model mesh file")
    try:
        tm = trimesh.load(io.BytesIO(raw), file_type=p.suffix.lstrip(".").lower() or None, force="mesh",
                          process=False)
    except Exception as exc:  # trimesh raises many kinds for bad files
        raise InputError(f"expected a mesh file trimesh reads (PLY, STL, OBJ, OFF, GLB); found one it cannot "
                         f"({type(exc).__name__})", file=str(p)) from None
    faces = getattr(tm, "faces", None)
    if faces is None or len(faces) == 0:
        raise InputError("expected a mesh with triangles; found none", file=str(p))
    if len(faces) > limit:
        raise InputError(f"expected at most {limit} triangles (the geometry budget, APO_KB_MAX_TRIANGLES); "
                         f"found {len(faces)}", file=str(p))
    v = np.asarray(tm.vertices, float)
    if not np.isfinite(v).all():
        raise InputError("expected finite vertex coordinates; found NaN or infinity", file=str(p))
    return v, np.asarray(faces, np.int64)
