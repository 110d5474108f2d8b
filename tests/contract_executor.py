"""An executor of the program contract (docs/programs.md) that knows nothing of
how programs are made: it reads the JSON, moves the tool centre point in straight
lines (about the stated centre for a rotate, along a helix for a screw), carries
the object from grasp to release, and checks what a robot would meet.

Used by the tests only; apo_kb's own simulator is elsewhere."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import manifold3d as mf
import numpy as np
from scipy.spatial.transform import Rotation, Slerp


def pose(p) -> np.ndarray:
    t = np.eye(4)
    w, x, y, z = p["quaternion_wxyz"]
    t[:3, :3] = Rotation.from_quat([x, y, z, w]).as_matrix()
    t[:3, 3] = p["position"]
    return t


def solid(vertices, triangles):
    return mf.Manifold(mf.Mesh64(np.ascontiguousarray(vertices, dtype=np.float64),
                                 np.ascontiguousarray(triangles, dtype=np.uint64)))


def depth(a, b) -> float:
    """How deep two solids overlap: the volume over the largest face of the
    overlap's bounding box (exact for a slab)."""
    inter = a ^ b
    if inter.is_empty():
        return 0.0
    lo, hi = np.asarray(inter.bounding_box()).reshape(2, 3)
    ext = np.maximum(hi - lo, 1e-12)
    return float(inter.volume()) / max(ext[0] * ext[1], ext[1] * ext[2], ext[0] * ext[2])


def gripper_solid(gripper_parts_tcp, tcp):
    """The gripper's boxes (corner arrays in the TCP frame) placed at ``tcp``."""
    out = None
    for corners in gripper_parts_tcp:
        w = corners @ tcp[:3, :3].T + tcp[:3, 3]
        hull = mf.Manifold.hull_points(w.tolist())
        out = hull if out is None else out + hull
    return out


@dataclass
class StepResult:
    position_error: float
    angle_error_deg: float
    worst_penetration: float
    worst_at: str
    guarded_without_contact: list = field(default_factory=list)
    # slides (a move-to-contact with keep) that start off the contacts they keep
    kept_not_felt: list = field(default_factory=list)
    inconsistent: list = field(default_factory=list)
    object2world: np.ndarray | None = None   # where the part ends


