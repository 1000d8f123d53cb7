"""Code generation: an assembled vehicle model -> CasADi Functions in generated/<model>/ with a manifest.

Functions (each self-describing: input and output names; the manifest lists the order of states, inputs,
parameters, gains and geometry columns):

* ``rhs_local(x, u, p, V, g) -> xdot``: the nonlinear first-order right-hand side, x = [q; q_dot; e] (q the
  coordinates with inertia, e the internal first-order ones: damper strokes of series spring-dampers),
  u = [u_1..u_n; u_1_dot..u_n_dot] (the alignment at each axle and its rate), ``g`` the wheel/rail geometry at
  every axle's excursion (per axle the manifest's ``geometry_columns``, then d phi / d dy).  The table that gives g
  is bound when the model is loaded: :meth:`railgen.models.GeneratedModel.on_geometry` for any
  :class:`railgen.geometry.WheelRailTable` (its own grid and interpolation), and ``model.rhs(x, u, p, V,
  geometry)`` for a table on the manifest's default grid read by linear interpolation;
* its Jacobians in x and u are made by CasADi AD when a model is loaded
  (:meth:`railgen.models.GeneratedModel.rhs_jacobian`), rather than stored (they are large);
* ``wheel_rail_forces_local(x, u, p, V, g) -> Y``: per wheelset, the lateral force of the rails on it in the
  track plane (creep and normal forces of both wheels, lbf); the track shifting force sum Y of EN 14363 is its
  negative;
* ``rhs_curve_local(x, u, c, p, V, g) -> xdot`` and ``wheel_rail_forces_curve_local(x, u, c, p, V, g) -> Y``: the
  same on a curved, canted track, c = (kappa, kappadot, phi_se, phidot_se) the curvature [1/in], its rate, the cant
  [rad] and its rate at the carbody's centre (manifest ``curve_inputs``; the assumptions the curve adds are the
  manifest's ``curving_assumptions``); with c = 0 they equal ``rhs_local`` and ``wheel_rail_forces_local``; at the
  general level ``wheel_forces_curve_local(x, u, c, p, V, g) -> W``, per wheelset each wheel's lateral force and
  load and wear number [Y_L, Q_L, Y_R, Q_R, Tgamma_L, Tgamma_R] (lbf);
* ``z(x, u, p) -> z``: the inputs of the nonlinear elements, by their docs/design.md names;
* ``eqlin(gains, p, V) -> (M, C, K, B0, B1)``: M y'' + C y' + K y = B0 u + B1 u_dot, every nonlinearity a gain;
* ``delays(p, V) -> tau``: the time each axle runs behind the first;
* the element form, at every level (issue 12): ``element_inputs(x, u, p)``, the inputs of the wheel/rail elements
  (manifest ``element_inputs``); ``element_<name>(z, c) -> h``, each element's outputs (its terms of the residuals
  named in the manifest's ``elements``) from its motion inputs and its coefficients
  ``c = element_<name>_coefficients(g, p, V)``, g = ``geometry_at(dy, geometry)`` the table read at the excursion
  z[0] as the rhs reads it; ``eqlin_elements(gains, p, V) -> (M, C, K, B0, B1)``, the
  equivalent linear system with every element a gain matrix (manifest ``element_gains``).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

from railgen.contract import GEOMETRY_COLUMNS, StateRole, UNITS
from railgen.geometry import default_grid_lookup
from railgen.contract import __version__ as _railgen_version
from railgen.models import DESCRIPTION_FILE, derivation_sources_hash, model_key

from .codegen import to_casadi
from .levels import level as _level
from .vehicle import VEHICLE_CURVING_ASSUMPTIONS, VehicleModel, standard_gravity_in
from .wheelset import CURVING_ASSUMPTIONS

__all__ = ["build_functions", "write_model", "derivation_sources_hash", "GEOMETRY_GRID", "model_key",
           "FUNCTION_NAMES"]

#: the excursion grid of the geometry tables: +-1 in at 0.01 in, as the thesis's 8 x 201 table (Chapter 3)
GEOMETRY_GRID = np.round(np.linspace(-1.0, 1.0, 201), 12)
FUNCTION_NAMES = ("rhs_local", "wheel_rail_forces_local", "rhs_curve_local", "wheel_rail_forces_curve_local",
                  "wheel_forces_curve_local", "z",
                  "eqlin", "delays", "geometry_functions", "element_inputs", "eqlin_elements", "geometry_at")


def _sx(symbols) -> tuple[ca.SX, dict]:
    vec = ca.SX.sym("v", len(symbols)) if symbols else ca.SX(0, 1)
    return vec, {s: vec[k] for k, s in enumerate(symbols)}


def build_functions(model: VehicleModel) -> dict[str, ca.Function]:
    """CasADi Functions of an assembled model (see the module docstring)."""
    n, m = len(model.coordinates), len(model.track)
    q, mq = _sx(model.coordinates)
    qd, mqd = _sx(model.rates)
    qdd, mqdd = _sx(model.accelerations)
    u, mu_ = _sx(model.track)
    ud, mud = _sx(model.track_rates)
    p, mp = _sx(model.parameters)
    V = ca.SX.sym("V")
    geo, mgeo = _sx(model.geometry)
    mapping = {**mq, **mqd, **mqdd, **mu_, **mud, **mp, **mgeo, model.V: V}
    cache: dict = {}
    internal = set(model.internal or [])
    second = [k for k, c in enumerate(model.coordinates) if c not in internal]     # coordinates with inertia
    first = [k for k, c in enumerate(model.coordinates) if c in internal]          # internal, first order
    n2 = len(second)

    # --- nonlinear residuals -> their highest derivatives w = [q_ddot (inertial); e_dot (internal)] -------------
    # the residuals are linear in w: r = A w + f with A = dr/dw (the mass matrix, and the internal dampers), so
    # w = -A^-1 f (numerically, never inverted symbolically)
    r = to_casadi(model.residuals, mapping, cache)
    w = ca.vertcat(*[qdd[k] for k in second], *[qd[k] for k in first])
    M_expr = ca.jacobian(r, w)
    f_expr = ca.substitute(r, w, ca.DM.zeros(n))
    core = ca.Function("rhs_core", [q, qd, u, ud, p, V, geo], [M_expr, f_expr],
                       ["q", "q_dot", "u", "u_dot", "p", "V", "geometry_at_axles"], ["M", "f"])
    diagonal = M_expr.sparsity().is_diag() if M_expr.nnz() else True
    n_x = 2 * n2 + len(first)
    X = ca.MX.sym("x", n_x)
    U = ca.MX.sym("u", 2 * m)
    P = ca.MX.sym("p", len(model.parameters))
    VV = ca.MX.sym("V")
    # the wheel/rail geometry at every axle's excursion: per axle the model's geometry columns, then d phi / d dy;
    # the table that gives it is bound when the model is loaded (railgen.models.GeneratedModel.on_geometry)
    GA = ca.MX.sym("g", len(model.geometry))
    # the state x = [q (inertial); q_dot (inertial); e (internal)] as full coordinate and rate vectors
    q_full = [None] * n
    qd_full = [None] * n
    for j, k in enumerate(second):
        q_full[k], qd_full[k] = X[j], X[n2 + j]
    for j, k in enumerate(first):
        q_full[k], qd_full[k] = X[2 * n2 + j], 0
    Q_full = ca.vertcat(*q_full)
    Mx, fx = core(Q_full, ca.vertcat(*qd_full), U[:m], U[m:], P, VV, GA)
    w_x = -fx / ca.diag(Mx) if diagonal else -ca.solve(Mx, fx)
    xdot = ca.vertcat(X[n2:2 * n2], w_x)
    in_names = ["x", "u", "p", "V", "g"]
    # saved as MX graphs around the SX core: bound to a table's lookup on load, the whole is expanded into one SX
    # graph then (fast, batchable), the same graph a single expansion of lookup and core gives
    funcs = {"rhs_local": ca.Function("rhs_local", [X, U, P, VV, GA], [xdot], in_names, ["xdot"])}
    # the rails' lateral force on each wheelset, from the same state and geometry as the rhs
    Y = to_casadi(model.wheel_rail_forces, mapping, cache)
    y_core = ca.Function("wheel_rail_core", [q, qd, u, ud, p, V, geo], [Y])
    Y_x = y_core(Q_full, ca.vertcat(*qd_full), U[:m], U[m:], P, VV, GA)
    funcs["wheel_rail_forces_local"] = ca.Function("wheel_rail_forces_local", [X, U, P, VV, GA], [Y_x], in_names,
                                                   ["Y"])
    if model.curve_residuals:
        funcs.update(_curve_functions(model, mapping, cache, w, (q, qd, u, ud, p, V, geo),
                                      (X, U, P, VV, GA, Q_full, ca.vertcat(*qd_full)), n2, diagonal))
    n_grid = len(GEOMETRY_GRID)
    look = _lookup()

    # --- nonlinearity inputs ------------------------------------------------------------------------------------
    zs = to_casadi(list(model.nonlinearity_inputs.values()), mapping, cache)
    xq = ca.vertcat(*[q[k] for k in second], *[qd[k] for k in second], *[q[k] for k in first])
    if any(ca.depends_on(zs, qd[k]) for k in first):
        raise ValueError("a nonlinearity input depends on the rate of an internal state (a series spring-damper's "
                         "damper stroke rate); use the stroke itself")
    uu = ca.vertcat(u, ud)
    funcs["z"] = ca.Function("z", [xq, uu, p], [zs], ["x", "u", "p"], ["z"])

    # --- equivalent linear ------------------------------------------------------------------------------------
    if model.eqlin_residuals:
        gains, mg = _sx(model.gains)
        rl = to_casadi(model.eqlin_residuals, {**mapping, **mg}, cache)
        mats = [ca.jacobian(rl, qdd), ca.jacobian(rl, qd), ca.jacobian(rl, q), -ca.jacobian(rl, u),
                -ca.jacobian(rl, ud)]
        mats = [ca.densify(mx) for mx in mats]
        funcs["eqlin"] = ca.Function("eqlin", [gains, p, V], mats, ["gains", "p", "V"],
                                     ["M", "C", "K", "B0", "B1"])
    # --- the element form: wheel/rail elements at any level, their inputs, the equivalent linear matrices -----
    if model.elements is not None:
        funcs.update(_element_functions(model, mapping, cache, xq, uu, p, q, qd, qdd, u, ud, V, look, n_grid))
    tau = to_casadi(list(model.delays), mapping, cache)
    funcs["delays"] = ca.Function("delays", [p, V], [tau], ["p", "V"], ["tau"])
    funcs["geometry_functions"] = _geometry_functions(model)
    return funcs


def _curve_functions(model: VehicleModel, mapping: dict, cache: dict, w, sx_args, mx_args, n2: int,
                     diagonal: bool) -> dict:
    """``rhs_curve_local(x, u, c, p, V, g)`` and ``wheel_rail_forces_curve_local``: the right-hand side and the rails'
    lateral forces on a curved, canted track, c = (kappa, kappadot, phi_se, phidot_se) the curve's inputs
    (:attr:`railgen.derivation.vehicle.VehicleModel.curve_residuals`); with c = 0 they are ``rhs_local`` and
    ``wheel_rail_forces_local``."""
    q, qd, u, ud, p, V, geo = sx_args
    X, U, P, VV, GA, Q_full, QD_full = mx_args
    m = len(model.track)
    c, mc = _sx(model.curve)
    cmap = {**mapping, **mc}
    r = to_casadi(model.curve_residuals, cmap, cache)
    M_expr = ca.jacobian(r, w)
    f_expr = ca.substitute(r, w, ca.DM.zeros(w.numel()))
    core = ca.Function("rhs_curve_core", [q, qd, u, ud, c, p, V, geo], [M_expr, f_expr])
    C = ca.MX.sym("c", len(model.curve))
    Mx, fx = core(Q_full, QD_full, U[:m], U[m:], C, P, VV, GA)
    w_x = -fx / ca.diag(Mx) if diagonal else -ca.solve(Mx, fx)
    xdot = ca.vertcat(X[n2:2 * n2], w_x)
    names = ["x", "u", "c", "p", "V", "g"]
    out = {"rhs_curve_local": ca.Function("rhs_curve_local", [X, U, C, P, VV, GA], [xdot], names, ["xdot"])}
    Y = to_casadi(model.curve_wheel_rail_forces, cmap, cache)
    y_core = ca.Function("wheel_rail_curve_core", [q, qd, u, ud, c, p, V, geo], [Y])
    out["wheel_rail_forces_curve_local"] = ca.Function(
        "wheel_rail_forces_curve_local", [X, U, C, P, VV, GA], [y_core(Q_full, QD_full, U[:m], U[m:], C, P, VV, GA)],
        names, ["Y"])
    if model.curve_wheel_forces:
        W = to_casadi([e for row in model.curve_wheel_forces for e in row], cmap, cache)
        w_core = ca.Function("wheel_forces_curve_core", [q, qd, u, ud, c, p, V, geo], [W])
        out["wheel_forces_curve_local"] = ca.Function(
            "wheel_forces_curve_local", [X, U, C, P, VV, GA], [w_core(Q_full, QD_full, U[:m], U[m:], C, P, VV, GA)],
            names, ["W"])
    return out


def _lookup() -> ca.Function:
    """The default grid's parametric lookup (:func:`railgen.geometry.default_grid_lookup`)."""
    return default_grid_lookup(GEOMETRY_GRID)


