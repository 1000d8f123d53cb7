"""Creep laws: Kalker's linear theory (A.8.1-A.8.3), the heuristic saturation of A.9 (A.9.4-A.9.6) and Polach's
method (not in the seed).

Each is given as sympy expressions, for the derivation and for code generation (Piecewise becomes an ``if_else``),
and the two nonlinear laws also as vectorised numpy functions for numerical models and tests.

Polach's method (O. Polach, "A fast wheel-rail forces calculation computer code", Vehicle System Dynamics 33 Suppl.
(1999) 728-739; "Creep forces in simulations of traction vehicles running on adhesion limit", Wear 258 (2005)
992-1000) limits the resultant creep force by

    F = (2 Q mu / pi) (k_A eps / (1 + (k_A eps)^2) + arctan(k_S eps)),    eps = pi F' / (4 mu Q),

with F' the linear Kalker (unlimited) resultant, Q the normal load, k_A and k_S the reduction factors of the
adhesion and slip areas (k_S <= k_A <= 1; 1 and 1 in the 1999 method) and the friction coefficient falling with the
slip velocity w (Wear 2005): mu = mu_0 ((1 - A) exp(-B w) + A).  As for A.9.6, both components are scaled by
k = F / F' and the spin moment stays linear.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from .symbols import f11, f12, f22, f33

__all__ = ["CreepLaw", "LINEAR_KALKER", "HEURISTIC_SATURATION", "POLACH", "CREEP_LAWS", "kalker_linear",
           "saturation_factor", "saturated_forces", "saturated_forces_numeric", "polach_factor", "polach_forces",
           "polach_friction", "slip_norm", "polach_factor_numeric", "polach_forces_numeric",
           "polach_friction_numeric", "POLACH_DRY", "POLACH_WET", "creep_law", "CREEP_LAW_ALIASES"]


def kalker_linear(xi_x, xi_y, xi_sp, coefficients=None, spin_moment: bool = True):
    """Linear (unlimited) Kalker creep forces (A.8.1-A.8.3).

    Parameters
    ----------
    xi_x, xi_y, xi_sp : sympy.Expr
        Longitudinal, lateral and spin creepage of one wheel.
    coefficients : tuple of sympy.Expr, optional
        (f11, f12, f22, f33) of this wheel; default the common symbols f_11, f_12, f_22, f_33 of the thesis.
    spin_moment : bool
        Keep the spin moment M_z (default); without it M_z = 0.

    Returns
    -------
    tuple of sympy.Expr
        ``(F_x, F_y, M_z)``: F_x = -f33 xi_x, F_y = -f11 xi_y - f12 xi_sp, M_z = f12 xi_y - f22 xi_sp.
    """
    c11, c12, c22, c33 = coefficients if coefficients is not None else (f11, f12, f22, f33)
    M_z = c12 * xi_y - c22 * xi_sp if spin_moment else sp.Integer(0)
    return -c33 * xi_x, -c11 * xi_y - c12 * xi_sp, M_z


def saturation_factor(F_bar):
    """Ratio of limited to unlimited normalised resultant creep force, F_R / F_R' (A.9.5).

    Vermeulen-Johnson: F_R = F' - F'^2/3 + F'^3/27 for F' <= 3, else 1, with F' the unlimited resultant normalised by
    mu N (the scan lost the exponents of A.9.5; this form is the one that is smooth at 3 and tends to F' as F' -> 0).
    Returns a sympy Piecewise.
    """
    F_bar = sp.sympify(F_bar)
    return sp.Piecewise((1 - F_bar / 3 + F_bar**2 / 27, F_bar <= 3), (1 / F_bar, True))


def saturated_forces(F_x, F_y, mu_N):
    """Heuristic nonlinear creep forces (A.9.4-A.9.6) from the unlimited ones, symbolic.

    The spin contribution is already in the unlimited lateral force (A.9.5 note); the spin moment stays linear.
    """
    F_bar = sp.sqrt(F_x**2 + F_y**2) / mu_N                      # A.9.4
    k = saturation_factor(F_bar)                                   # A.9.5
    return k * F_x, k * F_y                                        # A.9.6


def saturated_forces_numeric(F_x, F_y, mu_N):
    """Vectorised numpy version of :func:`saturated_forces` (A.9.4-A.9.6).

    Parameters
    ----------
    F_x, F_y : array_like
        Unlimited (linear Kalker) longitudinal and lateral creep forces.
    mu_N : array_like
        Adhesion limit mu times the normal load; must be positive.

    Returns
    -------
    tuple of numpy.ndarray
        The limited forces (F_xN, F_yN).
    """
    F_x, F_y, mu_N = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (F_x, F_y, mu_N)))
    if np.any(mu_N <= 0):
        raise ValueError("saturated_forces_numeric: mu_N (friction coefficient times normal load) must be > 0; "
                         "a wheel with no load has lifted, which the no-lift wheelset model does not cover")
    F_bar = np.hypot(F_x, F_y) / mu_N
    k = np.where(F_bar <= 3.0, 1.0 - F_bar / 3.0 + F_bar**2 / 27.0, 1.0 / np.maximum(F_bar, 3.0))
    return k * F_x, k * F_y


# --- Polach's method (1999, 2005) ----------------------------------------------------------------------------------
#: below this value of x^2 = (k_S eps)^2, arctan(x)/x is its Taylor series 1 - x^2/3 (truncation error < x^4/5 =
#: 2e-17, below rounding): no square root of (nearly) zero is formed, so the generated values and Jacobians are
#: finite at zero creepage
_ATAN_SERIES_BELOW = sp.Rational(1, 10**8)
#: the slip velocity's |xi| is taken as sqrt(|xi|^2 + s0^2) - s0 with this s0: |xi| has no derivative at 0, and the
#: falling friction would give the rhs no Jacobian at the equilibrium.  The smooth form is within s0 of |xi|
#: everywhere, so the friction is within mu_0 (1 - A) B V s0 of Polach's (< 2e-7 mu_0 at 100 mph for B = 0.6 s/m).
SLIP_NORM_SMOOTHING = sp.Rational(1, 10**8)

#: Polach (Wear 258, 2005, Table 2), dry and wet rail: k_A, k_S, mu_0, A and B (s/m, SI; railgen's descriptions take
#: B as a quantity, e.g. ``"0.6 s/m"``, converted to s/in)
POLACH_DRY = {"k_A": 1.00, "k_S": 0.40, "mu_0": 0.55, "A": 0.40, "B": 0.60}
POLACH_WET = {"k_A": 0.30, "k_S": 0.10, "mu_0": 0.30, "A": 0.40, "B": 0.20}


#: added under the square root of the closed-form branch: CasADi evaluates both branches of an ``if_else`` (and a
#: zero seed times the infinite derivative of sqrt at 0 is NaN), so the root must stay away from 0 where the series
#: is selected.  Above the threshold it changes sqrt(x^2) by a relative 5e-23, below rounding.  (A Max(x^2, t) would
#: do the same, but sympy rebuilds a Max on large arguments slowly: minutes in the assembly.)
_ROOT_GUARD = sp.Rational(1, 10**30)


def _atan_ratio(x2):
    """arctan(x)/x as a function of x^2 >= 0 (the closed form; :func:`polach_factor` takes its series near 0).  The
    root is of x^2 + :data:`_ROOT_GUARD`: CasADi evaluates this branch even where it is not selected."""
    root = sp.sqrt(x2 + _ROOT_GUARD)
    return sp.atan(root) / root


def polach_factor(eps2, k_A=1, k_S=1):
    """Ratio k = F / F' of Polach's limited to the unlimited resultant creep force, from eps^2, symbolic.

    With F' = 4 mu Q eps / pi (Polach's gradient eps of the tangential stress in terms of the linear Kalker
    resultant F'), k = (k_A / (1 + k_A^2 eps^2) + k_S arctan(k_S eps) / (k_S eps)) / 2, an even function of eps:
    k = (k_A + k_S)/2 - (k_A^3 + k_S^3/3) eps^2 / 2 + (k_A^5 + k_S^5/5) eps^4 / 2 - ...  (1 - 2 eps^2/3 + ... for
    k_A = k_S = 1).

    Parameters
    ----------
    eps2 : sympy.Expr
        eps^2 = (pi F' / (4 mu Q))^2 (no square root is needed to form it).
    k_A, k_S : sympy.Expr or number
        Reduction factors of the adhesion and slip areas (Polach 2005), k_S <= k_A <= 1.

    Returns
    -------
    sympy.Expr
        A Piecewise in eps^2: the series 1 - x^2/3 of arctan(x)/x (x = k_S eps) below x^2 = 1e-8, the closed form
        above; finite, with finite derivatives, at eps = 0.
    """
    eps2 = sp.sympify(eps2)
    k_A, k_S = sp.sympify(k_A), sp.sympify(k_S)
    x2 = k_S**2 * eps2
    adhesion = k_A / (1 + k_A**2 * eps2)
    # one Piecewise for the whole factor: the residuals are expanded around it, never inside it
    # (vehicle._expand_keeping_piecewise)
    return sp.Piecewise(((adhesion + k_S * (1 - x2 / 3)) / 2, x2 < _ATAN_SERIES_BELOW),
                        ((adhesion + k_S * _atan_ratio(x2)) / 2, True))


def polach_forces(F_x, F_y, mu_N, k_A=1, k_S=1):
    """Polach's creep forces from the unlimited (linear Kalker) ones, symbolic.

    Parameters
    ----------
    F_x, F_y : sympy.Expr
        Unlimited longitudinal and lateral creep forces (the spin's contribution is in F_y, as in A.9).
    mu_N : sympy.Expr
        Friction coefficient times the normal load, mu Q (mu may fall with the slip velocity,
        :func:`polach_friction`).
    k_A, k_S : sympy.Expr or number
        Reduction factors (1, 1: Polach 1999).

    Returns
    -------
    tuple of sympy.Expr
        ``(k F_x, k F_y)``, k = :func:`polach_factor` of eps^2 = pi^2 (F_x^2 + F_y^2) / (16 (mu Q)^2).
    """
    eps2 = sp.pi**2 * (F_x**2 + F_y**2) / (16 * mu_N**2)
    k = polach_factor(eps2, k_A, k_S)
    return k * F_x, k * F_y


def polach_friction(mu_0, w, A=1, B=0):
    """Friction coefficient falling with the slip velocity (Polach 2005): mu = mu_0 ((1 - A) exp(-B w) + A).

    Parameters
    ----------
    mu_0 : sympy.Expr
        Maximum friction coefficient (at zero slip velocity).
    w : sympy.Expr
        Slip velocity magnitude [in/s].
    A, B : sympy.Expr or number
        Ratio of the friction at infinite slip velocity to mu_0, and the rate of the exponential decrease [s/in].
        A = 1 (or B = 0): constant friction mu_0.

    Returns
    -------
    sympy.Expr
    """
    return mu_0 * ((1 - sp.sympify(A)) * sp.exp(-sp.sympify(B) * w) + A)


def slip_norm(xi_x, xi_y):
    """|xi| = sqrt(xi_x^2 + xi_y^2), smoothed as sqrt(|xi|^2 + s0^2) - s0 (s0 = :data:`SLIP_NORM_SMOOTHING`) so that
    it has a derivative (zero) at zero creepage; the slip velocity is w = V |xi|.

    Parameters
    ----------
    xi_x, xi_y : sympy.Expr
        Longitudinal and lateral creepage.

    Returns
    -------
    sympy.Expr
        Zero at zero creepage, within s0 of |xi| everywhere, smooth (no branch: the square root's argument is at
        least s0^2).
    """
    s0 = SLIP_NORM_SMOOTHING
    return sp.sqrt(xi_x**2 + xi_y**2 + s0**2) - s0


def polach_factor_numeric(eps, k_A=1.0, k_S=1.0):
    """Vectorised k = F / F' of Polach's method as a function of eps >= 0 (see :func:`polach_factor`).

    Parameters
    ----------
    eps : array_like
        Polach's eps = pi F' / (4 mu Q), non-negative.
    k_A, k_S : array_like
        Reduction factors, positive.

    Returns
    -------
    numpy.ndarray
        k, equal to (k_A + k_S)/2 at eps = 0.
    """
    eps, k_A, k_S = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (eps, k_A, k_S)))
    x = k_S * eps
    x2 = x * x
    series = 1.0 - x2 / 3.0
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(x2 < float(_ATAN_SERIES_BELOW), series, np.arctan(x) / x)
    return 0.5 * (k_A / (1.0 + (k_A * eps)**2) + k_S * ratio)


def polach_forces_numeric(F_x, F_y, mu_N, k_A=1.0, k_S=1.0):
    """Vectorised numpy version of :func:`polach_forces` (Polach 1999, 2005).

    Parameters
    ----------
    F_x, F_y : array_like
        Unlimited (linear Kalker) longitudinal and lateral creep forces.
    mu_N : array_like
        Friction coefficient times the normal load, mu Q (with falling friction, mu from
        :func:`polach_friction_numeric`); must be positive.
    k_A, k_S : array_like
        Reduction factors of the adhesion and slip areas (Polach 2005), positive; 1 and 1 give the 1999 method.

    Returns
    -------
    tuple of numpy.ndarray
        The limited forces (k F_x, k F_y); the resultant tends to mu Q as the creepage grows.

    Examples
    --------
    >>> from railgen.derivation.creep import polach_forces_numeric
    >>> [round(float(f), 6) for f in polach_forces_numeric(1e-3, 0.0, 1.0)]
    [0.001, 0.0]
    """
    F_x, F_y, mu_N, k_A, k_S = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                                    for v in (F_x, F_y, mu_N, k_A, k_S)))
    if np.any(mu_N <= 0):
        raise ValueError("polach_forces_numeric: mu_N (friction coefficient times normal load) must be > 0; "
                         "a wheel with no load has lifted, which the no-lift wheelset model does not cover")
    if np.any(k_A <= 0) or np.any(k_S <= 0):
        raise ValueError("polach_forces_numeric: the reduction factors k_A, k_S must be > 0 (Polach: "
                         "k_S <= k_A <= 1)")
    eps = np.pi * np.hypot(F_x, F_y) / (4.0 * mu_N)
    k = polach_factor_numeric(eps, k_A, k_S)
    return k * F_x, k * F_y


def polach_friction_numeric(mu_0, w, A=1.0, B=0.0):
    """Vectorised :func:`polach_friction`: mu = mu_0 ((1 - A) exp(-B |w|) + A).

    Parameters
    ----------
    mu_0 : array_like
        Maximum friction coefficient.
    w : array_like
        Slip velocity (its magnitude is used), in the unit of 1/B.
    A, B : array_like
        Ratio mu(inf)/mu_0 (>= 0) and the rate of the exponential decrease (>= 0).

    Returns
    -------
    numpy.ndarray
    """
    mu_0, w, A, B = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (mu_0, w, A, B)))
    if np.any(A < 0) or np.any(B < 0):
        raise ValueError("polach_friction_numeric: A and B must be >= 0")
    return mu_0 * ((1.0 - A) * np.exp(-B * np.abs(w)) + A)


@dataclass(frozen=True)
class CreepLaw:
    """A named creep force law.

    Attributes
    ----------
    name : str
        ``"linear_kalker"``, ``"heuristic_saturation"`` or ``"polach"``.
    equations : str
        The seed's equation numbers (for Polach's method, the papers).
    saturated : bool
        Whether the longitudinal and lateral forces are limited by mu N (A.9, Polach); such a law needs the
        ``general`` level.
    description : str
        One line for listings.
    """

    name: str
    equations: str
    saturated: bool
    description: str


LINEAR_KALKER = CreepLaw("linear_kalker", "A.8.1-A.8.3", False, "Kalker's linear theory, unlimited")
HEURISTIC_SATURATION = CreepLaw("heuristic_saturation", "A.9.4-A.9.6", True,
                                "linear Kalker forces limited by mu N (Vermeulen-Johnson cubic, A.9; the law of "
                                "Shen, Hedrick and Elkins, 1983)")
POLACH = CreepLaw("polach", "Polach, VSD 33 Suppl. (1999) 728-739; Wear 258 (2005) 992-1000", True,
                  "linear Kalker forces limited by Polach's method (reduction factors k_A, k_S, friction falling "
                  "with slip velocity)")
CREEP_LAWS = {law.name: law for law in (LINEAR_KALKER, HEURISTIC_SATURATION, POLACH)}


#: other names of the laws: the saturation of A.9 (the Vermeulen-Johnson cubic of the resultant of the linear
#: forces, spin included in F_y) is the law Shen, Hedrick and Elkins published in 1983 (VSD 12 (1983) 79-83), which
#: codes such as DYTSI call SHE
CREEP_LAW_ALIASES = {"shen_hedrick_elkins": "heuristic_saturation", "she": "heuristic_saturation"}


def creep_law(name: str) -> CreepLaw:
    """Look up a creep law by name (or an alias of :data:`CREEP_LAW_ALIASES`); an unknown name is an error that
    lists the known ones."""
    try:
        return CREEP_LAWS[CREEP_LAW_ALIASES.get(name, name)]
    except KeyError:
        raise ValueError(f"unknown creep law {name!r}; known creep laws: {', '.join(CREEP_LAWS)} (and "
                         f"{', '.join(CREEP_LAW_ALIASES)} for heuristic_saturation)") from None
