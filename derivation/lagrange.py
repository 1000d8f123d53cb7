"""The Lagrangian route to the wheelset's inertial and gyroscopic terms: an independent check of A.3.3-A.3.5.

Newton-Euler (``kinematics.angular_momentum_rate``) differentiates the angular momentum vector.  Here the same terms
come from the kinetic energy alone, T = M |v|^2 / 2 + omega_b . I omega_b / 2, through Lagrange's generalised inertia
forces Q_q = d/dt (dT/dq_dot) - dT/dq.  For a rigid body Q_q equals (dH/dt) . (d omega / d q_dot), so the two routes
must agree exactly; truncated to the thesis's order they give A.3.5 and the yaw gyroscopic term I_wy (V/r0) phidot of
A.6.19.  With the no-lift constraints (A.2) the generalised coordinates are the excursion and the yaw.
"""
from __future__ import annotations

import sympy as sp

from .kinematics import spin
from .symbols import (I_wx, I_wy, M, V, ddt, dy, dydot, dyddot, phi, phidot, phiddot, psi, psidot, ydot, z, zdot,
                      zddot)

__all__ = ["kinetic_energy", "generalised_inertia", "Phi", "Z", "constrained_kinetic_energy",
           "constrained_generalised_inertia"]


def kinetic_energy() -> sp.Expr:
    """T of the free wheelset: translation at (V, ydot, zdot) and rotation with body rates (A.3.1) at spin V/r0."""
    omega_b = sp.Matrix([phidot, spin + psidot * sp.sin(phi), psidot * sp.cos(phi)])
    inertia = sp.diag(I_wx, I_wy, I_wx)
    return (M * (V**2 + ydot**2 + zdot**2) + (omega_b.T * inertia * omega_b)[0]) / 2


def generalised_inertia() -> dict[str, sp.Expr]:
    """Lagrange's generalised inertia forces of the rotation, for roll, yaw (coordinates phi, psi).

    Returns ``{"roll": Q_phi, "yaw": Q_psi}``; the spin rate is held at its value (beta_ddot = 0, as in A.3.10).
    """
    T = kinetic_energy()
    q_phi = ddt(sp.diff(T, phidot)) - sp.diff(T, phi)
    q_psi = ddt(sp.diff(T, psidot)) - sp.diff(T, psi)
    return {"roll": sp.expand(q_phi), "yaw": sp.expand(q_psi)}


#: roll and vertical displacement as functions of the excursion only (the constraints of A.2 in closed form)
Phi = sp.Function("Phi", real=True)(dy)
Z = sp.Function("Z", real=True)(dy)


def constrained_kinetic_energy() -> sp.Expr:
    """T with the no-lift constraints phi = Phi(dy), z = Z(dy) (A.2.1, A.2.2), coordinates dy and psi (y_r = 0)."""
    rates = {phidot: sp.diff(Phi, dy) * dydot, zdot: sp.diff(Z, dy) * dydot, ydot: dydot}
    return kinetic_energy().subs(rates).subs(phi, Phi)


def constrained_generalised_inertia() -> dict[str, sp.Expr]:
    """Lagrange's generalised inertia forces of the constrained wheelset: ``{"lateral": Q_dy, "yaw": Q_psi}``."""
    T = constrained_kinetic_energy()
    q_dy = ddt(sp.diff(T, dydot)) - sp.diff(T, dy)
    q_psi = ddt(sp.diff(T, psidot)) - sp.diff(T, psi)
    return {"lateral": sp.expand(q_dy), "yaw": sp.expand(q_psi)}


def constraint_rates() -> dict:
    """phi, its rates, and z's rates in terms of the excursion (for comparing with Newton-Euler)."""
    return {phidot: sp.diff(Phi, dy) * dydot, phiddot: sp.diff(Phi, dy, 2) * dydot**2 + sp.diff(Phi, dy) * dyddot,
            zdot: sp.diff(Z, dy) * dydot, zddot: sp.diff(Z, dy, 2) * dydot**2 + sp.diff(Z, dy) * dyddot,
            phi: Phi, z: Z}