def _geometry_at(look, dy, G, columns) -> list:
    """The geometry columns and d phi / d dy at excursion ``dy`` (the per-axle geometry symbols' values)."""
    vals = []
    for c, col in enumerate(columns):
        value, slope = look(dy, G[:, c])
        vals.append(value)
        if col == "phi":
            phi_slope = slope
    return vals + [phi_slope]


def _element_functions(model: VehicleModel, mapping, cache, xq, uu, p, q, qd, qdd, u, ud, V, look,
                       n_grid) -> dict:
    """``element_inputs(x, u, p)``; per wheel/rail element ``element_<name>(z, c) -> h`` with its coefficients
    ``c = element_<name>_coefficients(g, p, V)``, g the geometry at the element's excursion z[0] as
    ``geometry_at(dy, geometry) -> g`` gives it (r_L, r_R, delta_L, delta_R, phi and d phi / d dy, the rhs's own
    lookup; :func:`_split_coefficients`); and ``eqlin_elements(gains, p, V) -> (M, C, K, B0, B1)``."""
    out = {}
    zin = to_casadi(list(model.element_inputs.values()), mapping, cache)
    out["element_inputs"] = ca.Function("element_inputs", [xq, uu, p], [zin], ["x", "u", "p"], ["z"])
    per_axle = len(model.geometry_columns) + 1
    for el in model.elements:
        i = el["wheelset"]
        geo_syms = model.geometry[(i - 1) * per_axle:i * per_axle]
        zs = ca.SX.sym("z", len(el["inputs"]))
        gs = ca.SX.sym("g", per_axle)
        motion = {sym for sym in el["input_expressions"][1:] if sym.is_Symbol}
        outputs, coefficients = _split_coefficients(el["outputs"], motion)
        cs = ca.SX.sym("c", len(coefficients))
        local = {**mapping}
        local.update({sym: gs[k] for k, sym in enumerate(geo_syms)})
        c = to_casadi(coefficients, local, {})
        out[f"element_{el['name']}_coefficients"] = ca.Function(
            f"element_{el['name']}_coefficients", [gs, p, V], [c], ["g", "p", "V"], ["c"])
        local = {sym: zs[k] for k, sym in enumerate(el["input_expressions"]) if sym.is_Symbol}
        local.update({sp.Symbol(f"_c{k}"): cs[k] for k in range(len(coefficients))})
        h = to_casadi(outputs, local, {})
        out[f"element_{el['name']}"] = ca.Function(f"element_{el['name']}", [zs, cs], [h], ["z", "c"], ["h"])
    dy = ca.MX.sym("dy")
    G = ca.MX.sym("geometry", n_grid, len(model.geometry_columns))
    out["geometry_at"] = ca.Function("geometry_at", [dy, G], [ca.vertcat(*_geometry_at(look, dy, G,
                                                                                     model.geometry_columns))],
                                     ["dy", "geometry"], ["g"]).expand()
    gains, mg = _sx(model.element_gains)
    rl = to_casadi(model.element_residuals, {**mapping, **mg}, {})     # own memo: the gain symbols are new
    mats = [ca.jacobian(rl, qdd), ca.jacobian(rl, qd), ca.jacobian(rl, q), -ca.jacobian(rl, u), -ca.jacobian(rl, ud)]
    out["eqlin_elements"] = ca.Function("eqlin_elements", [gains, p, V], [ca.densify(mx) for mx in mats],
                                        ["gains", "p", "V"], ["M", "C", "K", "B0", "B1"])
    return out


