"""The observables: what a task-model slot can be filled with from an observation.

A slot with ``observe: <id>`` takes its value from this table, keyed by a stable
id. Each entry says the value's type and what it is; the instantiation of a step
computes them from the world model. An unknown id is a validation error that
quotes it. Settings (safe height, distances) are observables too: they come from
the scene's or the user's settings rather than from a pose.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Observable", "OBSERVABLES"]


@dataclass(frozen=True)
class Observable:
    id: str
    type: str
    description: str


OBSERVABLES: dict[str, Observable] = {o.id: o for o in (
    Observable("object-position", "vector",
               "final position of the manipulated object's body origin, world frame"),
    Observable("object-orientation", "rotation",
               "final orientation of the manipulated object"),
    Observable("start-position", "vector",
               "position of the manipulated object before the step (on the part table)"),
    Observable("start-orientation", "rotation",
               "orientation of the manipulated object before the step"),
    Observable("region-centre", "vector",
               "centre direction of the admissible region of the relation after the step"),
    Observable("new-contact-direction", "vector",
               "centre direction of the admissible region of the contacts the step adds"),
    Observable("insertion-axis", "vector",
               "axis of a 3d-e or 3d-h relation, pointing out toward where the object came from"),
    Observable("approach-distance", "scalar",
               "projection of the bounding box of the contact environmental patches on the approach direction"),
    Observable("approach-position", "vector",
               "the approach position of the step's own task model"),
    Observable("start-support-direction", "vector",
               "admissible direction of the object's relation before the step (the part table's normal)"),
    Observable("grasp-position", "vector",
               "grasp point of the chosen grasp, world frame"),
    Observable("grasp-approach", "vector",
               "approach direction of the chosen grasp's gripper, world frame"),
    Observable("hold-position", "vector",
               "where the second hand holds the nut, from the observed hand positions"),
    Observable("driver-direction", "vector",
               "approach direction of the screwdriver, from the observed hand positions"),
    Observable("thread-pitch", "scalar", "pitch of the mated bolt-nut thread"),
    Observable("thread-depth", "scalar", "engaged length of the mated thread"),
    Observable("safe-height", "scalar", "height above which space is free (a setting)"),
    Observable("up-direction", "vector", "the world's up direction (a setting)"),
    Observable("depart-distance", "scalar", "how far to lift before a transfer (a setting)"),
    Observable("grasp-clearance", "scalar", "how far the open gripper stands off before grasping (a setting)"),
)}
