"""Tolerances, units and named epsilons: each written once.

A :class:`Tolerances` travels with every world model; the functions of the core
take it (or a world that carries it) as an argument and never pick a number of
their own. The defaults and their reasons are here and nowhere else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .errors import InputError

__all__ = ["Tolerances", "UNIT_MM", "DEFAULT_ANGLE_DEG", "MAX_ANGLE_DEG", "DEFAULT_DISTANCE_MM",
           "ZERO_LENGTH", "ORTHONORMAL_TOL", "INTERVAL_EPS_DEG", "BARYCENTRIC_EPS",
           "RADIUS_RTOL", "NOISE_DISTANCE_SIGMAS", "NOISE_ANGLE_SIGMAS", "MAX_COORDINATE", "DEFAULT_MAX_TRIANGLES",
           "MAX_OBJECT_STATES", "mm_per_unit"]

#: Millimetres per length unit of a scene file.
UNIT_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}

#: The default angular tolerance, in degrees. Under the 0.5 degree observation
#: noise the classifier is specified to absorb, every decisive angle (two copies
#: of one normal, a 180 degree gap bounded by two normals, an antipodal pair)
#: moves by at most 1 degree; 1.5 leaves half a degree to spare, and still
#: resolves faces 4 degrees apart (measured: tests/normal_sets.py generators at
#: 4 degree features, worst-case noise, no error; at 2.0 degrees, 0.6% wrong).
DEFAULT_ANGLE_DEG = 1.5

#: Tolerances for an observation of known error (``Tolerances.for_noise``): a
#: face is within 2 sigma of its plane 95% of the time along its normal, and
#: 1.5 sigma of a turn about a random axis tilts a face by less (its part
#: across the normal) in about 90%; settling before classification
#: (reasoning/cleanup.py) doubles both again. Measured on the contract bench
#: at 2 mm / 2 degrees: 61 of 90 steps recognised with the defaults, 80 with these.
NOISE_DISTANCE_SIGMAS = 2.0
NOISE_ANGLE_SIGMAS = 1.5

#: Largest angular tolerance accepted: beyond it, distinct faces of ordinary parts merge.
MAX_ANGLE_DEG = 15.0

#: Default distance tolerance, 2 mm in the scene's unit. An observed pose off by
#: 0.5 mm and 0.5 degrees moves a point 100 mm from the object's origin by up to
#: 0.5 + 0.87 mm; 2 mm absorbs that for parts up to about 150 mm.
DEFAULT_DISTANCE_MM = 2.0

#: Radii come from the part models, not from the observed poses, so they are
#: compared relatively: equal curvature within 2 percent (a sliding fit).
RADIUS_RTOL = 0.02

#: Largest size, radius or coordinate in a scene, in scene units: far beyond a
#: workcell in any unit, far below what makes the geometry kernel overflow.
MAX_COORDINATE = 1e9
#: Most triangles the shapes of one world state may have, by default (a scene
#: setting or APO_KB_MAX_TRIANGLES changes it).
DEFAULT_MAX_TRIANGLES = 2_000_000
#: Most objects a demonstration may hold over all its states together (each
#: state's objects counted): 200 steps of 200 objects are 40,000; a file of
#: small changes each adding an object would otherwise grow as the square.
MAX_OBJECT_STATES = 1_000_000

#: A vector shorter than this (relative to unit inputs) is zero.
ZERO_LENGTH = 1e-12
#: Largest deviation of ``R R^T`` from the identity accepted for a rotation matrix.
ORTHONORMAL_TOL = 1e-6
#: Angular intervals (degrees) closer than this touch.
INTERVAL_EPS_DEG = 1e-9
#: Slack of barycentric and half-space tests on unit-scale coordinates.
BARYCENTRIC_EPS = 1e-9


def mm_per_unit(unit: str) -> float:
    """Millimetres in one ``unit`` (``mm``, ``cm``, ``m``, ``in``)."""
    try:
        return UNIT_MM[unit]
    except KeyError:
        raise InputError(f"expected a length unit, one of {', '.join(UNIT_MM)}; found {unit!r}") from None


@dataclass(frozen=True)
class Tolerances:
    """How close is equal, for one world model.

    Attributes
    ----------
    distance : float
        Surfaces closer than this touch (scene units; default 2 mm).
    angle_deg : float
        Directions closer than this are one (degrees; default 1.5).
    penetration : float
        Deepest interpenetration accepted as an observation error rather than
        refused (scene units; default twice ``distance``).
    unit : str
        The length unit of ``distance`` and ``penetration``.
    """

    distance: float = DEFAULT_DISTANCE_MM
    angle_deg: float = DEFAULT_ANGLE_DEG
    penetration: float = 2.0 * DEFAULT_DISTANCE_MM
    unit: str = "mm"

    def __post_init__(self):
        for name in ("distance", "angle_deg", "penetration"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise InputError(f"tolerance {name} must be a positive finite number; found {v!r}")
        if self.angle_deg > MAX_ANGLE_DEG:
            raise InputError(f"tolerance angle_deg must be at most {MAX_ANGLE_DEG:g} degrees; "
                             f"found {self.angle_deg!r}")
        mm_per_unit(self.unit)

    @classmethod
    def for_unit(cls, unit: str = "mm", **overrides) -> "Tolerances":
        """The defaults in ``unit``, with ``overrides`` (``distance``, ``angle_deg``,
        ``penetration``); ``penetration`` defaults to twice the distance."""
        distance = overrides.get("distance", DEFAULT_DISTANCE_MM / mm_per_unit(unit))
        return cls(distance=distance, angle_deg=overrides.get("angle_deg", DEFAULT_ANGLE_DEG),
                   penetration=overrides.get("penetration", 2.0 * distance), unit=unit)

    def with_(self, **changes) -> "Tolerances":
        return replace(self, **changes)

    def for_noise(self, sigma_mm: float, sigma_deg: float) -> "Tolerances":
        """These tolerances, widened for poses observed with standard errors
        ``sigma_mm`` (each axis) and ``sigma_deg`` (the turn): the distance to
        at least ``NOISE_DISTANCE_SIGMAS`` sigma, the angle to at least
        ``NOISE_ANGLE_SIGMAS`` sigma, the penetration to twice the distance."""
        distance = max(self.distance, NOISE_DISTANCE_SIGMAS * sigma_mm / mm_per_unit(self.unit))
        return replace(self, distance=distance, angle_deg=min(MAX_ANGLE_DEG, max(self.angle_deg,
                                                                                NOISE_ANGLE_SIGMAS * sigma_deg)),
                       penetration=max(self.penetration, 2.0 * distance))
