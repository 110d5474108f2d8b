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


def _titled(rgb: np.ndarray, caption: str) -> np.ndarray:
    """The frame (h, w, 3) with ``caption`` on a dark band across its top."""
    if not caption:
        return rgb
    from PIL import Image, ImageDraw, ImageFont

    img = Image.fromarray(rgb)
    draw = ImageDraw.Draw(img)
    band = max(18, img.height // 20)
    try:
        font = ImageFont.load_default(size=int(band * 0.7))
    except TypeError:   # Pillow before 10.1 has one size
        font = ImageFont.load_default()
    draw.rectangle([0, 0, img.width, band], fill=(30, 30, 30))
    draw.text((8, band * 0.15), caption[:110], fill=(255, 255, 255), font=font)
    return np.asarray(img)


class FrameRecorder:
    """Call it as ``on_frame(p, client)``; ``frames`` holds RGB arrays (h, w, 3).

    Before each step the simulation calls :meth:`begin_step`: the camera then
    looks at where the step's part goes, from a distance that shows it some
    tens of pixels wide, and every frame carries the step's title.

    Parameters
    ----------
    target, distance_m, yaw_deg, pitch_deg : the camera, looking at ``target``
        (metres, world frame) from ``distance_m`` away, until a step begins.
    size : (width, height) pixels
    every : int
        Keep one call in ``every``.
    """

    def __init__(self, target=(0.2, 0.1, 0.0), distance_m=1.1, yaw_deg=35.0, pitch_deg=-35.0,
                 size=(640, 480), every: int = 2):
        self.target, self.distance, self.yaw, self.pitch = target, distance_m, yaw_deg, pitch_deg
        self.size, self.every = size, every
        self.calls = 0
        self.caption = ""
        self.frames: list[np.ndarray] = []

    def begin_step(self, k: int, n: int, title: str, place_m, size_m: float) -> None:
        """Aim at ``place_m`` (3,) and title the frames of step ``k`` of ``n``."""
        self.target = tuple(float(v) for v in place_m)
        # a part of size_m fills about a sixth of the picture's height
        self.distance = float(min(1.4, max(0.3, 5.0 * size_m)))
        self.caption = f"step {k} of {n}: {title}"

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
        self.frames.append(_titled(rgba[:, :, :3].copy(), self.caption))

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
