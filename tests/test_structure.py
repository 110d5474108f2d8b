"""The package's structure: the layers import downward only, with no cycle
(imports inside functions counted), and the core reads no file."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "apo_kb"

#: The layers, lowest first; a module may import its own layer and those below.
LAYERS = {"errors": 0, "tolerances": 0, "geometry": 1, "knowledge": 2, "world": 3, "reasoning": 4,
          "robot": 5, "observation": 5, "files": 6, "report": 6, "simulation": 6, "facade": 7, "locating": 7, "cli": 8, "batch": 8}


def modules():
    for p in sorted(PACKAGE.rglob("*.py")):
        rel = p.relative_to(PACKAGE).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield ".".join(["apo_kb"] + parts), p


def imports(name, path):
    """Every apo_kb module ``name`` imports, at any depth of its code."""
    is_pkg = path.name == "__init__.py"
    package = name.split(".") if is_pkg else name.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else [])) if node.level else node.module
            if not mod or not mod.startswith("apo_kb"):
                continue
            yield mod
            for a in node.names:  # ``from . import x`` may name a module
                yield f"{mod}.{a.name}"
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("apo_kb"):
                    yield a.name


def graph():
    mods = dict(modules())
    return {m: {i for i in imports(m, p) if i in mods and i != m} for m, p in mods.items()}


def layer(mod):
    parts = mod.split(".")
    return LAYERS.get(parts[1]) if len(parts) > 1 else None


def test_every_module_belongs_to_a_layer():
    assert [m for m in graph() if m != "apo_kb" and layer(m) is None] == []


def test_imports_go_down_the_layers():
    upward = [(m, i) for m, deps in graph().items() for i in deps
              if m != "apo_kb" and i != "apo_kb" and layer(i) > layer(m)]
    assert upward == []


def test_no_import_cycle():
    g = graph()
    state, stack = {}, []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for d in sorted(g[n]):
            if state.get(d) == 1:
                pytest.fail("import cycle: " + " -> ".join(stack[stack.index(d):] + [d]))
            if d not in state:
                visit(d)
        stack.pop()
        state[n] = 2

    for n in sorted(g):
        if n not in state:
            visit(n)


#: Calls that read files, the environment or the shipped knowledge.
IO_NAMES = {"open", "read_text", "read_bytes", "environ", "getenv", "home", "load_kb", "load_scene",
            "load_demonstration", "read_document", "iterdir", "rglob", "glob"}


@pytest.mark.parametrize("name", [m for m, _ in modules() if layer(m) is not None and layer(m) <= LAYERS["robot"]])
def test_the_core_reads_no_file(name):
    path = dict(modules())[name]
    used = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Attribute) and node.attr in IO_NAMES:
            used.add(node.attr)
        elif isinstance(node, ast.Name) and node.id in IO_NAMES:
            used.add(node.id)
    assert used == set()


def test_function_level_imports_say_why():
    """An import inside a function keeps a query fast; the module says so."""
    missing = []
    for name, path in modules():
        text = path.read_text()
        tree = ast.parse(text)
        inner = [n for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
                 for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))]
        if inner and not any(w in text for w in ("heavy", "must not pay", "cold start", "imports neither")):
            missing.append(name)
    assert missing == []


def test_module_and_function_sizes():
    big_modules, big_functions = [], []
    for name, path in modules():
        lines = path.read_text().splitlines()
        if len(lines) > 520:
            big_modules.append((name, len(lines)))
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > 70:
                    big_functions.append((name, node.name, n))
    assert big_modules == [] and big_functions == []
