"""The knowledge base as Python objects: task models, macros, surface rules.

Objects are built from schema-valid documents by :mod:`apo_kb.knowledge.build`; each
remembers the file and line it came from (``where``) so later checks and the
engine's explanations can point at the YAML.
"""

from __future__ import annotations

import difflib
import functools
from dataclasses import dataclass, field

from ..errors import UnknownNameError
from .tree import ProcedureTree

__all__ = [
    "Where", "Slot", "TaskModel", "Primitive", "Macro", "Recovery", "CurvatureClass",
    "CurvatureRules", "Fit", "nominal_module", "nominal_thread", "MatingEntry", "MatingTable", "MechanicalProperty",
    "SkeletonSection", "TEXT_FIELDS", "Gripper", "StepSkeleton", "Vocabulary", "KnowledgeBase",
    "condition_key",
]


@dataclass(frozen=True)
class Where:
    """A place in a knowledge file (1-based line and column)."""

    file: str
    line: int | None = None
    column: int | None = None

    def __str__(self) -> str:
        parts = [self.file] + [str(x) for x in (self.line, self.column) if x is not None]
        return ":".join(parts)


@dataclass
class Slot:
    """One motion parameter of a task model.

    Attributes
    ----------
    symbol : str
        Short symbol used in formulas and macros (``NP``).
    name : str
        Readable name (``object-position``).
    type : str
        ``scalar``, ``vector`` or ``rotation``.
    meaning : str
        What it holds.
    observe : str or None
        The observable that fills it, for observed slots.
    formula : str or None
        The formula text, for computed slots.
    """

    symbol: str
    name: str
    type: str
    meaning: str
    observe: str | None = None
    formula: str | None = None
    where: Where | None = None
    formula_where: Where | None = None

    def to_dict(self) -> dict:
        d = {"symbol": self.symbol, "name": self.name, "type": self.type, "meaning": self.meaning}
        if self.observe is not None:
            d["observe"] = self.observe
        if self.formula is not None:
            d["formula"] = self.formula
        return d


def condition_key(conditions) -> tuple:
    """Invocation conditions (a list of dicts) in a comparable, order-free form."""
    return tuple(sorted(tuple(sorted((k, str(v)) for k, v in c.items())) for c in conditions))


@dataclass
class TaskModel:
    """A relation transition, the motion macro that causes it, and its slots."""

    id: str
    from_: str
    to: str
    family: str
    macro: str
    slots: list[Slot]
    priority: int = 0
    description: str = ""
    conditions: list[dict] = field(default_factory=list)
    where: Where | None = None

    @property
    def in_tree(self) -> bool:
        """Whether the model is an arc of the procedure tree (not a global or a
        revolute model: a turn in place changes no relation of translation)."""
        return self.family not in ("global", "revolute")

    def __repr__(self) -> str:
        return (f"TaskModel({self.id!r}: {self.from_} -> {self.to}, {self.family}, macro {self.macro!r}, "
                f"{len(self.slots)} slots, {len(self.conditions)} conditions)")

    def slot(self, symbol: str) -> Slot:
        for s in self.slots:
            if s.symbol == symbol:
                return s
        raise UnknownNameError(f"task model {self.id!r} has no slot {symbol!r}; "
                               f"slots: {', '.join(s.symbol for s in self.slots)}")

    def condition_key(self) -> tuple:
        """The invocation conditions in a comparable, order-free form."""
        return condition_key(self.conditions)

    def to_dict(self) -> dict:
        return {
            "id": self.id, "from": self.from_, "to": self.to, "family": self.family,
            "macro": self.macro, "priority": self.priority, "description": self.description,
            "conditions": self.conditions, "slots": [s.to_dict() for s in self.slots],
            "source": str(self.where) if self.where else None,
        }


#: The fields of a command for its text form, beside its primitive's arguments
#: (see docs/programs.md): the tool centre point's position, rpy and quaternion,
#: the object's position and rpy, and the fields some commands add. ``hand``,
#: ``orientation`` and ``yaw`` are the first version's names of ``tcp``,
#: ``object_rpy`` and its yaw.
TEXT_FIELDS = ("tcp", "tcp_rpy", "tcp_quaternion", "object", "object_rpy", "direction", "distance", "centre",
               "stop_force_n", "max_travel", "force_n", "opening", "axis_point", "angle_deg", "handedness", "torque_nm",
               "hand", "orientation", "yaw", "search_radius", "search_pitch")


