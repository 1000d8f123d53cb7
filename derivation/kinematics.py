"""A.2, A.3 and A.7: the wheelset's motion, its angular momentum, and the creepages at the two contacts.

Reads like the appendix: degrees of freedom and constraints (A.2), angular velocity and momentum (A.3.1-A.3.5),
contact-point position vectors (A.3.6b, A.7.2, A.7.5), then the creepages as the wheel's material velocity at the
contact point, relative to the (fixed) rail, over the nominal speed (A.7.1-A.7.7).
All vectors are 3x1 columns of equilibrium-axis components.
"""
from __future__ import annotations

import sympy as sp

from .axes import axes as ax
from .axes import roll
from .ordering import SMALL_ANGLES, SMALL_RATES, eps, truncate
from .symbols import (CURVE, I_wx, I_wy, Omega0, V, a, ddt, delta_L, delta_R, kappa, phi, phidot,
                      phidot_se, psidot, r_L, r_R, s_L, s_R, ydot, z, zdot)

__all__ = [
    "betadot", "spin", "angular_velocity_body", "angular_velocity", "axis_angular_velocity",
    "angular_momentum", "angular_momentum_rate", "velocity_cg", "position_cg",
    "contact_arm_left", "contact_arm_right", "contact_velocity", "Creepages", "creepages",
    "track_frame_rate",
]

#: perturbation of the spin rate about the axle (A.2); the lateral equations use the nominal spin V/r0
betadot = sp.Symbol("betadot", real=True)
spin = Omega0 + betadot

# --- A.3.1: angular velocity --------------------------------------------------------------------------------------
#: body components (omega_x, omega_y, omega_z) of omega = phidot i'' + (Omega + betadot) j' + psidot k''
angular_velocity_body = sp.Matrix([phidot, spin + psidot * sp.sin(phi), psidot * sp.cos(phi)])
#: the same vector in equilibrium components
angular_velocity = ax.body * angular_velocity_body
#: the angular velocity of the (non-spinning) body axes, A.3.4
axis_angular_velocity = phidot * ax.i2 + psidot * ax.k3

# --- A.3.2-A.3.3: angular momentum about the centre of mass and its rate ---------------------------------------
_inertia_body = sp.diag(I_wx, I_wy, I_wx)                    # I_wz = I_wx for a wheelset
angular_momentum = ax.body * (_inertia_body * angular_velocity_body)


# --- curved track: the equilibrium axes follow the track centreline -------------------------------------------------
#: the angular velocity of the equilibrium axes when they follow a curved, canted track at the speed V: they yaw
#: at V kappa about k3 and roll at the cant's rate about i3 (first order in the cant: the yaw axis is k3)
track_frame_rate = phidot_se * ax.i3 + V * kappa * ax.k3


def angular_momentum_rate(curving: bool = False) -> sp.Matrix:
    """dH/dt in equilibrium components, exact (A.3.3): the time derivative of H's equilibrium components.

    The spin perturbation is constant in the lateral problem (its equation A.3.11 decouples), so betadot-dot = 0.
    The thesis's small-angle form is A.3.5.  With ``curving`` the equilibrium axes follow the track
    (:data:`track_frame_rate` W): the wheelset's absolute angular velocity is omega + W, and the absolute rate of
    its momentum in the moving axes is d/dt H + W x H (the frame's rates give I_wx V kappadot in yaw and the
    gyroscopic moments of the spin with the frame's yaw and roll).
    """
    if not curving:
        return angular_momentum.applyfunc(ddt)
    H = _angular_momentum_in_track_frame()
    return H.applyfunc(ddt) + track_frame_rate.cross(H)


def _angular_velocity_in_track_frame() -> sp.Matrix:
    """omega + W in equilibrium components: the wheelset's angular velocity with the track frame's rates."""
    return angular_velocity + track_frame_rate


def _angular_momentum_in_track_frame() -> sp.Matrix:
    """H = I (omega + W) in equilibrium components, the body components of W by the body axes."""
    body_rates = angular_velocity_body + ax.body.T * track_frame_rate
    return ax.body * (_inertia_body * body_rates)


# --- A.2 and A.3.6b: positions ------------------------------------------------------------------------------------
#: velocity of the centre of mass: the nominal forward speed, the lateral rate and the constrained vertical rate
velocity_cg = V * ax.i3 + ydot * ax.j3 + zdot * ax.k3
#: vertical position of the centre of mass (the no-lift constraint z(dy), A.2.1)
position_cg = z * ax.k3

#: contact points from the centre of mass (A.3.6b): R_L = (a - Delta_L) j' - r_L k', R_R = -(a + Delta_R) j' - r_R k'
contact_arm_left = (a - s_L) * ax.j1 - r_L * ax.k1
contact_arm_right = -(a + s_R) * ax.j1 - r_R * ax.k1


