"""Frames of a simulation from pybullet's CPU renderer (no display, no GPU),
collected as PNG bytes, and an animated GIF of them (Pillow, which matplotlib
already brings).

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import io

import numpy as np

__all__ = ["FrameRecorder"]


class FrameRecorder:
    """Call it as ``on_frame(p, client)``; ``frames`` holds RGB arrays (h, w, 3).

    Parameters
    ----------
    target, distance_m, yaw_deg, pitch_deg : the camera, looking at ``target``
        (metres, world frame) from ``distance_m`` away.
    size : (width, height) pixels
    every : int
        Keep one call in ``every``.
    """

    def __init__(self, target=(0.2, 0.1, 0.0), distance_m=1.1, yaw_deg=35.0, pitch_deg=-35.0,
                 size=(320, 240), every: int = 2):
        self.target, self.distance, self.yaw, self.pitch = target, distance_m, yaw_deg, pitch_deg
        self.size, self.every = size, every
        self.calls = 0
        self.frames: list[np.ndarray] = []

    def __call__(self, p, client) -> None:
        self.calls += 1
        if (self.calls - 1) % self.every:
            return
        w, h = self.size
        view = p.computeViewMatrixFromYawPitchRoll(self.target, self.distance, self.yaw, self.pitch, 0, 2,
                                                   physicsClientId=client)
        proj = p.computeProjectionMatrixFOV(50, w / h, 0.05, 5.0, physicsClientId=client)
        img = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=client)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))
        self.frames.append(rgba[:, :, :3].copy())

    def png_files(self) -> dict[str, bytes]:
        """``frame_0000.png`` ... as bytes."""
        from PIL import Image
        out = {}
        for k, f in enumerate(self.frames):
            buf = io.BytesIO()
            Image.fromarray(f).save(buf, format="PNG")
            out[f"frame_{k:04d}.png"] = buf.getvalue()
        return out

    def gif(self, frame_s: float = 0.2) -> bytes:
        """All frames as one animated GIF, ``frame_s`` seconds each."""
        from PIL import Image
        images = [Image.fromarray(f) for f in self.frames] or [Image.new("RGB", self.size)]
        buf = io.BytesIO()
        images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                       duration=int(frame_s * 1000), loop=0)
        return buf.getvalue()