@dataclass
class Primitive:
    """A primitive robot command: id, typed arguments and its text form.

    ``text`` is the command's line in the Figure-10 style program, a template
    whose ``{field}`` places are filled from the command (see
    ``docs/knowledge-base.md``); None writes ``ID (hand, yaw)``. ``fails``
    says when the command fails (empty: it does not); a skeleton section's
    recovery applies to the commands that can.
    """

    id: str
    arguments: list[dict]
    description: str = ""
    text: str | None = None
    where: Where | None = None
    fails: str = ""


@dataclass(frozen=True)
class SkeletonSection:
    """One section of a step's program.

    Attributes
    ----------
    id : str
        The section's name in the program (``grasp``); ``arcs`` stands for the
        recognised task models' macros, in order.
    model, macro : str or None
        A task model whose macro and slots the section uses, or a macro whose
        parameters ``bind`` fills.
    bind : dict
        Parameter symbol -> observable id.
    frame : str
        ``object`` (positions are of the object's origin) or ``hand`` (of the
        tool centre point).
    in_place : bool
        Whether the section is part of a step done in place (a turn on a shaft).
    recovery : Recovery or None
        What to do when one of its commands fails, where its macro step names
        none (``on_failure``).
    """

    id: str
    model: str | None = None
    macro: str | None = None
    bind: tuple = ()
    frame: str = "object"
    where: Where | None = None
    in_place: bool = True
    recovery: object = None

    @property
    def is_arcs(self) -> bool:
        return self.model is None and self.macro is None


@dataclass(frozen=True)
class StepSkeleton:
    """The sections every step's program is made of, in order."""

    sections: tuple[SkeletonSection, ...]
    where: Where | None = None


@dataclass(frozen=True)
class Gripper:
    """A parallel two-finger gripper (lengths in mm, forces in newtons).

    The tool centre point (TCP) lies between the fingertips; its z axis points
    from the palm toward the fingertips, its x axis along the closing direction.
    Fingers are boxes ``finger_thickness`` (along x) by ``finger_width`` by
    ``finger_length`` (along z), their tips ``tip_depth`` past the TCP; the palm
    is a box behind them.
    """

    id: str = "franka-hand"
    finger_thickness: float = 8.0
    finger_width: float = 16.0
    finger_length: float = 45.0
    tip_depth: float = 0.0
    palm: tuple = (90.0, 30.0, 25.0)
    stroke: float = 80.0
    default_opening: float = 40.0
    tcp_offset: float = 103.4
    closing_force: float = 70.0
    contact_force: float = 10.0
    wrist_turn_deg: float = 170.0
    description: str = ""
    where: Where | None = None

    def to_dict(self) -> dict:
        return {"id": self.id, "stroke_mm": self.stroke, "tcp_offset_mm": self.tcp_offset,
                "closing_force_n": self.closing_force, "contact_force_n": self.contact_force,
                "wrist_turn_deg": self.wrist_turn_deg}


@dataclass(frozen=True)
class Vocabulary:
    """What the YAML may name that the code implements: observables (id ->
    value type) and condition tests (id -> parameter names), and the tests
    that speak of one contact and so may bind a contact variable. The loader
    checks the knowledge against it; :func:`apo_kb.reasoning.vocabulary` builds
    it from the registries."""

    observables: dict
    conditions: dict
    joinable: frozenset = frozenset()


@dataclass
class Recovery:
    """What the robot does when a macro step's command fails: ``steps``
    (primitive commands with formula arguments, as a macro's), then the command
    again, at most ``attempts`` times."""

    attempts: int
    steps: list[dict]
    step_where: list[dict] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"attempts": self.attempts, "steps": self.steps}


