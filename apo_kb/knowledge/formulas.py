"""Slot formulas: a small, safe expression language over slot symbols.

A formula such as ``NP + AD * AN`` is parsed with :func:`ast.parse` and checked
against a whitelist before anything else happens to it:

* numbers (not text, not booleans), magnitudes up to 1e15;
* declared symbols (upper-case slot symbols such as ``NP``);
* ``+ - * / **`` and unary minus or plus;
* calls of the functions in :data:`FUNCTIONS`, by name, with positional
  arguments of the right types;
* at most :data:`MAX_LENGTH` characters and :data:`MAX_DEPTH` levels of nesting;
  an exponent must be a number of magnitude at most :data:`MAX_EXPONENT`;
* a static bound on the magnitude the whole expression can reach (every symbol
  taken at :data:`SYMBOL_MAGNITUDE`) of at most 10 ** :data:`MAX_LOG10`, and
  every part without symbols (``0 ** -1``, ``acos(2)``, ``sqrt(0 - 1)``) a
  finite real number, computed when the formula is checked.

Everything else (attribute access, subscripts, lambdas, comprehensions,
comparisons, strings, keyword arguments, unknown names) is rejected with a
message naming the offending token and its column. Types are inferred on the way:
each value is a ``scalar`` or a ``vector`` (3 numbers), and ``rotation`` symbols
may only stand alone.

Only the checked tree is turned into sympy objects (by building them node by node,
never from text), and :meth:`Formula.evaluate` compiles the expression once with
``sympy.lambdify`` for numpy. YAML text never reaches ``sympify``, ``parse_expr``,
``eval`` or ``exec``. Numbers become floating-point constants, so evaluation is
in floating point (never sympy's exact integers), and a result that is NaN,
infinite or complex is an error. sympy is imported on first evaluation only.
"""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass, field

from ..errors import ApoInternalError, FormulaError

# sympy and numpy are heavy: they are imported inside the functions that build
# and evaluate a formula, so that checking the knowledge (on every load, and
# on a command-line query) does not pay for them.

__all__ = ["Formula", "parse_formula", "FUNCTIONS", "MAX_LENGTH", "MAX_DEPTH", "MAX_EXPONENT"]

MAX_LENGTH = 500
MAX_DEPTH = 20
MAX_EXPONENT = 10
MAX_MAGNITUDE = 1e15
#: Largest magnitude a slot value is assumed to have when a formula is bounded.
SYMBOL_MAGNITUDE = 1e15
#: The bound on log10 of a formula's magnitude: well inside floating point (1e308).
MAX_LOG10 = 300.0
SYMBOL_RE = re.compile(r"^[A-Z][A-Z0-9]{0,7}\Z")

S, V, R = "scalar", "vector", "rotation"


@dataclass(frozen=True)
class _Fn:
    args: tuple[str, ...]
    result: str
    doc: str


#: The functions a formula may call: argument types, result type, meaning.
FUNCTIONS: dict[str, _Fn] = {
    "dot": _Fn((V, V), S, "dot product of two vectors"),
    "cross": _Fn((V, V), V, "cross product of two vectors"),
    "norm": _Fn((V,), S, "length of a vector"),
    "normalize": _Fn((V,), V, "the vector scaled to unit length"),
    "sqrt": _Fn((S,), S, "square root"),
    "abs": _Fn((S,), S, "absolute value"),
    "sin": _Fn((S,), S, "sine (radians)"),
    "cos": _Fn((S,), S, "cosine (radians)"),
    "tan": _Fn((S,), S, "tangent (radians)"),
    "asin": _Fn((S,), S, "arc sine (radians)"),
    "acos": _Fn((S,), S, "arc cosine (radians)"),
    "atan2": _Fn((S, S), S, "arc tangent of y/x with the quadrant (radians)"),
    "min": _Fn((S, S), S, "the smaller of two numbers"),
    "max": _Fn((S, S), S, "the larger of two numbers"),
}

_OPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}

