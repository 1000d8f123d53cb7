"""A.8: the ladder of simplification levels, each derived from the general equations by its stated assumptions.

    general (A.6.18-19) --> linear_creep (A.8.4-5) --> thesis (A.8.13-14)
            \\--> small_angle (A.8.15-16) --> linear_profile (A.8.18-19) --> conical (A.8.21-24)

A level is a :class:`Level` (name, seed equations, parent, assumptions); :func:`derive` applies the chain of
assumptions from ``general`` down and returns :class:`WheelsetEquations`.  Nothing below the general equations is
typed in: the creep law is substituted, the terms are grouped by the motion variable they multiply, and each group's
geometric coefficient is reduced as the level says (and written with the thesis's named functions where it is one).
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp

from . import contact as ct
from .creep import creep_law as _creep_law
from .creep import kalker_linear, polach_forces, polach_friction, saturated_forces, slip_norm
from .kinematics import reduced_creepages
from .ordering import drop_nonlinear_kinematics, leading_order
from .contact_model import THESIS_CONTACT, ContactModel
from .symbols import (CREEP_FORCES, GEOMETRY_FUNCTIONS, KINEMATIC, NAMED_GEOMETRY, WHEEL_CREEP, I_wx, I_wy, L_A, M, f11, f12,
                      f22, f33, k_A, k_S, A_mu, B_mu, V, Delta, Delta_1, Delta_2, Delta_3, Delta_4,
                      Delta_L, Delta_N, Delta_psi, F_Lx, F_Ly, F_Rx, F_Ry, F_susp_y, M_Lz, M_Rz, M_susp_z, a, a1,
                      delta0, mu, delta_L, delta_m, delta_R, dy, lam, phi, phidot, phidot_se, r0, r_L, r_m, r_R, s_L,
                      s_R, y, y_r, y_rdot, ydot)
from .wheelset import GENERAL_ASSUMPTIONS, NO_CURVE, Assumption, general_equations

__all__ = ["Level", "WheelsetEquations", "LEVELS", "level", "derive", "named_definitions", "parity"]

_GEOMETRIC = GEOMETRY_FUNCTIONS + NAMED_GEOMETRY + (r_m, delta_m)


# --- the levels ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Level:
    """One rung of the simplification ladder of A.8.

    Attributes
    ----------
    name : str
        Identifier used by the API and ``railgen equations --level``.
    title : str
        One line, in the thesis's words.
    equations : str
        The seed's equation numbers of the lateral and yaw equations at this level.
    parent : str or None
        The level this one simplifies (None for ``general``).
    assumptions : tuple of Assumption
        What this level assumes on top of its parent.
    """

    name: str
    title: str
    equations: str
    parent: str | None
    assumptions: tuple

    def chain(self) -> list["Level"]:
        """This level and its ancestors, from ``general`` down."""
        out, lv = [], self
        while lv is not None:
            out.append(lv)
            lv = LEVELS[lv.parent] if lv.parent else None
        return out[::-1]

    def all_assumptions(self) -> list[Assumption]:
        """Every assumption from the exact Newton-Euler equations to this level, in order."""
        return [a_ for lv in self.chain() for a_ in lv.assumptions]


_LINEAR_KALKER = Assumption("linear_kalker", "creep forces by Kalker's linear theory, unlimited", "A.8.1-A.8.3")
_LINEAR_MOTION = Assumption("linear_in_motion", "products of two motion variables (psi, rates) are neglected",
                            "A.7.10")

LEVELS: dict[str, Level] = {lv.name: lv for lv in (
    Level("general", "complete nonlinear wheelset equations, creep forces as symbols", "A.6.18-A.6.19", None,
          GENERAL_ASSUMPTIONS),
    Level("linear_creep", "linear creep force/creepage, nonlinear geometry with Delta_3, Delta_4, Delta_psi",
          "A.8.4-A.8.5", "general", (
              _LINEAR_KALKER,
              Assumption("small_creepages", "creepages for small yaw, roll and lateral velocity, the contact points' "
                         "vertical velocity neglected", "A.7.10-A.7.11"),
              Assumption("nominal_radius_roll_creepage", "r_L phidot = r_R phidot = r0 phidot in the creepages (on a "
                         "curved track the cant's rate phidot_se likewise)", "A.8.4"),
              Assumption("common_normal_load_factor",
                         "both wheels' normal-load factors (1 + r Delta_psi/a) taken at the tangent-weighted mean "
                         "radius, giving one factor Delta_N = Delta_3/Delta_4 (implicit in the grouping of A.8.4)",
                         "A.8.4, A.8.10"),
              _LINEAR_MOTION)),
    Level("thesis", "the thesis's model: even functions at their nominal values, odd ones kept", "A.8.13-A.8.14",
          "linear_creep", (
              Assumption("even_functions_nominal",
                         "even functions of the excursion at their nominal values for a small nominal contact angle: "
                         "Delta_3 = Delta_4 = 1, Delta_psi = delta_0, (r_L + r_R)/2 = r0", "A.8.12-A.8.14"),)),
    Level("small_angle", "linear creep and small contact angles", "A.8.15-A.8.16", "general", (
        _LINEAR_KALKER,
        Assumption("small_contact_angle_creepages", "creepages with small contact angles", "A.7.12-A.7.13"),
        _LINEAR_MOTION,
        Assumption("small_contact_angles", "each term to leading order in the contact angles and the roll angle",
                   "A.8.15-A.8.16"))),
    Level("linear_profile", "linear creep, linear profiled wheel", "A.8.18-A.8.19", "small_angle", (
        Assumption("linear_profile", "(delta_L - delta_R)/2 = (Delta/a) dy, (r_L - r_R)/2 = lambda dy, "
                   "phi = (a1/a) dy; the means (r_L + r_R)/2, (delta_L + delta_R)/2 stay functions", "A.8.17"),)),
    Level("conical", "linear creep, conical wheel; track input on the right-hand side", "A.8.21-A.8.24",
          "linear_profile", (
              Assumption("conical_wheel", "delta_L = delta_R (Delta = 0), (r_L + r_R)/2 = r0, "
                         "(delta_L + delta_R)/2 = delta_0; a1 = lambda for a true cone", "A.8.20"),)),
)}


def level(name: str) -> Level:
    """Look up a level by name; an unknown name is an error that lists the known ones.

    Parameters
    ----------
    name : str
        A key of :data:`LEVELS`.

    Returns
    -------
    Level
    """
    try:
        return LEVELS[name]
    except KeyError:
        raise ValueError(f"unknown level {name!r}; known levels: {', '.join(LEVELS)}") from None


# --- the result --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class WheelsetEquations:
    """The lateral and yaw equations of one level.

    Attributes
    ----------
    level : Level
    lateral, yaw : sympy.Expr
        Residuals: the equation is ``residual = 0``; inertia terms positive, the suspension force F_susp_y (moment
        M_susp_z) with negative sign.  The rail's displacement y_r enters through the excursion (or, at the linear
        levels, explicitly).
    definitions : dict
        Named geometric function -> expression in the rail geometry, for every named function used.
    track_inputs : dict
        ``{"u_L": expr, "u_psi": expr}`` at the conical level (A.8.23, A.8.24), else empty: the terms of the
        residuals in y_r, ydot_r, moved to the right-hand side.
    creep_law : str
        ``linear_kalker`` (every level below ``general`` has it built in), ``heuristic_saturation`` or ``polach``.
    creep_forces : dict
        At the ``general`` level with a creep law: creep force symbol -> its expression in the motion and geometry
        (creepages A.7.10-A.7.11; for the saturation, normal loads from A.4.5-A.4.6).  Empty otherwise.
    contact : railgen.derivation.contact.ContactModel
        How the contact is modelled beyond the level (the thesis's by default).
    curving : bool
        Whether the equations are in the axes that follow a curved track (the curve's inputs kappa, kappadot,
        phi_se, phidot_se in them).
    """

    level: Level
    lateral: sp.Expr
    yaw: sp.Expr
    definitions: dict
    track_inputs: dict = field(default_factory=dict)
    creep_law: str = "linear_kalker"
    creep_forces: dict = field(default_factory=dict)
    contact: ContactModel = THESIS_CONTACT
    curving: bool = False

    def with_creep_forces(self, which: str) -> sp.Expr:
        """The ``lateral`` or ``yaw`` residual with the creep forces replaced by the level's creep law."""
        return getattr(self, which).subs(self.creep_forces)

    def equations(self) -> dict[str, sp.Eq]:
        """``{"lateral": Eq, "yaw": Eq}`` with the applied suspension force/moment (and track input) on the right."""
        out = {}
        for name, applied, key in (("lateral", F_susp_y, "u_L"), ("yaw", M_susp_z, "u_psi")):
            u = self.track_inputs.get(key)
            lhs = sp.expand(getattr(self, name) + applied + (u if u is not None else 0))
            out[name] = sp.Eq(lhs, applied + (sp.Symbol(key) if u is not None else 0))
        return out

    def terms(self, which: str) -> list[sp.Expr]:
        """The additive terms of the ``lateral`` or ``yaw`` residual."""
        return list(sp.Add.make_args(sp.expand(getattr(self, which))))

    def in_geometry(self, expr: sp.Expr) -> sp.Expr:
        """``expr`` with every named function replaced by its expression in the rail geometry."""
        return _expand_named(expr, self.definitions)


# --- named functions, parity, nominal values -----------------------------------------------------------------------
@lru_cache(maxsize=None)
def _definitions() -> dict:
    g = general_equations().definitions
    tL, tR = ct.tan_L, ct.tan_R
    q = (r_L * tL + r_R * tR) / a
    d = dict(g)
    d[Delta_N] = 2 / (2 - q)
    d[Delta_4] = (sp.cos(ct.gamma_L)**2 + sp.cos(ct.gamma_R)**2) / 2                          # A.8.11
    d[Delta_1] = (sp.sin(delta_L) * sp.cos(ct.gamma_L) - sp.sin(delta_R) * sp.cos(ct.gamma_R)) / 2   # A.8.8
    d[Delta_3] = d[Delta_N] * d[Delta_4]                                                        # A.8.10
    d[Delta_2] = d[Delta_N] * d[Delta_1]                                                        # A.8.9
    # the common-radius identity behind Delta_N: 1 + rbar Delta_psi / a = Delta_N with rbar the tangent-weighted mean
    rbar = (r_L * tL + r_R * tR) / (tL + tR)
    assert sp.simplify(1 + rbar * d[Delta_psi] / a - d[Delta_N]) == 0
    return d


def named_definitions() -> dict:
    """Every named geometric function of Appendix A with its expression in the rail geometry (A.6.9-A.8.11)."""
    return dict(_definitions())


def _expand_named(expr: sp.Expr, definitions: dict) -> sp.Expr:
    return sp.sympify(expr).subs(definitions)


_MIRROR = {r_L: r_R, r_R: r_L, delta_L: delta_R, delta_R: delta_L, phi: -phi, s_L: s_R, s_R: s_L}


@lru_cache(maxsize=None)
def parity(func: sp.Expr) -> int:
    """+1 for an even, -1 for an odd named function of the excursion (mirror symmetry of the track), 0 for neither."""
    d = _definitions()[func]
    m = d.xreplace(_MIRROR)
    if sp.simplify(m - d) == 0:
        return 1
    if sp.simplify(m + d) == 0:
        return -1
    return 0


def _mirror(expr: sp.Expr) -> sp.Expr:
    rules = dict(_MIRROR)
    rules.update({f: parity(f) * f for f in NAMED_GEOMETRY if expr.has(f)})
    rules[dy] = -dy
    return sp.sympify(expr).xreplace(rules)


def _nominal(expr: sp.Expr) -> sp.Expr:
    """Value for the centred wheelset, to leading order in the nominal contact angle (A.8.12)."""
    centred = {r_L: r0, r_R: r0, delta_L: delta0, delta_R: delta0, phi: 0, s_L: 0, s_R: 0, dy: 0}
    e = _expand_named(expr, _definitions()).xreplace(centred)
    return leading_order(sp.simplify(e), (delta0,))


# --- grouping by motion variables -------------------------------------------------------------------------------
_MONOMIAL = frozenset(KINEMATIC + CREEP_FORCES + (f11, f12, f22, f33, L_A, M, I_wx, I_wy, F_susp_y, M_susp_z))


def _groups(expr: sp.Expr) -> dict[sp.Expr, sp.Expr]:
    """Split ``expr`` into {monomial in the motion, forces and stiffness parameters: coefficient}.

    The coefficient holds the geometry and the dimensions (a, r0, V, ...): it is what a level's rule reduces.
    """
    out: dict[sp.Expr, sp.Expr] = {}
    for term in sp.Add.make_args(sp.expand(expr)):
        mono, coeff = [], []
        for factor in sp.Mul.make_args(term):
            base = factor.as_base_exp()[0]
            (mono if base in _MONOMIAL else coeff).append(factor)
        key = sp.Mul(*mono)
        out[key] = out.get(key, 0) + sp.Mul(*coeff)
    return out


def _regroup(groups: dict) -> sp.Expr:
    return sp.Add(*[mono * coeff for mono, coeff in groups.items()])


_rng = random.Random(1980)


def _numeric_ratio(num: sp.Expr, den: sp.Expr) -> float | None:
    vals = []
    for _ in range(3):
        point = {r_L: _rng.uniform(18, 22), r_R: _rng.uniform(18, 22), delta_L: _rng.uniform(0.01, 0.6),
                 delta_R: _rng.uniform(0.01, 0.6), phi: _rng.uniform(-0.01, 0.01), a: _rng.uniform(28, 31),
                 r0: _rng.uniform(19, 21)}
        try:
            v = complex(sp.N((num / den).xreplace(point)))
        except (TypeError, ZeroDivisionError):
            return None
        vals.append(v)
    if not all(abs(v - vals[0]) <= 1e-9 * max(1.0, abs(vals[0])) for v in vals) or abs(vals[0].imag) > 1e-12:
        return None
    return vals[0].real


_CANDIDATES = (Delta_4, Delta_1, Delta_L, Delta_psi)
_PRODUCTS = {Delta_N * Delta_4: Delta_3, Delta_N * Delta_1: Delta_2}


def _recognise(coeff: sp.Expr) -> sp.Expr:
    """Write a geometric coefficient with the thesis's named functions where it is one (times a number)."""
    c = sp.factor_terms(coeff)
    number, rest = c.as_coeff_Mul()
    factors = sp.Mul.make_args(rest)
    named = [f for f in factors if f in NAMED_GEOMETRY]
    dims = [f for f in factors if f not in NAMED_GEOMETRY and not f.has(*_GEOMETRIC)]
    core = sp.Mul(*[f for f in factors if f not in NAMED_GEOMETRY and f.has(*_GEOMETRIC)])
    if core.has(*GEOMETRY_FUNCTIONS):
        for cand in _CANDIDATES:
            definition = _definitions()[cand]
            ratio = _numeric_ratio(core, definition)
            if ratio is None:
                continue
            r = sp.nsimplify(ratio, rational=True)
            if sp.simplify(core - r * definition) == 0:
                core = r * cand
                break
    out = sp.expand(number * core * sp.Mul(*named) * sp.Mul(*dims))
    return out.subs(_PRODUCTS)


# --- the derivations ---------------------------------------------------------------------------------------------
def _linear_creep_forces(creepages: dict, spin_moment: bool = True, per_wheel: bool = False) -> dict:
    """Kalker's linear forces of both wheels (A.8.1-A.8.3): common coefficients f_ij, or each wheel's own
    (``per_wheel``: :data:`railgen.derivation.symbols.WHEEL_CREEP`); the spin moments zero without
    ``spin_moment``."""
    cL, cR = (WHEEL_CREEP["L"], WHEEL_CREEP["R"]) if per_wheel else (None, None)
    Fx, Fy, Mz = kalker_linear(creepages["xi_xL"], creepages["xi_yL"], creepages["xi_spL"], cL, spin_moment)
    Gx, Gy, Nz = kalker_linear(creepages["xi_xR"], creepages["xi_yR"], creepages["xi_spR"], cR, spin_moment)
    return {F_Lx: Fx, F_Ly: Fy, M_Lz: Mz, F_Rx: Gx, F_Ry: Gy, M_Rz: Nz}


def _general(spin_moment: bool = True, contact_shift: bool = False, roll_lever: str = "exact",
             curving: bool = False):
    g = general_equations(contact_shift, roll_lever, curving)
    return g.lateral, g.yaw


def _linear_creep(spin_moment: bool = True, curving: bool = False) -> tuple[sp.Expr, sp.Expr]:
    lat, yaw_ = _general(curving=curving)
    xi = reduced_creepages(small_contact_angles=False, curving=curving)                # A.7.10, A.7.11
    roll_rates = (phidot, phidot_se) if curving else (phidot,)          # the frame's roll rate as the wheelset's
    xi = {k: sp.expand(v).subs({r * w: r0 * w for w in roll_rates for r in (r_L, r_R)}) for k, v in xi.items()}
    common = {r_L * Delta_psi: a * (Delta_N - 1), r_R * Delta_psi: a * (Delta_N - 1)}   # common normal-load factor
    lat = sp.expand(lat).subs(common)
    forces = _linear_creep_forces(xi, spin_moment)
    out = []
    for eq in (lat, yaw_):
        e = drop_nonlinear_kinematics(sp.expand(eq.subs(forces)))
        out.append(_regroup({m: _recognise(c) for m, c in _groups(e).items()}))
    return tuple(out)


def _thesis(spin_moment: bool = True, curving: bool = False) -> tuple[sp.Expr, sp.Expr]:
    out = []
    for eq in _derived("linear_creep", spin_moment, False, "exact", curving):
        groups = {}
        for mono, coeff in _groups(eq).items():
            even = sp.expand((coeff + _mirror(coeff)) / 2)
            odd = sp.expand((coeff - _mirror(coeff)) / 2)
            groups[mono] = _nominal(even) + odd if even != 0 else odd
        out.append(_regroup(groups))
    return tuple(out)


def _small_angle(spin_moment: bool = True, curving: bool = False) -> tuple[sp.Expr, sp.Expr]:
    lat, yaw_ = (_expand_named(e, _definitions()) for e in _general(curving=curving))
    forces = _linear_creep_forces(reduced_creepages(small_contact_angles=True, curving=curving),
                                  spin_moment)                                          # A.7.12, A.7.13
    out = []
    for eq in (lat, yaw_):
        e = drop_nonlinear_kinematics(sp.expand(eq.subs(forces)))
        groups = {m: leading_order(c, (delta_L, delta_R, phi), masked=False) for m, c in _groups(e).items()}
        out.append(_regroup(groups))
    return tuple(out)


def _linear_profile(spin_moment: bool = True, curving: bool = False) -> tuple[sp.Expr, sp.Expr]:
    profile = {r_L: r_m + lam * dy, r_R: r_m - lam * dy,                              # A.8.17
               delta_L: delta_m + Delta / a * dy, delta_R: delta_m - Delta / a * dy,
               phi: a1 / a * dy, phidot: a1 / a * (ydot - y_rdot)}
    hide = {r_m: sp.Symbol("_rm"), delta_m: sp.Symbol("_dm")}
    out = []
    for eq in _derived("small_angle", spin_moment, False, "exact", curving):
        e = eq.xreplace(profile).xreplace(hide).xreplace({dy: y - y_r})
        out.append(sp.expand(e.xreplace({v: k for k, v in hide.items()})))
    return tuple(out)


def _conical(spin_moment: bool = True, curving: bool = False) -> tuple[sp.Expr, sp.Expr]:
    cone = {Delta: 0, r_m: r0, delta_m: delta0}                                          # A.8.20
    return tuple(sp.expand(eq.xreplace(cone)) for eq in _derived("linear_profile", spin_moment, False, "exact", curving))


_DERIVE = {"general": _general, "linear_creep": _linear_creep, "thesis": _thesis, "small_angle": _small_angle,
           "linear_profile": _linear_profile, "conical": _conical}


@lru_cache(maxsize=None)
def _derived(name: str, spin_moment: bool = True, contact_shift: bool = False,
             roll_lever: str = "exact", curving: bool = False) -> tuple[sp.Expr, sp.Expr]:
    if name == "general":
        return _general(spin_moment, contact_shift, roll_lever, curving)
    if not curving:
        # the tangent track is the curve's inputs at zero: the same derivation serves both
        return tuple(e.xreplace(NO_CURVE) for e in _derived(name, spin_moment, contact_shift, roll_lever, True))
    return _DERIVE[name](spin_moment, curving=True)


def _track_inputs(lat: sp.Expr, yaw_: sp.Expr) -> dict:
    """The terms in the rail's displacement and rate, moved to the right-hand side (A.8.21-A.8.24)."""
    track = [-sp.Add(*[t_ for t_ in sp.Add.make_args(sp.expand(eq)) if t_.has(y_r, y_rdot)]) for eq in (lat, yaw_)]
    return {"u_L": track[0], "u_psi": track[1]}


def general_creep_forces(law: str, contact: ContactModel = THESIS_CONTACT, curving: bool = False) -> dict:
    """Creep forces of the general level under a creep law, from the creepages of A.7.10-A.7.11.

    Parameters
    ----------
    law : {"linear_kalker", "heuristic_saturation", "polach"}
        ``linear_kalker``: A.8.1-A.8.3.  ``heuristic_saturation``: the same forces limited by mu N (A.9.4-A.9.6)
        with the static normal loads N = n / cos(inclination) of A.4.5, A.4.6 (the Vermeulen-Johnson cubic of the
        resultant with the spin in F_y: the law of Shen, Hedrick and Elkins).  ``polach``: the same forces
        limited by Polach's method (:func:`railgen.derivation.creep.polach_forces`) with the same normal loads, the
        reduction factors ``k_A``, ``k_S`` and the friction mu_0 ((1 - A) exp(-B w) + A) (symbols ``mu``,
        ``A_mu``, ``B_mu``) at each wheel's slip velocity w = V |xi| of its translational creepages
        (:func:`railgen.derivation.creep.slip_norm`; spin excluded, as Polach's w = V s).
    contact : ContactModel
        Each wheel's own coefficients (``creep_coefficients = "table"``: the symbols of
        :data:`railgen.derivation.symbols.WHEEL_CREEP`), the spin moment or none, the contact points at their
        shifted positions (``contact_position = "table"``: creepages and normal loads with s_L, s_R).
    curving : bool
        The creepages in the axes that follow a curved track (:func:`railgen.derivation.kinematics.reduced_creepages`).

    Returns
    -------
    dict
        Creep force symbol (F'_Lx, ..., M'_Rz) -> expression; the spin moments are linear under every law (zero
        without the spin moment).
    """
    law_ = _creep_law(law)
    shift = contact.contact_position == "table"
    xi = reduced_creepages(small_contact_angles=False, contact_shift=shift, curving=curving)
    forces = _linear_creep_forces(xi, contact.spin_moment, per_wheel=contact.creep_coefficients == "table")
    if not law_.saturated:
        return forces
    n_L, n_R = general_equations(shift, contact.roll_lever).normal_load_static
    N = {"L": n_L / sp.cos(ct.gamma_L), "R": n_R / sp.cos(ct.gamma_R)}
    out = dict(forces)
    for side, (fx, fy) in (("L", (F_Lx, F_Ly)), ("R", (F_Rx, F_Ry))):
        if law_.name == "polach":
            w = V * slip_norm(xi[f"xi_x{side}"], xi[f"xi_y{side}"])
            mu_w = polach_friction(mu, w, A_mu, B_mu)
            out[fx], out[fy] = polach_forces(forces[fx], forces[fy], mu_w * N[side], k_A, k_S)
        else:
            out[fx], out[fy] = saturated_forces(forces[fx], forces[fy], mu * N[side])
    return out


def derive(name: str, creep_law: str | None = None, contact: ContactModel | None = None,
           curving: bool = False) -> WheelsetEquations:
    """Derive the wheelset equations of a level of A.8.

    Parameters
    ----------
    name : str
        One of ``general``, ``linear_creep``, ``thesis``, ``small_angle``, ``linear_profile``, ``conical``.
    creep_law : str, optional
        At the ``general`` level, ``linear_kalker``, ``heuristic_saturation`` or ``polach`` fills ``creep_forces``
        (the equations keep the force symbols); the levels below have linear creep built in and refuse the
        others.
    contact : railgen.derivation.contact.ContactModel, optional
        How the contact is modelled beyond the level (default: the thesis's).  Creep coefficients and contact
        points that follow a table need the ``general`` level; without the spin moment any level.
    curving : bool
        The equations in the axes that follow a curved, canted track, with the curve's inputs kappa, kappadot,
        phi_se, phidot_se (:data:`railgen.derivation.wheelset.CURVING_ASSUMPTIONS`); every term they add vanishes
        with them, and the level's own steps treat them as motion variables (the linear levels keep them to the
        first order).

    Returns
    -------
    WheelsetEquations
        Lateral and yaw residuals, the named functions they use and, for ``conical``, the track inputs.

    Raises
    ------
    ValueError
        An unknown level or creep law, a saturated law below ``general``, a table contact below ``general``.

    Examples
    --------
    >>> from railgen.derivation.levels import derive
    >>> eqs = derive("thesis")
    >>> sorted(eqs.equations())
    ['lateral', 'yaw']
    """
    lv = level(name)
    contact = contact or THESIS_CONTACT
    if contact.needs_general and name != "general":
        raise ValueError(f"level {name!r} has its contact at the nominal points with constant creep coefficients "
                         f"(A.8); creep_coefficients = {contact.creep_coefficients!r} and contact_position = "
                         f"{contact.contact_position!r} need level 'general'")
    forces: dict = {}
    if creep_law is not None:
        law_ = _creep_law(creep_law)
        if name != "general" and law_.saturated:
            raise ValueError(f"level {name!r} assumes linear creep (A.8); the creep law {creep_law!r} needs "
                             f"level 'general'")
        if name == "general":
            forces = general_creep_forces(law_.name, contact, curving)
        creep_law = law_.name
    elif contact.creep_coefficients == "table" or not contact.spin_moment or curving:
        if name == "general":
            forces = general_creep_forces("linear_kalker", contact, curving)
    lat, yaw_ = _derived(name, contact.spin_moment, contact.contact_position == "table", contact.roll_lever, curving)
    inputs = {}
    if name == "conical":
        inputs = _track_inputs(lat, yaw_)
    used = {f: d for f, d in _definitions().items() if lat.has(f) or yaw_.has(f)}
    return WheelsetEquations(level=lv, lateral=lat, yaw=yaw_, definitions=used, track_inputs=inputs,
                             creep_law=creep_law or "linear_kalker", creep_forces=forces, contact=contact,
                             curving=curving)
