"""``apo_kb.locate``: a known model located in one real depth frame, from files
(docs/observation.md, "Locating a known part in one depth image").

The public façade of :mod:`apo_kb.observation.locating`, as :mod:`apo_kb.facade`
is of the rest: it reads the files, checks the arguments and calls the core.

Imports inside functions: numpy, scipy, Pillow and trimesh are heavy, and a
knowledge query must not pay for them.
"""

from __future__ import annotations

import os

from .errors import InputError

__all__ = ["locate"]


def _depth_mm(depth, scale: float):
    import numpy as np

    from .files.depth_files import read_depth_png

    if isinstance(depth, (str, os.PathLike)):
        return read_depth_png(depth).astype(float) * scale
    arr = np.asarray(depth, dtype=float)
    if arr.ndim != 2:
        raise InputError(f"expected depth as a 16-bit PNG's path or an (h, w) array of mm; found shape {arr.shape}")
    return arr


def _camera(camera, depth, image):
    import numpy as np

    from .files.depth_files import DepthCamera, image_id_of, read_camera_file

    if isinstance(camera, DepthCamera):
        return camera
    if isinstance(camera, (str, os.PathLike)):
        if image is None and isinstance(depth, (str, os.PathLike)):
            image = image_id_of(depth)
        return read_camera_file(camera, image)
    k = np.asarray(camera, dtype=float)
    if k.shape != (3, 3) or not np.isfinite(k).all() or k[0, 0] <= 0 or k[1, 1] <= 0:
        raise InputError(f"expected a camera file's path, a DepthCamera or intrinsics K (3, 3) with positive focal "
                         f"lengths; found {type(camera).__name__} of shape {k.shape}")
    return DepthCamera(k)


def _model(model):
    import numpy as np

    from .files.depth_files import read_model_mesh
    from .files.scene_files import max_triangles

    if isinstance(model, (str, os.PathLike)):
        return read_model_mesh(model, max_triangles())
    try:
        v, t = (np.asarray(a) for a in model)
    except (TypeError, ValueError):
        raise InputError(f"expected a model mesh file's path or (vertices, triangles); found "
                         f"{type(model).__name__}") from None
    if v.ndim != 2 or v.shape[1] != 3 or t.ndim != 2 or t.shape[1] != 3 or len(t) == 0:
        raise InputError(f"expected vertices (n, 3) and triangles (m, 3); found {v.shape} and {t.shape}")
    if not np.isfinite(v.astype(float)).all() or t.min() < 0 or t.max() >= len(v):
        raise InputError("expected finite vertices and triangles that index them")
    return v.astype(float), t.astype(np.int64)


def locate(depth, camera, model, box=None, mask=None, image=None, inlier_mm=None, seed: int = 0):
    """Locate a known model in one depth image.

    Parameters
    ----------
    depth : path or (h, w) float
        A 16-bit depth PNG (scaled by the camera's ``depth_scale``), or depth in mm.
    camera : path, DepthCamera or (3, 3) float
        BOP's ``scene_camera.json`` (the entry of ``image``, by default the depth
        file's name: ``000003.png`` is image 3), one entry of it, a dataset's
        ``camera.json``, or the intrinsics.
    model : path or (vertices, triangles)
        The part's mesh, in mm (BOP's ``models/obj_000005.ply``).
    box : (4,) int, optional
        x, y, width, height in pixels (a detector's box): only the points inside are fitted.
    mask : path or (h, w) bool, optional
        A mask PNG (nonzero: the part) or array: only these pixels are fitted.
    image : str, optional
        The image id in ``scene_camera.json``.
    inlier_mm : float, optional
        Default: 2.5 mm a metre of the points' depth, at least 1.5 mm.
    seed : int

    Returns
    -------
    Location
        ``model2camera`` (4, 4) mm, its fit, the alternatives and the
        symmetric equivalents; ``model2world`` where the camera file gives its pose.
    """
    import dataclasses

    import numpy as np

    from .files.depth_files import read_mask_png
    from .observation.locating import LocateOptions, locate_model, model_spacing_mm
    from .observation.registration import surface_model

    cam = _camera(camera, depth, image)
    d = _depth_mm(depth, cam.depth_scale)
    size = (d.shape[1], d.shape[0])
    if cam.size is not None and tuple(cam.size) != size:
        raise InputError(f"expected a depth image of the camera's {cam.size[0]}x{cam.size[1]} pixels; found "
                         f"{size[0]}x{size[1]}", file=str(depth) if isinstance(depth, (str, os.PathLike)) else None)
    if isinstance(mask, (str, os.PathLike)):
        mask = read_mask_png(mask, size)
    if inlier_mm is not None and not (isinstance(inlier_mm, (int, float)) and 0 < inlier_mm <= 100):
        raise InputError(f"expected inlier_mm as a number above 0 and at most 100; found {inlier_mm!r}")
    v, t = _model(model)
    diameter = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    if not diameter > 0:
        raise InputError("expected a model with extent; found all its vertices at one point")
    sm = surface_model(v, t, spacing=model_spacing_mm(diameter))
    found = locate_model(d, cam.K, sm, box=box, mask=mask, opts=LocateOptions(inlier_mm=inlier_mm, seed=int(seed)))
    return dataclasses.replace(found, camera2world=cam.camera2world)
