"""sympy -> CasADi: every supported node evaluates as sympy does; unsupported ones are named."""
import casadi as ca
import numpy as np
import pytest
import sympy as sp

from railgen.derivation.codegen import CodegenError, to_casadi

x, y = sp.symbols("x y", real=True)


@pytest.mark.parametrize("expr", [
    x + 2 * y - 3, x * y**2 / 7, x**-3 + sp.sqrt(y), sp.Rational(3, 4) * (x**2 + 1)**sp.Rational(3, 2),
    sp.sin(x) * sp.cos(y) + sp.tan(x / 3), sp.exp(-x) * sp.log(y), sp.Abs(x - y) * sp.sign(x), sp.Max(x, y, 0.3),
    sp.Min(x, y), sp.Piecewise((x**2, x > y), (y, x < -y), (0, True)),
    sp.Piecewise((1, sp.And(x > 0, y > 0)), (2, sp.Or(x < -1, sp.Not(y > 0))), (3, True)), sp.erf(x) + sp.atan(y),
])
def test_translation_matches_sympy(expr):
    X, Y = ca.SX.sym("x"), ca.SX.sym("y")
    f = ca.Function("f", [X, Y], [to_casadi(expr, {x: X, y: Y})])
    g = sp.lambdify((x, y), expr, "numpy")
    for xv, yv in [(0.7, 1.3), (-0.4, 2.1), (1.9, 0.2), (-1.5, 0.6)]:
        assert float(f(xv, yv)) == pytest.approx(float(g(xv, yv)), rel=1e-14, abs=1e-14)


def test_unknown_symbol_and_node_are_named():
    with pytest.raises(CodegenError, match="symbol z has no CasADi counterpart"):
        to_casadi(x + sp.Symbol("z"), {x: ca.SX.sym("x")})
    with pytest.raises(CodegenError, match="no CasADi translation for gamma"):
        to_casadi(sp.gamma(x), {x: ca.SX.sym("x")})


def test_shared_subexpressions_stay_shared():
    X = ca.SX.sym("x")
    common = sp.sin(x) ** 3 + sp.cos(x)
    shared = ca.Function("f", [X], [to_casadi([common * 2, common + 1], {x: X})])
    apart = ca.Function("g", [X], [ca.vertcat(to_casadi(common * 2, {x: X}), to_casadi(common + 1, {x: X}))])
    assert shared.n_instructions() < apart.n_instructions()
    assert np.allclose(np.array(shared(0.3)), np.array(apart(0.3)))
