"""Vehicle assembly: from a description to the equations of motion, nonlinear and equivalent-linear.

Frames, then coordinates, then strokes, then forces, then equations:

1. bodies and their degrees of freedom (wheelsets: lateral, yaw; trucks: lateral, yaw, roll; bolsters: yaw;
   carbody: lateral, roll and, for the full carbody, yaw), each body's longitudinal position;
2. the stroke of every suspension element: the lateral displacement of a point (x, z) of a body is
   y + x psi - z phi, angular strokes are differences of angles; a wheelset's roll is its geometric roll phi(dy);
3. generalised forces by virtual work, Q_q = -F(s, s_dot) ds/dq (potential and Rayleigh functions for the linear
   elements); a roll element on a wheelset acts on the truck only, its reaction on the wheelset is taken by the rail
   (A.6.8: M_susp_x does not enter the lateral and yaw equations);
4. each wheelset's lateral and yaw equations from the chosen level (F_susp_y, M_susp_z the generalised suspension
   forces), with its excursion dy_i = y_i - u_i and the track input u_i = u_a(t - tau_i) it sees;
5. the residuals ``inertia - applied = 0``: nonlinear (geometry as per-axle symbols filled from tables, nonlinear
   elements as written) and equivalent-linear (every nonlinearity a gain times its input, Appendix B.2 form).
The mass matrix stays separate from the forces; no matrix is inverted symbolically.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from railgen.contract import GEOMETRY_COLUMNS, StateRole
from railgen.models import creep_law_suffix

from .contact_model import THESIS_CONTACT, ContactModel
from .description import SPACED_DIRECTIONS, VehicleDescription, VehicleVariant
from .wheelset import Assumption

from . import symbols as S
from .levels import derive, named_definitions

__all__ = ["VehicleModel", "assemble", "GEOMETRY_COLUMNS", "VEHICLE_CURVING_ASSUMPTIONS", "standard_gravity_in"]

#: the forms of the generalised forces (see ``assemble``)
_FORMS = ("nonlinear", "eqlin", "elements", "curved")

#: what following a curved track adds to the vehicle's equations beside the wheelsets' own terms
#: (:data:`railgen.derivation.wheelset.CURVING_ASSUMPTIONS`)
VEHICLE_CURVING_ASSUMPTIONS = (
    Assumption("body_track_frames",
               "each body's coordinates are taken relative to the track at its own longitudinal position: a "
               "suspension's stroke holds the versine -kappa x^2/2 of its attachment point x from each body's centre "
               "and the chord angle -kappa x in the bodies' relative yaw", "issue 25"),
    Assumption("one_curve_over_the_vehicle",
               "one curvature and one cant, the track's at the carbody's centre, over the vehicle's length (in a "
               "transition the curvature's change over the vehicle's length is neglected)", "issue 25"),
    Assumption("body_curving_inertia",
               "every body with a lateral coordinate carries m (V^2 kappa - g phi_se), the unbalanced centrifugal "
               "force, and every body with a yaw coordinate I V kappadot; the frame's roll acceleration (zero along a "
               "clothoid) is neglected", "issue 25"),
)
_GEOMETRY_FUNCS = {"r_L": S.r_L, "r_R": S.r_R, "delta_L": S.delta_L, "delta_R": S.delta_R, "phi": S.phi}
#: the five wheel/rail geometry gains of the thesis level (4.42-4.46), per wheelset
GEOMETRY_GAINS = ("lambda", "k_phi", "k_g", "k_Delta1", "k_Delta2")


@dataclass
class _Body:
    name: str
    kind: str
    truck: int            # 1-based truck index (0 for the carbody)
    x: sp.Expr            # longitudinal position of the c.g. from the carbody c.g.
    dofs: dict            # direction -> coordinate symbol
    inertia: dict         # direction -> inertia expression


@dataclass
class VehicleModel:
    """The assembled equations of a vehicle variant at a level.

    Attributes
    ----------
    name : str
        ``<vehicle>_<half|full>_<level>``.
    coordinates : list of sympy.Symbol
        Generalised coordinates q (their rates ``rates``, accelerations ``accelerations``).
    coordinate_names : list of str
    track, track_rates : list of sympy.Symbol
        u_i = u_a(t - tau_i) and its rate, one per axle.
    delays : list of sympy.Expr
        tau_i, the time axle i runs behind axle 1 (V a symbol).
    parameters : list of sympy.Symbol
        The physical parameters (per-axle ones expanded), in vector order.
    parameter_values : list of float
    gains : list of sympy.Symbol
        Equivalent gains of every nonlinearity (wheel/rail geometry per wheelset, then suspension elements).
    geometry : list of sympy.Symbol
        Per wheelset: r_L, r_R, delta_L, delta_R, phi and dphi/d(dy) at its excursion (filled by interpolation).
    residuals : list of sympy.Expr
        Nonlinear residuals (inertia - applied forces).
    eqlin_residuals : list of sympy.Expr
        Equivalent-linear residuals in the gains.
    nonlinearity_inputs : dict
        Name (``excursion_i``, ``lateral_stroke_i``, ``yaw_stroke_i``, ``bolster_yaw_rate_t``) -> expression.
    gain_inputs : dict
        Gain name -> the name of the nonlinearity input it depends on.
    nonlinear_elements : dict
        Nonlinearity input name -> {kind, element, gain(s), parameters (role -> parameter name)}.
    coordinate_roles : list of railgen.contract.StateRole
        What each coordinate is (body, degree of freedom, axle or truck), in the order of ``coordinates``.
    internal : list of sympy.Symbol
        The first-order coordinates among ``coordinates`` (the damper strokes of series spring-dampers): no
        inertia, their residuals hold their rate and no acceleration.
    parameter_roles : dict
        Role (:data:`railgen.contract.PARAMETER_ROLES`) -> parameter name, or a list of names per axle.
    elements : list of dict
        The wheel/rail nonlinear elements of this level, one per wheelset (:func:`_wheel_rail_elements`).
    element_inputs : dict
        Their inputs: name -> expression in the states and the track input.
    element_gains : list of sympy.Symbol
        Gains of the element form: the wheel/rail elements' G and c, then the suspension elements' gains.
    element_residuals : list of sympy.Expr
        The residuals with every nonlinear element (wheel/rail and suspension) replaced by its equivalent linear
        form, at every level.
    wheel_rail_forces : list of sympy.Expr
        Per wheelset (front first), the lateral force of the rails on it in the track plane: the sum of its two
        wheels' creep forces and normal forces' lateral components (A.6.1 without the inertia and the suspension
        terms).  Its negative is the force on the track, EN 14363's track shifting force sum Y.
    curve : tuple of sympy.Symbol
        The curve's inputs (kappa, kappadot, phi_se, phidot_se) of the curved-track equations.
    curve_residuals : list of sympy.Expr
        The nonlinear residuals on a curved, canted track (:data:`VEHICLE_CURVING_ASSUMPTIONS` and the wheelsets'
        :data:`railgen.derivation.wheelset.CURVING_ASSUMPTIONS`); with the curve's inputs zero they are
        ``residuals``.
    curve_wheel_rail_forces : list of sympy.Expr
        ``wheel_rail_forces`` on the curved track.
    curve_wheel_forces : list of list or None
        At the general level, per wheelset (front first) [Y_L, Q_L, Y_R, Q_R, Tgamma_L, Tgamma_R] on the curved
        track: each wheel's lateral force from its rail in the track plane and its wheel load
        (:func:`railgen.derivation.wheelset.wheel_forces`), and its creep work per unit distance, the wear number
        T gamma = -(F_x xi_x + F_y xi_y); None at the other levels (their grouped terms hold no wheel alone).
    """

    name: str
    description: VehicleDescription
    variant: str
    level: str
    coordinates: list
    coordinate_names: list
    rates: list
    accelerations: list
    track: list
    track_rates: list
    delays: list
    parameters: list
    parameter_values: list
    gains: list
    geometry: list
    residuals: list
    eqlin_residuals: list
    nonlinearity_inputs: dict
    gain_inputs: dict
    V: sp.Symbol = S.V
    creep_law: str = "linear_kalker"
    nonlinear_elements: dict = None
    coordinate_roles: list = None
    internal: list = None
    parameter_roles: dict = None
    elements: list = None
    element_inputs: dict = None
    element_gains: list = None
    element_residuals: list = None
    wheel_rail_forces: list = None
    geometry_columns: tuple = GEOMETRY_COLUMNS
    contact: ContactModel = THESIS_CONTACT
    gravity_roll: dict = None
    curve: tuple = S.CURVE
    curve_residuals: list = None
    curve_wheel_rail_forces: list = None
    curve_wheel_forces: list = None


def standard_gravity_in() -> float:
    """The standard gravitational acceleration in in/s^2 (9.80665 m/s^2), for a description without a gravity
    parameter."""
    from railgen.units import unit_registry
    return float(unit_registry().Quantity(1.0, "standard_gravity").to("inch / second ** 2").magnitude)


def _param(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


def _expr(text: str, scope: dict) -> sp.Expr:
    return sp.sympify(text, locals=scope)


def _point_lateral(body: _Body, x: sp.Expr, z: sp.Expr) -> sp.Expr:
    d = body.dofs
    return d.get("lateral", 0) + x * d.get("yaw", 0) - z * d.get("roll", 0)


def _element_force(kind: str, s: sp.Expr, sdot: sp.Expr, p: dict) -> sp.Expr:
    """The nonlinear force laws (2.6)-(2.8) and the linear ones."""
    if kind == "spring":
        return p["stiffness"] * s
    if kind == "damper":
        return p["damping"] * sdot
    if kind == "deadband_spring":                                                   # (2.6)
        k, d = p["stiffness"], p["clearance"]
        return sp.Piecewise((k * (s - d), s > d), (k * (s + d), s < -d), (0, True))
    if kind == "hardening_spring":                                                  # (2.7)
        k1, k2, d = p["stiffness"], p["stiffness_outside"], p["linear_range"]
        return sp.Piecewise((k1 * d + k2 * (s - d), s > d), (-k1 * d + k2 * (s + d), s < -d), (k1 * s, True))
    if kind == "coulomb":                                                           # (2.8), (4.56)
        return p["breakout"] * sp.sign(sdot)
    raise ValueError(kind)


def _maxwell_force(s: sp.Expr, e: sp.Expr, e_dot: sp.Expr, p: dict) -> tuple[sp.Expr, sp.Expr]:
    """A spring k in series with a damper c: the force F = k (s - e) and the residual of the damper's stroke e,
    c de/dt - k (s - e) = 0 (the node between them has no mass)."""
    F = p["stiffness"] * (s - e)
    return F, p["damping"] * e_dot - F


def _input_name(element, body_a: _Body, body_b: _Body, axle: int | None) -> tuple[str, bool]:
    """docs/design.md names of the nonlinearity inputs; (name, uses the rate)."""
    pair = (body_a.kind, body_b.kind)
    if element.kind == "deadband_spring" and element.direction == "lateral" and pair == ("wheelset", "truck"):
        return f"lateral_stroke_{axle}", False
    if element.kind == "hardening_spring" and element.direction == "yaw" and pair == ("wheelset", "truck"):
        return f"yaw_stroke_{axle}", False
    if element.kind == "coulomb" and pair == ("bolster", "carbody"):
        return f"bolster_yaw_rate_{body_a.truck}", True
    index = axle if axle is not None else body_a.truck
    return f"{element.name}_{index}", element.kind == "coulomb"


#: Polach's parameters: derivation symbol -> (optional [wheelset] entry naming a parameter, value without one); the
#: defaults are Polach's 1999 method (no reduction of the initial slope, friction constant at mu_0)
POLACH_ROLES = {S.k_A: ("polach_k_A", 1), S.k_S: ("polach_k_S", 1), S.A_mu: ("polach_A", 1),
                S.B_mu: ("polach_B", 0)}

#: constants of the linear-profile levels (A.8.17, A.8.20), read from the description's parameters by these names
PROFILE_CONSTANTS = {S.lam: "lambda", S.Delta: "Delta", S.a1: "a1"}


@lru_cache(maxsize=None)
def _level_equations(level: str, creep_law: str = "linear_kalker", contact: ContactModel = THESIS_CONTACT,
                     curving: bool = False):
    """A level's lateral and yaw residuals in the rail geometry's primitives (named functions expanded)."""
    eqs = derive(level, creep_law if level == "general" else None, contact, curving)
    defs = named_definitions()
    lat, yaw_ = eqs.lateral, eqs.yaw
    if eqs.creep_forces:
        lat, yaw_ = lat.subs(eqs.creep_forces), yaw_.subs(eqs.creep_forces)
    # the even means of a linear profile at their nominal values (they multiply odd terms only at these levels)
    means = {S.r_m: S.r0, S.delta_m: S.delta0}
    return lat.subs(defs).xreplace(means), yaw_.subs(defs).xreplace(means), eqs


def assemble(description: VehicleDescription, variant: str, level: str | None = None,
             creep_law: str | None = None) -> VehicleModel:
    """Assemble the equations of motion of a vehicle variant (``half`` or ``full``) at a wheelset level.

    Parameters
    ----------
    description : VehicleDescription
    variant : {"half", "full"}
    level : str, optional
        Wheelset equation level (default: the description's).  The equivalent-linear form needs the ``thesis``
        level (odd geometric functions only, A.8.12); other levels assemble the nonlinear form and leave
        ``eqlin_residuals`` empty.  The linear-profile levels read their constants from parameters named
        ``lambda``, ``Delta`` and ``a1``.
    creep_law : {"linear_kalker", "heuristic_saturation", "polach"}, optional
        Creep law of the ``general`` level (A.8.1-A.8.3, A.9 or Polach's method; default the description's,
        ``[vehicle] creep_law``); the other levels have linear creep built in.  Polach's parameters are the [wheelset] entries ``polach_k_A``, ``polach_k_S``,
        ``polach_A``, ``polach_B`` (names of parameters) where the description has them, else k_A = k_S = 1,
        A = 1, B = 0 (Polach 1999: no reduction, constant friction); ``friction`` is mu_0.

    Returns
    -------
    VehicleModel
    """
    vv: VehicleVariant = description.variant(variant)
    level = level or description.level
    d = description
    contact_model = d.contact
    creep_law = _creep_law_name(creep_law or d.creep_law)
    if contact_model.needs_general and level != "general":
        raise ValueError(f"{d.source}: the contact follows a table ([contact]: creep_coefficients = "
                         f"{contact_model.creep_coefficients!r}, contact_position = {contact_model.contact_position!r}), "
                         "which "
                         f"needs level 'general', not {level!r}")
    geometry_columns = tuple(GEOMETRY_COLUMNS) + contact_model.geometry_columns()
    n_axles_truck = len(d.truck["axles"])
    scope = {name: _param(name) for name in d.parameters}

    # --- parameters: scalars, then per-axle lists expanded over the model's axles ----------------------------
    parameters, values, per_axle = [], [], {}
    for name, value in d.parameters.items():
        if isinstance(value, tuple):
            syms = []
            for t in range(vv.n_trucks):
                for j in range(n_axles_truck):
                    s = _param(f"{name}_{t * n_axles_truck + j + 1}")
                    parameters.append(s)
                    values.append(value[j])
                    syms.append(s)
            per_axle[name] = syms
        else:
            parameters.append(scope[name])
            values.append(value)

    def axle_param(name: str, i: int) -> sp.Expr:
        return per_axle[name][i - 1] if name in per_axle else scope[name]

    # --- bodies and coordinates -------------------------------------------------------------------------------
    bodies: list[_Body] = []
    wheelsets: list[_Body] = []
    trucks: list[_Body] = []
    bolsters: list[_Body] = []
    factor = sp.Rational(1, 2) if variant == "half" else sp.Integer(1)
    carbody_dofs = {"lateral": _param("y_c"), "roll": _param("phi_c")}
    carbody_inertia = {"lateral": factor * scope[d.carbody["mass"]], "roll": factor * scope[d.carbody["roll_inertia"]]}
    if vv.carbody_yaw:
        carbody_dofs["yaw"] = _param("psi_c")
        carbody_inertia["yaw"] = scope[d.carbody["yaw_inertia"]]
    carbody = _Body("carbody", "carbody", 0, sp.Integer(0), carbody_dofs, carbody_inertia)
    axle = 0
    for t in range(1, vv.n_trucks + 1):
        X = _expr(d.truck["centres"][t - 1], scope)
        for j, xj in enumerate(d.truck["axles"]):
            axle += 1
            ws = _Body(f"wheelset_{axle}", "wheelset", t, X + _expr(xj, scope),
                       {"lateral": _param(f"y_w{axle}"), "yaw": _param(f"psi_w{axle}")},
                       {"lateral": scope[d.wheelset["mass"]], "yaw": scope[d.wheelset["yaw_inertia"]]})
            ws.axle_x = _expr(xj, scope)        # position on its truck
            ws.index = axle
            wheelsets.append(ws)
            bodies.append(ws)
        tr = _Body(f"truck_{t}", "truck", t, X,
                   {"lateral": _param(f"y_t{t}"), "yaw": _param(f"psi_t{t}"), "roll": _param(f"phi_t{t}")},
                   {"lateral": scope[d.truck["mass"]], "yaw": scope[d.truck["yaw_inertia"]],
                    "roll": scope[d.truck["roll_inertia"]]})
        trucks.append(tr)
        bodies.append(tr)
        if "bolster_yaw_inertia" in d.truck:
            bo = _Body(f"bolster_{t}", "bolster", t, X, {"yaw": _param(f"psi_b{t}")},
                       {"yaw": scope[d.truck["bolster_yaw_inertia"]]})
            bolsters.append(bo)
            bodies.append(bo)
    bodies.append(carbody)

    pairs_of = {"wheelset": lambda t: [w for w in wheelsets if w.truck == t], "truck": lambda t: [trucks[t - 1]],
                "bolster": lambda t: [bolsters[t - 1]] if bolsters else [], "carbody": lambda t: [carbody]}

    def instances(el):
        """Every (truck, body A, body B, axle or None) an element connects."""
        for t in range(1, vv.n_trucks + 1):
            for A in pairs_of[el.between[0]](t):
                for B in pairs_of[el.between[1]](t):
                    yield t, A, B, (A.index if A.kind == "wheelset" else (B.index if B.kind == "wheelset" else None))

    coords, names, inertia, roles = [], [], [], []
    for b in bodies:
        for direction, q in b.dofs.items():
            coords.append(q)
            names.append(str(q))
            inertia.append(b.inertia[direction])
            roles.append(StateRole(b.kind, direction, b.index if b.kind == "wheelset" else b.truck))
    # internal coordinates: the damper stroke of every series spring-damper (massless node, first order)
    internal, internal_of = [], {}
    for el in d.elements:
        if el.kind != "maxwell":
            continue
        for t, A, B, axle_i in instances(el):
            e = _param(f"e_{el.name}_{axle_i or t}")
            internal_of[(el.name, A.name, B.name)] = e
            internal.append(e)
            coords.append(e)
            names.append(str(e))
            inertia.append(sp.Integer(0))
            roles.append(StateRole(A.kind, "internal", axle_i or t, element=el.name))
    rates = [_param(f"{q}_dot") for q in coords]
    accels = [_param(f"{q}_ddot") for q in coords]
    rate_of = dict(zip(coords, rates))

    track = [_param(f"u_{i}") for i in range(1, vv.n_axles + 1)]
    track_rates = [_param(f"u_{i}_dot") for i in range(1, vv.n_axles + 1)]
    V = S.V
    delays = [sp.simplify((wheelsets[0].x - ws.x) / V) for ws in wheelsets]

    # --- wheelset geometry: table symbols (nonlinear) and gains (equivalent linear) --------------------------
    a_ = scope[d.wheelset["half_gauge"]]
    geometry, gains, gain_inputs = [], [], {}
    geo_of, gain_of = {}, {}
    for ws in wheelsets:
        i = ws.index
        g = {c: _param(f"{c}_{i}") for c in geometry_columns}
        g["dphi"] = _param(f"dphi_{i}")
        geo_of[i] = g
        geometry += [g[c] for c in (*geometry_columns, "dphi")]
        k = {n: _param(f"{n}_{i}") for n in GEOMETRY_GAINS}
        gain_of[i] = k
        gains += [k[n] for n in GEOMETRY_GAINS]
        for n in GEOMETRY_GAINS:
            gain_inputs[f"{n}_{i}"] = f"excursion_{i}"
    excursion = {ws.index: ws.dofs["lateral"] - track[ws.index - 1] for ws in wheelsets}
    excursion_rate = {ws.index: rates[coords.index(ws.dofs["lateral"])] - track_rates[ws.index - 1]
                      for ws in wheelsets}

    def roll_of(ws: _Body, linear: bool) -> tuple[sp.Expr, sp.Expr]:
        i = ws.index
        if linear:
            k = gain_of[i]["k_phi"] / a_
            return k * excursion[i], k * excursion_rate[i]
        return geo_of[i]["phi"], geo_of[i]["dphi"] * excursion_rate[i]

    def rate(expr: sp.Expr) -> sp.Expr:
        out = sum(sp.diff(expr, q) * rate_of[q] for q in coords if expr.has(q))
        out += sum(sp.diff(expr, u) * ud for u, ud in zip(track, track_rates) if expr.has(u))
        if expr.has(S.kappa):                      # a stroke on a curved track: its versine and chord angle
            out += sp.diff(expr, S.kappa) * S.kappadot
        return out

    # --- elements: strokes and generalised forces --------------------------------------------------------------
    # three forms of every generalised force: ``nonlinear`` (the element laws), ``eqlin`` (the thesis level's
    # equivalent linear form: gains for the elements, the wheelset roll by its gain k_phi) and ``elements`` (gains
    # for the suspension elements, the wheelset roll still the geometric phi(dy): the wheel/rail terms are
    # linearized elementwise from the generated model, see :func:`_wheel_rail_elements`)
    Q_of = {form: {q: sp.Integer(0) for q in coords} for form in _FORMS}
    Q_nl, Q_lin = Q_of["nonlinear"], Q_of["eqlin"]
    inputs: dict[str, sp.Expr] = {f"excursion_{i}": e for i, e in excursion.items()}
    nonlinear = {f"excursion_{i}": {"kind": "wheel_rail_geometry", "element": f"wheelset_{i}",
                                    "gains": [f"{n}_{i}" for n in GEOMETRY_GAINS]} for i in excursion}
    suspension_gains = []
    internal_residual = {}
    for el in d.elements:
        # a left/right pair at a lateral spacing does the work of two elements (antisymmetric strokes)
        factor = el.count * (2 if el.direction in SPACED_DIRECTIONS else 1)
        for t, A, B, axle_i in instances(el):
                    p = {role: (axle_param(pn, axle_i) if axle_i else scope[pn]) for role, pn in el.parameters.items()}
                    for form in _FORMS:
                        linear = form == "eqlin"
                        s, sdot, partial_coords = _stroke(el, A, B, scope, roll_of, rate, coords, linear,
                                                          curved=form == "curved")
                        Q = Q_of[form]
                        if el.kind == "maxwell":
                            e = internal_of[(el.name, A.name, B.name)]
                            F, internal_residual[(e, form)] = _maxwell_force(s, e, rate_of[e], p)
                            F = factor * F
                            for q in partial_coords:
                                Q[q] -= F * sp.diff(s, q)
                            continue
                        if el.nonlinear and form not in ("nonlinear", "curved"):
                            zname, on_rate = _input_name(el, A, B, axle_i)
                            gname = ("c_" if on_rate else "k_") + zname
                            gsym = _param(gname)
                            if gsym not in gains:
                                gains.append(gsym)
                                suspension_gains.append(gsym)
                                gain_inputs[gname] = zname
                                inputs[zname] = sdot if on_rate else s
                                nonlinear[zname] = {"kind": el.kind, "element": el.name, "gain": gname,
                                                    "parameters": {r: str(v) for r, v in p.items()}}
                            F = gsym * (sdot if on_rate else s)
                        else:
                            F = _element_force(el.kind, s, sdot, p)
                        F = factor * F
                        for q in partial_coords:
                            Q[q] -= F * sp.diff(s, q)

    # --- gravity: the roll (pendulum) stiffness of the static loads the vertical springs carry ------------------
    gravity_roll_terms = {}
    if d.gravity_roll:
        gravity_roll_terms = _gravity_roll(d, vv, instances, trucks, carbody, scope, axle_param)
        by_name = {b.name: b for b in bodies}
        for name, K in gravity_roll_terms.items():
            q = by_name[name].dofs["roll"]
            for form in _FORMS:
                Q_of[form][q] -= K * q

    # --- equations: wheelsets from the level, the other bodies from Newton ------------------------------------
    if level != "general" and creep_law != "linear_kalker":
        raise ValueError(f"level {level!r} has linear creep built in (A.8); the creep law {creep_law!r} needs "
                         f"level 'general'")
    lat_nl, yaw_nl, level_eqs = _level_equations(level, creep_law, contact_model)
    needed = [c for c in PROFILE_CONSTANTS if lat_nl.has(c) or yaw_nl.has(c)]
    missing = [PROFILE_CONSTANTS[c] for c in needed if PROFILE_CONSTANTS[c] not in scope]
    if missing:
        raise ValueError(f"level {level!r} uses the profile constants {', '.join(PROFILE_CONSTANTS[c] for c in needed)} "
                         f"(A.8.17); add {', '.join(missing)} to [parameters] of {d.source}")
    lat_cv, yaw_cv, eqs_cv = _level_equations(level, creep_law, contact_model, True)
    per_wheel = _wheel_force_terms(contact_model, eqs_cv) if level == "general" else None
    gravity = scope[d.gravity] if d.gravity else sp.Float(standard_gravity_in())
    lat_th = yaw_th = None
    if level == "thesis":
        lat_th, yaw_th, _ = _level_equations("thesis")
    wheel_params = {S.M: scope[d.wheelset["mass"]], S.I_wx: scope[d.wheelset["yaw_inertia"]],
                    S.I_wy: scope[d.wheelset["spin_inertia"]], S.L_A: scope[d.wheelset["axle_load"]], S.a: a_,
                    S.r0: scope[d.wheelset["rolling_radius"]], S.mu: scope[d.wheelset["friction"]],
                    **{sym: scope[d.wheelset[role]] for sym, role in ((S.f11, "f11"), (S.f12, "f12"),
                                                                      (S.f22, "f22"), (S.f33, "f33"))
                       if role in d.wheelset},
                    **{sym: scope[d.wheelset[role]] if role in d.wheelset else sp.Integer(default)
                       for sym, (role, default) in POLACH_ROLES.items()},
                    **{c: scope[name] for c, name in PROFILE_CONSTANTS.items() if name in scope}}
    residuals, eqlin, mixed_residuals, curve_residuals = [], [], [], []
    ws_eq, ws_mixed, wheel_rail, ws_curved, wheel_rail_curved, wheels_curved = {}, {}, {}, {}, {}, {}
    for ws in wheelsets:
        i = ws.index
        y_, psi_ = ws.dofs["lateral"], ws.dofs["yaw"]
        base = {S.y: y_, S.ydot: rate_of[y_], S.yddot: accels[coords.index(y_)],
                S.psi: psi_, S.psidot: rate_of[psi_], S.psiddot: accels[coords.index(psi_)],
                S.y_r: track[i - 1], S.y_rdot: track_rates[i - 1],
                S.delta0: axle_param(d.wheelset["nominal_contact_angle"], i), **wheel_params}
        nl = dict(base)
        nl.update({_GEOMETRY_FUNCS[c]: geo_of[i][c] for c in GEOMETRY_COLUMNS})
        nl.update(_contact_substitutions(contact_model, geo_of[i], a_, scope.get(d.shear_modulus)))
        nl[S.phidot] = geo_of[i]["dphi"] * excursion_rate[i]
        nl[S.F_susp_y], nl[S.M_susp_z] = Q_nl[y_], Q_nl[psi_]
        ws_eq[i] = (lat_nl.xreplace(nl), yaw_nl.xreplace(nl))
        # the rails' lateral force on the wheelset: the lateral residual (A.6.1: M y'' minus the forces) without its
        # inertia and suspension terms, negated
        contact = {**nl, S.yddot: 0, S.psiddot: 0, S.F_susp_y: 0, S.M_susp_z: 0}
        wheel_rail[i] = -lat_nl.xreplace(contact)
        cv = {**nl, S.g: gravity, S.F_susp_y: Q_of["curved"][y_], S.M_susp_z: Q_of["curved"][psi_]}
        ws_curved[i] = (lat_cv.xreplace(cv), yaw_cv.xreplace(cv))
        if per_wheel is not None:
            wheels_curved[i] = [e.xreplace(cv) for e in per_wheel]
        # on the curved track the lateral residual also holds the wheelset's m (V^2 kappa - g phi_se), which is not
        # a force of the rails
        unbalanced = wheel_params[S.M] * (S.V**2 * S.kappa - gravity * S.phi_se)
        wheel_rail_curved[i] = unbalanced - lat_cv.xreplace({**cv, S.yddot: 0, S.psiddot: 0, S.F_susp_y: 0,
                                                             S.M_susp_z: 0})
        mixed = dict(nl)
        mixed[S.F_susp_y], mixed[S.M_susp_z] = Q_of["elements"][y_], Q_of["elements"][psi_]
        ws_mixed[i] = (lat_nl.xreplace(mixed), yaw_nl.xreplace(mixed))
        if lat_th is not None:
            k = gain_of[i]
            lin = dict(base)
            dy_i = excursion[i]
            r0_ = wheel_params[S.r0]
            lin.update({S.Delta_L: k["k_g"] / a_ * dy_i, S.Delta_1: k["k_Delta1"] / a_ * dy_i,
                        S.Delta_2: k["k_Delta2"] / a_ * dy_i,                          # (4.42)-(4.46)
                        S.r_L: r0_ + k["lambda"] * dy_i, S.r_R: r0_ - k["lambda"] * dy_i,
                        S.phidot: k["k_phi"] / a_ * excursion_rate[i]})
            lin[S.F_susp_y], lin[S.M_susp_z] = Q_lin[y_], Q_lin[psi_]
            eqs = derive("thesis")
            ws_eq[i] += (eqs.lateral.xreplace(lin), eqs.yaw.xreplace(lin))
    for b in bodies:
        for direction, q in b.dofs.items():
            acc = accels[coords.index(q)]
            if b.kind == "wheelset":
                eq = ws_eq[b.index]
                k = 0 if direction == "lateral" else 1
                residuals.append(eq[k])
                mixed_residuals.append(ws_mixed[b.index][k])
                curve_residuals.append(ws_curved[b.index][k])
                if lat_th is not None:
                    eqlin.append(eq[2 + k])
            else:
                residuals.append(b.inertia[direction] * acc - Q_nl[q])
                mixed_residuals.append(b.inertia[direction] * acc - Q_of["elements"][q])
                curve_residuals.append(b.inertia[direction] * (acc + _frame_acceleration(direction, gravity))
                                       - Q_of["curved"][q])
                if lat_th is not None:
                    eqlin.append(b.inertia[direction] * acc - Q_lin[q])
    for e in internal:
        residuals.append(internal_residual[(e, "nonlinear")])
        mixed_residuals.append(internal_residual[(e, "elements")])
        curve_residuals.append(internal_residual[(e, "curved")])
        if lat_th is not None:
            eqlin.append(internal_residual[(e, "eqlin")])
    motion = {*coords, *rates, *accels, *track, *track_rates}
    elements, element_inputs, element_gains, element_residuals = _wheel_rail_elements(
        mixed_residuals, {i: list(g.values()) for i, g in geo_of.items()}, excursion, motion, residual_names(names))
    element_gains += suspension_gains
    w = d.wheelset
    axles = range(1, vv.n_axles + 1)
    parameter_roles = {"half_gauge": w["half_gauge"], "rolling_radius": w["rolling_radius"],
                       "axle_load": w["axle_load"],
                       "nominal_contact_angle": [str(axle_param(w["nominal_contact_angle"], i)) for i in axles]}
    if "flange_clearance" in w:
        parameter_roles["flange_clearance"] = w["flange_clearance"]
    model_name = f"{d.name}_{variant}_{level}" + creep_law_suffix(creep_law)
    return VehicleModel(name=model_name, description=d, variant=variant, level=level, coordinates=coords,
                        coordinate_names=names, rates=rates, accelerations=accels, track=track,
                        track_rates=track_rates, delays=delays, parameters=parameters, parameter_values=values,
                        gains=gains, geometry=geometry, residuals=residuals, eqlin_residuals=eqlin,
                        nonlinearity_inputs=inputs, gain_inputs=gain_inputs, creep_law=creep_law,
                        nonlinear_elements=nonlinear, coordinate_roles=roles, internal=internal,
                        parameter_roles=parameter_roles, elements=elements, element_inputs=element_inputs,
                        element_gains=element_gains, element_residuals=element_residuals,
                        wheel_rail_forces=[wheel_rail[ws.index] for ws in wheelsets],
                        geometry_columns=geometry_columns, contact=contact_model,
                        gravity_roll=gravity_roll_terms, curve_residuals=curve_residuals,
                        curve_wheel_rail_forces=[wheel_rail_curved[ws.index] for ws in wheelsets],
                        curve_wheel_forces=None if per_wheel is None else [wheels_curved[ws.index] for ws in wheelsets])


def _wheel_force_terms(contact: ContactModel, eqs) -> list:
    """[Y_L, Q_L, Y_R, Q_R, Tgamma_L, Tgamma_R] of the general level on a curved track, in the wheelset's symbols
    (creep forces by the level's creep law, creepages of A.7.10-A.7.11)."""
    from .kinematics import reduced_creepages
    from .wheelset import wheel_forces
    shift = contact.contact_position == "table"
    w = wheel_forces(shift, contact.roll_lever)
    xi = reduced_creepages(small_contact_angles=False, contact_shift=shift, curving=True)
    F = eqs.creep_forces
    wear = [-(F[S.F_Lx] * xi["xi_xL"] + F[S.F_Ly] * xi["xi_yL"]), -(F[S.F_Rx] * xi["xi_xR"] + F[S.F_Ry] * xi["xi_yR"])]
    return [w["Y_L"].subs(F), w["Q_L"].subs(F), w["Y_R"].subs(F), w["Q_R"].subs(F), *wear]


def _frame_acceleration(direction: str, gravity: sp.Expr) -> sp.Expr:
    """What the track frame adds to a body's acceleration in a direction (:data:`VEHICLE_CURVING_ASSUMPTIONS`):
    laterally the unbalanced acceleration V^2 kappa - g phi_se, in yaw the frame's V kappadot, in roll nothing."""
    if direction == "lateral":
        return S.V**2 * S.kappa - gravity * S.phi_se
    if direction == "yaw":
        return S.V * S.kappadot
    return sp.Integer(0)


#: which body of a vertical spring carries the other's load: the upper body of each pair
_UPPER = {frozenset(("wheelset", "truck")): "truck", frozenset(("truck", "carbody")): "carbody"}


def _gravity_roll(d: VehicleDescription, vv: VehicleVariant, instances, trucks, carbody, scope, axle_param) -> dict:
    """The roll stiffness of every body from the static loads of the vertical springs it rests on or carries.

    A vertical spring carrying the static load P acts on each body at a point h above the body's c.g.; when the
    body rolls by phi, that point moves sideways by -h phi and the vertical force's roll moment about the c.g. is
    -h phi F_z (F_z = +P upward on the carried, upper body; -P on the lower one).  So each body's roll row gets the
    stiffness sum(h P) as the upper body and -sum(h P) as the lower one: positive (a pendulum) where the load hangs
    from above the c.g., negative (an inverted pendulum) where the c.g. stands above its springs.  The loads come
    from the weights: the carbody's (its share in the half carbody) over all the truck-carbody springs, each truck's
    own with its share of the carbody's over its wheelset-truck springs, shared among parallel springs as their
    stiffnesses.  A wheelset's roll is its geometric roll, its moment taken by the rail (A.6.8): it gets none.
    Dampers carry no static load.

    Returns
    -------
    dict
        Body name -> its gravitational roll stiffness (an expression, lbf in / rad).
    """
    g = scope[d.gravity]
    half = sp.Rational(1, 2) if vv.carbody_variant == "half" else sp.Integer(1)
    W_c = half * scope[d.carbody["mass"]] * g
    springs = [el for el in d.elements if el.direction == "vertical" and el.kind == "spring"]
    share_of, carried = {}, {}
    for el in springs:
        for t, A, B, axle_i in instances(el):
            upper = _UPPER.get(frozenset((A.kind, B.kind)))
            if upper is None:
                raise ValueError(f"{d.source}: vertical spring {el.name!r} between {A.kind} and {B.kind}: gravity_roll "
                                 "knows the loads of wheelset-truck and truck-carbody springs")
            U, L = (A, B) if A.kind == upper else (B, A)
            k = axle_param(el.parameters["stiffness"], axle_i) if axle_i else scope[el.parameters["stiffness"]]
            n = 2 * el.count                                   # a left/right pair of count each
            hA, hB = (_expr(h, scope) for h in el.heights)
            hU, hL = (hA, hB) if U is A else (hB, hA)
            key = (U.name, L.name) if upper == "truck" else (U.name, L.truck)
            carried.setdefault(upper, {}).setdefault(key, []).append((U, L, k * n, hU, hL))
    terms: dict = {}

    def load(U, L_bodies, W):
        total = sp.Add(*[kn for (_, _, kn, _, _) in L_bodies])
        for (Ub, Lb, kn, hU, hL) in L_bodies:
            P = W * kn / total                                 # this element's share (both sides, all count)
            terms[Ub.name] = terms.get(Ub.name, 0) + hU * P
            if Lb.kind != "wheelset":
                terms[Lb.name] = terms.get(Lb.name, 0) - hL * P

    # the carbody on its trucks' springs: each truck carries its share
    by_truck = carried.get("carbody", {})
    if not by_truck:
        raise ValueError(f"{d.source}: gravity_roll: no vertical spring carries the carbody (truck-carbody, "
                         "direction = \"vertical\")")
    n_trucks = len(trucks)
    for t_key, group in by_truck.items():
        load(carbody, group, W_c / n_trucks)
    # each truck on its wheelsets' springs: its own weight and its share of the carbody
    for tr in trucks:
        group = [e for key, es in carried.get("truck", {}).items() if key[0] == tr.name for e in es]
        if not group:
            raise ValueError(f"{d.source}: gravity_roll: no vertical spring carries {tr.name} (wheelset-truck, "
                             "direction = \"vertical\")")
        load(tr, group, scope[d.truck["mass"]] * g + W_c / n_trucks)
    return {b: sp.expand(K) for b, K in terms.items() if K != 0}     # body name -> stiffness


def _creep_law_name(name: str) -> str:
    from .creep import creep_law
    return creep_law(name).name


def _contact_substitutions(contact: ContactModel, geo: dict, a_: sp.Expr, G: sp.Expr | None) -> dict:
    """What a table contact puts in a wheelset's equations: the contact shifts from the table's contact positions
    (the left contact point at aw_L = a - s_L, the right at aw_R = a + s_R, A.3.6b), and each wheel's Kalker
    coefficients from its ellipse and C_ij (f33 = G a b C11, f11 = G a b C22, f12 = G (ab)^(3/2) C23,
    f22 = G (ab)^2 C33)."""
    out = {}
    if contact.contact_position == "table":
        out[S.s_L] = a_ - geo["aw_L"]
        out[S.s_R] = geo["aw_R"] - a_
    if contact.creep_coefficients == "table":
        for side in "LR":
            ab = geo[f"a_{side}"] * geo[f"b_{side}"]
            c11, c12, c22, c33 = S.WHEEL_CREEP[side]
            out[c33] = G * ab * geo[f"C11_{side}"]
            out[c11] = G * ab * geo[f"C22_{side}"]
            out[c12] = G * ab**sp.Rational(3, 2) * geo[f"C23_{side}"]
            out[c22] = G * ab**2 * geo[f"C33_{side}"] if contact.spin_moment else sp.Integer(0)
    return out


def residual_names(coordinate_names) -> list[str]:
    """The residuals' names: each coordinate's equation (``<coordinate>_equation``), in coordinate order."""
    return [f"{c}_equation" for c in coordinate_names]


def _wheel_rail_elements(residuals, geometry_of: dict, excursion: dict, motion: set, row_names):
    """Identify the wheel/rail nonlinear elements of any level and linearize them with gains (issue 12).

    Every additive term of the residuals that holds the geometry of wheelset i (r_L, r_R, delta_L, delta_R, phi,
    dphi/d(dy) at its excursion, which is how every level's named functions enter) belongs to the wheel/rail
    element of wheelset i.  The element is a function of its inputs: the excursion dy_i and every motion variable
    those terms hold (e.g. psi for Delta_3(dy) psi, the rates in the creepages, both creepages' variables of a
    saturated creep force); its outputs are its terms summed per residual.  In the equivalent form each element is
    replaced by ``c + G z`` (4.17 generalised: G = E[dh/dz], c = E[h] - G E[z]) with gain symbols
    ``g_<element>_<row>_<input>`` and ``c_<element>_<row>``; what is left of a residual must be linear.

    Returns
    -------
    elements : list of dict
        name, wheelset, inputs (names), input expressions, degree per input (the element's polynomial degree in it,
        None where it is not polynomial), polynomial_degree (total, in the polynomial inputs), rows (residual indices), outputs (sympy expressions), gains.
    element_inputs : dict
        Input name -> expression in the states and the track input (union over the elements, in order).
    element_gains : list of sympy.Symbol
    element_residuals : list of sympy.Expr
        The residuals with every element replaced by its equivalent linear form.
    """
    inputs: dict[str, sp.Expr] = {}
    elements, gains = [], []
    out_res = [sp.Integer(0)] * len(residuals)
    owner_of = {g: i for i, gs in geometry_of.items() for g in gs}
    terms_of = {i: {} for i in geometry_of}
    for j, r in enumerate(residuals):
        for term in sp.Add.make_args(_expand_keeping_piecewise(r)):
            owners = {owner_of[g] for g in term.free_symbols if g in owner_of}
            if len(owners) > 1:
                raise ValueError(f"the term {term} of {row_names[j]} couples the geometry of wheelsets "
                                 f"{sorted(owners)}; a wheel/rail element has the geometry of one wheelset")
            if owners:
                i = owners.pop()
                terms_of[i][j] = terms_of[i].get(j, 0) + term
                continue
            held = term.free_symbols & motion
            if term.has(sp.Piecewise, sp.sign, sp.Abs) or (held and (
                    not term.is_polynomial(*held) or sp.Poly(term, *held).total_degree() > 1)):
                raise ValueError(f"the term {term} of {row_names[j]} is nonlinear in the motion but holds no "
                                 "wheel/rail geometry or suspension gain: no element takes it")
            out_res[j] += term
    for i in sorted(terms_of):
        rows = sorted(terms_of[i])
        if not rows:
            continue
        name = f"wheel_rail_{i}"
        held = set().union(*(terms_of[i][j].free_symbols & motion for j in rows))
        channels = [(f"excursion_{i}", excursion[i])] + [(str(v), v) for v in sorted(held, key=str)]
        polys = [terms_of[i][j] for j in rows]
        degrees = [None] + [int(max(sp.degree(t, v) for t in polys)) if all(t.is_polynomial(v) for t in polys)
                            else None for _, v in channels[1:]]
        poly_vars = [v for (_, v), dg in zip(channels, degrees) if dg is not None]
        total = max((sp.Poly(t, *poly_vars).total_degree() for t in polys), default=0) if poly_vars else 0
        for cname, cexpr in channels:
            inputs.setdefault(cname, cexpr)
        g_syms = {}
        for j in rows:
            c = _param(f"c_{name}_{row_names[j]}")
            g_syms[(j, None)] = c
            lin = c
            for cname, cexpr in channels:
                g = _param(f"g_{name}_{row_names[j]}_{cname}")
                g_syms[(j, cname)] = g
                lin += g * cexpr
            out_res[j] += lin
        gains += [g_syms[(j, cname)] for j in rows for cname, _ in channels] + [g_syms[(j, None)] for j in rows]
        elements.append({"name": name, "kind": "wheel_rail", "wheelset": i,
                         "inputs": [c for c, _ in channels], "input_expressions": [e for _, e in channels],
                         "degrees": degrees, "polynomial_degree": int(total), "rows": rows, "row_names": [row_names[j] for j in rows],
                         "outputs": [terms_of[i][j] for j in rows],
                         "gains": [str(g_syms[(j, c)]) for j in rows for c, _ in channels],
                         "constants": [str(g_syms[(j, None)]) for j in rows]})
    return elements, inputs, gains, out_res


def _expand_keeping_piecewise(expr: sp.Expr) -> sp.Expr:
    """``sp.expand(expr)`` with every Piecewise kept whole (a placeholder while expanding).

    Splitting a residual into its additive terms needs no expansion inside a Piecewise (a saturated creep force's
    factor, the only Piecewise in the wheel/rail terms); multiplying out its creep forces' squares there took most of
    the generation of a nonlinear creep law (minutes for Polach's).  Without a Piecewise this is ``sp.expand``.
    """
    expr = sp.sympify(expr)
    pieces = expr.atoms(sp.Piecewise)
    if not pieces:
        return sp.expand(expr)
    hide = {pw: sp.Dummy(f"pw{k}") for k, pw in enumerate(pieces)}
    out = sp.expand(expr.xreplace(hide))
    return out.xreplace({d: pw for pw, d in hide.items()})


def _stroke(el, A: _Body, B: _Body, scope: dict, roll_of, rate, coords, linear: bool, curved: bool = False):
    """Stroke s, its rate, and the coordinates the element's force acts on (virtual work).

    ``curved``: each body's coordinates relative to the track at its own centre (:data:`VEHICLE_CURVING_ASSUMPTIONS`),
    so the lateral stroke holds the versines -kappa x^2/2 of the attachment's distances x from the bodies' centres
    and the yaw strokes the chord angles -kappa x."""
    xA, xB = _relative_x(A, B)
    if el.direction == "lateral":
        zA, zB = (_expr(h, scope) for h in el.heights)
        s = _point_lateral(A, xA, zA) - _point_lateral(B, xB, zB)
        if curved:
            s += -S.kappa * (xA**2 - xB**2) / 2
        return s, rate(s), [q for q in coords if s.has(q)]
    if el.direction in SPACED_DIRECTIONS:
        # the right-hand element of a left/right pair at lateral spacing b: its stroke is b times the difference of
        # the bodies' yaw (longitudinal elements) or roll (vertical elements) angles; the left one's is the negative
        angle = "yaw" if el.direction == "longitudinal" else "roll"
        b = _expr(el.lateral_spacing, scope)
        parts, acting = [], []
        for body, sign in ((A, 1), (B, -1)):
            if angle == "roll" and body.kind == "wheelset":
                parts.append(sign * roll_of(body, linear)[0])
            elif angle in body.dofs:
                parts.append(sign * body.dofs[angle])
                acting.append(body.dofs[angle])
        if curved and angle == "yaw":
            parts.append(-S.kappa * (xA - xB))
        s = b * sp.Add(*parts)
        sdot = rate(s) if not (angle == "roll" and "wheelset" in (A.kind, B.kind)) else sp.Add(*(
            sg * (roll_of(bd, linear)[1] if bd.kind == "wheelset" else rate(bd.dofs["roll"]))
            for bd, sg in ((A, 1), (B, -1)) if bd.kind == "wheelset" or "roll" in bd.dofs)) * b
        return s, sdot, acting
    if el.direction == "yaw":
        s = A.dofs.get("yaw", 0) - B.dofs.get("yaw", 0)
        if curved:
            s += -S.kappa * (xA - xB)
        return s, rate(s), [q for q in coords if sp.sympify(s).has(q)]
    # roll: a wheelset's roll is its geometric roll; its reaction goes to the rail (A.6.8)
    parts, rates_, acting = [], [], []
    for body, sign in ((A, 1), (B, -1)):
        if body.kind == "wheelset":
            phi_w, phidot_w = roll_of(body, linear)
            parts.append(sign * phi_w)
            rates_.append(sign * phidot_w)
        else:
            q = body.dofs["roll"]
            parts.append(sign * q)
            rates_.append(sign * rate(q))
            acting.append(q)
    return sp.Add(*parts), sp.Add(*rates_), acting


def _relative_x(A: _Body, B: _Body) -> tuple[sp.Expr, sp.Expr]:
    """x of the attachment on each body, from its c.g.: the axle on its truck, the truck centre on the carbody."""
    if A.kind == "wheelset":
        return sp.Integer(0), A.axle_x
    if B.kind == "wheelset":
        return B.axle_x, sp.Integer(0)
    if B.kind == "carbody":
        return sp.Integer(0), A.x
    if A.kind == "carbody":
        return B.x, sp.Integer(0)
    return sp.Integer(0), sp.Integer(0)
