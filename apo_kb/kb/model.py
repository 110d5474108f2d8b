"""The knowledge base as Python objects: task models, macros, surface rules.

Objects are built from schema-valid documents by :mod:`apo_kb.kb.loader`; each
remembers the file and line it came from (``where``) so later checks and the
engine's explanations can point at the YAML.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import UnknownNameError

__all__ = [
    "Where", "Slot", "TaskModel", "Primitive", "Macro", "CurvatureClass",
    "CurvatureRules", "MatingEntry", "MatingTable", "MechanicalProperty", "Mate",
    "KnowledgeBase",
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
        """Whether the model is an arc of the procedure tree (not a global model)."""
        return self.family != "global"

    def slot(self, symbol: str) -> Slot:
        for s in self.slots:
            if s.symbol == symbol:
                return s
        raise UnknownNameError(f"task model {self.id!r} has no slot {symbol!r}; "
                               f"slots: {', '.join(s.symbol for s in self.slots)}")

    def condition_key(self) -> tuple:
        """The invocation conditions in a comparable, order-free form."""
        return tuple(sorted(tuple(sorted((k, str(v)) for k, v in c.items())) for c in self.conditions))

    def to_dict(self) -> dict:
        return {
            "id": self.id, "from": self.from_, "to": self.to, "family": self.family,
            "macro": self.macro, "priority": self.priority, "description": self.description,
            "conditions": self.conditions, "slots": [s.to_dict() for s in self.slots],
            "source": str(self.where) if self.where else None,
        }


@dataclass
class Primitive:
    """A primitive robot command: id and typed arguments."""

    id: str
    arguments: list[dict]
    description: str = ""
    where: Where | None = None


@dataclass
class Macro:
    """A motion macro: primitive commands with formula arguments."""

    id: str
    parameters: list[str]
    steps: list[dict]
    description: str = ""
    where: Where | None = None
    step_where: list[dict] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"id": self.id, "description": self.description,
                "parameters": self.parameters, "steps": self.steps}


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
    entries: dict[tuple[str, str], MatingEntry]
    where: Where | None = None

    def entry(self, manipulated: str, environment: str) -> MatingEntry:
        try:
            return self.entries[(manipulated, environment)]
        except KeyError:
            raise UnknownNameError(f"no mating-table entry for {manipulated}-{environment}") from None


@dataclass
class MechanicalProperty:
    id: str
    surface_classes: tuple[str, ...]
    parameters: dict[str, dict]
    description: str = ""
    where: Where | None = None


@dataclass
class Mate:
    id: str
    between: tuple[str, str]
    equal: list[dict]
    description: str = ""
    where: Where | None = None


@dataclass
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
    properties, mates : dict
        Mechanical properties and mating rules by id.
    sources : list of str
        The files it was loaded from.
    """

    models: dict[str, TaskModel] = field(default_factory=dict)
    macros: dict[str, Macro] = field(default_factory=dict)
    primitives: dict[str, Primitive] = field(default_factory=dict)
    curvature: CurvatureRules | None = None
    mating: MatingTable | None = None
    properties: dict[str, MechanicalProperty] = field(default_factory=dict)
    mates: dict[str, Mate] = field(default_factory=dict)
    sources: list[str] = field(default_factory=list)
    shipped_files: set = field(default_factory=set, repr=False)
    partial: bool = False  # some files failed their schema; cross-checks are lenient
    _tree: object = field(default=None, repr=False)

    def model(self, model_id: str) -> TaskModel:
        """The task model ``model_id``; an unknown id is an error that quotes it."""
        try:
            return self.models[model_id]
        except KeyError:
            import difflib

            hint = difflib.get_close_matches(model_id, list(self.models), n=3)
            extra = f"; did you mean {', '.join(map(repr, hint))}?" if hint else ""
            raise UnknownNameError(f"unknown task model {model_id!r}{extra} "
                                   f"(known: {', '.join(sorted(self.models))})") from None

    def macro(self, macro_id: str) -> Macro:
        try:
            return self.macros[macro_id]
        except KeyError:
            raise UnknownNameError(f"unknown macro {macro_id!r}; known: "
                                   f"{', '.join(sorted(self.macros))}") from None

    @property
    def tree(self):
        """The procedure tree built from the models (see :mod:`apo_kb.kb.tree`)."""
        if self._tree is None:
            from .tree import ProcedureTree

            self._tree = ProcedureTree.from_models(self.models.values())
        return self._tree
