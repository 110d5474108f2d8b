"""YAML documents that remember where every value came from.

PyYAML's ``safe_load`` loses positions and silently keeps the last of duplicate
keys. :func:`read_document` composes the node tree instead and builds plain
Python data beside a map from each value's path (a tuple of keys and indices) to
its 1-based line and column, so any later check can say ``file:line:col``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import KnowledgeError

__all__ = ["Document", "parse_document"]


@dataclass
class Document:
    """One YAML file's data with source positions.

    Attributes
    ----------
    path : str
        The file, as given.
    data : object
        The parsed data (dicts, lists, scalars).
    values : dict
        ``path tuple -> (line, column)`` of each value (1-based).
    keys : dict
        ``path tuple -> (line, column)`` of each mapping key.
    styles : dict
        ``path tuple -> quote character`` of quoted scalars, whose text starts
        one column after their position.
    """

    path: str
    data: object
    values: dict = field(default_factory=dict)
    keys: dict = field(default_factory=dict)
    styles: dict = field(default_factory=dict)
    shipped: bool = False

    def to_json(self, path: str | None = None) -> dict:
        """A JSON-ready form (for the caches); ``path`` replaces the file name."""
        return {"path": self.path if path is None else path, "data": self.data,
                "values": [[list(p), ln, col] for p, (ln, col) in self.values.items()],
                "keys": [[list(p), ln, col] for p, (ln, col) in self.keys.items()],
                "styles": [[list(p), s] for p, s in self.styles.items()]}

    @classmethod
    def from_json(cls, blob: dict, path: str | None = None) -> "Document":
        doc = cls(path=blob["path"] if path is None else path, data=blob["data"])
        doc.values = {tuple(p): (ln, col) for p, ln, col in blob["values"]}
        doc.keys = {tuple(p): (ln, col) for p, ln, col in blob["keys"]}
        doc.styles = {tuple(p): s for p, s in blob["styles"]}
        return doc

    def where(self, path=(), key: bool = False) -> tuple[int | None, int | None]:
        """Line and column of the value (or key) at ``path``, else of its nearest parent."""
        path = tuple(path)
        table = self.keys if key else self.values
        while True:
            if path in table:
                return table[path]
            if key and path in self.values:
                return self.values[path]
            if not path:
                return (None, None)
            path = path[:-1]

    def error(self, message: str, path=(), key: bool = False, cls=KnowledgeError,
              offset: int = 0) -> KnowledgeError:
        """A ``cls`` error located at ``path`` in this file (``offset`` columns in)."""
        line, col = self.where(path, key=key)
        if col is not None:
            col += offset
        return cls(message, file=self.path, line=line, column=col)


def parse_document(text: str, path: str = "<string>") -> Document:
    """Parse YAML ``text`` (named ``path`` in messages) into a :class:`Document`."""
    import yaml  # a query on the cached knowledge must not pay for the YAML parser

    # libyaml's composer keeps the same marks and is several times faster.
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        node = yaml.compose(text, Loader=loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        raise KnowledgeError(f"expected valid YAML; found a syntax error: {problem}",
                             file=path, line=line, column=col) from None
    except yaml.YAMLError as exc:
        raise KnowledgeError(f"expected valid YAML; found: {exc}", file=path) from None
    doc = Document(path=path, data=None)
    if node is None:
        return doc
    doc.data = _build(node, (), doc, yaml, yaml.constructor.SafeConstructor())
    return doc


def _mark(node) -> tuple[int, int]:
    return (node.start_mark.line + 1, node.start_mark.column + 1)


def _build(node, path: tuple, doc: Document, yaml, constructor):
    doc.values[path] = _mark(node)
    if isinstance(node, yaml.MappingNode):
        out = {}
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                line, col = _mark(knode)
                raise KnowledgeError("expected a plain key; found a complex mapping key",
                                     file=doc.path, line=line, column=col)
            if knode.tag == "tag:yaml.org,2002:merge":
                line, col = _mark(knode)
                raise KnowledgeError("expected a plain key; found a merge key '<<' "
                                     "(reuse whole lists with anchors and aliases instead)",
                                     file=doc.path, line=line, column=col)
            key = constructor.construct_object(knode)
            if not isinstance(key, (str, int, float, bool)) or key is None:
                line, col = _mark(knode)
                raise KnowledgeError(f"expected a text key; found {key!r}",
                                     file=doc.path, line=line, column=col)
            if key in out:
                line, col = _mark(knode)
                first = doc.keys[path + (key,)]
                raise KnowledgeError(
                    f"expected each key once; found {key!r} again (first at line {first[0]})",
                    file=doc.path, line=line, column=col)
            doc.keys[path + (key,)] = _mark(knode)
            out[key] = _build(vnode, path + (key,), doc, yaml, constructor)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(v, path + (i,), doc, yaml, constructor) for i, v in enumerate(node.value)]
    if node.style in ("'", '"'):
        doc.styles[path] = node.style
    try:
        return constructor.construct_object(node)
    except yaml.constructor.ConstructorError as exc:
        line, col = _mark(node)
        raise KnowledgeError(f"expected a plain value; found {exc.problem}",
                             file=doc.path, line=line, column=col) from None
