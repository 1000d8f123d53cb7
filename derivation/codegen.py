"""sympy -> CasADi SX: a memoised tree walker.

Every sympy node is converted once (shared subexpressions stay shared in the SX graph).  Supported: numbers (and pi, E),
symbols (looked up in a mapping), Add, Mul, Pow, the trigonometric and exponential functions, Abs, sign, Max, Min,
Piecewise (nested ``if_else``), relationals and boolean And/Or/Not.  Anything else is an error naming the node, never
a silent fallback.
"""
from __future__ import annotations

import casadi as ca
import sympy as sp

__all__ = ["to_casadi", "CodegenError"]


class CodegenError(TypeError):
    """A sympy expression contains a node the CasADi walker does not translate."""


_FUNCS = {
    sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan, sp.asin: ca.asin, sp.acos: ca.acos, sp.atan: ca.atan,
    sp.sinh: ca.sinh, sp.cosh: ca.cosh, sp.tanh: ca.tanh, sp.exp: ca.exp, sp.log: ca.log, sp.erf: ca.erf,
    sp.Abs: ca.fabs, sp.sign: ca.sign, sp.sqrt: ca.sqrt, sp.floor: ca.floor, sp.ceiling: ca.ceil,
}


def to_casadi(exprs, mapping: dict, cache: dict | None = None):
    """Translate sympy expressions to CasADi.

    Parameters
    ----------
    exprs : sympy.Expr or sequence of sympy.Expr
    mapping : dict
        sympy Symbol -> CasADi SX (or MX) scalar.
    cache : dict, optional
        Shared memo across calls (keeps common subexpressions common).

    Returns
    -------
    casadi.SX (column) for a sequence, a scalar SX otherwise.
    """
    memo = cache if cache is not None else {}

    def walk(e):
        try:
            return memo[e]
        except KeyError:
            pass
        out = _node(e, walk, mapping)
        memo[e] = out
        return out

    if isinstance(exprs, (list, tuple)):
        return ca.vertcat(*[walk(sp.sympify(e)) for e in exprs]) if exprs else ca.SX(0, 1)
    return walk(sp.sympify(exprs))


def _fold(f, args):
    out = args[0]
    for a in args[1:]:
        out = f(out, a)
    return out


def _node(e, walk, mapping):
    if e.is_Symbol:
        try:
            return mapping[e]
        except KeyError:
            raise CodegenError(f"symbol {e} has no CasADi counterpart (not an input or parameter)") from None
    if e.is_Number:
        if e is sp.nan or e.is_infinite:
            raise CodegenError(f"non-finite number {e} in an expression")
        return float(e)
    if isinstance(e, sp.NumberSymbol):                 # pi, E, ...
        return float(e)
    if e is sp.true or e is sp.S.true:
        return 1.0
    if e is sp.false or e is sp.S.false:
        return 0.0
    if e.is_Add:
        return _fold(lambda x, y: x + y, [walk(a) for a in e.args])
    if e.is_Mul:
        return _fold(lambda x, y: x * y, [walk(a) for a in e.args])
    if e.is_Pow:
        base, ex = e.args
        b = walk(base)
        if ex.is_Integer:
            n = int(ex)
            if n == 2:
                return b * b
            if n == -1:
                return 1.0 / b
            return ca.constpow(b, float(n))
        if ex == sp.Rational(1, 2):
            return ca.sqrt(b)
        return b ** walk(ex)
    if isinstance(e, sp.Piecewise):
        out = None
        for value, cond in reversed(e.args):
            v = walk(value)
            if out is None:
                if cond is not sp.true:
                    raise CodegenError(f"Piecewise without a default branch: {e}")
                out = v
            else:
                out = ca.if_else(walk(cond), v, out)
        return out
    if isinstance(e, (sp.Max, sp.Min)):
        return _fold(ca.fmax if isinstance(e, sp.Max) else ca.fmin, [walk(a) for a in e.args])
    if isinstance(e, sp.StrictGreaterThan):
        return walk(e.lhs) > walk(e.rhs)
    if isinstance(e, sp.GreaterThan):
        return walk(e.lhs) >= walk(e.rhs)
    if isinstance(e, sp.StrictLessThan):
        return walk(e.lhs) < walk(e.rhs)
    if isinstance(e, sp.LessThan):
        return walk(e.lhs) <= walk(e.rhs)
    if isinstance(e, (sp.And, sp.Or)):
        return _fold(ca.logic_and if isinstance(e, sp.And) else ca.logic_or, [walk(a) for a in e.args])
    if isinstance(e, sp.Not):
        return ca.logic_not(walk(e.args[0]))
    f = _FUNCS.get(e.func)
    if f is not None:
        return f(*[walk(a) for a in e.args])
    raise CodegenError(f"no CasADi translation for {e.func.__name__}: {e}")
