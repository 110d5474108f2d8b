"""JSON Schema validation of knowledge files, with located, readable messages.

The schemas (JSON Schema 2020-12) live in ``apo_kb/kb/schemas/``, one per kind of
file, and are part of the documentation: every field has a description.
jsonschema is imported here only, so a cached CLI query never pays for it.
"""

from __future__ import annotations

import difflib
import functools
import json
import math
from importlib import resources

from ..errors import KnowledgeError
from ..knowledge.yaml_source import Document

__all__ = ["KINDS", "CONTROL_CODES", "escaped", "load_schema", "schema_errors", "definition_errors"]

#: Every kind of knowledge file, by the value of its top-level ``kind`` key.
KINDS = ("task_models", "macros", "curvature_classes", "mating_table", "mechanical_properties",
         "step_skeleton", "gripper", "rotational_relations")


@functools.cache
def load_schema(kind: str) -> dict:
    """The JSON Schema of one kind of file."""
    text = resources.files("apo_kb.files.schemas").joinpath(f"{kind}.schema.json").read_text("utf-8")
    schema = json.loads(text)
    if kind == "demonstration":  # a change of state writes objects and poses as scene files do: one definition
        scene = load_schema("scene")
        schema["$defs"] = {**scene["$defs"], "hand": scene["properties"]["hand"]}
    return schema


@functools.cache
def _validator(kind: str):
    # The schemas themselves are checked against the metaschema by the tests;
    # doing it here would double the cost of an uncached load.
    return _strict_validator()(load_schema(kind))


def _pattern(validator, pattern, instance, schema):
    """JSON Schema's ``pattern``, with ``$`` the end of the text as in ECMA-262:
    Python's ``$`` also matches before a final newline, so an id ``"bolt\\n"``
    would pass ``^[a-z]+$`` and split the lines of a program."""
    import re

    import jsonschema

    if not isinstance(instance, str):
        return
    if pattern.endswith("$") and not pattern.endswith("\\$"):
        pattern = pattern[:-1] + r"\Z"
    if not re.search(pattern, instance):
        yield jsonschema.ValidationError(f"{instance!r} does not match {pattern!r}")


def schema_errors(doc: Document, kinds=KINDS) -> list[KnowledgeError]:
    """Check a document against the schema of its ``kind`` (one of ``kinds``);
    every problem, located."""
    data = doc.data
    if not isinstance(data, dict):
        found = "an empty file" if data is None else f"a {type(data).__name__}"
        return [doc.error(f"expected a mapping with a 'kind' key (one of {', '.join(kinds)}); "
                          f"found {found}")]
    kind = data.get("kind")
    if kind not in kinds:
        if "kind" not in data:
            return [doc.error(f"expected a top-level 'kind' key (one of {', '.join(kinds)}); "
                              "found none")]
        return [doc.error(f"expected kind to be one of {', '.join(kinds)}; found {kind!r}",
                          ("kind",))]
    # JSON Schema's bounds pass NaN (every comparison with it is false), and an
    # infinite count, force or time step is no input: none of a file's numbers may be
    # A name reaches terminals, tables and program lines: an escape sequence
    # in it could write a terminal's clipboard, a line break forge a row.
    scalars = list(_scalars(data))
    errors = [doc.error(f"expected a finite number at {_what(path)}; found {value!r}", path)
              for path, value, _ in scalars if _is_non_finite(value)]
    errors += [doc.error(f"expected {'text' if free else 'a name or value on one line'} without control "
                         f"characters at {_what(path)}; found {escaped(value)}", path)
               for path, value, free in scalars if _has_control(value, free)]
    seen = set()
    for err in sorted(_validator(kind).iter_errors(data), key=lambda e: list(map(str, e.absolute_path))):
        where = _what(tuple(err.absolute_path))
        for e in _explain(err, doc):
            # A list reused through a YAML alias fails once per use, at one place.
            key = (e.line, e.column, e.message.replace(where, ""))
            if key not in seen:
                seen.add(key)
                errors.append(e)
    errors.sort(key=lambda e: (e.line or 0, e.column or 0))
    return errors


def definition_errors(data, kind: str, definition: str, where: str = "") -> list[KnowledgeError]:
    """Check plain data (a shape given to the library, not read from a file)
    against one definition of a kind's schema (``scene``, ``shape``): the same
    rules a file's would meet, unlocated; ``where`` names it in messages."""
    doc = Document(path=where or definition, data={"kind": kind, definition: data})
    schema = load_schema(kind)
    wrapped = {"$defs": schema["$defs"], "type": "object",
               "properties": {"kind": {"const": kind}, definition: {"$ref": f"#/$defs/{definition}"}}}
    errors = [doc.error(f"expected a finite number at {_what(path)}; found {value!r}", path)
              for path, value, _ in _scalars(data, (definition,)) if _is_non_finite(value)]
    for err in _strict_validator()(wrapped).iter_errors(doc.data):
        errors.extend(_explain(err, doc))
    return errors


@functools.cache
def _strict_validator():
    import jsonschema  # heavy: a query on the cached knowledge must not pay for it

    return jsonschema.validators.extend(jsonschema.Draft202012Validator, {"pattern": _pattern})


#: Fields of free text, which may hold line breaks and tabs (YAML block scalars).
FREE_TEXT = frozenset({"description", "note", "example", "meaning", "notes"})

