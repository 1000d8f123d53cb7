"""A.3, A.4 and A.6: the wheelset's Newton-Euler equations, its normal loads, and the final lateral and yaw equations.

The order follows Appendix A: forces and moments on the free body (A.3.6-A.3.12), the normal loads from the vertical
and roll equations (A.4.3-A.4.6), the gravitational stiffness force and moment (A.6.3-A.6.17), and the lateral and yaw
equations of A.6.18-A.6.19.  Every approximation on the way is a named step (see :data:`GENERAL_ASSUMPTIONS`) applied
to the exact equations, so the general equations are derived, not typed in.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from . import contact as ct
from .axes import axes as ax
from .contact_model import ROLL_LEVERS
from .kinematics import angular_momentum_rate, betadot, contact_arm_left, contact_arm_right
from .ordering import SMALL_ANGLES, eps, leading_order, mark, truncate, unmask_inclinations
from .symbols import (CREEP_FORCES, CURVE, Delta_c, Delta_cpsi, Delta_L, Delta_psi, F_susp_x, F_susp_y, F_susp_z,
                      L_A, M, M_susp_x, M_susp_y, M_susp_z, V, a, g, kappa, phi_se, s_L, s_R, yddot, zddot)

__all__ = [
    "tau_inertia", "tau_vertical_creep", "tau_creep_moment", "tau_suspension", "NORMAL_LOAD_TAGS",
    "Fz_star", "Mphi_star", "newton_euler", "normal_load_problem", "normal_loads", "Assumption",
    "GENERAL_ASSUMPTIONS", "GeneralEquations", "general_equations", "gravitational_definitions",
    "CONTACT_SHIFT_LIFTS", "ROLL_LEVERS", "CURVING_ASSUMPTIONS", "NO_CURVE", "wheel_forces",
]

# Tags on the contributions to the normal-load problem, so that A.6.5-A.6.8 and A.6.13 can remove them by name.
tau_inertia = sp.Symbol("tau_inertia")                 # M z'' and dH/dt . i''' in the vertical and roll equations
tau_vertical_creep = sp.Symbol("tau_vertical_creep")   # vertical components of the creep forces
tau_creep_moment = sp.Symbol("tau_creep_moment")       # spin creep moments
tau_suspension = sp.Symbol("tau_suspension")           # suspension force and moment (zero at equilibrium)
NORMAL_LOAD_TAGS = (tau_inertia, tau_vertical_creep, tau_creep_moment, tau_suspension)

#: right-hand sides of the normal-load problem: n_L + n_R = F_z*, roll moment of the normal forces = M_phi* (A.4)
Fz_star, Mphi_star = sp.symbols("F_z^* M_phi^*", real=True)


@dataclass(frozen=True)
class Assumption:
    """One named approximation of the derivation.

    Attributes
    ----------
    name : str
        Short identifier (used by ``railgen equations`` and in comparisons).
    statement : str
        What is assumed, in words.
    seed : str
        Where the thesis states it.
    """

    name: str
    statement: str
    seed: str


GENERAL_ASSUMPTIONS = (
    Assumption("no_contact_shift", "the contact points' lateral shifts Delta_L, Delta_R are small against a", "A.6.18"),
    Assumption("quasi_static_normal_load",
               "in the normal-load problem the inertia, the suspension's vertical force and roll moment (zero at "
               "equilibrium), the creep forces' vertical components and the spin moments are neglected, so F_z* = L_A",
               "A.6.5-A.6.8, A.6.13"),
    Assumption("normal_load_arms_leading_order",
               "the arms of the normal-load problem and of the normal forces are taken to leading order in the small "
               "yaw and roll angles", "A.6.4, A.6.16"),
    Assumption("one_wheel_on_flange",
               "products of both wheels' contact-angle tangents are neglected (at most one wheel is on its flange), "
               "which removes Delta_c and Delta_cpsi", "A.6.12, A.6.17"),
    Assumption("small_yaw_and_roll",
               "first order in the yaw angle and in the roll angle where it stands alone (not in delta_L + phi, "
               "delta_R - phi), with their rates; spin at its nominal value V/r0", "A.3.5, A.6.18"),
    Assumption("yaw_second_order_creep",
               "in the yaw equation, creep forces multiplied by a small angle are of higher order against a F'_x and "
               "M'_z and are neglected", "A.6.19"),
)


#: what following a curved, canted track adds to the wheelset's equations (``curving``), each a named statement;
#: every term they add vanishes with the curve's inputs kappa, kappadot, phi_se, phidot_se (the tangent track)
CURVING_ASSUMPTIONS = (
    Assumption("track_frame",
               "the equilibrium axes follow the track centreline at the speed V: they yaw at V kappa and roll with the "
               "cant phi_se, so the wheelset's angular velocity holds the frame's rates and its centre the curve's "
               "centripetal acceleration V^2 kappa", "issue 25 (the thesis's axes on a curved track)"),
    Assumption("small_curve_inputs",
               "first order in the curvature, its rate, the cant and its rate: their products with each other and "
               "with the small angles and rates are neglected (cos phi_se = 1, sin phi_se = phi_se)",
               "issue 25"),
    Assumption("normal_axle_load",
               "the axle load L_A acts normal to the track plane; the wheelset's own weight has the component "
               "M g phi_se in it (the other bodies' weights reach the wheelset through the suspension)", "issue 25"),
    Assumption("offset_path_neglected",
               "the centre's forward speed at its lateral offset, V (1 - kappa y), is taken as V (kappa y is small "
               "against the gauge's a kappa in the longitudinal creepages)", "issue 25"),
    Assumption("clothoid_rates",
               "the curvature and the cant are linear in the arclength along each segment (clothoid transitions): "
               "their second rates vanish", "issue 25"),
)


def _residuals(arm_left: sp.Matrix, arm_right: sp.Matrix, tagged: bool,
               curving: bool = False) -> tuple[sp.Matrix, sp.Matrix]:
    """Translational and rotational residuals (inertia minus applied), A.3.7-A.3.12, with optional tags; with
    ``curving``, in the axes that follow a curved, canted track (:data:`CURVING_ASSUMPTIONS`)."""
    tin, tvc, tcm, ts = NORMAL_LOAD_TAGS if tagged else (1, 1, 1, 1)
    vert = sp.diag(1, 1, tvc)
    FL, FR = vert * ct.creep_force_left, vert * ct.creep_force_right
    NL, NR = ct.normal_force_left, ct.normal_force_right
    F_susp = sp.Matrix([F_susp_x, F_susp_y, ts * F_susp_z])
    M_susp = sp.Matrix([ts * M_susp_x, M_susp_y, M_susp_z])
    weight = -L_A * ax.k3                                                    # axle load (A.3.9)
    acceleration = sp.Matrix([0, yddot, tin * zddot])                        # longitudinal motion decouples (A.6)
    forces = FL + FR + NL + NR + F_susp + weight
    if curving:
        acceleration += V**2 * kappa * ax.j3                                 # the frame's centripetal acceleration
        forces += M * g * phi_se * ax.j3                                     # the wheelset's weight in the track plane
    moments = (arm_left.cross(FL + NL) + arm_right.cross(FR + NR)
               + tcm * (ct.creep_moment_left + ct.creep_moment_right) + M_susp)
    H_rate = angular_momentum_rate(curving).subs(betadot, 0)
    H_rate = sp.Matrix([tin * H_rate[0], H_rate[1], H_rate[2]])
    return M * acceleration - forces, H_rate - moments


def newton_euler(contact_shift: bool = True) -> dict[str, sp.Expr]:
    """The six Newton-Euler equations of the wheelset in the equilibrium axes (A.3.7-A.3.12), as residuals.

    Parameters
    ----------
    contact_shift : bool
        Keep the contact points' lateral shifts (the thesis's Delta_L, Delta_R of A.3.6b).

    Returns
    -------
    dict
        ``longitudinal``, ``lateral``, ``vertical``, ``roll``, ``spin``, ``yaw``: inertia minus applied forces, in
        terms of the normal-force vertical components ``n_L``, ``n_R`` (unknowns of the normal-load problem).
    """
    arms = _arms(contact_shift)
    trans, rot = _residuals(*arms, tagged=False)
    names = ("longitudinal", "lateral", "vertical", "roll", "spin", "yaw")
    return dict(zip(names, [*trans, *rot]))


def _arms(contact_shift: bool) -> tuple[sp.Matrix, sp.Matrix]:
    if contact_shift:
        return contact_arm_left, contact_arm_right
    return contact_arm_left.subs({s_L: 0, s_R: 0}), contact_arm_right.subs({s_L: 0, s_R: 0})


def normal_load_problem(arm_left: sp.Matrix, arm_right: sp.Matrix,
                        tags: dict | None = None) -> tuple[sp.Matrix, sp.Matrix, sp.Expr, sp.Expr]:
    """The vertical (A.3.9) and roll (A.3.10) equations as a linear problem A n = (F_z*, M_phi*) in n_L, n_R.

    Returns ``(A, n, F_z*, M_phi*)`` with the right-hand sides as expressions (tags applied).
    """
    trans, rot = _residuals(arm_left, arm_right, tagged=True)
    if tags:
        trans, rot = trans.subs(tags), rot.subs(tags)
    vertical, roll_ = trans[2], rot[0]
    n = sp.Matrix([ct.n_L, ct.n_R])
    zero = {ct.n_L: 0, ct.n_R: 0}
    F_rhs, M_rhs = vertical.subs(zero), roll_.subs(zero)
    A = sp.Matrix([[-sp.diff(vertical, ct.n_L), -sp.diff(vertical, ct.n_R)],
                   [-sp.diff(roll_, ct.n_L), -sp.diff(roll_, ct.n_R)]])
    return A, n, F_rhs, M_rhs


def normal_loads(A: sp.Matrix) -> tuple[sp.Expr, sp.Expr]:
    """Solve A n = (F_z*, M_phi*) by Cramer's rule (A.4.3, A.4.4): n_L = N_L cos(delta_L+phi), n_R = N_R cos(...)."""
    det = A.det()
    n_L = (Fz_star * A[1, 1] - A[0, 1] * Mphi_star) / det
    n_R = (A[0, 0] * Mphi_star - A[1, 0] * Fz_star) / det
    return n_L, n_R


