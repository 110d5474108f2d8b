"""Safe slot formulas: what parses, its type, its value, and every refusal."""

import sys

import numpy as np
import pytest

from apo_kb.errors import FormulaError
from apo_kb.knowledge.formulas import MAX_LENGTH, parse_formula

SYMS = {"NP": "vector", "AN": "vector", "AD": "scalar", "DE": "scalar", "PI": "scalar",
        "NR": "rotation"}


def test_approach_position_formula_evaluates():
    f = parse_formula("NP + AD * AN", SYMS)
    assert f.type == "vector" and f.symbols == ("AD", "AN", "NP")
    out = f.evaluate(NP=[1.0, 2.0, 3.0], AD=2.5, AN=[0.0, 0.0, 1.0])
    np.testing.assert_allclose(out, [1.0, 2.0, 5.5])


def test_scalar_formula_and_functions():
    assert parse_formula("DE / PI", SYMS).evaluate(DE=10.0, PI=1.25) == pytest.approx(8.0)
    f = parse_formula("norm(cross(NP, AN)) + dot(normalize(AN), NP) - sqrt(AD) ** 2", SYMS)
    assert f.type == "scalar"
    got = f.evaluate(NP=[1.0, 0, 0], AN=[0, 0, 2.0], AD=4.0)
    assert got == pytest.approx(2.0 + 0.0 - 4.0)  # |(0,-2,0)| + 0 - 4


def test_evaluation_matches_for_random_inputs():
    rng = np.random.default_rng(5)
    f = parse_formula("NP + AD * AN - -2 * AN / DE", SYMS)
    for _ in range(20):
        np_, an = rng.normal(size=3), rng.normal(size=3)
        ad, de = rng.uniform(0.1, 5, size=2)
        np.testing.assert_allclose(f.evaluate(NP=np_, AN=an, AD=ad, DE=de),
                                   np_ + ad * an + 2 * an / de)


def test_sympy_expression_is_built_from_the_tree():
    import sympy

    f = parse_formula("NP + AD * AN", SYMS)
    assert f.expr == sympy.Symbol("NP") + sympy.Symbol("AD") * sympy.Symbol("AN")


def test_parsing_imports_no_heavy_module():
    import subprocess

    code = ("import sys; from apo_kb.knowledge.formulas import parse_formula; "
            "parse_formula('NP + AD * AN', {'NP': 'vector', 'AD': 'scalar', 'AN': 'vector'}); "
            "print(sorted(m for m in ('sympy', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("text, match, col", [
    ("__import__('os').system('rm -rf /')", r"found attribute access in \"__import__\('os'\).system\"", 15),
    ("__import__('os')", r"unknown function '__import__'", 15),
    ("NP.real", r"found attribute access in 'NP.real'", 15),
    ("lambda: NP", r"found a lambda in 'lambda: NP'", 15),
    ("[x for x in NP]", r"found a comprehension", 15),
    ("9**9**9", r"exponent that is a number of magnitude at most 10; found '9\*\*9'", 18),
    ("AD ** AD", r"exponent .* found 'AD'", 21),
    ("NP[0]", r"found a subscript in 'NP\[0\]'", 15),
    ("AD if AD else DE", r"found a conditional expression", 15),
    ("AD < DE", r"found a comparison", 15),
    ("'text'", r"expected a number; found \"'text'\"", 15),
    ("open('x')", r"unknown function 'open'; allowed: abs", 15),
    ("sqrt(x=AD)", r"keyword arguments are not allowed", 15),
    ("dot(NP)", r"dot takes 2 argument\(s\); found 1", 15),
    ("XX + 1", r"unknown symbol 'XX'; declared symbols: AD, AN", 15),
    ("NP * AN", r"cannot multiply two vectors", 15),
    ("NP + AD", r"cannot add a scalar to a vector", 15),
    ("NR * 2", r"a rotation can only stand alone", 15),
    ("1e300 * AD", r"magnitude at most 1e\+15", 15),
    ("AD +", r"syntax error", 15),
    ("dot", r"the function 'dot' without a call", 15),
])
def test_refusals_name_file_line_and_token(text, match, col):
    with pytest.raises(FormulaError, match=match) as info:
        parse_formula(text, SYMS, "models.yaml", 7, 15)
    err = info.value
    assert (err.file, err.line) == ("models.yaml", 7)
    assert err.column >= col
    assert str(err).startswith("models.yaml:7:")


def test_huge_formula_is_refused_before_parsing():
    with pytest.raises(FormulaError, match=rf"at most {MAX_LENGTH} characters; found 100000"):
        parse_formula("A" * 100_000, SYMS, "m.yaml", 1, 1)


def test_deep_nesting_is_refused():
    text = "sqrt(" * 25 + "AD" + ")" * 25
    with pytest.raises(FormulaError, match="levels of nesting"):
        parse_formula(text, SYMS)


def test_no_code_runs(tmp_path):
    marker = tmp_path / "pwned"
    attack = f"__import__('os').system('touch {marker}')"
    with pytest.raises(FormulaError):
        parse_formula(attack, SYMS)
    assert not marker.exists()


def test_missing_value_on_evaluate():
    f = parse_formula("NP + AD * AN", SYMS)
    with pytest.raises(FormulaError, match="needs values for AN"):
        f.evaluate(NP=[0, 0, 0], AD=1.0)