# Why a construct is refused, by AST node class name.
_REFUSED = {
    "Attribute": "attribute access",
    "Subscript": "a subscript",
    "Lambda": "a lambda",
    "ListComp": "a comprehension",
    "SetComp": "a comprehension",
    "DictComp": "a comprehension",
    "GeneratorExp": "a comprehension",
    "Compare": "a comparison",
    "BoolOp": "a boolean operator",
    "IfExp": "a conditional expression",
    "JoinedStr": "an f-string",
    "List": "a list",
    "Tuple": "a tuple",
    "Dict": "a mapping",
    "Set": "a set",
    "Starred": "a starred argument",
    "NamedExpr": "an assignment expression",
    "Await": "await",
    "Yield": "yield",
    "YieldFrom": "yield",
    "Slice": "a slice",
}


@dataclass
class Formula:
    """A checked formula.

    Attributes
    ----------
    text : str
        The source text.
    type : str
        ``scalar``, ``vector`` or ``rotation``.
    symbols : tuple of str
        The symbols it uses, sorted.
    """

    text: str
    type: str
    symbols: tuple[str, ...]
    _tree: ast.AST = field(repr=False, compare=False, default=None)
    _expr: object = field(repr=False, compare=False, default=None)
    _fn: object = field(repr=False, compare=False, default=None)

    @property
    def expr(self):
        """The formula as a sympy expression (built from the checked tree)."""
        if self._expr is None:
            self._expr = _to_sympy(self._tree)
        return self._expr

    def evaluate(self, **values):
        """Evaluate with numpy values for the symbols.

        Parameters
        ----------
        **values
            One value per symbol: a float for scalars, a (3,) array for vectors.

        Returns
        -------
        float or (3,) ndarray
        """
        missing = [s for s in self.symbols if s not in values]
        if missing:
            raise FormulaError(f"formula {self.text!r} needs values for {', '.join(missing)}")
        if self._fn is None:
            import sympy

            # sympy folds ``AD - AD`` to 0 and ``AN / 0`` to complex infinity,
            # which no value of the symbols changes and numpy cannot print
            if self.expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
                raise FormulaError(f"formula {self.text!r} is undefined for every value of "
                                   f"{', '.join(self.symbols) or 'its symbols'}: it simplifies to {self.expr}")
            self._fn = _compile(self.expr, self.symbols)
        import numpy as np

        try:
            args = [np.asarray(values[s], dtype=float) for s in self.symbols]
        except (TypeError, ValueError, OverflowError):
            raise FormulaError(f"formula {self.text!r}: expected numbers for "
                               f"{', '.join(self.symbols)}; found something else") from None
        with np.errstate(all="ignore"):
            try:
                out = np.asarray(self._fn(*args))
            except (ValueError, TypeError, ZeroDivisionError, OverflowError) as exc:
                raise FormulaError(f"formula {self.text!r} cannot be evaluated for "
                                   f"{_shown(values, self.symbols)}: {exc}") from None
        want = () if self.type == S else (3,)
        if np.iscomplexobj(out) or out.shape != want or not np.isfinite(out).all():
            got = out.tolist() if out.size <= 3 else f"an array of shape {out.shape}"
            raise FormulaError(f"formula {self.text!r} gives {got} for {_shown(values, self.symbols)}; "
                               f"expected a finite real {self.type}")
        return float(out) if self.type == S else out.astype(float)


def parse_formula(text, symbols: dict[str, str], file: str | None = None,
                  line: int | None = None, column: int | None = None) -> Formula:
    """Check a formula and infer its type.

    Parameters
    ----------
    text : str or number
        The formula.
    symbols : dict
        Declared symbols and their types (``scalar``, ``vector``, ``rotation``).
    file, line, column : optional
        Where the formula's first character is, for error messages.

    Returns
    -------
    Formula

    Raises
    ------
    FormulaError
        Naming the file, line, column and the offending token.
    """
    if isinstance(text, bool) or not isinstance(text, (str, int, float)):
        raise FormulaError(f"expected a formula (text or a number); found {type(text).__name__}",
                           file, line, column)
    src = str(text)
    if len(src) > MAX_LENGTH:
        raise FormulaError(f"expected a formula of at most {MAX_LENGTH} characters; "
                           f"found {len(src)}", file, line, column)
    if "\n" in src.strip():
        raise FormulaError("expected a formula on one line; found a line break", file, line, column)
    src = src.strip()
    if not src:
        raise FormulaError("expected a formula; found empty text", file, line, column)
    checker = _Checker(src, symbols, file, line, column)
    try:
        tree = ast.parse(src, mode="eval")
    except SyntaxError as exc:
        col = (exc.offset or 1) - 1
        raise checker.fail(f"expected a formula; found a syntax error ({exc.msg})", col) from None
    except (ValueError, MemoryError, RecursionError):
        raise checker.fail("expected a formula; found text Python cannot parse", 0) from None
    typ = checker.visit(tree.body, 1)
    checker.bound(tree.body)
    return Formula(text=src, type=typ, symbols=tuple(sorted(checker.used)), _tree=tree.body)


