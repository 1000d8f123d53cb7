"""Orders of smallness: the bookkeeping behind "small angles" and "neglecting higher order terms".

The thesis reduces its exact equations by statements such as "a small yaw and roll angle assumption reduces ... to"
(A.3.5, A.6.4, A.6.16) or "neglecting the higher order terms" (A.6.18, A.7.8).  Here each such statement is an
operation on expressions: the small quantities are multiplied by a marker ``eps``, the expression is expanded in
``eps`` and truncated, and ``eps`` is set back to one.  The contact-plane inclinations delta_L + phi and delta_R - phi
are *not* small (flange contact reaches 40 degrees and more): they are masked before marking, so that the roll angle is
small only where it stands alone.
"""
from __future__ import annotations

from typing import Iterable

import sympy as sp

from .symbols import (KINEMATIC, delta_L, delta_R, dy, phi, phidot, phiddot, psi, psiddot, psidot, y_rdot,
                      ydot, zdot)

__all__ = ["eps", "SMALL_ANGLES", "SMALL_RATES", "mask_inclinations", "unmask_inclinations", "mark",
           "truncate", "leading_order", "order_of", "drop_nonlinear_kinematics"]

eps = sp.Symbol("epsilon", positive=True)

#: yaw and roll, with their rates (A.3.5)
SMALL_ANGLES = (psi, psidot, psiddot, phi, phidot, phiddot)
#: lateral and vertical velocities, small against the forward speed V (A.7.10)
SMALL_RATES = (ydot, y_rdot, zdot)

_GL = sp.Function("gamma_L", real=True)(dy)
_GR = sp.Function("gamma_R", real=True)(dy)


def mask_inclinations(expr: sp.Expr) -> sp.Expr:
    """Hide the contact-plane inclinations delta_L + phi and delta_R - phi behind single functions."""
    return sp.sympify(expr).subs({delta_L + phi: _GL, delta_R - phi: _GR})


def unmask_inclinations(expr: sp.Expr) -> sp.Expr:
    """Undo :func:`mask_inclinations`."""
    return sp.sympify(expr).subs({_GL: delta_L + phi, _GR: delta_R - phi})


def mark(expr: sp.Expr, small: Iterable[sp.Expr], masked: bool = True) -> sp.Expr:
    """Multiply every occurrence of the ``small`` quantities by ``eps``.

    With ``masked`` (the default) the inclinations delta_L + phi, delta_R - phi are hidden first, so they stay finite.
    """
    e = mask_inclinations(expr) if masked else sp.sympify(expr)
    return e.xreplace({s: eps * s for s in small})


def _taylor(expr: sp.Expr, order: int) -> list[sp.Expr]:
    terms, d = [], expr
    for k in range(order + 1):
        terms.append(d.subs(eps, 0) / sp.factorial(k))
        if k < order:
            d = sp.diff(d, eps)
    return terms


def truncate(expr: sp.Expr, small: Iterable[sp.Expr], order: int = 1) -> sp.Expr:
    """Expand in the ``small`` quantities together and keep the terms up to ``order``.

    Example: ``truncate(sin(psi) * cos(phi), SMALL_ANGLES)`` is ``psi``.
    """
    coeffs = _taylor(mark(expr, small), order)
    return unmask_inclinations(sp.Add(*coeffs))


def order_of(expr: sp.Expr, small: Iterable[sp.Expr], highest: int = 3) -> int | None:
    """The lowest order in ``small`` at which ``expr`` does not vanish (None if zero up to ``highest``)."""
    for k, c in enumerate(_taylor(mark(expr, small), highest)):
        if sp.simplify(c) != 0:
            return k
    return None


def leading_order(expr: sp.Expr, small: Iterable[sp.Expr], highest: int = 3, masked: bool = True) -> sp.Expr:
    """The lowest-order non-vanishing term of ``expr`` in the ``small`` quantities (A.6.4: "small angles")."""
    small = tuple(small)
    for c in _taylor(mark(expr, small, masked), highest):
        c = sp.simplify(c)
        if c != 0:
            return unmask_inclinations(c)
    return sp.Integer(0)


def _motion_degree(term: sp.Expr, motion: tuple) -> int:
    degree = 0
    for base, power in term.as_powers_dict().items():
        if base in motion:
            degree += int(power)
        elif base.has(*motion):
            raise ValueError(f"motion variable inside {base}: expand in the small quantities first")
    return degree


def drop_nonlinear_kinematics(expr: sp.Expr) -> sp.Expr:
    """Keep only the terms of degree 0 and 1 in the motion variables (displacements enter through the geometry).

    Below the general level the creepages are linear in the motion (A.7.10): products such as psi * psidot are of
    second order and dropped.  The excursion itself is not a motion variable here: its nonlinearity is the geometry's.
    """
    motion = tuple(s for s in KINEMATIC if expr.has(s))
    if not motion:
        return expr
    e = sp.expand(expr)
    return sp.Add(*[term for term in sp.Add.make_args(e) if _motion_degree(term, motion) <= 1])
