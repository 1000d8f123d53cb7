"""Steady-state curving: the equilibrium of the nonlinear model in a constant curve at a speed.

On a curved, canted track the generated models' ``rhs_curve`` holds what following the track adds to the equations
(the manifest's ``curving_assumptions``: the frame's yaw rate V kappa in the creepages, the unbalanced centrifugal
force m (V^2 kappa - g phi_se) on every body, the versines and chord angles in the suspension's strokes).  In a
constant curve the vehicle settles where every rate is zero: Newton on the accelerations and the internal rates,
the equilibrium of :mod:`railgen.solvers.stability.linear_stability` with the curve's inputs.  Where a direct
Newton solve from the tangent track's equilibrium fails (flange contact, a saturated creep law) the curve is entered
in steps: its curvature and cant are scaled from zero up to their values, each solve starting from the last.  Where
that fails too (the equilibrium jumps: a creep-carried state gives way to flange contact, a fold of the equilibrium
in the curvature) the vehicle is run into the curve, as it would be: a simulation along a clothoid transition into
the curve (:func:`railgen.solvers.simulation.simulate.simulate` with a route), whose settled state Newton then
solves exactly.  The result says which way it was found (:class:`CurvingMethod`).

The outputs per wheelset are its lateral displacement from the track centreline, its yaw to the local track (the
angle of attack, signed to the curve's outside) and the lateral force of the rails on it (creep and normal forces,
:attr:`railgen.derivation.vehicle.VehicleModel.wheel_rail_forces`; its negative is EN 14363's track shifting force
sum Y).  In the steady state the rails carry the whole unbalanced centrifugal force, sum_i Y_i = m (V^2 kappa -
g phi_se), m the mass of the bodies with a lateral coordinate: :attr:`CurvingResult.balance` checks it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..sl.fixed_point import ValueEnum
from ..simulation.route import Curve
from ..stability.linear_stability import IN_S_PER_MPH, _Linearizer

__all__ = ["CurvingStatus", "CurvingMethod", "CurvingResult", "steady_curving", "curving_equilibrium",
           "linear_stability_in_curve", "curving_sensitivity"]


class CurvingStatus(ValueEnum):
    """The outcome of a steady-curving solve: ``converged``, ``not_converged`` (no equilibrium found, even entering
    the curve in steps) or ``out_of_table`` (the equilibrium's excursions leave the wheel/rail geometry table: the
    wheelsets would climb beyond the tabulated flange)."""

    CONVERGED = "converged"
    NOT_CONVERGED = "not_converged"
    OUT_OF_TABLE = "out_of_table"


class CurvingMethod(ValueEnum):
    """How a steady state was found: ``newton`` (directly from the start), ``entered_in_steps`` (the curve's
    curvature and cant scaled up in steps), ``run_into_the_curve`` (a simulation along a transition into the
    curve, then Newton from its settled state)."""

    NEWTON = "newton"
    ENTERED_IN_STEPS = "entered_in_steps"
    RUN_INTO_THE_CURVE = "run_into_the_curve"


@dataclass(frozen=True)
class CurvingResult:
    """A vehicle's steady state in a constant curve (:func:`steady_curving`).

    Attributes
    ----------
    inputs : dict
        Model, speed, curve (:meth:`railgen.solvers.simulation.route.Curve.to_dict`), geometry, parameters.
    status : CurvingStatus
    residual : float
        Largest acceleration residual of the solution [in/s^2].
    state : numpy.ndarray
        The equilibrium state (rates zero), in the order of the model's states.
    lateral_in : list of float
        Per wheelset (front first), its lateral displacement from the track centreline [in] (negative: towards
        the outer rail of a curve towards +y).
    yaw_rad : list of float
        Per wheelset, its yaw relative to the local track [rad] (the model's sign: positive towards +y).
    angle_of_attack_rad : list of float
        Per wheelset, its yaw signed to the curve's outside: positive when it points to the outer rail (the
        flanging attitude of a leading wheelset).
    wheel_rail_force_lbf : list of float
        Per wheelset, the rails' lateral force on it in the track plane [lbf]; EN 14363's sum Y is its negative.
    body_states : dict
        Every displacement state of the other bodies: name -> value at the equilibrium [in or rad].
    unbalanced_acceleration_in_s2 : float
        V^2 kappa - g phi_se.
    lateral_mass_lbf_s2_in : float
        The mass of the bodies with a lateral coordinate [lbf s^2/in] (the half carbody's half).
    method : CurvingMethod or None
        How the steady state was found (None where none was).
    wheels : list of dict
        At the general level (each wheel's contact is its own there), per wheelset: ``Y_L_lbf``, ``Y_R_lbf`` each
        wheel's lateral force from its rail (positive towards +y), ``Q_L_lbf``, ``Q_R_lbf`` the wheel loads,
        ``Y_over_Q_L``, ``Y_over_Q_R`` (signed; EN 14363's derailment quotient is the flanging wheel's),
        ``T_gamma_L_lbf``, ``T_gamma_R_lbf`` the wear numbers (creep work per unit distance).  Empty at the other
        levels.
    """

    inputs: dict
    status: CurvingStatus
    residual: float
    state: np.ndarray = field(repr=False)
    lateral_in: list = field(default_factory=list)
    yaw_rad: list = field(default_factory=list)
    angle_of_attack_rad: list = field(default_factory=list)
    wheel_rail_force_lbf: list = field(default_factory=list)
    body_states: dict = field(default_factory=dict)
    unbalanced_acceleration_in_s2: float = 0.0
    lateral_mass_lbf_s2_in: float = 0.0
    method: CurvingMethod | None = None
    wheels: list = field(default_factory=list)

    @property
    def converged(self) -> bool:
        return self.status == CurvingStatus.CONVERGED

    @property
    def unbalanced_force_lbf(self) -> float:
        """m (V^2 kappa - g phi_se): what the rails must carry in the steady state [lbf]."""
        return self.lateral_mass_lbf_s2_in * self.unbalanced_acceleration_in_s2

    @property
    def balance(self) -> float:
        """The relative balance (sum_i Y_i - F) / abs(F), F = m (V^2 kappa - g phi_se) the unbalanced force: zero to
        the solver's tolerance in a steady state (nan at the balance speed, where F vanishes)."""
        f = self.unbalanced_force_lbf
        return float((sum(self.wheel_rail_force_lbf) - f) / abs(f)) if f != 0 else float("nan")

    def to_dict(self) -> dict:
        """JSON-ready dict (the units are in the keys' names; the full state is :attr:`state`)."""
        return {"inputs": self.inputs, "status": str(self.status), "residual": float(self.residual),
                "method": None if self.method is None else str(self.method),
                "lateral_in": list(self.lateral_in), "yaw_rad": list(self.yaw_rad),
                "angle_of_attack_rad": list(self.angle_of_attack_rad),
                "wheel_rail_force_lbf": list(self.wheel_rail_force_lbf), "body_states": dict(self.body_states),
                "unbalanced_acceleration_in_s2": float(self.unbalanced_acceleration_in_s2),
                "lateral_mass_lbf_s2_in": float(self.lateral_mass_lbf_s2_in),
                "unbalanced_force_lbf": float(self.unbalanced_force_lbf), "balance": self.balance,
                "wheels": [dict(w) for w in self.wheels]}


def _wheelset_yaw_indices(model) -> list:
    """The wheelsets' yaw states, front first (the order of their lateral ones)."""
    return [model.state_index("wheelset", "yaw", i) for i in range(1, model.n_axles + 1)]


def curving_equilibrium(lin: _Linearizer, V_in_s: float, x0=None, *, tol: float = 1e-10):
    """The equilibrium of a linearizer made with a curve at speed ``V_in_s`` (:meth:`railgen.solvers.stability.
    linear_stability._Linearizer.equilibrium`: damped Newton, the curve entered in steps where that fails).  Returns
    (x, converged, residual, :class:`CurvingMethod`)."""
    x, ok, res = lin.equilibrium(V_in_s, x0, tol=tol)
    how = None if not ok else CurvingMethod.ENTERED_IN_STEPS if lin.entered_in_steps else CurvingMethod.NEWTON
    return x, ok, res, how


#: the run into the curve when Newton alone finds no steady state: a transition of this many seconds at the speed,
#: then this many seconds in the curve (the settled state is then solved by Newton)
_RUN_IN_S = {"transition": 3.0, "curve": 12.0}


def _run_into_the_curve(model, lin: _Linearizer, speed_mph: float, curve: Curve, tol: float, parameters):
    """The vehicle run from the tangent track through a clothoid into the curve (no irregularities), and Newton from
    its last state: (x, converged, residual), or (None, False, inf) where the run leaves the geometry table or
    diverges (the vehicle does not settle: hunting, or flange climbing)."""
    from ..simulation.route import Route, Segment
    from ..simulation.simulate import simulate
    V = speed_mph * IN_S_PER_MPH
    lengths = {k: V * t for k, t in _RUN_IN_S.items()}
    route = Route((Segment("transition", lengths["transition"], 0.0, curve.curvature, 0.0, curve.cant),
                   Segment("curve", lengths["curve"] * 1.01, curve.curvature, curve.curvature, curve.cant, curve.cant)))
    try:
        sim = simulate(model, lin.table, speed_mph, None, sum(_RUN_IN_S.values()), parameters=parameters,
                       method="rk4_python", route=route, save_every=50)
    except ValueError:                                     # left the table, or diverged: no steady state reached
        return None, False, float("inf")
    return lin.equilibrium(V, sim.states[-1], tol=tol)


def steady_curving(model, geometry, speed_mph: float, curve: Curve, *, parameters=None, x0=None,
                   tol: float = 1e-10) -> CurvingResult:
    """The steady state of a vehicle in a constant curve at a speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level and creep law (generated with the curved-track equations).
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table, or the base columns on the model's default grid).
    speed_mph : float
    curve : railgen.solvers.simulation.route.Curve
        Curvature and cant (``Curve.from_radius(R, cant)``).
    parameters : dict, optional
        Parameter overrides by name.
    x0 : array_like, optional
        A starting state (e.g. the solution at a neighbouring radius or speed).
    tol : float
        Largest acceleration residual [in/s^2].

    Returns
    -------
    CurvingResult
        With ``status`` ``not_converged`` or ``out_of_table`` where no steady state was found (never an exception
        for a curve the vehicle cannot negotiate).

    Raises
    ------
    ValueError
        A speed that is not positive.
    railgen.models.ModelError
        A model generated before the curved-track equations.
    """
    from railgen.geometry import GeometryTableError

    v = float(speed_mph)
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"speed_mph must be a positive speed, got {speed_mph!r}")
    lin = _Linearizer(model, geometry, parameters, curve.inputs())
    V = v * IN_S_PER_MPH
    x, ok, res, how = curving_equilibrium(lin, V, x0, tol=tol)
    if not ok:
        xr, ok, res_r = _run_into_the_curve(model, lin, v, curve, tol, parameters)
        if ok:
            x, res, how = xr, res_r, CurvingMethod.RUN_INTO_THE_CURVE
    status = CurvingStatus.CONVERGED if ok else CurvingStatus.NOT_CONVERGED
    lat = model.wheelset_lateral_indices()
    try:
        lin.table.check_excursions(x[lat])
    except GeometryTableError:
        status = CurvingStatus.OUT_OF_TABLE
    roles = model.state_roles
    names = model.states
    yaw = _wheelset_yaw_indices(model)
    forces = model.on_geometry(lin.table).curve_function("wheel_rail_forces_curve")
    Y = np.asarray(forces(x, np.zeros(len(model.manifest["inputs"])), curve.inputs(), lin.p, V)).ravel()
    wheels = []
    if "wheel_forces_curve_local" in model.manifest["functions"]:
        Wf = model.on_geometry(lin.table).curve_function("wheel_forces_curve")
        W = np.asarray(Wf(x, np.zeros(len(model.manifest["inputs"])), curve.inputs(), lin.p, V)).ravel()
        for YL, QL, YR, QR, TL, TR in W.reshape(-1, 6):
            wheels.append({"Y_L_lbf": float(YL), "Q_L_lbf": float(QL), "Y_R_lbf": float(YR), "Q_R_lbf": float(QR),
                           "Y_over_Q_L": float(YL / QL), "Y_over_Q_R": float(YR / QR),
                           "T_gamma_L_lbf": float(TL), "T_gamma_R_lbf": float(TR)})
    side = 1.0 if curve.curvature >= 0 else -1.0
    coord_roles = model.coordinate_roles
    lateral_mass = float(sum(m for m, r in zip(lin.mass, coord_roles) if r.dof == "lateral"))
    a_n = V**2 * curve.curvature - model.gravity(lin.p) * curve.cant
    others = {names[k]: float(x[k]) for k, r in enumerate(roles) if r.body != "wheelset" and not r.rate}
    inputs = {"model": model.name, "speed_mph": v, "curve": curve.to_dict(), "geometry": lin.table.describe(),
              "parameters": dict(parameters or {})}
    return CurvingResult(inputs, status, float(res), x, [float(x[i]) for i in lat], [float(x[k]) for k in yaw],
                         [float(-side * x[k]) for k in yaw], [float(y) for y in Y], others, float(a_n), lateral_mass,
                         how if ok else None, wheels)


def _continued_in_speed(lin: _Linearizer, V_from: float, x_from, V_to: float, min_step: float = 0.05):
    """The steady state at ``V_to`` continued from the one at ``V_from`` in speed steps, each halved until Newton
    converges from the last (down to ``min_step`` in/s): (x, converged, residual)."""
    v, x, step = V_from, np.array(x_from, dtype=float), V_to - V_from
    res = float("inf")
    while v != V_to:
        target = V_to if abs(step) >= abs(V_to - v) else v + step
        xs, ok, res = lin.equilibrium(target, x)
        if ok:
            v, x = target, xs
            step *= 2.0
        else:
            step *= 0.5
            if abs(step) < min_step:
                return x, False, res
    return x, True, res


def linear_stability_in_curve(model, geometry, speeds_mph, curve: Curve, *, parameters=None, **options):
    """The linear stability of a vehicle in a constant curve: the eigenvalues of the model linearized at its
    steady-curving equilibrium at each speed, and the linear critical speed in the curve.

    Every speed's equilibrium is :func:`steady_curving`'s, from the last speed's (the vehicle run into the curve
    where Newton alone finds none), or, where that fails, the last steady state continued in speed in steps halved
    until each converges; :func:`railgen.solvers.stability.linear_stability.linear_stability` linearizes there
    and locates the critical speed.

    Parameters
    ----------
    model, geometry, speeds_mph, parameters
        As for :func:`railgen.solvers.stability.linear_stability.linear_stability`.
    curve : railgen.solvers.simulation.route.Curve
    **options
        ``xtol_mph``, ``frequency_band_hz``.

    Returns
    -------
    railgen.solvers.stability.linear_stability.LinearStability
        With ``inputs["curve"]``; a speed without a steady state has the status ``not_converged``.
    """
    from ..stability.linear_stability import linear_stability
    lin = _Linearizer(model, geometry, parameters, curve.inputs())
    last: dict = {}

    def equilibrium(V_in_s, x0):
        r = steady_curving(model, geometry, V_in_s / IN_S_PER_MPH, curve, parameters=parameters, x0=x0)
        x, ok, res = r.state, r.converged, r.residual
        if not ok and last:
            x, ok, res = _continued_in_speed(lin, last["V"], last["x"], V_in_s)
        if ok:
            last.update(V=V_in_s, x=x)
        return x, ok, res

    return linear_stability(model, geometry, speeds_mph, parameters=parameters, curve=curve,
                            equilibrium=equilibrium, **options)


def curving_sensitivity(model, geometry, speed_mph: float, curve: Curve, names, *, parameters=None,
                        result: CurvingResult | None = None) -> dict:
    """Exact design sensitivities of steady curving: d(output)/d(parameter) at the steady state, by the implicit
    function theorem on its equations.

    With f(x, p) = 0 the accelerations and internal rates at the steady state (rates zero), dx/dp = -f_x^-1 f_p
    (CasADi AD of the curved-track right-hand side, the geometry table read as the model reads it); the rails'
    forces add their own partial, dY/dp = Y_x dx/dp + Y_p.

    Parameters
    ----------
    model, geometry, speed_mph, curve, parameters
        As for :func:`steady_curving`.
    names : sequence of str
        The parameters to differentiate by (names of ``model.parameter_names``).
    result : CurvingResult, optional
        The steady state (default: solved here).

    Returns
    -------
    dict
        Parameter name -> {``lateral_in``, ``yaw_rad``, ``angle_of_attack_rad``, ``wheel_rail_force_lbf``}: each a
        list over the wheelsets of the derivative per unit of the parameter (its internal unit).

    Raises
    ------
    ValueError
        An unknown parameter name, or a steady state that was not found.
    """
    import casadi as ca
    unknown = [n for n in names if n not in model.parameter_names]
    if unknown:
        raise ValueError(f"unknown parameters {', '.join(unknown)}; the model's: {', '.join(model.parameter_names)}")
    r = result if result is not None else steady_curving(model, geometry, speed_mph, curve, parameters=parameters)
    if not r.converged:
        raise ValueError(f"no steady state to differentiate ({r.status}) at {speed_mph:g} mph")
    lin = _Linearizer(model, geometry, parameters, curve.inputs())
    bound = model.on_geometry(lin.table)
    V = float(speed_mph) * IN_S_PER_MPH
    u = np.zeros(len(model.manifest["inputs"]))
    c = curve.inputs()
    cols = [model.parameter_names.index(n) for n in names]
    jac = {}
    for fname in ("rhs_curve", "wheel_rail_forces_curve"):
        f = bound.curve_function(fname)
        X, P = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("p", f.size1_in(3))
        out = f(X, u, c, P, V)
        jac[fname] = ca.Function(f"{fname}_sens", [X, P], [ca.jacobian(out, X), ca.jacobian(out, P)])
    fx, fp = (np.asarray(m) for m in jac["rhs_curve"](r.state, lin.p))
    J = fx[np.ix_(lin.rate_rows, lin.disp)]
    dx = np.zeros((lin.n, len(cols)))
    dx[lin.disp] = -np.linalg.solve(J, fp[np.ix_(lin.rate_rows, cols)])
    yx, yp = (np.asarray(m) for m in jac["wheel_rail_forces_curve"](r.state, lin.p))
    dY = yx @ dx + yp[:, cols]
    lat = model.wheelset_lateral_indices()
    yaw = _wheelset_yaw_indices(model)
    side = 1.0 if curve.curvature >= 0 else -1.0
    return {n: {"lateral_in": [float(v) for v in dx[lat, j]], "yaw_rad": [float(v) for v in dx[yaw, j]],
                "angle_of_attack_rad": [float(-side * v) for v in dx[yaw, j]],
                "wheel_rail_force_lbf": [float(v) for v in dY[:, j]]} for j, n in enumerate(names)}