def _shown(values, symbols) -> str:
    def one(v):
        try:
            return ", ".join(f"{x:.6g}" for x in (v if hasattr(v, "__len__") else [v]))
        except (TypeError, ValueError):
            return "?"
    return ", ".join(f"{s}=({one(values[s])})" if hasattr(values[s], "__len__") else f"{s}={one(values[s])}"
                     for s in symbols) or "no symbols"


class _Checker:
    def __init__(self, src, symbols, file, line, column):
        self.src = src
        self.symbols = symbols
        self.file = file
        self.line = line
        self.column = column
        self.used: set[str] = set()

    def fail(self, message: str, col: int) -> FormulaError:
        column = None if self.column is None else self.column + col
        return FormulaError(f"formula {self._short()}: {message}", self.file, self.line, column)

    def _short(self) -> str:
        s = self.src
        return repr(s if len(s) <= 60 else s[:57] + "...")

    def _token(self, node) -> str:
        seg = ast.get_source_segment(self.src, node) or type(node).__name__
        return seg if len(seg) <= 40 else seg[:37] + "..."

    def visit(self, node, depth: int) -> str:
        col = getattr(node, "col_offset", 0)
        if depth > MAX_DEPTH:
            raise self.fail(f"expected at most {MAX_DEPTH} levels of nesting; found more", col)
        kind = type(node).__name__
        if isinstance(node, ast.Constant):
            v = node.value
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise self.fail(f"expected a number; found {self._token(node)!r}", col)
            if abs(v) > MAX_MAGNITUDE or v != v:
                raise self.fail(f"expected a number of magnitude at most {MAX_MAGNITUDE:g}; "
                                f"found {self._token(node)!r}", col)
            return S
        if isinstance(node, ast.Name):
            name = node.id
            if name in FUNCTIONS:
                raise self.fail(f"expected a value; found the function {name!r} without a call", col)
            if name not in self.symbols:
                known = ", ".join(sorted(self.symbols)) or "none"
                raise self.fail(f"unknown symbol {name!r}; declared symbols: {known}", col)
            self.used.add(name)
            return self.symbols[name]
        if isinstance(node, ast.UnaryOp):
            if not isinstance(node.op, (ast.USub, ast.UAdd)):
                raise self.fail(f"expected unary minus or plus; found {self._token(node)!r}", col)
            t = self.visit(node.operand, depth + 1)
            self._no_rotation(t, node)
            return t
        if isinstance(node, ast.BinOp):
            op = _OPS.get(type(node.op))
            if op is None:
                raise self.fail(f"expected one of + - * / **; found the operator in "
                                f"{self._token(node)!r}", col)
            if op == "**":
                self._check_exponent(node.right)
            a = self.visit(node.left, depth + 1)
            b = self.visit(node.right, depth + 1)
            self._no_rotation(a, node.left)
            self._no_rotation(b, node.right)
            return self._binop_type(op, a, b, node)
        if isinstance(node, ast.Call):
            return self._call(node, depth)
        what = _REFUSED.get(kind, f"the construct {kind}")
        raise self.fail(f"expected numbers, symbols, + - * / ** and function calls; "
                        f"found {what} in {self._token(node)!r}", col)

    def bound(self, node) -> float:
        """log10 of the largest magnitude ``node`` can reach; parts without symbols
        are computed (in floats) and must be finite real numbers."""
        value = self._constant(node)
        if value is not None:
            return math.log10(abs(value)) if value else -math.inf
        if isinstance(node, ast.Name):
            return math.log10(SYMBOL_MAGNITUDE)
        if isinstance(node, ast.UnaryOp):
            return self.bound(node.operand)
        if isinstance(node, ast.BinOp):
            a, b = self.bound(node.left), self.bound(node.right)
            op = type(node.op)
            if op in (ast.Add, ast.Sub):
                out = max(a, b) + math.log10(2)
            elif op is ast.Mult:
                out = a + b
            elif op is ast.Div:  # the divisor may be small: it is checked when evaluated
                out = a + math.log10(SYMBOL_MAGNITUDE)
            else:
                e = abs(self._constant(node.right))
                out = a * e if a > 0 else a
            if out > MAX_LOG10:
                raise self.fail(f"expected a formula whose magnitude stays below 1e{MAX_LOG10:g} for slot "
                                f"values up to {SYMBOL_MAGNITUDE:g}; found one that may reach 1e{out:.3g}",
                                node.col_offset)
            return out
        if isinstance(node, ast.Call):
            bounds = [self.bound(a) for a in node.args]
            name = node.func.id
            if name in ("sin", "cos", "asin", "acos", "atan2", "normalize"):
                return 1.0
            if name == "sqrt":
                return bounds[0] / 2
            if name in ("dot", "cross"):
                return bounds[0] + bounds[1] + 1
            return max(bounds) + 1  # norm, abs, tan (unbounded near pi/2; checked when evaluated), min, max
        return 0.0

    def _constant(self, node):
        """The value of a part of the formula without symbols (a float), else None."""
        if isinstance(node, ast.Constant):
            return float(node.value)
        try:
            if isinstance(node, ast.UnaryOp):
                v = self._constant(node.operand)
                return None if v is None else (-v if isinstance(node.op, ast.USub) else v)
            if isinstance(node, ast.BinOp):
                a, b = self._constant(node.left), self._constant(node.right)
                if a is None or b is None:
                    return None
                v = _FLOAT_OPS[type(node.op)](a, b)
            elif isinstance(node, ast.Call) and node.func.id in _FLOAT_FUNCTIONS:
                args = [self._constant(a) for a in node.args]
                if any(a is None for a in args):
                    return None
                v = _FLOAT_FUNCTIONS[node.func.id](*args)
            else:
                return None
        except ZeroDivisionError:
            raise self.fail(f"{self._token(node)!r} divides by zero", node.col_offset) from None
        except (OverflowError, ValueError):
            raise self.fail(f"{self._token(node)!r} has no finite real value", node.col_offset) from None
        if isinstance(v, complex) or not math.isfinite(v) or abs(v) > 10 ** MAX_LOG10:
            raise self.fail(f"{self._token(node)!r} has no finite real value", node.col_offset)
        return float(v)

    def _no_rotation(self, t, node):
        if t == R:
            raise self.fail(f"a rotation can only stand alone; found {self._token(node)!r} "
                            "inside arithmetic", node.col_offset)

    def _check_exponent(self, node):
        v = node
        sign = 1
        while isinstance(v, ast.UnaryOp) and isinstance(v.op, (ast.USub, ast.UAdd)):
            sign = -sign if isinstance(v.op, ast.USub) else sign
            v = v.operand
        if not (isinstance(v, ast.Constant) and isinstance(v.value, (int, float))
                and not isinstance(v.value, bool) and abs(v.value) <= MAX_EXPONENT):
            raise self.fail(f"expected an exponent that is a number of magnitude at most "
                            f"{MAX_EXPONENT}; found {self._token(node)!r}", node.col_offset)

    def _binop_type(self, op, a, b, node):
        if op in "+-":
            if a != b:
                raise self.fail(f"cannot {'add' if op == '+' else 'subtract'} a {b} "
                                f"{'to' if op == '+' else 'from'} a {a} in {self._token(node)!r}",
                                node.col_offset)
            return a
        if op == "*":
            if a == V and b == V:
                raise self.fail(f"cannot multiply two vectors in {self._token(node)!r}; "
                                "use dot(a, b) or cross(a, b)", node.col_offset)
            return V if V in (a, b) else S
        if op == "/":
            if b == V:
                raise self.fail(f"cannot divide by a vector in {self._token(node)!r}",
                                node.col_offset)
            return a
        if a == V:
            raise self.fail(f"cannot raise a vector to a power in {self._token(node)!r}",
                            node.col_offset)
        return S

    def _call(self, node, depth):
        col = node.col_offset
        if not isinstance(node.func, ast.Name):
            what = _REFUSED.get(type(node.func).__name__, "a computed function")
            raise self.fail(f"expected a call of a named function; found {what} in "
                            f"{self._token(node.func)!r}", node.func.col_offset)
        name = node.func.id
        fn = FUNCTIONS.get(name)
        if fn is None:
            raise self.fail(f"unknown function {name!r}; allowed: {', '.join(sorted(FUNCTIONS))}", col)
        if node.keywords:
            raise self.fail(f"keyword arguments are not allowed; found {self._token(node)!r}", col)
        if len(node.args) != len(fn.args):
            raise self.fail(f"{name} takes {len(fn.args)} argument(s); found {len(node.args)}", col)
        for arg, want in zip(node.args, fn.args):
            got = self.visit(arg, depth + 1)
            if got != want:
                raise self.fail(f"{name} expects a {want} here; found a {got} in "
                                f"{self._token(arg)!r}", arg.col_offset)
        return fn.result


