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


#: Deepest nesting of mappings and sequences accepted (knowledge and scene files
#: nest about ten deep; libyaml's composer recurses and crashes far deeper).
MAX_DEPTH = 64
#: Most alias uses (``*name``) in one file.
MAX_ALIASES = 1000
#: Most values one file may hold once its aliases are expanded: far above any
#: real file (the shipped knowledge has about 3,000), far below what a nest of
#: aliases ("billion laughs") would make.
MAX_VALUES = 200_000


def parse_document(text: str, path: str = "<string>", cls=KnowledgeError) -> Document:
    """Parse YAML ``text`` (named ``path`` in messages) into a :class:`Document`.

    Raises
    ------
    KnowledgeError (or ``cls``)
        Located: a syntax error, a duplicate or merge key, a tag that is not
        plain data, nesting deeper than :data:`MAX_DEPTH`, more than
        :data:`MAX_ALIASES` aliases, an alias inside itself, more than
        :data:`MAX_VALUES` values once aliases are expanded, an integer too
        long to read.
    """
    import yaml  # a query on the cached knowledge must not pay for the YAML parser

    # libyaml's parser and composer keep the same marks and are several times faster.
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        _check_shape(text, path, yaml, loader, cls)
        node = yaml.compose(text, Loader=loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        line = mark.line + 1 if mark else None
        col = mark.column + 1 if mark else None
        raise cls(f"expected valid YAML; found a syntax error: {problem}",
                  file=path, line=line, column=col) from None
    except yaml.YAMLError as exc:
        raise cls(f"expected valid YAML; found: {exc}", file=path) from None
    doc = Document(path=path, data=None)
    if node is None:
        return doc
    doc.data = _Builder(doc, yaml, cls).build(node, ())
    return doc


def _check_shape(text, path, yaml, loader, cls) -> None:
    """Depth and alias count from the parser's events, before the (recursive)
    composer sees the text."""
    depth = aliases = 0
    for ev in yaml.parse(text, Loader=loader):
        if isinstance(ev, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                raise cls(f"expected mappings and lists nested at most {MAX_DEPTH} deep; found deeper",
                          file=path, line=ev.start_mark.line + 1, column=ev.start_mark.column + 1)
        elif isinstance(ev, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
            depth -= 1
        elif isinstance(ev, yaml.AliasEvent):
            aliases += 1
            if aliases > MAX_ALIASES:
                raise cls(f"expected at most {MAX_ALIASES} YAML aliases (*name); found more",
                          file=path, line=ev.start_mark.line + 1, column=ev.start_mark.column + 1)


#: The tags of plain data (what a file without explicit tags resolves to).
_PLAIN_TAGS = frozenset("tag:yaml.org,2002:" + k for k in
                        ("map", "seq", "str", "int", "float", "bool", "null", "timestamp"))


def _mark(node) -> tuple[int, int]:
    return (node.start_mark.line + 1, node.start_mark.column + 1)


class _Builder:
    """Plain data from the composed nodes, with every value's position."""

    def __init__(self, doc, yaml, cls):
        self.doc, self.yaml, self.cls = doc, yaml, cls
        self.constructor = yaml.constructor.SafeConstructor()
        self.count = 0
        self.active: set[int] = set()

    def fail(self, message, node):
        line, col = _mark(node)
        return self.cls(message, file=self.doc.path, line=line, column=col)

    def build(self, node, path: tuple):
        self.count += 1
        if self.count > MAX_VALUES:
            raise self.fail(f"expected at most {MAX_VALUES} values once YAML aliases are expanded; "
                            f"found more (aliases of aliases?)", node)
        if id(node) in self.active:
            raise self.fail("expected an alias to refer to a finished value; found one inside itself", node)
        self.doc.values[path] = _mark(node)
        yaml = self.yaml
        if node.tag not in _PLAIN_TAGS:
            shown = node.tag.replace("tag:yaml.org,2002:", "!!")
            raise self.fail(f"expected plain YAML data; found the tag {shown}", node)
        if isinstance(node, (yaml.MappingNode, yaml.SequenceNode)):
            self.active.add(id(node))
            try:
                if isinstance(node, yaml.MappingNode):
                    return self._mapping(node, path)
                return [self.build(v, path + (i,)) for i, v in enumerate(node.value)]
            finally:
                self.active.discard(id(node))
        return self._scalar(node, path)

    def _mapping(self, node, path):
        out = {}
        for knode, vnode in node.value:
            if not isinstance(knode, self.yaml.ScalarNode):
                raise self.fail("expected a plain key; found a complex mapping key", knode)
            if knode.tag == "tag:yaml.org,2002:merge":  # before the tag check: a clearer message
                raise self.fail("expected a plain key; found a merge key '<<' "
                                "(reuse whole lists with anchors and aliases instead)", knode)
            key = self._scalar(knode, None)
            if not isinstance(key, (str, int, float, bool)) or key is None:
                raise self.fail(f"expected a text key; found {key!r}", knode)
            if key in out:
                first = self.doc.keys[path + (key,)]
                raise self.fail(f"expected each key once; found {key!r} again (first at line {first[0]})", knode)
            self.doc.keys[path + (key,)] = _mark(knode)
            out[key] = self.build(vnode, path + (key,))
        return out

    def _scalar(self, node, path):
        if path is not None and node.style in ("'", '"'):
            self.doc.styles[path] = node.style
        try:
            return self.constructor.construct_object(node)
        except self.yaml.constructor.ConstructorError as exc:
            raise self.fail(f"expected a plain value; found {exc.problem}", node) from None
        except ValueError:  # Python refuses integers of more than 4300 digits
            raise self.fail(f"expected a number of at most 4300 digits; found one of {len(node.value)} "
                            f"characters", node) from None
