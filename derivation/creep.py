"""Creep laws: Kalker's linear theory (A.8.1-A.8.3) and the heuristic saturation of A.9 (A.9.4-A.9.6).

Both are given twice: as sympy expressions, for the derivation and for code generation (Piecewise becomes an
``if_else``), and the saturation also as a vectorised numpy function for numerical models and tests.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from .symbols import f11, f12, f22, f33

__all__ = ["CreepLaw", "LINEAR_KALKER", "HEURISTIC_SATURATION", "CREEP_LAWS", "kalker_linear",
           "saturation_factor", "saturated_forces", "saturated_forces_numeric", "creep_law"]


def kalker_linear(xi_x, xi_y, xi_sp):
    """Linear (unlimited) Kalker creep forces (A.8.1-A.8.3).

    Parameters
    ----------
    xi_x, xi_y, xi_sp : sympy.Expr
        Longitudinal, lateral and spin creepage of one wheel.

    Returns
    -------
    tuple of sympy.Expr
        ``(F_x, F_y, M_z)``: F_x = -f33 xi_x, F_y = -f11 xi_y - f12 xi_sp, M_z = f12 xi_y - f22 xi_sp.
    """
    return -f33 * xi_x, -f11 * xi_y - f12 * xi_sp, f12 * xi_y - f22 * xi_sp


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


@dataclass(frozen=True)
class CreepLaw:
    """A named creep force law.

    Attributes
    ----------
    name : str
        ``"linear_kalker"`` or ``"heuristic_saturation"``.
    equations : str
        The seed's equation numbers.
    saturated : bool
        Whether the longitudinal and lateral forces are limited by mu N (A.9).
    description : str
        One line for listings.
    """

    name: str
    equations: str
    saturated: bool
    description: str


LINEAR_KALKER = CreepLaw("linear_kalker", "A.8.1-A.8.3", False, "Kalker's linear theory, unlimited")
HEURISTIC_SATURATION = CreepLaw("heuristic_saturation", "A.9.4-A.9.6", True,
                                "linear Kalker forces limited by mu N (Vermeulen-Johnson cubic, A.9)")
CREEP_LAWS = {law.name: law for law in (LINEAR_KALKER, HEURISTIC_SATURATION)}


def creep_law(name: str) -> CreepLaw:
    """Look up a creep law by name; an unknown name is an error that lists the known ones."""
    try:
        return CREEP_LAWS[name]
    except KeyError:
        raise ValueError(f"unknown creep law {name!r}; known creep laws: {', '.join(CREEP_LAWS)}") from None
