"""The robot cell: which robot stands where, and the physics of a simulation
(``cells/panda.yaml`` by default; a user's cell is a YAML file of the same
schema).

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

from ..geometry.poses import matrix_from_rpy_deg

__all__ = ["Cell", "cell_from_data", "BUILT_HAND_LINKS", "BUILT_FINGER_JOINTS", "BUILT_TCP_JOINT"]

#: Colours of bodies in rendered frames, by role; parts cycle through the rest.
_ROLE_COLOURS = {"table": (0.78, 0.72, 0.62, 1.0), "part-table": (0.62, 0.66, 0.7, 1.0)}
_PART_COLOURS = ((0.85, 0.33, 0.25, 1.0), (0.25, 0.55, 0.85, 1.0), (0.35, 0.7, 0.35, 1.0),
                 (0.9, 0.7, 0.2, 1.0), (0.6, 0.4, 0.75, 1.0), (0.3, 0.7, 0.7, 1.0))


def _pose(d) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = matrix_from_rpy_deg(d.get("rpy", (0, 0, 0)))
    t[:3, 3] = d.get("position", (0, 0, 0))
    return t


@dataclass(frozen=True)
class Cell:
    """A robot on a base pose, and the simulation's physics (see the module
    docstring). Lengths in mm, as in the cell file."""

    id: str
    robot: str
    base2world_mm: np.ndarray
    tcp_link: int
    link2tcp_mm: np.ndarray
    arm_joints: tuple
    finger_joints: tuple
    rest_joints: tuple
    joint_speed: float = math.radians(90)
    ik_tolerance_mm: float = 0.05
    time_step: float = 1.0 / 240.0
    #: The time step while a part turns in its thread (None: ``time_step``).
    thread_time_step: float | None = None
    density: float = 1200.0
    min_mass_kg: float = 0.05
    friction: float = 1.0
    fixed_friction: float = 0.7
    rolling_friction_mm: float = 0.1
    clearance_mm: float = 0.1
    fit_hold_n: float = 5.0
    first_grip_n: float = 2.0
    settle_s: float = 0.5
    grasp: str = "friction"
    finger_max: float = 0.04
    finger_friction: float = 1.0
    finger_force_open: float = 20.0
    position_gain: float = 0.3
    ik_rounds: int = 40
    hand_links: tuple = ()
    finger_joint_names: tuple = ()
    tcp_joint: str = ""
    where: str = ""
    #: A link of an arm without a hand, on which a parallel hand is built from
    #: the gripper file (:mod:`apo_kb.simulation.hand_urdf`), and the hand's pose on it (mm).
    hand_mount: str = ""
    hand_in_mount_mm: np.ndarray | None = None

    def base2world(self) -> np.ndarray:
        """The base pose (4, 4) in metres."""
        t = self.base2world_mm.copy()
        t[:3, 3] = t[:3, 3] / 1000.0
        return t

    def tcp_in_link(self, scale: float) -> np.ndarray:
        """The TCP's pose (4, 4) in the TCP link's frame, in scene units
        (``scale``: metres per scene unit)."""
        t = self.link2tcp_mm.copy()
        t[:3, 3] = t[:3, 3] / 1000.0 / scale
        return t

    def colour(self, role: str, k: int) -> tuple:
        return _ROLE_COLOURS.get(role, _PART_COLOURS[k % len(_PART_COLOURS)])


def _check_joints(r: dict, where: str) -> None:
    """What the schema cannot say of a cell's joints: a rest angle for each arm
    joint, and no joint both an arm's and a finger's."""
    arm, fingers = r["arm_joints"], r["finger_joints"]
    if len(r["rest_joints_deg"]) != len(arm):
        raise InputError(f"{where}: expected robot.rest_joints_deg to have one angle for each of the "
                         f"{len(arm)} arm joints; found {len(r['rest_joints_deg'])}")
    both = sorted(set(arm) & set(fingers))
    if both:
        raise InputError(f"{where}: expected robot.arm_joints and robot.finger_joints to be different joints; "
                         f"found {', '.join(map(str, both))} in both")


def cell_from_data(data: dict, where: str = "") -> Cell:
    """A :class:`Cell` from a schema-valid cell document.

    Raises
    ------
    InputError
        For joints the schema cannot check (see :func:`_check_joints`).
    """
    r = data["robot"]
    _check_joints(r, where or "cell")
    ph = data.get("physics", {})
    link2tcp = _pose(r.get("tcp_in_link", {}))
    return Cell(
        id=data["id"], robot=r["urdf"], base2world_mm=_pose(r["base"]), tcp_link=r["tcp_link"],
        link2tcp_mm=link2tcp, arm_joints=tuple(r["arm_joints"]), finger_joints=tuple(r["finger_joints"]),
        rest_joints=tuple(math.radians(x) for x in r["rest_joints_deg"]),
        joint_speed=math.radians(r.get("joint_speed_deg_s", 90.0)),
        ik_tolerance_mm=r.get("ik_tolerance_mm", 0.05),
        time_step=ph.get("time_step_s", 1.0 / 240.0), thread_time_step=ph.get("thread_time_step_s"),
        density=ph.get("density_kg_m3", 1200.0),
        min_mass_kg=ph.get("min_mass_kg", 0.05),
        friction=ph.get("friction", 1.0), fixed_friction=ph.get("fixed_friction", 0.7),
        rolling_friction_mm=ph.get("rolling_friction_mm", 0.1),
        clearance_mm=ph.get("clearance_mm", 0.1), fit_hold_n=ph.get("fit_hold_n", 5.0),
        first_grip_n=ph.get("first_grip_n", 2.0),
        settle_s=ph.get("settle_s", 0.5), grasp=data.get("grasp", "friction"),
        **_hand(r.get("hand", {})), where=where)


#: The names of a hand built on a mount link (:func:`apo_kb.simulation.hand_urdf.robot_urdf`).
BUILT_HAND_LINKS = ("apo_hand", "apo_finger_left", "apo_finger_right")
BUILT_FINGER_JOINTS = ("apo_finger_left_joint", "apo_finger_right_joint")
BUILT_TCP_JOINT = "apo_tcp_joint"


def _hand(h: dict) -> dict:
    """The Cell fields of a cell file's ``robot.hand``: the URDF's own hand, or one built on ``mount``."""
    if "mount" in h:
        return {"hand_links": BUILT_HAND_LINKS, "finger_joint_names": BUILT_FINGER_JOINTS,
                "tcp_joint": BUILT_TCP_JOINT, "hand_mount": h["mount"], "hand_in_mount_mm": _pose(h.get("in_mount", {}))}
    return {"hand_links": tuple(h.get("links", ())), "finger_joint_names": tuple(h.get("finger_joints", ())),
            "tcp_joint": h.get("tcp_joint", "")}