def _split_coefficients(exprs, motion: set) -> tuple[list, list]:
    """An element's outputs as functions of its motion inputs and of coefficients free of them: every maximal
    subexpression without a motion variable (the geometric functions of the excursion, the parameters, the speed)
    becomes a coefficient ``_c<k>``.  The coefficients are evaluated once per knot of the geometry table and the
    motion part once per node of the quadrature, so a rule of many nodes pays the geometry only per knot."""
    coefficients, memo = [], {}

    def coefficient(e):
        k = len(coefficients)
        coefficients.append(e)
        return sp.Symbol(f"_c{k}")

    def walk(e):
        got = memo.get(e)
        if got is not None:
            return got
        if e.is_Number or isinstance(e, sp.logic.boolalg.BooleanAtom):
            out = e
        elif isinstance(e, (sp.core.relational.Relational, sp.And, sp.Or, sp.Not)):
            out = e.func(*[walk(a) for a in e.args])          # a condition: its sides become coefficients
        elif not (e.free_symbols & motion):
            out = coefficient(e)
        elif e.is_Add or e.is_Mul:
            free = [a for a in e.args if not (a.free_symbols & motion)]
            held = [walk(a) for a in e.args if a.free_symbols & motion]
            parts = held + ([walk(e.func(*free))] if free else [])
            out = e.func(*parts)
        elif e.args:
            out = e.func(*[walk(a) for a in e.args])
        else:
            out = e
        memo[e] = out
        return out

    return [walk(sp.sympify(e)) for e in exprs], coefficients