def contact_velocity(arm: sp.Matrix, curving: bool = False) -> sp.Matrix:
    """Velocity of the wheel's material point at the contact, v_cg + omega x R (A.7.2-A.7.7).

    The rail does not move, so this is also the velocity relative to the rail.  With ``curving`` the angular
    velocity holds the track frame's rates (omega + W x R: the wheel at the gauge's half a from the centreline
    runs a path longer or shorter by a kappa per unit length, -+ a kappa in the longitudinal creepage); the centre's
    forward speed at its lateral offset y, V (1 - kappa y), is taken as V
    (:data:`railgen.derivation.wheelset.CURVING_ASSUMPTIONS`).
    """
    w = _angular_velocity_in_track_frame() if curving else angular_velocity
    return velocity_cg + w.cross(arm)


class Creepages:
    """Longitudinal, lateral and spin creepage of both wheels (A.7.1-A.7.7), exact.

    ``xi_x = v . e1 / V``, ``xi_y = v . e2 / V``, ``xi_sp = omega . e3 / V`` with v the material velocity at the
    contact; the nominal spin V/r0 is the rolling speed, so the spin's share of xi_x is -(r/r0) (A.7.3).
    """

    def __init__(self):
        vL = contact_velocity(contact_arm_left)
        vR = contact_velocity(contact_arm_right)
        w = angular_velocity
        self.xi_xL = vL.dot(ax.e1L) / V
        self.xi_yL = vL.dot(ax.e2L) / V
        self.xi_spL = w.dot(ax.e3L) / V
        self.xi_xR = vR.dot(ax.e1R) / V
        self.xi_yR = vR.dot(ax.e2R) / V
        self.xi_spR = w.dot(ax.e3R) / V

    def as_dict(self) -> dict[str, sp.Expr]:
        """The six creepages by name (``xi_xL``, ..., ``xi_spR``)."""
        return {k: getattr(self, k) for k in ("xi_xL", "xi_yL", "xi_spL", "xi_xR", "xi_yR", "xi_spR")}


creepages = Creepages()


def _contact_velocity_horizontal(arm: sp.Matrix, curving: bool = False) -> sp.Matrix:
    v = contact_velocity(arm, curving)
    return sp.Matrix([v[0], v[1], 0])


def _spin_creepage(e3_body: sp.Matrix, e3: sp.Matrix, curving: bool = False) -> sp.Expr:
    """omega . e3 / V, each part of omega = phidot i'' + spin j' + psidot k''' dotted in the axes it lives in (with
    ``curving``, the track frame's rates W . e3 too)."""
    xi = (phidot * ax.i2.dot(e3) + spin * sp.Matrix([0, 1, 0]).dot(e3_body) + psidot * ax.k3.dot(e3)) / V
    return xi + track_frame_rate.dot(e3) / V if curving else xi


def reduced_creepages(small_contact_angles: bool = False, contact_shift: bool = False,
                      curving: bool = False) -> dict[str, sp.Expr]:
    """Creepages for small yaw and roll and small vertical velocity (A.7.10, A.7.11), or also small contact angles
    (A.7.12, A.7.13).

    Derived from the exact material-point velocities: contact shifts dropped, the contact points' vertical velocity
    (zdot + a phidot, A.7.8) neglected, then first order in the yaw and roll angles, their rates, and the lateral
    and vertical velocities over V.  With ``small_contact_angles`` the inclinations are small too (first order in
    delta_L, delta_R with phi).  With ``contact_shift`` the contact points stay where their shifts s_L, s_R put
    them (at a - s_L and -(a + s_R) from the centre, A.3.6b).  With ``curving`` the track frame's rates are in the
    angular velocity (:func:`contact_velocity`), and the curve's inputs are small quantities of the first order
    (their products with the small angles and rates are dropped).
    """
    no_shift = {} if contact_shift else {s_L: 0, s_R: 0}
    arm_L, arm_R = contact_arm_left.subs(no_shift), contact_arm_right.subs(no_shift)
    vL, vR = _contact_velocity_horizontal(arm_L, curving), _contact_velocity_horizontal(arm_R, curving)
    raw = {
        "xi_xL": vL.dot(ax.e1L) / V, "xi_yL": vL.dot(ax.e2L) / V,
        "xi_spL": _spin_creepage(roll(delta_L)[:, 2], ax.e3L, curving),
        "xi_xR": vR.dot(ax.e1R) / V, "xi_yR": vR.dot(ax.e2R) / V,
        "xi_spR": _spin_creepage(roll(-delta_R)[:, 2], ax.e3R, curving),
    }
    small = SMALL_ANGLES + SMALL_RATES + (CURVE if curving else ())
    out = {}
    for name, xi in raw.items():
        xi = truncate(xi.subs(betadot, 0), small, order=1)
        if small_contact_angles:
            e = xi.xreplace({delta_L: eps * delta_L, delta_R: eps * delta_R, phi: eps * phi})
            e = e.subs(eps, 0) + sp.diff(e, eps).subs(eps, 0)
            xi = truncate(e, small, order=1)
        out[name] = sp.expand(xi)
    return out