@dataclass
class Macro:
    """A motion macro: primitive commands with formula arguments; ``recovery``
    maps a step's index to its :class:`Recovery`."""

    id: str
    parameters: list[str]
    steps: list[dict]
    description: str = ""
    where: Where | None = None
    step_where: list[dict] = field(default_factory=list)
    recovery: dict = field(default_factory=dict)

    def every_step(self):
        """``(label, step, where)`` of each step and each recovery's step, in
        order: what the checks read."""
        for j, step in enumerate(self.steps):
            yield f"step {j + 1}", step, self.step_where[j] if j < len(self.step_where) else {}
            rec = self.recovery.get(j)
            for i, r in enumerate(rec.steps if rec else ()):
                yield (f"step {j + 1}'s recovery step {i + 1}", r,
                       rec.step_where[i] if i < len(rec.step_where) else {})

    def to_dict(self) -> dict:
        steps = [dict(s, on_failure=self.recovery[j].to_dict()) if j in self.recovery else s
                 for j, s in enumerate(self.steps)]
        return {"id": self.id, "description": self.description, "parameters": self.parameters, "steps": steps}


@dataclass
class CurvatureClass:
    id: str
    name: str
    gaussian: str
    mean: str
    example: str = ""


@dataclass
class CurvatureRules:
    """Curvature classes and the tolerances at which a curvature is zero."""

    zero_gaussian: float
    zero_mean: float
    classes: dict[str, CurvatureClass]
    where: Where | None = None


@dataclass
class MatingEntry:
    """What one (manipulated, environment) class pair can form."""

    manipulated: str
    environment: str
    contact: str
    relations: tuple[str, ...] = ()
    equal_curvature: bool = False
    otherwise: str = "plain"
    note: str = ""
    where: Where | None = None


@dataclass
class MatingTable:
    """The mating table (``surface_rules/mating_table.yaml``): its entries by
    (manipulated, environment) class, and the fit by which two curved
    surfaces count as of equal curvature."""

    entries: dict[tuple[str, str], MatingEntry]
    where: Where | None = None
    fit: "Fit | None" = None

    def entry(self, manipulated: str, environment: str) -> MatingEntry:
        try:
            return self.entries[(manipulated, environment)]
        except KeyError:
            raise UnknownNameError(f"no mating-table entry for {manipulated}-{environment}") from None


@dataclass(frozen=True)
class Fit:
    """When a convex and a concave surface are of one radius: the concave
    one's radius exceeds the convex one's by at most ``radial_clearance`` (mm:
    a shaft in a clearance bore), and they differ by at most
    ``relative_tolerance`` of the larger either way."""

    radial_clearance: float = 0.0
    relative_tolerance: float = 0.02
    fits: tuple[str, ...] = ()

    def mates(self, convex_radius: float, concave_radius: float, mm_per_unit: float = 1.0) -> bool:
        """Whether a convex surface of ``convex_radius`` mates a concave one of
        ``concave_radius`` (both in the scene's unit)."""
        gap = concave_radius - convex_radius
        if abs(gap) <= self.relative_tolerance * max(convex_radius, concave_radius):
            return True
        return 0.0 <= gap <= self.radial_clearance / mm_per_unit


def nominal_module(measured: float, standard, mm: float = 1.0) -> float:
    """The standard module (``standard``: mm) nearest ``measured`` when within
    2 percent of it, else the measured module; lengths in the scene's unit."""
    near = [m / mm for m in standard if abs(m / mm - measured) <= 0.02 * m / mm]
    return min(near, key=lambda m: abs(m - measured)) if near else measured


def nominal_thread(measured_diameter: float, pitch: float, standard, mm: float = 1.0) -> float:
    """The nominal diameter of the standard thread (``standard``: (diameter,
    pitch) pairs in mm) of ``pitch`` (within 1 percent) nearest
    ``measured_diameter`` when within 6 percent of it, else the measured
    diameter; lengths in the scene's unit, ``mm`` millimetres to one."""
    best = None
    for d, p in standard:
        d, p = d / mm, p / mm
        if abs(p - pitch) <= 0.01 * p and abs(d - measured_diameter) <= 0.06 * d:
            if best is None or abs(d - measured_diameter) < abs(best - measured_diameter):
                best = d
    return measured_diameter if best is None else best