def element_manifest(model: VehicleModel) -> list[dict]:
    """The manifest's record of the wheel/rail elements (names, inputs, degrees, residual rows, gains)."""
    keep = ("name", "kind", "wheelset", "inputs", "degrees", "polynomial_degree", "rows", "row_names", "gains",
            "constants")
    return [{k: el[k] for k in keep} | {"function": f"element_{el['name']}",
                                        "coefficients": f"element_{el['name']}_coefficients"}
            for el in model.elements or []]


#: outputs of ``geometry_functions``: the odd geometric nonlinearities of the thesis level (4.37)-(4.41) and the even
#: ones of A.8.7, A.8.10, A.8.11, from the derived definitions
GEOMETRY_FUNCTION_NAMES = ("half_radius_difference", "phi", "Delta_L", "Delta_1", "Delta_2", "Delta_psi",
                           "Delta_3", "Delta_4")


def _geometry_functions(model: VehicleModel) -> ca.Function:
    """``geometry_functions(g, a) -> values``: for a table row g = (r_L, r_R, delta_L, delta_R, phi) and the half
    gauge a, the functions the describing gains (4.47)-(4.51) integrate; vectorise it with ``map``."""
    from . import symbols as S
    from .levels import named_definitions
    defs = named_definitions()
    exprs = [(S.r_L - S.r_R) / 2, S.phi] + [defs[f] for f in (S.Delta_L, S.Delta_1, S.Delta_2, S.Delta_psi,
                                                             S.Delta_3, S.Delta_4)]
    g = ca.SX.sym("g", len(GEOMETRY_COLUMNS))
    a = ca.SX.sym("a")
    prim = {S.r_L: g[0], S.r_R: g[1], S.delta_L: g[2], S.delta_R: g[3], S.phi: g[4], S.a: a}
    dummies = {f: sp.Symbol(f"_g{k}") for k, f in enumerate(prim)}
    out = to_casadi([e.xreplace(dummies) for e in exprs], {dummies[f]: v for f, v in prim.items()})
    return ca.Function("geometry_functions", [g, a], [out], ["geometry_row", "a"], ["values"])