#: Code points no text of a file may hold: C0 controls but tab and line feed,
#: DEL, C1 controls, and the bidirectional overrides that reorder a line
#: (the command line's output shows the same ones as escapes).
CONTROL_CODES = (*range(0, 9), *range(11, 32), *range(127, 160), *range(0x202A, 0x202F), *range(0x2066, 0x206A))
_CONTROL_TABLE = {c: None for c in CONTROL_CODES}


def escaped(text) -> str:
    """``text`` for a terminal, on one line: control characters shown as Python
    escapes (``\\x1b``, ``\\n``), the rest as it is."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c == " " else repr(c)[1:-1] for c in text)


def _scalars(data, path=(), depth=0, free=False):
    """(path, value, free) of every scalar and mapping key of a parsed document,
    ``free`` under a free-text field; a key is never free text."""
    if depth < 64 and isinstance(data, dict):
        for k, v in data.items():
            yield path + (k,), k, False
            yield from _scalars(v, path + (k,), depth + 1, free or k in FREE_TEXT)
    elif depth < 64 and isinstance(data, list):
        for i, v in enumerate(data):
            yield from _scalars(v, path + (i,), depth + 1, free)
    elif not isinstance(data, (dict, list)):
        yield path, data, free


def _is_non_finite(value) -> bool:
    return isinstance(value, float) and not math.isfinite(value)


def _has_control(value, free: bool) -> bool:
    """A string holding a control character (a line break or a tab, but in free text)."""
    return isinstance(value, str) and (value.translate(_CONTROL_TABLE) != value
                                       or (not free and ("\n" in value or "\t" in value)))


def _describe(value) -> str:
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "nothing (null)"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    return repr(value)


_TYPE_NAMES = {"string": "text", "number": "a number", "integer": "a whole number",
               "object": "a mapping", "array": "a list", "boolean": "true or false",
               "null": "null"}


def _what(path) -> str:
    """'models[3].slots[1]' style name of a place."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "the file"


def _exclusive_keys(alternatives) -> list[str] | None:
    """The fields of a oneOf whose alternatives each only require one field."""
    keys = []
    for alt in alternatives:
        if not (isinstance(alt, dict) and set(alt) - {"description"} == {"required"} and len(alt["required"]) == 1):
            return None
        keys.append(alt["required"][0])
    return keys


def _explain(err, doc: Document) -> list[KnowledgeError]:
    path = tuple(err.absolute_path)
    v = err.validator
    inst = err.instance
    where = _what(path)
    if v == "additionalProperties" and isinstance(inst, dict):
        allowed = sorted(err.schema.get("properties", {}))
        extra = [k for k in inst if k not in err.schema.get("properties", {})]
        out = []
        for k in extra:
            hint = difflib.get_close_matches(str(k), allowed, n=1)
            msg = f"unknown field {k!r} in {where}; expected one of: {', '.join(allowed)}"
            if hint:
                msg += f" (did you mean {hint[0]!r}?)"
            out.append(doc.error(msg, path + (k,), key=True))
        return out
    if v == "required":
        missing = [k for k in err.validator_value if k not in inst]
        return [doc.error(f"missing required field {k!r} in {where}", path) for k in missing]
    if v == "enum":
        return [doc.error(f"expected {where} to be one of {', '.join(map(str, err.validator_value))}; "
                          f"found {_describe(inst)}", path)]
    if v == "const":
        return [doc.error(f"expected {where} to be {err.validator_value!r}; found {_describe(inst)}", path)]
    if v == "type":
        want = err.validator_value
        want = [want] if isinstance(want, str) else want
        names = " or ".join(_TYPE_NAMES.get(w, w) for w in want)
        return [doc.error(f"expected {where} to be {names}; found {_describe(inst)}", path)]
    if v == "pattern":
        desc = err.schema.get("description", f"text matching {err.validator_value}")
        return [doc.error(f"expected {where} to be {desc[0].lower() + desc[1:]}; found {_describe(inst)}", path)]
    keys = _exclusive_keys(err.validator_value) if v == "oneOf" else None
    if keys and isinstance(inst, dict):  # one field of several, as a oneOf of required fields
        present = [k for k in keys if k in inst]
        found = "neither" if not present else "both" if len(keys) == 2 else " and ".join(map(repr, present))
        return [doc.error(f"expected {where} to have exactly one of {' or '.join(map(repr, keys))}; "
                          f"found {found}", path)]
    if v == "minProperties":
        return [doc.error(f"expected {where} to have at least {err.validator_value} field(s); found "
                          f"{len(inst) if isinstance(inst, dict) else '?'}", path)]
    if v in ("minItems", "maxItems"):
        n = len(inst) if isinstance(inst, list) else "?"
        bound = "at least" if v == "minItems" else "at most"
        return [doc.error(f"expected {where} to have {bound} {err.validator_value} item(s); found {n}", path)]
    if v in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        rel = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<"}[v]
        return [doc.error(f"expected {where} {rel} {err.validator_value}; found {_describe(inst)}", path)]
    if v == "uniqueItems" and isinstance(inst, list):
        seen, again = [], []
        for x in inst:
            (again if x in seen else seen).append(x)
        return [doc.error(f"expected each item of {where} once; found {_describe(again[0])} again", path)]
    if v == "maxLength":
        return [doc.error(f"expected {where} of at most {err.validator_value} characters; "
                          f"found {len(inst)}", path)]
    return [doc.error(f"{where}: {err.message}", path)]
