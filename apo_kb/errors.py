"""The one exception hierarchy of apo_kb.

Every error the library raises on bad input derives from :class:`ApoError`, so a
caller (and the CLI) can catch one class. An error that concerns a place in a file
carries ``file``, ``line`` and ``column`` (1-based) and renders as
``file:line:col: message``, the form editors and CI logs link to.
"""

from __future__ import annotations

__all__ = [
    "ApoError",
    "InputError",
    "KnowledgeError",
    "FormulaError",
    "UnknownNameError",
    "ValidationFailed",
    "RecognitionError",
    "NoTaskModelError",
    "PlanningError",
    "NoFreeGraspError",
    "InterpenetrationError",
    "ApoInternalError",
]


class ApoError(Exception):
    """Root of every apo_kb error.

    Parameters
    ----------
    message : str
        What was expected and what was found.
    file : str, optional
        The file the problem is in.
    line, column : int, optional
        1-based position in ``file``.
    """

    def __init__(self, message: str, file: str | None = None,
                 line: int | None = None, column: int | None = None):
        super().__init__(message)
        self.message = message
        self.file = None if file is None else str(file)
        self.line = line
        self.column = column

    @property
    def location(self) -> str:
        """``file:line:col`` as far as it is known, or ``""``."""
        if self.file is None:
            return ""
        parts = [self.file]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def __str__(self) -> str:
        loc = self.location
        return f"{loc}: {self.message}" if loc else self.message


class InputError(ApoError, ValueError):
    """Numeric or structural input that cannot be used (NaN, zero normal, bad shape)."""


class UnknownNameError(ApoError, KeyError):
    """A name (relation, class, model, macro, property) that is not defined.

    The message quotes the name and lists the known ones.
    """

    def __str__(self) -> str:  # KeyError would add quotes around the message
        return ApoError.__str__(self)


class KnowledgeError(ApoError):
    """A knowledge-base file that is malformed or inconsistent."""


class FormulaError(KnowledgeError):
    """A slot formula that is not in the safe formula language."""


class ValidationFailed(KnowledgeError):
    """Several knowledge problems found in one run.

    Attributes
    ----------
    problems : list of ApoError
        Every problem found, in file order.
    """

    def __init__(self, problems):
        self.problems = list(problems)
        first = self.problems[0] if self.problems else None
        summary = f"{len(self.problems)} problem(s) in the knowledge base"
        if first is not None:
            summary += f"; first: {first}"
        super().__init__(summary)

    def __str__(self) -> str:
        return "\n".join(str(p) for p in self.problems)


class RecognitionError(ApoError):
    """Valid input whose step cannot be recognised or turned into a program.

    Apart from :class:`InputError` so that a caller can tell a malformed file
    (fix the file) from an observation that the knowledge does not cover (add a
    task model, a grasp, or observe again). The command line exits with status 4.
    """


class NoTaskModelError(RecognitionError):
    """No task model of the knowledge base covers the observed transition."""


class NoFreeGraspError(RecognitionError):
    """Every grasp of the manipulated object is blocked on its way in."""


class PlanningError(RecognitionError):
    """No program the robot can execute: a motion of the program cuts into an
    object, no joint angles within the limits reach a pose, or a guarded move
    meets no contact."""


class InterpenetrationError(RecognitionError):
    """Two objects of an observed world state overlap more than the penetration
    tolerance: usually an observation error in a pose."""


class ApoInternalError(ApoError, RuntimeError):
    """A broken invariant of apo_kb itself (a bug), never a problem of the input.

    The command line exits with status 3 and asks for a report.
    """