def _description_file(description) -> str | None:
    """The resolved path of the TOML file a (not built-in) description was read from, or None."""
    if description.builtin:
        return None
    p = Path(description.source)
    return str(p.resolve()) if p.suffix == ".toml" and p.is_file() else None


def _versions() -> dict:
    return {"casadi": ca.__version__, "sympy": sp.__version__, "railgen": _railgen_version}


def state_names_and_roles(model: VehicleModel) -> tuple[list[str], list[dict]]:
    """The state vector of ``rhs``: the inertial coordinates, their rates, then the internal coordinates; with the
    role of each (:class:`railgen.contract.StateRole`)."""
    internal = set(model.internal or [])
    second = [(c, r) for c, r in zip(model.coordinates, model.coordinate_roles) if c not in internal]
    first = [(c, r) for c, r in zip(model.coordinates, model.coordinate_roles) if c in internal]
    names = [str(c) for c, _ in second] + [f"{c}_dot" for c, _ in second] + [str(c) for c, _ in first]
    roles = ([r.to_dict() for _, r in second] + [StateRole(r.body, r.dof, r.index, True).to_dict() for _, r in second]
             + [r.to_dict() for _, r in first])
    return names, roles


def write_model(model: VehicleModel, out_dir: Path, functions: dict | None = None) -> Path:
    """Generate and save a model's Functions and manifest to ``out_dir/<model.name>/``; returns that folder."""
    functions = functions or build_functions(model)
    folder = Path(out_dir) / model.name
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.casadi"):                  # a function an older generation wrote and this one does not
        if old.stem not in functions:
            old.unlink()
    files = {}
    for name, f in functions.items():
        path = folder / f"{name}.casadi"
        f.save(str(path))
        files[name] = {"file": path.name, "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
                       "inputs": [f.name_in(k) for k in range(f.n_in())],
                       "outputs": [f.name_out(k) for k in range(f.n_out())]}
    lv = _level(model.level)
    states, state_roles = state_names_and_roles(model)
    if not model.description.builtin:
        # the description travels with the model: its identity is its content, not the path it was read from
        (folder / DESCRIPTION_FILE).write_text(json.dumps(model.description.raw, indent=1, sort_keys=True) + "\n")
    manifest = {
        "model": model.name,
        "vehicle": model.description.name,
        "title": model.description.title,
        "variant": model.variant,
        "level": model.level,
        "level_equations": lv.equations,
        "creep_law": model.creep_law,
        "assumptions": [{"name": a.name, "statement": a.statement, "seed": a.seed} for a in lv.all_assumptions()],
        "key": model_key(model.description.text_hash, model.variant, model.level, model.creep_law),
        "builtin": bool(model.description.builtin),
        "description_source": model.description.source if model.description.builtin else DESCRIPTION_FILE,
        # the file a user's description was read from: a model whose file has changed since is stale
        "description_file": _description_file(model.description),
        "description_hash": model.description.text_hash,
        "derivation_hash": derivation_sources_hash(),
        "versions": _versions(),
        "coordinates": model.coordinate_names,
        "states": states,
        "state_roles": state_roles,
        "coordinate_roles": [r.to_dict() for r in model.coordinate_roles],
        "parameter_roles": model.parameter_roles,
        "inputs": [str(s) for s in model.track] + [str(s) for s in model.track_rates],
        "curve_inputs": [str(s) for s in model.curve],
        # the gravitational acceleration of the curve's unbalanced acceleration: the description's parameter, or the
        # standard value [in/s^2] for a description without one
        "gravity": model.description.gravity or standard_gravity_in(),
        "curving_assumptions": [{"name": a.name, "statement": a.statement, "seed": a.seed}
                                for a in CURVING_ASSUMPTIONS + VEHICLE_CURVING_ASSUMPTIONS],
        "parameters": [str(s) for s in model.parameters],
        "parameter_values": [float(v) for v in model.parameter_values],
        "gains": [str(s) for s in model.gains],
        "gain_inputs": model.gain_inputs,
        "nonlinearity_inputs": list(model.nonlinearity_inputs),
        "nonlinear_elements": model.nonlinear_elements,
        "elements": element_manifest(model),
        "element_inputs": list(model.element_inputs or {}),
        "element_gains": [str(g) for g in model.element_gains or []],
        "geometry_columns": list(model.geometry_columns),
        "geometry_functions": list(GEOMETRY_FUNCTION_NAMES),
        "geometry_grid": {"start": float(GEOMETRY_GRID[0]), "stop": float(GEOMETRY_GRID[-1]),
                          "n": int(len(GEOMETRY_GRID))},
        "units": UNITS,
        "functions": files,
    }
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return folder


def generate(description, variants=("half", "full"), level: str | None = None, out_dir=None,
             creep_law: str | None = None) -> list[Path]:
    """Assemble, generate and save the models of a description; returns the model folders.

    Parameters
    ----------
    description : VehicleDescription
    variants : sequence of {"half", "full"}
    level : str, optional
        Wheelset level (default: the description's).
    out_dir : path, optional
        Default: the user cache (:func:`railgen.contract.models_cache_dir`); never the installed package.
    creep_law : str, optional
        ``linear_kalker``, ``heuristic_saturation`` or ``polach`` (the saturated laws at level ``general`` only);
        default the description's (``[vehicle] creep_law``).

    Returns
    -------
    list of pathlib.Path
        The model folders written (``<vehicle>_<variant>_<level>``).
    """
    from railgen.contract import models_cache_dir

    from .vehicle import assemble

    out = Path(out_dir) if out_dir else models_cache_dir()
    return [write_model(assemble(description, v, level, creep_law), out) for v in variants]
