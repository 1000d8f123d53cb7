"""Time-domain ("digital") simulation of a generated model on random alignment (Chapter 3).

The nonlinear ``rhs`` is integrated by fixed-step fourth-order Runge-Kutta inside CasADi: one step is a CasADi
Function and the whole run is its ``mapaccum`` (no Python call per step).  As in the thesis, the step is refined where
it matters: when a wheelset's excursion exceeds the flange clearance the step is taken as two half steps
(``if_else``, short-circuited).  The centreplate's Coulomb friction sticks as the thesis's digital program does: when
the bolster's rate relative to the carbody changes sign in a step and the friction torque can hold the bolster (the
bolster's acceleration without friction is below the friction's), the relative rate is set to zero (the bolster locks
to the carbody until the spring torque exceeds the breakout).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .._compat import UNSET, renamed
from ..roles import flange_clearance as _flange_clearance
from ..roles import lateral_indices, yaw_rate_pairs
from .track import MPH, axle_inputs, track_input as _track_input

__all__ = ["Simulation", "simulate", "simulate_varying_speed", "linear_geometry_table", "profile_pair_table",
           "csv_geometry_table", "ExcursionOutOfTable"]


@dataclass(frozen=True)
class Simulation:
    """Time traces of a simulation.

    Attributes
    ----------
    inputs : dict
    t : numpy.ndarray
        Times [s] of the saved samples.
    states : numpy.ndarray
        Shape (len(t), n_states), order of the model's manifest.
    z : dict
        Nonlinearity input name -> trace.
    state_names : list of str
    stuck_fraction : float or None
        Share of the steps in which a centreplate was stuck (averaged over the bolsters); None for a model without
        a Coulomb centreplate (nothing that can stick, e.g. a coach without bolsters).
    speeds_mph : numpy.ndarray or None
        The speed at each saved sample [mph] of a run at a varying speed (:func:`simulate_varying_speed`); None
        for a run at one speed (``inputs["speed_mph"]``).
    track : numpy.ndarray or None
        The track input at each saved sample, shape (len(t), 2 n_axles): the alignment at each axle, then its rate
        (the model's ``u`` [in, in/s]), as the integration read it.
    curve : numpy.ndarray or None
        On a route, the curve's inputs at each saved sample, shape (len(t), 4): curvature [1/in], its rate [1/(in s)],
        cant [rad], its rate [rad/s]; None on tangent track.
    """

    inputs: dict
    t: np.ndarray = field(repr=False)
    states: np.ndarray = field(repr=False)
    z: dict = field(repr=False)
    state_names: list = field(default_factory=list)
    stuck_fraction: float | None = 0.0
    speeds_mph: np.ndarray | None = field(default=None, repr=False)
    track: np.ndarray | None = field(default=None, repr=False)
    curve: np.ndarray | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        d = {k: v for k, v in asdict(self).items() if k not in ("t", "states", "z", "speeds_mph", "track", "curve")}
        return d


def linear_geometry_table(model, lam: float, Delta: float, a1: float, r0: float | None = None,
                          delta0: float | None = None) -> np.ndarray:
    """Wheel/rail geometry of a linear profile (A.8.17) on the model's excursion grid.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Gives the grid, the half gauge, the rolling radius and the first axle's nominal contact angle (by their
        roles).
    lam : float
        Conicity: r_L - r0 = lam y.
    Delta : float
        Contact-angle slope (Delta / a per inch of excursion).
    a1 : float
        Roll slope (phi = a1 / a y).
    r0 : float, optional
        Rolling radius [in] (default: the model's).
    delta0 : float, optional
        Contact angle at the centred position [rad] (default: the model's, 0 without one).

    Returns
    -------
    numpy.ndarray
        Columns r_L, r_R, delta_L, delta_R, phi on the excursion grid.
    """
    a = model.parameter_of("half_gauge")
    r0 = model.parameter_of("rolling_radius") if r0 is None else r0
    if delta0 is None:
        try:
            d0 = model.parameter_of("nominal_contact_angle", 1)
        except KeyError:
            d0 = 0.0
    else:
        d0 = delta0
    g = model.geometry_grid()
    return np.column_stack([r0 + lam * g, r0 - lam * g, d0 + Delta / a * g, d0 - Delta / a * g, a1 / a * g])


def _indices(model):
    """(number of states, the wheelsets' lateral states, the centreplates' (bolster yaw rate, carbody yaw rate or
    None, breakout parameter)), by the states' roles."""
    return len(model.states), lateral_indices(model, "wheelset"), yaw_rate_pairs(model, "coulomb")


def _stuck_share(model, stuck_counts) -> float | None:
    """Mean share of stuck centreplates per step; None for a model without a Coulomb centreplate."""
    nb = len(yaw_rate_pairs(model, "coulomb"))
    return None if nb == 0 else float(np.mean(np.asarray(stuck_counts))) / nb


def _check_memory(model, n_steps: int, duration_s: float, dt: float) -> None:
    """Refuse a run whose traces (every state and input at every step, as the integration keeps them) would not fit
    in half the machine's memory, saying how much it would need."""
    import os
    n, m = len(model.states), len(model.manifest["inputs"])
    need = 8.0 * (n_steps + 1) * (n + 10 * m + 8)           # states, the inputs at the RK4 stages, times
    try:
        have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):         # not a POSIX machine: 8 GiB as a guess
        have = 8 * 2**30
    if need > 0.5 * have:
        raise ValueError(f"duration_s = {duration_s:g} s at dt = {dt:g} s is {n_steps:.3g} steps, whose traces need "
                         f"about {need / 2**30:.3g} GiB (this machine has {have / 2**30:.3g} GiB): shorten the run, "
                         "or run several shorter ones (seeds) and pool their statistics")


def _checked_geometry(model, geometry):
    """The wheel/rail table as a :class:`railgen.geometry.WheelRailTable`: a table as it is (any grid, the model's
    columns), or a float array of the model's default shape (its excursion grid by its geometry columns)."""
    from railgen.geometry import WheelRailTable
    if isinstance(geometry, WheelRailTable):
        geometry.require(model.geometry_columns, f"model {model.name}")
        return geometry
    geometry = np.asarray(geometry, dtype=float)
    grid = model.geometry_grid()
    if geometry.shape != (len(grid), len(model.manifest["geometry_columns"])):
        raise ValueError(f"geometry table must be {len(grid)} x {len(model.manifest['geometry_columns'])} "
                         f"(rows: the excursion grid {grid[0]:g}..{grid[-1]:g} in; columns "
                         f"{', '.join(model.manifest['geometry_columns'])}), got {geometry.shape}; or a "
                         "WheelRailTable on its own grid")
    return model.on_geometry(geometry).table


class ExcursionOutOfTable(ValueError):
    """A wheelset's excursion left the wheel/rail geometry table during a run.

    Attributes
    ----------
    excursion_in : float
        The excursion [in] when it left.
    range_in : tuple of float
        The table's range [in].
    time_s : float
    axle : int
    source : str
        The table's source.
    diverged_at_s : float or None
        Where the integration diverged after the excursion left the table (None if it did not): a run that leaves
        the table within a step or two of its start is usually a step too large for the model.
    step_s : float or None
        The integration step.
    """

    def __init__(self, excursion_in, range_in, time_s, axle, source="", diverged_at_s=None, step_s=None):
        self.excursion_in, self.range_in, self.time_s, self.axle, self.source = (
            float(excursion_in), tuple(float(v) for v in range_in), float(time_s), int(axle), source)
        self.diverged_at_s = None if diverged_at_s is None else float(diverged_at_s)
        self.step_s = None if step_s is None else float(step_s)
        super().__init__(self.describe("in"))

    def describe(self, units: str = "in") -> str:
        """The message with the lengths in ``units`` (``in``, ``m`` or ``mm``)."""
        f, u = {"in": (1.0, "in"), "m": (0.0254, "m"), "mm": (25.4, "mm")}[units]
        lo, hi = self.range_in
        return (f"wheelset {self.axle}'s excursion reached {self.excursion_in * f:.4g} {u} at t = {self.time_s:.3f} "
                f"s and left the geometry table {self.source} ({lo * f:.4g} to {hi * f:.4g} {u}); the run stops "
                "there: a table covers the contact only over its own range (extend the table, or lower the speed "
                "or the track's amplitude)" + (
                    "" if self.diverged_at_s is None else
                    f"; the integration then diverged at t = {self.diverged_at_s:.3f} s (step {self.step_s:g} s): "
                    "if the step is too large for the model, reduce dt"))


def _check_in_table(table, excursions, dt_saved, diverged_at_s=None) -> None:
    """Raise :class:`ExcursionOutOfTable` at the first sample of ``excursions`` (axles x samples) outside the
    table's range (``diverged_at_s``: where the run blew up afterwards, if it did)."""
    lo, hi = table.range_in
    out = (excursions < lo - 1e-12) | (excursions > hi + 1e-12)
    if np.any(out):
        k = int(np.argmax(np.any(out, axis=0)))
        i = int(np.argmax(out[:, k]))
        raise ExcursionOutOfTable(excursions[i, k], (lo, hi), k * dt_saved, i + 1, table.source, diverged_at_s,
                                  dt_saved)


def _rhs_of(model, table, curved: bool = False):
    """``rhs(x, u, p, V)`` of the model on a table; ``curved``: on a curved, canted track, with the curve's inputs
    (kappa, kappadot, phi_se, phidot_se) appended to u (:meth:`railgen.models.ModelOnGeometry.curve_function`)."""
    bound = model.on_geometry(table)
    if not curved:
        return bound.rhs
    key = "_rhs_curve_appended"
    if key not in bound.__dict__:
        import casadi as ca
        f = bound.curve_function("rhs_curve")
        nu = f.size1_in(1)
        X, U = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("u", nu + f.size1_in(2))
        P, Vs = ca.SX.sym("p", f.size1_in(3)), ca.SX.sym("V")
        bound.__dict__[key] = ca.Function("rhs", [X, U, P, Vs], [f(X, U[:nu], U[nu:], P, Vs)],
                                          ["x", "u", "p", "V"], ["xdot"])
    return bound.__dict__[key]


def _step_function(model, p, V, table, dt, flange, curved: bool = False):
    """One RK4 step (half steps on the flange) with the centreplate Coulomb friction as a stick/slip constraint.

    The friction torque of bolster b acts on the rates as s_b D_b: D_b is the rhs effect of the full breakout torque
    at a positive relative yaw rate (measured once on the rhs) and s_b in [-1, 1] its share.  At the start of each
    step every bolster is either

    * stuck (relative rate zero) and held: the torque needed to keep the relative acceleration zero,
      s* = a_rel / F_b (F_b the relative deceleration by the full torque; the bolsters' small coupling through the
      carbody by a few Jacobi sweeps), is within the breakout, |s*| <= 1.  The step is integrated with s = s*(x) in
      every RK4 stage, so the bolster moves with the carbody (the thesis's lock below breakout);
    * or slipping (relative rate nonzero, or stuck but |s*| > 1: breakaway), with s = sign of its relative rate
      (or of s* at breakaway): the Coulomb torque.  If the relative rate reverses within the step, the friction
      stops it there: the overshoot is taken out (rate set to zero by the impulse along D_b) and it sticks.

    Stick and slip phases are integrated at RK4 accuracy; only the switching instants are resolved to the step.
    The speed is an input of the step (``rk4_step(x, u, V)``), so one compiled step serves every speed; ``V``
    here is where the friction's effect is measured (it does not depend on the speed, which is checked).
    ``curved``: on a curved track, the curve's four inputs appended to every input sample (:func:`_rhs_of`).
    """
    import casadi as ca
    n, lateral, bolsters = _indices(model)
    m = len(model.manifest["inputs"]) // 2
    rhs = _rhs_of(model, table, curved)   # interpreted SX here: the whole step is compiled to C below
    nu = rhs.size1_in(1)
    x = ca.MX.sym("x", n)
    U = ca.MX.sym("u", nu, 5)                 # inputs at t, t+h/4, t+h/2, t+3h/4, t+h
    Vs = ca.MX.sym("V")
    p_free = np.array(p, dtype=float)
    for _, _, breakout in bolsters:
        p_free[model.parameter_names.index(breakout)] = 0.0
    D, rel_rows = [], []
    for b, c, breakout in bolsters:
        k = model.parameter_names.index(breakout)
        probe = np.zeros(n)
        probe[b] = 1e-6
        p_one = p_free.copy()
        p_one[k] = p[k]
        effect = [np.array(rhs(probe, np.zeros(nu), p_one, v)).ravel()
                  - np.array(rhs(probe, np.zeros(nu), p_free, v)).ravel() for v in (V, 2.0 * V)]
        if not np.allclose(effect[0], effect[1], rtol=1e-9, atol=1e-12 * np.max(np.abs(effect[0]))):
            raise ValueError(f"the centreplate friction ({breakout}) enters the model's rhs through the speed")
        D.append(effect[0])
        row = np.zeros(n)
        row[b] = 1.0
        if c is not None:
            row[c] = -1.0
        rel_rows.append(row)
    # G[i, j]: the relative deceleration of bolster i by the full torque of bolster j
    G = -np.array([[r @ d for d in D] for r in rel_rows]).reshape(len(bolsters), len(bolsters))
    for i, (_, _, breakout) in enumerate(bolsters):
        if not G[i, i] > 0:
            raise ValueError(f"the centreplate friction ({breakout}) does not oppose the bolster's relative rate in "
                             "the model's rhs")
    P = ca.DM(p_free)
    R = ca.DM(np.array(rel_rows).reshape(len(bolsters), n))
    Dm = ca.DM(np.array(D).T.reshape(n, len(bolsters)))
    nb = len(bolsters)

    def f_free(xx, uu):
        return rhs(xx, uu, P, Vs)

    def hold_share(a_free, slip_share, stuck):
        """s for the stuck bolsters (relative acceleration zero), given the slipping ones' shares."""
        a_rel = ca.mtimes(R, a_free)
        s_ = ca.if_else(stuck, ca.DM.zeros(nb), slip_share)
        for _ in range(3 if nb > 1 else 1):
            sj = []
            for i in range(nb):
                others = sum(G[i, j] * s_[j] for j in range(nb) if j != i)
                sj.append(ca.if_else(stuck[i], (a_rel[i] - others) / G[i, i], slip_share[i]))
            s_ = ca.vertcat(*sj)
        return s_

    rel0 = ca.mtimes(R, x) if nb else None
    k1_free = f_free(x, U[:, 0])
    if nb:
        zero = ca.fabs(rel0) <= 1e-12
        s_star = hold_share(k1_free, ca.DM.zeros(nb), zero)
        stuck = ca.logic_and(zero, ca.fabs(s_star) <= 1)
        direction = ca.if_else(zero, ca.sign(s_star), ca.sign(rel0))
    else:
        stuck = direction = None

    def f(xx, uu, a_free=None):
        a = f_free(xx, uu) if a_free is None else a_free
        if not nb:
            return a
        return a + ca.mtimes(Dm, hold_share(a, direction, stuck))

    def rk4(x0, u0, um, u1, h, k1=None):
        k1 = f(x0, u0) if k1 is None else k1
        k2 = f(x0 + h / 2 * k1, um)
        k3 = f(x0 + h / 2 * k2, um)
        k4 = f(x0 + h * k3, u1)
        return x0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    k1 = f(x, U[:, 0], k1_free)
    one = rk4(x, U[:, 0], U[:, 2], U[:, 4], dt, k1)
    half = rk4(rk4(x, U[:, 0], U[:, 1], U[:, 2], dt / 2, k1), U[:, 2], U[:, 3], U[:, 4], dt / 2)
    excursion = ca.vertcat(*[x[lateral[i]] - U[i, 0] for i in range(m)])
    on_flange = ca.mmax(ca.fabs(excursion)) > flange
    x_next = ca.if_else(on_flange, half, one, True)
    if not nb:
        return ca.Function("rk4_step", [x, U, Vs], [x_next, ca.MX(0)], ["x", "u", "V"], ["x_next", "stuck"])
    # a stuck bolster ends the step at zero relative rate (to round-off: made exact); a slipping one whose rate
    # reversed is stopped by the friction: the impulse along D that zeroes its relative rate
    rel1 = ca.mtimes(R, x_next)
    stop = ca.logic_or(stuck, rel1 * direction < 0)
    # the impulses of the stopping bolsters together (they couple through the carbody): G_SS c_S = rel1_S
    c_ = ca.DM.zeros(nb)
    for _ in range(3 if nb > 1 else 1):
        c_ = ca.vertcat(*[ca.if_else(stop[i], (rel1[i] - sum(G[i, j] * c_[j] for j in range(nb) if j != i))
                                     / G[i, i], 0) for i in range(nb)])
    x_next = x_next + ca.mtimes(Dm, c_)
    return ca.Function("rk4_step", [x, U, Vs], [x_next, ca.sum1(stuck)], ["x", "u", "V"], ["x_next", "stuck"])


def _compiled_step(model, p, V, geometry, dt, flange_clearance, curved: bool = False):
    """The RK4 step of :func:`_step_function` as ``rk4_step(x, u_flat, V) -> (x_next, stuck)`` compiled to C (cached
    by this case's numbers and the step's code; the speed is an input, so one library serves every speed)."""
    flat = _interpreted_step(model, p, V, geometry, dt, flange_clearance, curved)
    # the step (RK4, flange half steps, stick check, with this case's parameters and table) compiled to C, cached
    from railgen.models import compile_function
    return compile_function(flat, _step_key(model, p, geometry, dt, flange_clearance, curved))


def _interpreted_step(model, p, V, geometry, dt, flange_clearance, curved: bool = False):
    """The RK4 step of :func:`_step_function` as ``rk4_step(x, u_flat, V) -> (x_next, stuck)``, the five input
    samples of a step flattened; interpreted (CasADi's virtual machine), :func:`_compiled_step` compiles it."""
    import casadi as ca
    step = _step_function(model, p, V, geometry, dt, flange_clearance, curved)
    nu = step.size1_in(1)
    x_sym = ca.MX.sym("x", step.size1_in(0))
    u_flat = ca.MX.sym("uf", nu * 5)
    v_sym = ca.MX.sym("V")
    xn, st = step(x_sym, ca.reshape(u_flat, nu, 5), v_sym)
    return ca.Function("rk4_step", [x_sym, u_flat, v_sym], [xn, st])


def _run_steps_python(flat, x_init, Ustack, speeds_in_s):
    """:func:`_run_steps` the straightforward way: one call of the step per step from Python."""
    n_steps = len(speeds_in_s)
    X, S = np.zeros((len(x_init), n_steps)), np.zeros(n_steps)
    xk = x_init
    for k in range(n_steps):
        xn, st = flat(xk, Ustack[:, k], speeds_in_s[k])
        xk = np.array(xn).ravel()
        X[:, k], S[k] = xk, float(st)
    return X, S


def _step_key(model, p, geometry, dt, flange_clearance, curved: bool = False) -> str:
    """The cache key of a compiled step: this case's numbers (not the speed: an input of the step), the model's rhs
    and the step's own code (a changed step never reuses a library built from an older one)."""
    import hashlib
    import inspect
    from .. import roles
    name = "rhs_curve_local" if curved else "rhs_local"
    rhs = model.manifest["functions"].get(name) or model.manifest["functions"]["rhs"]
    code = (inspect.getsource(_step_function) + inspect.getsource(_indices) + inspect.getsource(roles)
            + rhs["sha256"] + geometry.key).encode()
    if curved:
        code += inspect.getsource(_rhs_of).encode()
    case = hashlib.sha256(np.concatenate([np.asarray(p, float), [dt, flange_clearance]]).tobytes() + code
                          ).hexdigest()[:16]
    return f"{model.name}-{model.manifest['key'][:12]}-step-{case}"


def _run_steps(flat, x_init, Ustack, speeds_in_s):
    """Run the compiled step over ``len(speeds_in_s)`` steps: states after each step and the stuck counts.

    ``Ustack`` holds the five input samples of every step (rows), ``speeds_in_s`` the speed of every step [in/s].
    Chunks of steps: one mapaccum Function built once and called per chunk (not per step).
    """
    n_steps = len(speeds_in_s)
    chunk = min(n_steps, 2000)
    run = flat.mapaccum("simulate", chunk, 1, {})
    X, S = np.zeros((len(x_init), n_steps)), np.zeros(n_steps)
    xk = x_init
    for k0 in range(0, n_steps, chunk):
        k1 = min(k0 + chunk, n_steps)
        Uc = Ustack[:, k0:k1]
        Vc = np.asarray(speeds_in_s[k0:k1], float)
        if k1 - k0 < chunk:
            Uc = np.hstack([Uc, np.repeat(Uc[:, -1:], chunk - (k1 - k0), axis=1)])
            Vc = np.concatenate([Vc, np.repeat(Vc[-1:], chunk - (k1 - k0))])
        Xc, Sc = run(xk, Uc, Vc.reshape(1, chunk))
        X[:, k0:k1], S[k0:k1] = np.array(Xc)[:, :k1 - k0], np.array(Sc).ravel()[:k1 - k0]
        xk = X[:, k1 - 1]
    return X, S


def _cvodes_function(model, p, V, table, h, m, curved: bool = False):
    """One output interval of length h by CVODES (adaptive BDF with the CasADi Jacobian), the alignment (and the
    curve's inputs) linear in time inside the interval."""
    import casadi as ca
    f = _rhs_of(model, table, curved)
    n2, nu = f.size1_in(0), f.size1_in(1)
    x, t = ca.SX.sym("x", n2), ca.SX.sym("t")
    uk, uk1 = ca.SX.sym("uk", nu), ca.SX.sym("uk1", nu)
    u = uk + (t / h) * (uk1 - uk)
    dae = {"x": x, "t": t, "p": ca.vertcat(uk, uk1), "ode": f(x, u, ca.DM(p), V)}
    return ca.integrator("cvodes_interval", "cvodes", dae, 0.0, h, {"abstol": 1e-9, "reltol": 1e-7})


def simulate(model, geometry, speed_mph: float = 40.0, track_class: int | None = 6, duration_s: float = 100.0,
             seed: int = 0, *, dt: float = 0.002, flange_clearance: float | None = None, save_every: int = 5,
             parameters=None, x0=None, method: str = "rk4", track=UNSET, route=None) -> Simulation:
    """Simulate the nonlinear model on a random alignment realization, on tangent track or along a route of curves.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry: a table on its own grid (read over its own range only), or an array on the
        model's excursion grid (columns r_L, r_R, delta_L, delta_R, phi).
    speed_mph : float
        Speed [mph].
    track_class : int, str, TrackClass, SpectrumTrack or None
        The random alignment: an FRA class 1-6, or any track of :func:`railgen.solvers.simulation.track.track_input`
        (``erri:low``, ``psd:FILE``, ...); None is a perfect track (no input: the response to ``x0``).
    duration_s : float
        Simulated time [s].
    seed : int
        Seed of the alignment realization (the same seed gives the same realization).
    dt : float
        RK4 step [s]; halved while a wheelset is beyond ``flange_clearance`` [in].
    flange_clearance : float, optional
        Default: the model's flange clearance (its ``flange_clearance`` parameter role), else where the geometry's
        contact angles reach flange contact (:func:`railgen.solvers.roles.flange_clearance`).
    save_every : int
        Keep every n-th step.
    parameters : dict, optional
        Overrides of the model parameters.
    x0 : array_like, optional
        Initial state (default: at rest).
    method : {"rk4", "rk4_python", "cvodes"}
        Fixed-step RK4 with flange refinement and centreplate stick/slip (default: the step compiled to C, run in
        chunks of a CasADi mapaccum); ``rk4_python``, the same step interpreted and called once per step from a
        Python loop (the benchmark's baseline: the same work done the straightforward way); or CVODES (adaptive;
        ``dt`` is then the output interval).  CVODES is for models without Coulomb friction: the ideal friction's
        jump makes an adaptive integrator stall where the bolster sticks.
    track : int, optional
        Deprecated name of ``track_class``.
    route : railgen.solvers.simulation.route.Route, optional
        The track's curvature and cant along the run, from its start (s = 0 at t = 0, run at the speed; the run must
        end on the route): the model's curved-track right-hand side with the curve's inputs of the carbody's
        centre (``rhs_curve``; the irregularities on top).  Default: tangent track.

    Returns
    -------
    Simulation

    Raises
    ------
    ValueError
        When the integration diverges.
    ExcursionOutOfTable
        When an excursion leaves the geometry table (a ValueError; with the excursion, the time and the range).
    """
    track = renamed("track", "track_class", track, track_class, 6)
    if not speed_mph > 0 or not duration_s > 0 or not dt > 0:
        raise ValueError("speed, duration and step must be positive")
    geometry = _checked_geometry(model, geometry)
    flange_clearance = _flange_clearance(model, geometry, flange_clearance)
    cls = None if track is None else _track_input(track)
    V = speed_mph * MPH
    p = model.parameters(**(parameters or {}))
    tau = np.array(model.delays(p, V)).ravel()
    n_steps = int(round(duration_s / dt))
    _check_memory(model, n_steps, duration_s, dt)
    t = np.arange(n_steps + 1) * dt
    lead = 50.0 + V / 12 * tau.max()
    # the realization depends on the seed only (not on the step): 0.25 ft samples, read by linear interpolation
    tq = np.arange(4 * n_steps + 1) * dt / 4
    if cls is None:                  # a perfect track: no input (for the response to an initial disturbance)
        u = udot = np.zeros((len(tq), len(tau)))
    else:
        realization = cls.realization(lead + V / 12 * (duration_s + dt) + 10.0, 0.25, seed)
        u, udot = axle_inputs(realization, V, tau, tq, lead_ft=lead)
    Uall = np.hstack([u, udot]).T                                  # (2m, 4 N + 1)
    m = len(tau)
    curved = route is not None
    Cq = None
    if curved:
        if V * tq[-1] > route.length * (1 + 1e-12):
            raise ValueError(f"the run of {duration_s:g} s at {speed_mph:g} mph covers {V * tq[-1]:.6g} in, beyond the "
                             f"route's {route.length:.6g} in: shorten duration_s or lengthen the route")
        c = route.in_time(V, tq)
        Cq = np.vstack([c["curvature"], c["curvature_rate"], c["cant"], c["cant_rate"]])     # (4, 4 N + 1)
    Uext = Uall if Cq is None else np.vstack([Uall, Cq])
    nu = Uext.shape[0]
    Ustack = np.empty((nu * 5, n_steps))
    for j in range(5):
        Ustack[nu * j:nu * (j + 1)] = Uext[:, j:j + 4 * n_steps:4]
    x_init = _initial_state(model, x0)
    if method == "rk4":
        flat = _compiled_step(model, p, V, geometry, dt, flange_clearance, curved)
        X, S = _run_steps(flat, x_init, Ustack, np.full(n_steps, V))
    elif method == "rk4_python":
        flat = _interpreted_step(model, p, V, geometry, dt, flange_clearance, curved)
        X, S = _run_steps_python(flat, x_init, Ustack, np.full(n_steps, V))
    elif method == "cvodes":
        if any(i["kind"] == "coulomb" for i in model.manifest["nonlinear_elements"].values()):
            raise ValueError("method 'cvodes' needs a model without Coulomb friction (the ideal friction's jump "
                             "stalls an adaptive integrator where the bolster sticks); use method 'rk4', which "
                             "handles stick/slip")
        F = _cvodes_function(model, p, V, geometry, dt, m, curved)
        ends = np.vstack([Ustack[:nu], Ustack[nu * 4:nu * 5]])     # inputs at both ends of each interval
        try:
            X = F.mapaccum("simulate", n_steps, 1, {})(x0=x_init, p=ends)["xf"]
        except RuntimeError as exc:
            raise ValueError(f"the integration diverged (CVODES: {str(exc).splitlines()[-1]})") from None
        S = np.zeros(n_steps)
    else:
        raise ValueError(f"unknown integration method {method!r}; known: rk4, rk4_python, cvodes")
    X = np.hstack([x_init[:, None], np.array(X)])
    lateral = lateral_indices(model, "wheelset")
    blown = ~np.isfinite(X) | (np.abs(X) > 1e6)                    # 1e6 in, rad or per second: no motion of a train
    end = int(np.argmax(np.any(blown, axis=0))) if np.any(blown) else X.shape[1]
    # leaving the table comes first (a run beyond it soon blows up: the table's extrapolation is no contact)
    _check_in_table(geometry, X[lateral, :end] - Uall[:m, ::4][:, :end], dt,
                    end * dt if end < X.shape[1] else None)
    if end < X.shape[1]:
        raise ValueError(f"the integration diverged at t = {end * dt:.3f} s (step {dt} s): reduce --dt or check the "
                         "model and geometry")
    keep = slice(0, n_steps + 1, save_every)
    Zx, Zu = (v.full() for v in model.z_maps()(p))       # the nonlinearity inputs are linear in x and u
    Z = Zx @ X + Zu @ Uall[:, ::4]
    z = {name: Z[k, keep] for k, name in enumerate(model.nonlinearity_inputs)}
    inputs = {"model": model.name, "speed_mph": speed_mph, "track_class": None if cls is None else cls.number,
              "track": None if cls is None else cls.label,
              "duration_s": duration_s,
              "seed": seed, "dt": dt, "flange_clearance": flange_clearance, "method": method,
              "parameters": dict(parameters or {})}
    if curved:
        inputs["route"] = route.to_dict()
    return Simulation(inputs, t[keep], X[:, keep].T, z, model.states, _stuck_share(model, S),
                      track=Uall[:, ::4][:, keep].T, curve=None if Cq is None else Cq[:, ::4][:, keep].T)


def _initial_state(model, x0) -> np.ndarray:
    """The initial state: at rest, or ``x0`` checked against the model's number of states."""
    n = len(model.states)
    if x0 is None:
        return np.zeros(n)
    x = np.asarray(x0, float)
    if x.shape != (n,):
        raise ValueError(f"x0 must hold the model's {n} states, got {x.shape}")
    return x


def simulate_varying_speed(model, geometry, speed_mph, duration_s: float, *, dt: float = 0.002, x0=None,
                           save_every: int = 1, parameters=None, flange_clearance: float | None = None) -> Simulation:
    """Simulate the nonlinear model on a perfect track at a speed that varies with time (the ramping method).

    The same compiled RK4 step as :func:`simulate` (the speed is one of its inputs, so one compiled library serves
    every speed): step k, from t_k = k dt to t_k + dt, runs at the speed of its midpoint t_k + dt/2.  There is no
    track input: the response to the initial state ``x0`` (a hunting state, or a disturbance), as the ramping method
    uses it.  At a constant speed the result equals :func:`simulate` with ``track=None``.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table on its own grid, or an array on the model's excursion grid).
    speed_mph : callable or array_like
        ``speed_mph(t)`` [mph] of an array of times [s], or the speeds of the steps' midpoints (``n_steps`` values,
        ``n_steps = round(duration_s / dt)``).  Every speed must be positive.
    duration_s, dt : float
        Simulated time and RK4 step [s] (halved while a wheelset is beyond ``flange_clearance`` [in]).
    x0 : array_like, optional
        Initial state (default: at rest).
    save_every : int
        Keep every n-th step.
    parameters : dict, optional
        Overrides of the model parameters.
    flange_clearance : float, optional
        Excursion [in] beyond which the RK4 step is halved (default: the model's flange clearance, as in
        :func:`railgen.solvers.simulation.simulate.simulate`).

    Returns
    -------
    Simulation
        With ``speeds_mph`` the speed at each saved sample (the speed of the step that starts there; the last
        sample repeats the last step's speed).

    Raises
    ------
    ValueError
        When a speed is not positive, the speed array has the wrong length, the integration diverges or an
        excursion leaves the geometry table.
    """
    if not duration_s > 0 or not dt > 0:
        raise ValueError("duration_s and dt must be positive")
    if int(save_every) < 1:
        raise ValueError(f"save_every must be a positive integer, got {save_every}")
    geometry = _checked_geometry(model, geometry)
    flange_clearance = _flange_clearance(model, geometry, flange_clearance)
    n_steps = int(round(duration_s / dt))
    _check_memory(model, n_steps, duration_s, dt)
    t = np.arange(n_steps + 1) * dt
    mid = t[:-1] + dt / 2
    v_steps = np.asarray(speed_mph(mid) if callable(speed_mph) else speed_mph, dtype=float).ravel()
    if v_steps.shape != (n_steps,):
        raise ValueError(f"speed_mph must give one speed per step ({n_steps} for {duration_s} s at dt {dt} s), "
                         f"got {v_steps.size}")
    if not np.all(np.isfinite(v_steps)) or np.any(v_steps <= 0):
        raise ValueError("speed_mph must be positive and finite at every step")
    p = model.parameters(**(parameters or {}))
    m = len(model.manifest["inputs"]) // 2
    x_init = _initial_state(model, x0)
    flat = _compiled_step(model, p, float(v_steps[0]) * MPH, geometry, dt, flange_clearance)
    X, S = _run_steps(flat, x_init, np.zeros((2 * m * 5, n_steps)), v_steps * MPH)
    X = np.hstack([x_init[:, None], X])
    lateral = lateral_indices(model, "wheelset")
    blown = ~np.isfinite(X) | (np.abs(X) > 1e6)
    end = int(np.argmax(np.any(blown, axis=0))) if np.any(blown) else X.shape[1]
    _check_in_table(geometry, X[lateral, :end], dt, end * dt if end < X.shape[1] else None)
    if end < X.shape[1]:
        bad = end
        raise ValueError(f"the integration diverged at t = {bad * dt:.3f} s ({v_steps[min(bad, n_steps - 1)]:.2f} "
                         f"mph, step {dt} s): reduce dt or check the model and geometry")
    keep = slice(0, n_steps + 1, int(save_every))
    Zx, _ = (v.full() for v in model.z_maps()(p))       # no track input: z = Zx x
    Z = Zx @ X
    z = {name: Z[k, keep] for k, name in enumerate(model.nonlinearity_inputs)}
    inputs = {"model": model.name, "speed_mph": "varying", "speed_range_mph": [float(v_steps.min()),
                                                                                float(v_steps.max())],
              "track_class": None, "duration_s": duration_s, "dt": dt, "flange_clearance": flange_clearance,
              "method": "rk4", "parameters": dict(parameters or {})}
    return Simulation(inputs, t[keep], X[:, keep].T, z, model.states, _stuck_share(model, S),
                      np.append(v_steps, v_steps[-1])[keep], track=np.zeros((len(t[keep]), 2 * m)))


def profile_pair_table(model, wheel, rail, gauge_mm=None, rolling_radius_mm=None) -> np.ndarray:
    """The rigid contact geometry of a wheel and a rail profile (files or bundled names) on the model's excursion
    grid, with the flange region beyond flange climb continued (radii and roll linearly, contact angles held).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    wheel, rail : str or path
        The wheel profile (both wheels) and the rail profile (both rails).
    gauge_mm : float, optional
        Track gauge [mm] (default of :func:`railgen.solvers.contact.profile_contact.geometry_table`, 1435).
    rolling_radius_mm : float, optional
        Nominal rolling radius [mm]; default: the model's (its ``rolling_radius`` parameter), so that the table's
        radii at the centred position are the radius the equations are linearised about.

    Returns
    -------
    numpy.ndarray
        Columns r_L, r_R, delta_L, delta_R, phi.
    """
    from ..contact.profile_contact import MM_PER_IN, geometry_table
    opts = {}
    if gauge_mm is not None:
        opts["gauge_mm"] = float(gauge_mm)
    if rolling_radius_mm is None:
        rolling_radius_mm = model.parameter_of("rolling_radius") * MM_PER_IN
    opts["rolling_radius_mm"] = float(rolling_radius_mm)
    t = geometry_table(wheel, wheel, rail, model.geometry_grid(), extend="flange", **opts)
    return np.asarray(t.table, float)


def csv_geometry_table(model, path) -> np.ndarray:
    """A geometry table read from a CSV file (columns dy [in], r_L, r_R [in], delta_L, delta_R, phi [rad] on any
    increasing grid), interpolated to the model's excursion grid (which it must cover).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    path : str or path

    Returns
    -------
    numpy.ndarray
        Columns r_L, r_R, delta_L, delta_R, phi.
    """
    from pathlib import Path
    path = Path(path)
    try:
        data = np.loadtxt(path, delimiter=",", comments="#", ndmin=2)
    except ValueError as exc:
        raise ValueError(f"{path}: not a numeric CSV geometry table ({exc})") from None
    if data.shape[1] != 6:
        raise ValueError(f"{path}: expected 6 columns dy, r_L, r_R, delta_L, delta_R, phi; got {data.shape[1]}")
    dy = data[:, 0]
    if np.any(np.diff(dy) <= 0):
        raise ValueError(f"{path}: the excursion column is not strictly increasing")
    grid = model.geometry_grid()
    if dy[0] > grid[0] or dy[-1] < grid[-1]:
        raise ValueError(f"{path}: the table covers {dy[0]:g} to {dy[-1]:g} in; the model needs {grid[0]:g} to "
                         f"{grid[-1]:g} in")
    return np.column_stack([np.interp(grid, dy, data[:, k]) for k in range(1, 6)])