def _drop_tangent_products(numerator: sp.Expr) -> sp.Expr:
    """Remove the terms with both contact-angle tangents (the Delta_c and Delta_cpsi parts, A.6.11, A.6.17)."""
    e = sp.expand(numerator)
    return sp.Add(*[term for term in sp.Add.make_args(e) if not (term.has(ct.tan_L) and term.has(ct.tan_R))])


def _split_numerator(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """Write expr = (F_z* p + M_phi* q)/D and return (p, q, D)."""
    num, den = sp.fraction(sp.together(expr))
    num = sp.expand(num)
    return num.coeff(Fz_star), num.coeff(Mphi_star), den


@dataclass(frozen=True)
class GeneralEquations:
    """The general wheelset equations (A.6.18, A.6.19) and what they were built from.

    Attributes
    ----------
    lateral, yaw : sympy.Expr
        Residuals (inertia minus applied forces) of the lateral and yaw equations, with the creep forces as symbols
        and the gravitational functions Delta_L, Delta_psi as named functions of the excursion.
    definitions : dict
        Named geometric function -> its derived expression in the rail geometry (A.6.9-A.6.11, A.6.17).
    normal_load_static : tuple
        (n_L, n_R): the static vertical components of the normal loads (A.4.5, A.4.6), for the creep saturation.
    assumptions : tuple of Assumption
    """

    lateral: sp.Expr
    yaw: sp.Expr
    definitions: dict
    normal_load_static: tuple
    assumptions: tuple


def gravitational_definitions() -> dict:
    """Derive Delta_L, Delta_psi, Delta_c, Delta_cpsi (A.6.9-A.6.11, A.6.17) from the normal-load solution.

    The normal-load problem with leading-order arms (A.6.4) is solved by Cramer's rule; the net lateral component of
    the normal forces, F_grav = -(N_L + N_R) . j''' (A.6.3), is F_z* (Delta_L + Delta_c/a) + (M_phi*/a) Delta_psi, and
    their yaw moment is -a psi [F_z* (Delta_psi - Delta_cpsi) + (M_phi*/a) Delta_L] (A.6.16).
    """
    return _gravitational()[0]


def _normal_force_balance(arm_left, arm_right):
    """The normal loads of the quasi-static problem with these contact arms (Cramer's rule), and the normal
    forces' net lateral force (A.6.3) and yaw moment (A.6.15): ``(F_grav, M_grav, n_L, n_R)``."""
    A, _, _, _ = normal_load_problem(arm_left, arm_right)
    nL, nR = normal_loads(A)
    NL = ct.normal_force_left.subs(ct.n_L, nL)
    NR = ct.normal_force_right.subs(ct.n_R, nR)
    F_grav = -(NL[1] + NR[1])                                                  # A.6.3
    M_grav = -(arm_left.cross(NL)[2] + arm_right.cross(NR)[2])                 # A.6.15
    return F_grav, M_grav, nL, nR


@lru_cache(maxsize=None)
def _gravitational():
    F_grav, M_grav, nL, nR = _normal_force_balance(*_leading_arms(contact_shift=False))
    pF, pM, D = _split_numerator(F_grav)
    qF, qM, E = _split_numerator(M_grav)
    psi_factor = -a * SMALL_ANGLES[0]
    definitions = {
        Delta_L: _drop_tangent_products(pF) / D,                               # A.6.9
        Delta_psi: a * pM / D,                                                 # A.6.10
        Delta_c: a * (pF - _drop_tangent_products(pF)) / D,                    # A.6.11
        Delta_cpsi: -(sp.expand(qF / psi_factor) - _drop_tangent_products(sp.expand(qF / psi_factor))) / E,  # A.6.17
    }
    # the yaw moment's coefficients must be the same functions (a check on the derivation, not an assumption)
    yaw_F = _drop_tangent_products(sp.expand(qF / psi_factor)) / E
    yaw_M = a * sp.expand(qM / psi_factor) / E
    assert sp.simplify(yaw_F - definitions[Delta_psi]) == 0, "A.6.16: yaw moment coefficient is not Delta_psi"
    assert sp.simplify(yaw_M - definitions[Delta_L]) == 0, "A.6.16: yaw moment coefficient is not Delta_L"
    named_F_grav = Fz_star * Delta_L + Mphi_star * Delta_psi / a                   # A.6.12
    named_M_grav = psi_factor * (Fz_star * Delta_psi + Mphi_star * Delta_L / a)     # A.6.16 without Delta_cpsi
    static = tuple(sp.simplify(n.subs({Fz_star: L_A, Mphi_star: 0})) for n in (nL, nR))   # A.4.5, A.4.6
    return definitions, named_F_grav, named_M_grav, static


def _leading_arms(contact_shift: bool = False) -> tuple[sp.Matrix, sp.Matrix]:
    """Contact arms (without or with the contact shifts), each component to leading order in the small angles
    (A.6.4)."""
    left, right = _arms(contact_shift=contact_shift)
    return (left.applyfunc(lambda c: leading_order(c, SMALL_ANGLES)),
            right.applyfunc(lambda c: leading_order(c, SMALL_ANGLES)))




def _normal_load_arms(roll_lever: str = "exact") -> tuple[sp.Matrix, sp.Matrix]:
    """The contact arms of the normal-load problem with the contact shifts: leading order in the small angles, and
    without the rolling radii for ``roll_lever = "lateral"``."""
    from .symbols import r_L, r_R
    if roll_lever not in ROLL_LEVERS:
        raise ValueError(f"roll_lever {roll_lever!r}: use {' or '.join(ROLL_LEVERS)}")
    left, right = _leading_arms(contact_shift=True)
    if roll_lever == "lateral":
        left, right = left.subs({r_L: 0}), right.subs({r_R: 0})
    return left, right


@lru_cache(maxsize=None)
def _gravitational_at_contact(roll_lever: str = "exact"):
    """The normal forces' lateral force and yaw moment with the contact points where they are (contact shifts
    kept), from the exact solution of the quasi-static normal-load problem (no tangent products dropped).

    Returns ``(F_grav, M_grav, (n_L, n_R) static)`` in terms of F_z*, M_phi* and the rail geometry with the
    contact shifts s_L, s_R (a - s_L and a + s_R are the contact points' lateral distances from the centre).
    With ``roll_lever = "lateral"`` the roll balance takes the contact forces' lateral components without their
    lever r (:data:`ROLL_LEVERS`); the yaw moment is the same either way (the rolling radius is not its lever).
    """
    F_grav, M_grav, nL, nR = _normal_force_balance(*_normal_load_arms(roll_lever))
    static = tuple(n.subs({Fz_star: L_A, Mphi_star: 0}) for n in (nL, nR))     # A.4.5, A.4.6 at the contacts
    return F_grav, M_grav, static


#: the assumptions of the general level that keeping the contact points where the table puts them lifts
CONTACT_SHIFT_LIFTS = ("no_contact_shift", "one_wheel_on_flange")


def _drop_small_creep_terms(expr: sp.Expr, small=SMALL_ANGLES) -> sp.Expr:
    """Yaw: first order in the small angles, without creep forces multiplied by a small angle (A.6.19)."""
    e = mark(expr, small)
    c0 = e.subs(eps, 0)
    c1 = sp.expand(sp.diff(e, eps).subs(eps, 0))
    c1 = sp.Add(*[term for term in sp.Add.make_args(c1) if not term.has(*CREEP_FORCES)])
    return unmask_inclinations(c0 + c1)


#: the curve's inputs at zero: the tangent track
NO_CURVE = {c: sp.Integer(0) for c in CURVE}


@lru_cache(maxsize=None)
def general_equations(contact_shift: bool = False, roll_lever: str = "exact", curving: bool = False) -> GeneralEquations:
    """Derive the general lateral and yaw equations A.6.18, A.6.19 from the Newton-Euler equations.

    Steps, each an entry of :data:`GENERAL_ASSUMPTIONS`: drop the contact shifts; solve the quasi-static normal-load
    problem with leading-order arms; express the normal forces through the gravitational stiffness functions without
    the tangent products; keep first order in yaw and roll; in yaw drop creep forces times small angles.

    Parameters
    ----------
    contact_shift : bool
        Keep the contact points' lateral shifts s_L, s_R (A.3.6b: the contact points at a - s_L and -(a + s_R)
        from the centre, where a contact table puts them): the creep forces' moments and the normal-load problem
        use those arms, and the normal forces are written by the exact solution of the normal-load problem (no
        tangent products dropped), so the ``no_contact_shift`` and ``one_wheel_on_flange`` assumptions
        (:data:`CONTACT_SHIFT_LIFTS`) are not made.  The equations then use no named gravitational functions.
    roll_lever : {"exact", "lateral"}
        With the contact shifts: the levers of the contact forces in the roll balance of the normal-load problem
        (:data:`ROLL_LEVERS`).
    curving : bool
        In the axes that follow a curved, canted track (:data:`CURVING_ASSUMPTIONS`): the curve's inputs
        kappa, kappadot, phi_se, phidot_se are small quantities of the first order beside the small angles.  The
        normal-load problem is the tangent track's (its curve terms are inertial and drop with the quasi-static
        assumption).  The tangent track's equations are the curved ones with the curve's inputs at zero (every
        term the curve adds vanishes with them), so one derivation serves both.
    """
    if not curving:
        g = general_equations(contact_shift, roll_lever, True)
        return GeneralEquations(lateral=g.lateral.xreplace(NO_CURVE), yaw=g.yaw.xreplace(NO_CURVE),
                                definitions=g.definitions, normal_load_static=g.normal_load_static,
                                assumptions=tuple(a for a in g.assumptions if a not in CURVING_ASSUMPTIONS))
    if roll_lever != "exact" and not contact_shift:
        raise ValueError("roll_lever 'lateral' is an option of the contact points at their table positions "
                         "(contact_shift)")
    if contact_shift:
        F_grav, M_grav, static = _gravitational_at_contact(roll_lever)
        definitions = {}
        arm_left, arm_right = _normal_load_arms(roll_lever)
    else:
        definitions, F_grav, M_grav, static = _gravitational()
        arm_left, arm_right = _leading_arms(contact_shift)
    quasi_static = {tag: 0 for tag in NORMAL_LOAD_TAGS}
    _, _, F_rhs, M_rhs = normal_load_problem(arm_left, arm_right, quasi_static)
    normal_rhs = {Fz_star: F_rhs, Mphi_star: M_rhs}                              # F_z* = L_A (A.6.13), A.6.7

    trans, rot = _residuals(*_arms(contact_shift=contact_shift), tagged=False, curving=curving)
    small = SMALL_ANGLES + (CURVE if curving else ())
    no_normal = {ct.n_L: 0, ct.n_R: 0}
    # Lateral (A.6.1): Newton in j''' with the normal forces' lateral components written as -F_grav
    lateral = trans[1].subs(no_normal) + F_grav.subs(normal_rhs)
    lateral = sp.expand(truncate(lateral, small, order=1))
    # Yaw (A.6.2): Euler in k''' with the normal forces' moment written as -M_grav
    yaw_ = rot[2].subs(no_normal) + M_grav.subs(normal_rhs)
    yaw_ = sp.expand(_drop_small_creep_terms(yaw_, small))
    assumptions = tuple(a for a in GENERAL_ASSUMPTIONS if not (contact_shift and a.name in CONTACT_SHIFT_LIFTS))
    if curving:
        assumptions += CURVING_ASSUMPTIONS
    return GeneralEquations(lateral=lateral, yaw=yaw_, definitions=definitions,
                            normal_load_static=static, assumptions=assumptions)


@lru_cache(maxsize=None)
def wheel_forces(contact_shift: bool = False, roll_lever: str = "exact") -> dict:
    """Each wheel's forces from its rail, in the track axes, as the general equations have them (on a curved track).

    Y is the lateral force in the track plane (positive towards +j): the wheel's creep forces' component and its
    normal force's, -n tan(inclination) on the left wheel; Q is the wheel load, the normal force's component normal
    to the track plane, n_L or n_R of the quasi-static normal-load problem (A.4.3-A.4.6, A.6.5-A.6.8, A.6.13: the
    creep forces' components normal to the track neglected).  Y is first order in the small angles and the curve's
    inputs, as the lateral equation.  With ``contact_shift`` the two wheels' Y sum to the normal and creep forces of
    the lateral equation exactly; without, the lateral equation drops the products of both wheels' contact-angle
    tangents (``one_wheel_on_flange``, A.6.12) and the wheels' exact Y sum to it up to those.

    Returns
    -------
    dict
        ``Y_L``, ``Y_R``, ``Q_L``, ``Q_R`` in the creep force symbols and the rail geometry.
    """
    arm_left, arm_right = _normal_load_arms(roll_lever) if contact_shift else _leading_arms(False)
    A, _, F_rhs, M_rhs = normal_load_problem(arm_left, arm_right, {tag: 0 for tag in NORMAL_LOAD_TAGS})
    rhs = {Fz_star: F_rhs, Mphi_star: M_rhs}
    nL, nR = (n.subs(rhs) for n in normal_loads(A))
    small = SMALL_ANGLES + CURVE
    out = {}
    for side, creep, normal, n in (("L", ct.creep_force_left, ct.normal_force_left.subs(ct.n_L, nL), nL),
                                   ("R", ct.creep_force_right, ct.normal_force_right.subs(ct.n_R, nR), nR)):
        out[f"Y_{side}"] = sp.expand(truncate(creep[1] + normal[1], small, order=1))
        out[f"Q_{side}"] = n
    return out
