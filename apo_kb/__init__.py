"""apo_kb: Assembly Plan from Observation, as a knowledge base and rule engine.

The public API is re-exported here by name and imported on first use, so that
``import apo_kb`` (and a CLI query) does not pay for numpy, sympy or jsonschema
until they are needed.

>>> import apo_kb
>>> apo_kb.classify([[0, 0, 1], [1, 0, 0]]).name
'3d-c'
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# name -> module that defines it
_EXPORTS = {
    "classify": "classifier",
    "Classification": "classifier",
    "DirectionalGroup": "classifier",
    "DEFAULT_TOLERANCE_DEG": "classifier",
    "RELATIONS": "relations",
    "RELATION_NAMES": "relations",
    "check_relation_name": "relations",
    "curvature_class": "surfaces",
    "curvature_class_of": "surfaces",
    "Plane": "surfaces",
    "Cylinder": "surfaces",
    "Sphere": "surfaces",
    "TorusPatch": "surfaces",
    "load_kb": "kb.loader",
    "KnowledgeBase": "kb.model",
    "validate": "kb.checks",
    "Formula": "kb.formulas",
    "parse_formula": "kb.formulas",
    "load_scene": "scene",
    "World": "scene",
    "manipulated_between": "scene",
    "load_demonstration": "scene",
    "contacts": "contacts",
    "relation": "contacts",
    "build_shape": "shapes",
    "recognize": "recognize",
    "recognize_sequence": "recognize",
    "Step": "recognize",
    "step_program": "program",
    "render_text": "program",
    "render_json": "program",
    "ApoError": "errors",
    "InputError": "errors",
    "KnowledgeError": "errors",
    "FormulaError": "errors",
    "UnknownNameError": "errors",
    "ValidationFailed": "errors",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str):
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'apo_kb' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f"apo_kb.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
