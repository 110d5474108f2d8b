"""Recording a demonstration: the frames a person's demonstration would give
(000 and 001: a fixed camera, brightness frames, range images), rendered
headless from its world states.

Between the states of a step the manipulated object is carried along the
step's own program (lifted, moved, lowered along its insertion direction) by a
hand that comes from its resting place, takes the object at the grasp and goes
back; between steps the hand rests, still. Depth gets Gaussian noise, the
camera's quantisation and missing pixels (at depth edges and at random); the
grey image gets a grey level of noise. The true poses and step frames are
returned beside the frames, for evaluation only.

Imports inside functions: scipy and pybullet are heavy, and a knowledge query
must not pay for them.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np

from ..robot.waypoints import pose_from_json
from .bullet import pybullet_module, session
from .rendering import Renderer

__all__ = ["RecordOptions", "record_frames", "noisy_depth"]

log = logging.getLogger("apo_kb.simulation")

#: Missing pixels: a depth edge steeper than this between neighbours, mm.
_EDGE_MM = 8.0


@dataclass(frozen=True)
class RecordOptions:
    """How a demonstration is recorded.

    Attributes
    ----------
    fps : float
        Frames a second.
    noise_mm : float
        Standard deviation of the depth noise, mm.
    seed : int
    speed_mm_s, speed_deg_s : float
        The hand's speed along its path.
    screw_deg_s : float
        How fast the fingers turn a screw.
    still_s : float
        How long the hand rests before, between and after the steps.
    dropout : float
        Share of pixels missing at random (with noise only); pixels at depth edges
        go missing with probability one half.
    """

    fps: float = 10.0
    noise_mm: float = 0.0
    seed: int = 0
    speed_mm_s: float = 300.0
    speed_deg_s: float = 120.0
    screw_deg_s: float = 720.0
    still_s: float = 1.0
    dropout: float = 0.002


def noisy_depth(z_mm: np.ndarray, depth_scale: float, opts: RecordOptions, rng) -> np.ndarray:
    """Depth (h, w) mm as a sensor stores it: noisy, quantised to ``depth_scale``
    mm, 0 where missing; uint16."""
    z = z_mm.copy()
    if opts.noise_mm > 0:
        z = z + rng.normal(0.0, opts.noise_mm, z.shape) * (z > 0)
    edge = np.zeros(z.shape, bool)
    dz_x = np.abs(np.diff(z_mm, axis=1)) > _EDGE_MM
    dz_y = np.abs(np.diff(z_mm, axis=0)) > _EDGE_MM
    edge[:, 1:] |= dz_x
    edge[:, :-1] |= dz_x
    edge[1:, :] |= dz_y
    edge[:-1, :] |= dz_y
    missing = (edge & (rng.random(z.shape) < 0.5))
    if opts.noise_mm > 0:
        missing |= rng.random(z.shape) < opts.dropout
    units = np.clip(np.round(z / depth_scale), 0, 65535)
    units[missing] = 0
    return units.astype(np.uint16)


@dataclass
class _Track:
    """Keyframes of one step: times (s), hand poses, object poses."""

    times: list = field(default_factory=list)
    hands: list = field(default_factory=list)
    objects: list = field(default_factory=list)

    def add(self, dt, hand, obj):
        self.times.append((self.times[-1] if self.times else 0.0) + dt)
        self.hands.append(hand)
        self.objects.append(obj)


def _travel(a, b, opts, deg_s: float | None = None) -> float:
    """Seconds the hand takes from pose ``a`` to ``b`` (4, 4)."""
    from scipy.spatial.transform import Rotation
    dist = float(np.linalg.norm(b[:3, 3] - a[:3, 3]))
    ang = math.degrees(Rotation.from_matrix(b[:3, :3] @ a[:3, :3].T).magnitude())
    return max(dist / opts.speed_mm_s, ang / (deg_s or opts.speed_deg_s), 1e-3)


def _track(commands, start_obj, rest, opts) -> _Track:
    """The step's keyframes: rest, every commanded tool pose, rest again. A
    person turns a screw in one go: from the first screw command to the last,
    the hand turns with the part (the robot's regrasps are left out)."""
    tr = _Track()
    tr.add(0.0, rest, start_obj)
    hand, obj = rest, start_obj
    screws = [i for i, c in enumerate(commands) if c["command"] == "screw"]
    grip = None
    for i, c in enumerate(commands):
        if c.get("tcp") is None:
            continue
        if screws and screws[0] <= i <= screws[-1]:
            if c["command"] != "screw":
                continue
            grip = np.linalg.inv(obj) @ hand if grip is None else grip
            o = pose_from_json(c["object"])
            tr.add(_travel(obj, o, opts, opts.screw_deg_s), o @ grip, o)
            hand, obj = o @ grip, o
            continue
        h = pose_from_json(c["tcp"])
        o = pose_from_json(c["object"]) if c.get("object") else obj
        tr.add(max(_travel(hand, h, opts), _travel(obj, o, opts)), h, o)
        hand, obj = h, o
    tr.add(_travel(hand, rest, opts), rest, obj)
    return tr


def _at(tr: _Track, t: float):
    """Hand and object poses at time ``t`` of a track (linear, slerped)."""
    from scipy.spatial.transform import Rotation, Slerp
    k = int(np.searchsorted(tr.times, t, side="right"))
    if k >= len(tr.times):
        return tr.hands[-1], tr.objects[-1]
    k = max(k, 1)
    t0, t1 = tr.times[k - 1], tr.times[k]
    s = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
    out = []
    for a, b in ((tr.hands[k - 1], tr.hands[k]), (tr.objects[k - 1], tr.objects[k])):
        r = Slerp([0, 1], Rotation.from_matrix([a[:3, :3], b[:3, :3]]))(s).as_matrix()
        m = np.eye(4)
        m[:3, :3], m[:3, 3] = r, a[:3, 3] + s * (b[:3, 3] - a[:3, 3])
        out.append(m)
    return out[0], out[1]


def _rest_pose(worlds) -> np.ndarray:
    """The hand's resting place: above the far corner of the parts, pointing down."""
    hi = np.max([o.aabb[1] for w in worlds for o in w.objects.values() if not o.fixed], axis=0)
    t = np.diag([1.0, -1.0, -1.0, 1.0])
    t[:3, 3] = (hi[0] + 40.0, hi[1] + 40.0, hi[2] + 220.0)
    return t


def record_frames(worlds, steps, cameras, opts: RecordOptions, on_frame, mm_per_unit: float = 1.0) -> dict:
    """Render the demonstration ``worlds`` (its states) carried out by the
    program ``steps`` (the contract's steps: ``manipulated`` and ``commands``)
    through ``cameras``.

    ``on_frame(index, time_s, camera, grey, depth_units)`` receives every frame
    of every camera: grey (h, w) uint8, depth (h, w) uint16 in the camera's
    ``depth_scale``.

    Returns
    -------
    dict
        The truth, for evaluation only: each step's manipulated object, first and
        last moving frame, the hand's tool position at release, and every
        object's pose in every state.
    """
    p, _ = pybullet_module()
    rng = np.random.default_rng(opts.seed)
    rest = _rest_pose(worlds)
    still = max(1, int(round(opts.still_s * opts.fps)))
    frame = 0
    truth = {"steps": [], "states": []}

    def shoot(t_s):
        nonlocal frame
        for cam in cameras:
            grey, z, _ = renderer.render(cam)
            g = grey.astype(float) + rng.normal(0.0, 1.0, grey.shape) if opts.noise_mm > 0 else grey
            on_frame(frame, t_s, cam, np.clip(np.round(g), 0, 255).astype(np.uint8),
                     noisy_depth(z, cam.depth_scale, opts, rng))
        frame += 1

    with session() as client:
        renderer = Renderer(p, client, worlds[0], mm_per_unit)
        renderer.set_hand(rest)
        clock = 0.0
        for _ in range(still):
            shoot(clock)
            clock += 1.0 / opts.fps
        for k, (before, after, step) in enumerate(zip(worlds, worlds[1:], steps)):
            m, commands = step["manipulated"], step["commands"]
            tr = _track(commands, before.objects[m].object2world, rest, opts)
            first = frame
            n = max(2, int(math.ceil(tr.times[-1] * opts.fps)))
            release = next((i for i, c in enumerate(commands) if c["command"] == "release" and i > 0), None)
            for i in range(1, n + 1):
                hand, obj = _at(tr, min(i / opts.fps, tr.times[-1]))
                renderer.set_hand(hand)
                renderer.set_pose(m, obj if i < n else after.objects[m].object2world)
                shoot(clock)
                clock += 1.0 / opts.fps
            last = frame - 1
            hand_at = commands[release]["tcp"]["position"] if release is not None else None
            truth["steps"].append({"manipulated": m, "first_frame": first, "last_frame": last,
                                   "hand_at_release": hand_at})
            for _ in range(still):
                shoot(clock)
                clock += 1.0 / opts.fps
            log.info("recorded step %d (%s): frames %d-%d", k + 1, m, first, last)
    for w in worlds:
        truth["states"].append({oid: o.object2world.tolist() for oid, o in w.objects.items() if not o.fixed})
    truth["frames"] = frame
    return truth