class ContractExecutor:
    """Runs one step of a program against the step's environment.

    Parameters
    ----------
    obj_mesh : (vertices, triangles)
        The manipulated object in its body frame.
    environment : list of (name, vertices in the world, triangles)
        Every other object.
    gripper_parts_tcp : list of (8, 3) arrays
        The gripper's boxes in the TCP frame (z toward the fingertips).
    """

    def __init__(self, obj_mesh, environment, gripper_parts_tcp, rotate_step_deg=5.0, screw_step_deg=30.0):
        self.obj_v, self.obj_t = obj_mesh
        self.env = [(n, solid(v, t), v.min(axis=0), v.max(axis=0)) for n, v, t in environment]
        self.parts = gripper_parts_tcp
        self.rotate_step = rotate_step_deg
        self.screw_step = screw_step_deg

    def object_solid(self, t):
        return solid(self.obj_v @ t[:3, :3].T + t[:3, 3], self.obj_t)

    def _penetration(self, moving, label, result):
        lo, hi = np.asarray(moving.bounding_box()).reshape(2, 3)
        for name, env, elo, ehi in self.env:
            if (elo > hi + 1e-6).any() or (ehi < lo - 1e-6).any():
                continue
            d = depth(moving, env)
            if d > result.worst_penetration:
                result.worst_penetration, result.worst_at = d, f"{label} into {name}"

    def _check_translation(self, t0, t1, obj0, obj1, carried, label, result):
        """A straight line of the TCP: the sweep of each convex gripper part is
        the hull of its two placements; the object (possibly concave) is sampled."""
        g = None
        for corners in self.parts:
            a = corners @ t0[:3, :3].T + t0[:3, 3]
            b = corners @ t1[:3, :3].T + t1[:3, 3]
            hull = mf.Manifold.hull_points(np.vstack([a, b]).tolist())
            g = hull if g is None else g + hull
        self._penetration(g, f"{label}: gripper", result)
        if carried:
            n = max(1, int(math.ceil(np.linalg.norm(obj1[:3, 3] - obj0[:3, 3]) / 1.0)))
            for s in np.linspace(0.0, 1.0, min(n, 40) + 1):
                t = obj0.copy()
                t[:3, 3] = obj0[:3, 3] + s * (obj1[:3, 3] - obj0[:3, 3])
                self._penetration(self.object_solid(t), f"{label}: object", result)

    def run(self, step) -> StepResult:
        obj = pose(step["object_before"])
        tcp, carried, rel = None, False, None
        result = StepResult(0.0, 0.0, 0.0, "")
        for k, c in enumerate(step["commands"]):
            label = f"command {k + 1} ({c['command']}, {c['section']})"
            end = None if c["tcp"] is None else pose(c["tcp"])
            op = c["command"]
            if c.get("keep") is not None and not self._in_contact(obj, np.asarray(c["keep"])):
                result.kept_not_felt.append(label)
            if c.get("on_failure") and tcp is not None:
                # the recovery's motions, from where the command starts (a robot
                # stopped on the way has the rest of the way back)
                here, held = tcp, obj
                for r in c["on_failure"]["commands"]:
                    if r["tcp"] is None:
                        continue
                    to = pose(r["tcp"])
                    moved = to @ rel if carried else held
                    self._check_translation(here, to, held, moved, carried, f"{label} recovery", result)
                    here, held = to, moved
            if op == "screw":
                obj, tcp = self._screw(c, obj, tcp, rel, label, result)
            elif op == "rotate" and end is not None and tcp is not None:
                self._rotate(c, tcp, end, obj, rel, carried, label, result)
                tcp = end
                if carried:
                    obj = tcp @ rel
            elif end is not None:
                new_obj = end @ rel if carried else obj
                if tcp is not None:
                    self._check_translation(tcp, end, obj, new_obj, carried, label, result)
                tcp, obj = end, new_obj
            if op == "grasp":
                carried, rel = True, np.linalg.inv(tcp) @ obj
            elif op == "release":
                carried = False
            if op == "move-to-contact" and not self._in_contact(obj, np.asarray(c["direction"])):
                result.guarded_without_contact.append(label)
            declared = pose(c["object"])
            if np.linalg.norm(declared[:3, 3] - obj[:3, 3]) > 1e-3:
                result.inconsistent.append(label)
        after = pose(step["object_after"])
        result.object2world = obj
        result.position_error = float(np.linalg.norm(after[:3, 3] - obj[:3, 3]))
        r = after[:3, :3].T @ obj[:3, :3]
        result.angle_error_deg = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))
        return result

    def _rotate(self, c, t0, t1, obj, rel, carried, label, result):
        centre = np.asarray(c["centre"], float)
        rot = t1[:3, :3] @ t0[:3, :3].T
        angle = math.degrees(Rotation.from_matrix(rot).magnitude())
        n = max(1, int(math.ceil(angle / self.rotate_step)))
        slerp = Slerp([0, 1], Rotation.from_matrix([np.eye(3), rot]))
        for s in np.linspace(0, 1, n + 1)[1:]:
            r = slerp(s).as_matrix()
            t = np.eye(4)
            t[:3, :3] = r @ t0[:3, :3]
            t[:3, 3] = centre + r @ (t0[:3, 3] - centre)
            self._penetration(gripper_solid(self.parts, t), f"{label}: gripper", result)
            if carried:
                self._penetration(self.object_solid(t @ rel), f"{label}: object", result)

    def _screw(self, c, obj, tcp, rel, label, result):
        axis = np.asarray(c["axis"], float)
        point = np.asarray(c["axis_point"], float)
        sign = 1.0 if c["handedness"] == "right" else -1.0
        total = float(c["angle_deg"])
        n = max(1, int(math.ceil(total / self.screw_step)))
        for s in np.linspace(0, 1, n + 1)[1:]:
            a = total * s
            t = np.eye(4)
            t[:3, :3] = Rotation.from_rotvec(axis * math.radians(sign * a)).as_matrix()
            t[:3, 3] = point - t[:3, :3] @ point + axis * float(c["pitch"]) * a / 360.0
            moved = t @ obj
            self._penetration(self.object_solid(moved), f"{label}: object", result)
            self._penetration(gripper_solid(self.parts, t @ tcp), f"{label}: gripper", result)
        return moved, moved @ np.linalg.inv(rel)

    def _in_contact(self, obj, direction, gap=0.5) -> bool:
        """Contact: the carried object within ``gap`` of something."""
        moved = self.object_solid(obj)
        return any(moved.min_gap(env, 2 * gap) <= gap for _, env, _, _ in self.env)
