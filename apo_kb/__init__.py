"""apo_kb: Assembly Plan from Observation, as a knowledge base and rule engine.

Watch a step of an assembly (two world states), find the moved object's contacts,
classify them into one of ten assembly relations, choose the task models that
achieve the step and expand them into a robot program::

    import apo_kb
    step = apo_kb.recognize("before.yaml", "after.yaml")
    text = apo_kb.render_text(apo_kb.step_program(step))  # one line a command

The API, by stage of the pipeline:

- relations: ``classify``, ``Classification``, ``DirectionalGroup``, ``RELATIONS``,
  ``RELATION_NAMES``, ``check_relation_name``, ``Tolerances``
- surfaces: ``curvature_class``, ``curvature_class_of``, ``Plane``, ``Cylinder``,
  ``Sphere``, ``TorusPatch``, ``build_shape``, ``matrix_from_rpy_deg``,
  ``rpy_deg_from_matrix``
- knowledge: ``load_kb``, ``validate``, ``KnowledgeBase``, ``Formula``, ``parse_formula``
- worlds: ``load_scene``, ``load_demonstration``, ``World``, ``SceneObject``,
  ``manipulated_between``, ``contacts``, ``relation``, ``Contact``, ``ContactReport``
- recognition: ``recognize``, ``recognize_sequence``, ``Step``, ``Verdict``, ``propose``
- observation: ``record``, ``observe``, ``load_recording``, ``ObservedStep``, ``locate``,
  ``Location``
- programs: ``step_program``, ``render_text``, ``commands_json``, ``program_json``, ``Command``
- errors: ``ApoError`` and its subclasses

Names are imported on first use, so ``import apo_kb`` (and a command-line
query) does not pay for numpy, sympy or jsonschema until they are needed.

>>> import apo_kb
>>> apo_kb.classify([[0, 0, 1], [1, 0, 0]]).name
'3d-c'
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

# name -> module that defines it (below apo_kb)
_EXPORTS = {
    "classify": "geometry.classifier",
    "Classification": "geometry.classifier",
    "DirectionalGroup": "geometry.grouping",
    "RELATIONS": "geometry.relations",
    "RELATION_NAMES": "geometry.relations",
    "check_relation_name": "geometry.relations",
    "Tolerances": "tolerances",
    "DEFAULT_ANGLE_DEG": "tolerances",
    "Plane": "geometry.surfaces",
    "Cylinder": "geometry.surfaces",
    "Sphere": "geometry.surfaces",
    "TorusPatch": "geometry.surfaces",
    "matrix_from_rpy_deg": "geometry.poses",
    "rpy_deg_from_matrix": "geometry.poses",
    "KnowledgeBase": "knowledge.model",
    "Formula": "knowledge.formulas",
    "parse_formula": "knowledge.formulas",
    "World": "world.scene",
    "SceneObject": "world.scene",
    "manipulated_between": "world.scene",
    "Contact": "world.contact_report",
    "ContactReport": "world.contact_report",
    "Step": "reasoning.step",
    "Verdict": "reasoning.engine",
    "Command": "robot.program",
    "commands_json": "robot.renderers",
    "program_json": "robot.renderers",
    "load_kb": "facade",
    "validate": "facade",
    "load_scene": "facade",
    "load_demonstration": "facade",
    "contacts": "facade",
    "relation": "facade",
    "recognize": "facade",
    "propose": "facade",
    "recognize_sequence": "facade",
    "step_program": "facade",
    "render_text": "facade",
    "curvature_class": "facade",
    "curvature_class_of": "facade",
    "build_shape": "facade",
    "simulate": "facade",
    "check_arm": "facade",
    "load_cell": "facade",
    "SimulatedStep": "simulation.loop",
    "record": "facade",
    "observe": "facade",
    "load_recording": "files.recording_files",
    "ObservedStep": "observation.observer",
    "locate": "locating",
    "Location": "observation.locating",
    "ApoError": "errors",
    "InputError": "errors",
    "KnowledgeError": "errors",
    "FormulaError": "errors",
    "UnknownNameError": "errors",
    "ValidationFailed": "errors",
    "RecognitionError": "errors",
    "NoTaskModelError": "errors",
    "NoFreeGraspError": "errors",
    "PlanningError": "errors",
    "InterpenetrationError": "errors",
    "ApoInternalError": "errors",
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