@dataclass
class MechanicalProperty:
    """A mechanical property a surface can carry (``surface_rules/mechanical_properties.yaml``).

    ``measured`` says how a surface's measured geometry gives it (``from``,
    ``when``, ``parameters``), or is None.
    """

    id: str
    surface_classes: tuple[str, ...]
    parameters: dict[str, dict]
    description: str = ""
    where: Where | None = None
    measured: dict | None = None

    def from_measurement(self, kind: str, values: dict) -> dict | None:
        """The parameters that the measurement ``kind`` with ``values`` gives
        (for a thread: pitch, diameter, ...), or None when this property is
        not measured so or its ``when`` does not hold."""
        m = self.measured
        if not m or m["from"] != kind or any(values.get(k) != v for k, v in m.get("when", {}).items()):
            return None
        return {name: values[src] for name, src in m["parameters"].items() if values.get(src) is not None}


@dataclass(eq=False)
class KnowledgeBase:
    """Everything the engine knows, loaded from YAML.

    Attributes
    ----------
    models : dict
        Task models by id.
    macros, primitives : dict
        Motion macros and primitive commands by id.
    curvature : CurvatureRules
    mating : MatingTable
    rotational : RotationalTaxonomy or None
        The named rotational relations (:mod:`apo_kb.knowledge.rotational`).
    properties, mates : dict
        Mechanical properties and mating rules by id.
    standard_threads : tuple of (float, float)
        (nominal diameter, pitch) in mm of the standard threads
        (``standard_threads`` of the mechanical properties).
    standard_modules : tuple of float
        Standard gear modules in mm (``standard_modules``).
    sources : list of str
        The files it was loaded from.
    """

    models: dict[str, TaskModel] = field(default_factory=dict)
    macros: dict[str, Macro] = field(default_factory=dict)
    primitives: dict[str, Primitive] = field(default_factory=dict)
    curvature: CurvatureRules | None = None
    mating: MatingTable | None = None
    rotational: object = None
    properties: dict[str, MechanicalProperty] = field(default_factory=dict)
    mates: dict[str, "Mate"] = field(default_factory=dict)
    #: Standard threads, (nominal diameter, pitch) mm, that measured threads are named by.
    standard_threads: tuple = ()
    standard_modules: tuple = ()
    skeleton: StepSkeleton | None = None
    grippers: dict[str, Gripper] = field(default_factory=dict)
    sources: list[str] = field(default_factory=list)
    shipped_files: set = field(default_factory=set, repr=False)
    partial: bool = False  # some files failed their schema; cross-checks are lenient

    def __repr__(self) -> str:
        return (f"KnowledgeBase({len(self.models)} task models, {len(self.macros)} macros, "
                f"{len(self.primitives)} primitives, {len(self.sources)} files)")

    def model(self, model_id: str) -> TaskModel:
        """The task model ``model_id``; an unknown id is an error that quotes it."""
        try:
            return self.models[model_id]
        except KeyError:
            hint = difflib.get_close_matches(model_id, list(self.models), n=3)
            extra = f"; did you mean {', '.join(map(repr, hint))}?" if hint else ""
            raise UnknownNameError(f"unknown task model {model_id!r}{extra} "
                                   f"(known: {', '.join(sorted(self.models))})") from None

    def gripper(self, gripper_id: str | None = None) -> Gripper:
        """The gripper ``gripper_id`` (default: ``franka-hand``, else the only one)."""
        if gripper_id is None:
            if "franka-hand" in self.grippers or not self.grippers:
                gripper_id = "franka-hand"
            elif len(self.grippers) == 1:
                gripper_id = next(iter(self.grippers))
        try:
            return self.grippers[gripper_id] if self.grippers else Gripper()
        except KeyError:
            raise UnknownNameError(f"unknown gripper {gripper_id!r}; known: "
                                   f"{', '.join(sorted(self.grippers))}") from None

    def macro(self, macro_id: str) -> Macro:
        try:
            return self.macros[macro_id]
        except KeyError:
            raise UnknownNameError(f"unknown macro {macro_id!r}; known: "
                                   f"{', '.join(sorted(self.macros))}") from None

    @functools.cached_property
    def tree(self) -> ProcedureTree:
        """The procedure tree built from the models (see :mod:`apo_kb.knowledge.tree`)."""
        return ProcedureTree.from_models(self.models.values())