_FLOAT_OPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
              ast.Div: lambda a, b: a / b, ast.Pow: lambda a, b: a ** b}
_FLOAT_FUNCTIONS = {"sqrt": math.sqrt, "abs": abs, "sin": math.sin, "cos": math.cos, "tan": math.tan,
                    "asin": math.asin, "acos": math.acos, "atan2": math.atan2, "min": min, "max": max}


# ----------------------------------------------------------------------------------
# sympy construction and numeric compilation (lazy: sympy is heavy to import)


def _to_sympy(node):
    import sympy

    def build(n):
        if isinstance(n, ast.Constant):  # a float: evaluation never turns to exact integers
            return sympy.Float(float(n.value))
        if isinstance(n, ast.Name):
            return sympy.Symbol(n.id)
        if isinstance(n, ast.UnaryOp):
            v = build(n.operand)
            return -v if isinstance(n.op, ast.USub) else v
        if isinstance(n, ast.BinOp):
            a, b = build(n.left), build(n.right)
            op = type(n.op)
            if op is ast.Add:
                return a + b
            if op is ast.Sub:
                return a - b
            if op is ast.Mult:
                return a * b
            if op is ast.Div:
                return a / b
            return a ** b
        if isinstance(n, ast.Call):
            args = [build(a) for a in n.args]
            name = n.func.id
            native = {"sqrt": sympy.sqrt, "abs": sympy.Abs, "sin": sympy.sin, "cos": sympy.cos,
                      "tan": sympy.tan, "asin": sympy.asin, "acos": sympy.acos,
                      "atan2": sympy.atan2, "min": sympy.Min, "max": sympy.Max}
            if name in native:
                return native[name](*args)
            return sympy.Function(name)(*args)
        raise ApoInternalError(f"unchecked formula node {type(n).__name__}")

    return build(node)


def _compile(expr, symbols):
    import numpy as np
    import sympy

    def normalize(v):
        return v / np.linalg.norm(v)

    # Vector functions stay undefined in sympy and are bound to numpy here; the
    # symbol names reaching lambdify's code generator are checked identifiers.
    for s in symbols:
        if not SYMBOL_RE.match(s):
            raise ApoInternalError(f"unsafe formula symbol {s!r}")
    table = {"dot": np.dot, "cross": np.cross, "norm": np.linalg.norm, "normalize": normalize,
             "Min": np.minimum, "Max": np.maximum}
    return sympy.lambdify([sympy.Symbol(s) for s in symbols], expr,
                          modules=[table, "numpy"], cse=True)
