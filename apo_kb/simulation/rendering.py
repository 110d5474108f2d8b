"""Depth, grey and object-id images of world states from pybullet's CPU
renderer (ER_TINY_RENDERER: headless, no GPU), through the cameras of
:mod:`apo_kb.observation.cameras`.

The bodies here are visual only (nothing collides, nothing falls): a
recording shows poses that the caller sets. The projection is built from the
camera's intrinsics so that a pixel's centre is where the camera model says;
depth comes back as the z coordinate in millimetres.

Imports inside functions: scipy and pybullet are heavy, and a knowledge query
must not pay for them.
"""

from __future__ import annotations

import numpy as np

from .bullet import pybullet_module

__all__ = ["Renderer", "HAND_HALF_AXES_MM", "HAND_CENTRE_MM"]

#: The person's hand as an ellipsoid in the tool frame (z toward the object), mm.
HAND_HALF_AXES_MM = (22.0, 40.0, 45.0)
HAND_CENTRE_MM = (0.0, 0.0, -60.0)
#: Forearm: a cylinder behind the hand along the tool axis, mm.
_ARM_RADIUS_MM, _ARM_FROM_MM, _ARM_TO_MM = 28.0, -95.0, -420.0
_HAND_RGBA = (0.92, 0.72, 0.6, 1.0)
_GREYS = ((0.55, 0.55, 0.58, 1), (0.8, 0.35, 0.3, 1), (0.3, 0.55, 0.8, 1), (0.85, 0.75, 0.3, 1),
          (0.4, 0.7, 0.4, 1), (0.7, 0.45, 0.75, 1))
_NEAR_M, _FAR_M = 0.05, 5.0


def _projection(cam) -> list:
    """OpenGL projection (column-major 16) with the camera's intrinsics, pixel
    centres at integer OpenCV coordinates and image row 0 at the top."""
    (w, h), k, n, f = cam.size, cam.K, _NEAR_M, _FAR_M
    m = np.zeros((4, 4))
    m[0, 0] = 2 * k[0, 0] / w
    m[0, 2] = 1 - 2 * k[0, 2] / w
    m[1, 1] = 2 * k[1, 1] / h
    m[1, 2] = (2 * k[1, 2] + 2) / h - 1
    m[2, 2] = -(f + n) / (f - n)
    m[2, 3] = -2 * f * n / (f - n)
    m[3, 2] = -1
    return m.T.reshape(-1).tolist()


def _view(cam) -> list:
    """OpenGL view (column-major 16): OpenCV axes turned to y up, z back; metres."""
    v = np.diag([1.0, -1.0, -1.0, 1.0]) @ cam.world2camera
    v = v.copy()
    v[:3, 3] *= 1e-3   # cameras are in mm (BOP)
    return v.T.reshape(-1).tolist()


class Renderer:
    """A pybullet client holding a world's objects as visual bodies and a hand.

    Parameters
    ----------
    p, client : the pybullet module and client id
    world : World
        The objects (their meshes, in the world's unit, mm).
    mm_per_unit : float
    """

    def __init__(self, p, client, world, mm_per_unit: float = 1.0):
        from scipy.spatial.transform import Rotation
        self._rotation = Rotation
        self.p, self.client = p, client
        self.scale = mm_per_unit / 1000.0
        self.ids: dict = {}
        for k, obj in enumerate(world.objects.values()):
            rgba = _GREYS[0] if obj.fixed else _GREYS[1 + k % (len(_GREYS) - 1)]
            vis = p.createVisualShape(p.GEOM_MESH, vertices=(obj.body.vertices * self.scale).tolist(),
                                      indices=obj.body.triangles.reshape(-1).tolist(), rgbaColor=rgba,
                                      physicsClientId=client)
            self.ids[obj.id] = p.createMultiBody(0, -1, vis, [0, 0, 0], physicsClientId=client)
            self.set_pose(obj.id, obj.object2world)
        self.hand = self._hand_body()
        self.set_hand(None)

    def _hand_body(self) -> int:
        import trimesh
        p = self.p
        ell = trimesh.creation.icosphere(subdivisions=3)
        ell.apply_scale(HAND_HALF_AXES_MM)
        ell.apply_translation(HAND_CENTRE_MM)
        arm = trimesh.creation.cylinder(radius=_ARM_RADIUS_MM, segment=[[0, 0, _ARM_FROM_MM], [0, 0, _ARM_TO_MM]])
        mesh = trimesh.util.concatenate([ell, arm])
        vis = p.createVisualShape(p.GEOM_MESH, vertices=(mesh.vertices / 1000.0).tolist(),
                                  indices=mesh.faces.reshape(-1).tolist(), rgbaColor=_HAND_RGBA,
                                  physicsClientId=self.client)
        return p.createMultiBody(0, -1, vis, [0, 0, -100], physicsClientId=self.client)

    def set_pose(self, oid: str, object2world) -> None:
        """Put object ``oid`` at ``object2world`` (4, 4), scene units."""
        self._place(self.ids[oid], object2world, self.scale)

    def set_hand(self, tool2world) -> None:
        """Put the hand's tool frame at ``tool2world`` (4, 4), scene units; None hides it."""
        if tool2world is None:
            t = np.eye(4)
            t[:3, 3] = (0, 0, -1e5)
            self._place(self.hand, t, 1e-3)
        else:
            self._place(self.hand, tool2world, self.scale)

    def _place(self, body, t, scale) -> None:
        t = np.asarray(t, float)
        quat = self._rotation.from_matrix(t[:3, :3]).as_quat().tolist()
        self.p.resetBasePositionAndOrientation(body, (t[:3, 3] * scale).tolist(), quat,
                                               physicsClientId=self.client)

    def render(self, cam) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Grey (h, w) uint8, depth (h, w) float mm (0 where nothing is seen) and
        object ids (h, w) (index into the world's objects; -1 background, -2 hand)."""
        p = self.p
        w, h = cam.size
        img = p.getCameraImage(w, h, _view(cam), _projection(cam), renderer=p.ER_TINY_RENDERER,
                               physicsClientId=self.client)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))
        grey = (0.299 * rgba[:, :, 0] + 0.587 * rgba[:, :, 1] + 0.114 * rgba[:, :, 2]).round().astype(np.uint8)
        d = np.reshape(np.asarray(img[3], dtype=np.float64), (h, w))
        seg = np.reshape(np.asarray(img[4], dtype=np.int64), (h, w))
        z = 1000.0 * _FAR_M * _NEAR_M / (_FAR_M - (_FAR_M - _NEAR_M) * d)
        z[seg < 0] = 0.0
        by_body = {b: k for k, b in enumerate(self.ids.values())}
        by_body[self.hand] = -2
        ids = np.full(seg.shape, -1, dtype=np.int64)
        body = seg & 0xFFFFFF
        for b, k in by_body.items():
            ids[(seg >= 0) & (body == b)] = k
        return grey, z, ids
