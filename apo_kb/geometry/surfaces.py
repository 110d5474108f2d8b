"""Curvature classes of surfaces and the analytic (global-level) surfaces.

A surface patch's class (PL, PC, NC, PE, NE, HY) follows from the signs of its
Gaussian curvature ``K = k1 * k2`` and mean curvature ``M = (k1 + k2) / 2``, with
principal curvatures positive where the surface bends away from its outward
normal (000, section 3.2). The classes and the tolerance below which a curvature
counts as zero are data (``surface_rules/curvature_classes.yaml``).

The analytic surfaces hold the global level of the papers' two-level
representation: a plane, a cylinder (radius; convex like a bar's side or concave
like a hole's wall), a sphere (convex ball or concave socket) and a torus patch
(the outer or inner side of a ring or of a groove).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError

__all__ = ["curvature_class", "curvature_class_of", "Plane", "Cylinder", "Sphere", "TorusPatch"]


def _sign(value: float, zero: float) -> str:
    if abs(value) <= zero:
        return "zero"
    return "positive" if value > 0 else "negative"


def curvature_class(gaussian: float, mean: float, rules) -> str:
    """The curvature class of a patch with Gaussian curvature ``K`` and mean ``M``.

    Parameters
    ----------
    gaussian : float
        K, in 1/length^2.
    mean : float
        M, in 1/length; positive where the surface is convex.
    rules : CurvatureRules
        The classes and the zero tolerances (a knowledge base's ``curvature``).

    Returns
    -------
    str
        A class id such as ``PC``.

    Raises
    ------
    InputError
        For non-finite values, or ``K > M**2`` beyond the tolerance (no real
        surface has it: the principal curvatures would be complex).

    Examples
    --------
    >>> import apo_kb
    >>> rules = apo_kb.load_kb().curvature
    >>> curvature_class(0.0, 0.05, rules)
    'PC'
    >>> curvature_class(-0.01, 0.0, rules)
    'HY'
    """
    try:
        k, m = float(gaussian), float(mean)
    except (TypeError, ValueError):
        raise InputError(f"curvatures must be numbers; found K={gaussian!r}, M={mean!r}") from None
    if not (math.isfinite(k) and math.isfinite(m)):
        raise InputError(f"curvatures must be finite; found K={k}, M={m}")
    if rules is None:
        raise InputError("expected curvature rules (a knowledge base's curvature classes); found none")
    if k - m * m > rules.zero_gaussian + 2 * abs(m) * rules.zero_mean:
        raise InputError(f"no real surface has K={k:g} > M^2={m * m:g}: the principal "
                         "curvatures would be complex")
    sk, sm = _sign(k, rules.zero_gaussian), _sign(m, rules.zero_mean)
    for c in rules.classes.values():
        if c.gaussian in (sk, "any") and c.mean in (sm, "any"):
            return c.id
    raise InputError(f"no curvature class has K {sk} and M {sm} (K={k:g}, M={m:g}); "
                     "the curvature-class file does not cover this case")


@dataclass(frozen=True)
class Plane:
    """A plane: ``normal . x = offset``; outward normal (3,)."""

    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    offset: float = 0.0

    def principal_curvatures(self) -> tuple[float, float]:
        return (0.0, 0.0)


@dataclass(frozen=True)
class Cylinder:
    """A circular cylinder of ``radius``; ``convex`` for a bar's side, not for a hole's wall."""

    radius: float
    convex: bool = True
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        _check_radius(self.radius, "cylinder radius")

    def principal_curvatures(self) -> tuple[float, float]:
        k = 1.0 / self.radius
        return (k, 0.0) if self.convex else (-k, 0.0)


@dataclass(frozen=True)
class Sphere:
    """A sphere of ``radius``; ``convex`` for a ball, not for a socket."""

    radius: float
    convex: bool = True
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        _check_radius(self.radius, "sphere radius")

    def principal_curvatures(self) -> tuple[float, float]:
        k = 1.0 / self.radius
        return (k, k) if self.convex else (-k, -k)


@dataclass(frozen=True)
class TorusPatch:
    """A patch of a torus with tube centre-line radius ``major`` and tube radius ``minor``.

    Parameters
    ----------
    major, minor : float
        ``major > minor > 0`` (a ring torus).
    side : {'outer', 'inner'}
        The outer equator (farthest from the axis) or the inner one (the hole).
    convex : bool
        True for a solid ring (a donut, an O-ring); False for the torus cut out of
        a solid (a pulley's groove), whose curvatures change sign.
    """

    major: float
    minor: float
    side: str = "outer"
    convex: bool = True

    def __post_init__(self):
        _check_radius(self.major, "torus major radius")
        _check_radius(self.minor, "torus minor radius")
        if not self.major > self.minor:
            raise InputError(f"torus needs major > minor; found major={self.major}, minor={self.minor}")
        if self.side not in ("outer", "inner"):
            raise InputError(f"torus side must be 'outer' or 'inner'; found {self.side!r}")

    def principal_curvatures(self) -> tuple[float, float]:
        # Around the tube: 1/minor. Along the ring at angle v from the outer
        # equator: cos(v) / (major + minor cos v); v = 0 outer, v = pi inner.
        k1 = 1.0 / self.minor
        k2 = 1.0 / (self.major + self.minor) if self.side == "outer" else -1.0 / (self.major - self.minor)
        return (k1, k2) if self.convex else (-k1, -k2)


def _check_radius(r, what):
    try:
        ok = float(r) > 0 and math.isfinite(float(r))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise InputError(f"{what} must be a positive number; found {r!r}")


def curvature_class_of(surface, rules) -> str:
    """The curvature class of an analytic surface (Plane, Cylinder, Sphere, TorusPatch).

    Examples
    --------
    >>> import apo_kb
    >>> rules = apo_kb.load_kb().curvature
    >>> curvature_class_of(Cylinder(radius=5, convex=False), rules)
    'NC'
    >>> curvature_class_of(TorusPatch(major=30, minor=5, side="inner"), rules)
    'HY'
    """
    try:
        k1, k2 = surface.principal_curvatures()
    except AttributeError:
        raise InputError(f"expected an analytic surface (Plane, Cylinder, Sphere, TorusPatch); "
                         f"found {type(surface).__name__}") from None
    return curvature_class(k1 * k2, (k1 + k2) / 2.0, rules)
