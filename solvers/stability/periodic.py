"""Periodic orbits (limit cycles) by shooting on the compiled RK4 step, their continuation in speed and the fold.

The period map is the return map to a Poincare section of the discrete dynamics of the simulation itself: the RK4
step of :func:`railgen.solvers.simulation.simulate.simulate` on a perfect track (the same step, flange half steps and, for a
model with a Coulomb centreplate, the same stick/slip constraint), so an orbit found here is the limit cycle the
time simulation settles on, to round-off.

* Section: g(x) = x[k] = 0 crossed downwards, with x[k] the lateral rate of the first wheelset by default (a
  maximum of its lateral displacement).  The return is found on the steps and the crossing is placed between two
  steps by cubic Lagrange interpolation of the four surrounding states (error O(dt^4), like the step), so the map
  and the period T = (k + theta) dt are continuous in the state.
* Newton on the period map P: unknown the state x0 on the section, equations P(x0) - x0 = 0 and g(x0) = 0
  (n + 1 equations of rank n, solved by least squares, quadratic convergence).  The Jacobian of P is the product of
  the step Jacobians along the orbit, d x_{k+1} / d (x_k, V) by CasADi AD of the step, with the crossing's
  sensitivity.  Its eigenvalues (but the trivial 0 of the flow direction) are the orbit's Floquet multipliers.
* Continuation in speed: pseudo-arclength in (x0, V) with the tangent from the null vector of the Jacobian; a fold
  (saddle-node of periodic orbits) is where the tangent's speed component changes sign, located by bisection of
  the arclength step.  On a branch that starts stable at high speed and turns back at the fold, the fold speed is
  the lowest speed at which a limit cycle exists: the nonlinear critical speed.

Where it is feasible.  Newton needs a period map that is differentiable in the state.  Continuous piecewise-linear
forces (dead-band and hardening springs, the linearly interpolated wheel/rail table) give a continuous vector field:
the flow is differentiable wherever the orbit crosses the kinks transversally, and Newton converges (tested on a
dead-band model against harmonic balance).  The Coulomb centreplate is different in kind: the step's stick/slip
constraint switches on thresholds of the state, so where the bolster slips part of the cycle the map jumps when a
switch moves to another step.  On the SDP40 models shooting still converges where the centreplate stays stuck
(then the bolster holds at any angle: the orbits of one speed form a family with a Floquet multiplier exactly 1,
which the continuation steps across orthogonally) and on many stick/slip orbits, but not on all: where the
discrete switching makes the simulated motion itself aperiodic (successive returns scattering at the step's
resolution), Newton stalls, and a smaller step helps.  docs/nonlinear_critical_speed.md gives the cases; the ramp
(:func:`railgen.solvers.stability.hunting.ramp_bifurcation`) is the method that always applies, and shooting the check of
its folds.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from ..sl.fixed_point import ValueEnum
from ..roles import flange_clearance as _flange_clearance
from ..roles import lateral_indices
from ..simulation.track import MPH

__all__ = ["OrbitStatus", "OrbitBranchEnd", "PeriodMap", "PeriodicOrbit", "OrbitBranch", "shoot", "continue_orbits",
           "orbit_branch"]


class OrbitStatus(ValueEnum):
    """How a shooting solve ended."""

    converged = "converged"
    not_converged = "not_converged"      # Newton's residual did not fall below the tolerance
    no_return = "no_return"              # the trajectory did not come back to the section (no oscillation)
    equilibrium = "equilibrium"          # Newton went to the equilibrium (the "orbit" shrank to nothing)
    diverged = "diverged"                # the trajectory blew up


class OrbitBranchEnd(ValueEnum):
    """Why a continuation stopped."""

    reached_stop = "reached_stop"        # the branch reached the stop speed
    fold = "fold"                        # a fold was found (and the points asked for beyond it computed)
    corrector_failed = "corrector_failed"  # no convergence even at the smallest step: the branch ends here (a
    # grazing of a dead band, a non-smooth switch, or a family of orbits)
    max_points = "max_points"
    vanished = "vanished"                # the orbit shrank to the equilibrium (a Hopf point, or a neutral family of
    # small orbits at one speed: the linear critical speed of the motion inside a dead band)


@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit of the discrete dynamics (the compiled RK4 step) at one speed.

    Attributes
    ----------
    speed_mph : float
    period_s, frequency_hz : float
    state : numpy.ndarray
        The orbit's state on the section (x[section] = 0, a maximum of the section coordinate).
    multipliers : numpy.ndarray
        Floquet multipliers (complex, by decreasing modulus; the trivial one of the flow direction left out).
    stable : bool
        Every multiplier inside the unit circle, but those equal to 1 (to 1e-6) of a family of orbits (a stuck
        Coulomb centreplate holds the bolster at any angle: the orbits of one speed form a family).
    amplitudes : dict
        Output name -> half the peak-to-peak value over the orbit (outputs: the nonlinearity inputs of a model,
        or the states of a plain rhs).
    first_harmonic : dict
        Output name -> amplitude of the first Fourier harmonic over the orbit (what harmonic balance predicts).
    residual : float
        Largest scaled residual of the periodicity equations at the end.
    iterations : int
    status : OrbitStatus
    """

    speed_mph: float
    period_s: float
    frequency_hz: float
    state: np.ndarray = field(repr=False)
    multipliers: np.ndarray = field(repr=False)
    stable: bool
    amplitudes: dict
    first_harmonic: dict = field(repr=False)
    residual: float
    iterations: int
    status: OrbitStatus

    @property
    def converged(self) -> bool:
        return self.status == OrbitStatus.converged

    def to_dict(self) -> dict:
        d = asdict(self)
        d["state"] = [float(v) for v in self.state]
        d["multipliers"] = [[float(z.real), float(z.imag)] for z in self.multipliers]
        d["max_multiplier_modulus"] = float(np.max(np.abs(self.multipliers))) if len(self.multipliers) else None
        d["status"] = self.status.value
        return d


@dataclass(frozen=True)
class OrbitBranch:
    """Periodic orbits continued in speed.

    Attributes
    ----------
    inputs : dict
    method : str
        How the branch was computed.
    orbits : list of PeriodicOrbit
        In the order of the continuation.
    fold_speed_mph : float or None
        The speed of the first fold found (the lowest speed of a limit cycle on a branch continued downwards from
        a stable orbit: the nonlinear critical speed); None without a fold.
    end : OrbitBranchEnd
    lowest_speed_mph : float
        The lowest speed reached by the branch (with ``end == corrector_failed`` the branch ends there).
    table : list of dict
        One row per orbit: speed_mph, period_s, frequency_hz, stable, max_multiplier, and per output
        ``amplitude_<name>`` [in, rad, ...].
    """

    inputs: dict
    method: str
    orbits: list = field(repr=False)
    fold_speed_mph: float | None
    end: OrbitBranchEnd
    lowest_speed_mph: float
    table: list = field(repr=False)

    def to_dict(self) -> dict:
        return {"inputs": self.inputs, "method": self.method, "fold_speed_mph": self.fold_speed_mph,
                "end": self.end.value, "lowest_speed_mph": self.lowest_speed_mph, "table": self.table}


# --- the period map ---------------------------------------------------------------------------------------------
def _lagrange(theta: float):
    """Cubic Lagrange weights on the nodes -1, 0, 1, 2 at theta, and their derivatives."""
    t = theta
    w = np.array([-t * (t - 1) * (t - 2) / 6, (t + 1) * (t - 1) * (t - 2) / 2, -(t + 1) * t * (t - 2) / 2,
                  (t + 1) * t * (t - 1) / 6])
    dw = np.array([-(3 * t * t - 6 * t + 2) / 6, (3 * t * t - 4 * t - 1) / 2, -(3 * t * t - 2 * t - 2) / 2,
                   (3 * t * t - 1) / 6])
    return w, dw


class PeriodMap:
    """The return map to a section of a fixed-step discrete dynamics x_{k+1} = F(x_k, V), with its Jacobian.

    Build it with :meth:`from_model` (the simulation's compiled RK4 step of a generated model, perfect track) or
    :meth:`from_rhs` (RK4 of any CasADi ``rhs(x, V)``; for tests and small systems).

    Parameters
    ----------
    step : casadi.Function
        ``step(x, V) -> x_next`` (V in the step's own unit).
    step_jac : casadi.Function
        ``step_jac(x, V) -> (x_next, J)`` with J = d x_next / d [x; V], shape (n, n + 1).
    dt : float
        The step [s].
    section_index : int
        The state whose downward zero crossing is the section.
    speed_scale : float
        The step's speed per mph (``MPH`` for a generated model, 1 for a plain rhs).
    outputs : (numpy.ndarray, list of str)
        A matrix Z and names: the outputs z = Z x whose amplitudes an orbit reports.
    state_names : list of str
    threads : int
        Threads for the Jacobians along an orbit (CasADi ``map``).
    """

    def __init__(self, step, step_jac, dt: float, section_index: int, speed_scale: float = 1.0, outputs=None,
                 state_names=None, threads: int = 1, inputs=None):
        self.step, self.step_jac, self.dt = step, step_jac, float(dt)
        self.n = int(step.size1_in(0))
        if not 0 <= section_index < self.n:
            raise ValueError(f"section_index must be a state index 0..{self.n - 1}, got {section_index}")
        self.section_index = int(section_index)
        self.speed_scale = float(speed_scale)
        Z, names = outputs if outputs is not None else (np.eye(self.n), [f"x{i}" for i in range(self.n)])
        self.Z, self.output_names = np.asarray(Z, float), list(names)
        self.state_names = list(state_names) if state_names is not None else [f"x{i}" for i in range(self.n)]
        self.threads = max(1, int(threads))
        self.inputs = dict(inputs or {})
        self._runs, self._maps = {}, {}

    # -- construction ----------------------------------------------------------------------------------------------
    @classmethod
    def from_model(cls, model, geometry, dt: float = 0.002, parameters=None, flange_clearance: float | None = None,
                   compile_jacobian: bool = False, threads: int = 1) -> "PeriodMap":
        """The period map of a generated model on a perfect track, on the simulation's RK4 step.

        Parameters
        ----------
        model : railgen.models.GeneratedModel
        geometry : railgen.geometry.WheelRailTable or numpy.ndarray
            The wheel/rail geometry (a table on its own grid, or an array on the model's grid).
        dt, parameters, flange_clearance
            As in :func:`railgen.solvers.simulation.simulate.simulate` (the same step).
        compile_jacobian : bool
            Compile the step's Jacobian to C (cached; a half-carbody Jacobian takes about half a minute to
            build once, then each evaluation is about 5 times faster than interpreted).
        threads : int
            Threads for the Jacobians along an orbit.

        Returns
        -------
        PeriodMap
        """
        import casadi as ca

        from railgen.models import compile_function

        from ..simulation.simulate import _checked_geometry, _compiled_step, _step_function, _step_key
        geometry = _checked_geometry(model, geometry)
        if not dt > 0:
            raise ValueError(f"dt must be positive, got {dt}")
        flange_clearance = _flange_clearance(model, geometry, flange_clearance)
        p = model.parameters(**(parameters or {}))
        m = len(model.manifest["inputs"]) // 2
        V_ref = 50.0 * MPH                   # where the step measures the friction's effect (speed-independent)
        raw = _step_function(model, p, V_ref, geometry, dt, flange_clearance)
        x, V = ca.MX.sym("x", raw.size1_in(0)), ca.MX.sym("V")
        xn = raw(x, ca.DM.zeros(2 * m, 5), V)[0]
        jac = ca.Function("rk4_step_jac", [x, V], [xn, ca.jacobian(xn, ca.vertcat(x, V))])
        if compile_jacobian:
            jac = compile_function(jac, _step_key(model, p, geometry, dt, flange_clearance) + "-jac")
        flat = _compiled_step(model, p, V_ref, geometry, dt, flange_clearance)       # the simulation's library
        u0 = ca.DM.zeros(2 * m * 5)
        step = ca.Function("rk4_step_free", [x, V], [flat(x, u0, V)[0]])
        Zx = model.z_maps()(p)[0].full()
        inputs = {"model": model.name, "dt": dt, "flange_clearance": flange_clearance,
                  "parameters": dict(parameters or {}), "step": "the simulation's compiled RK4 step, perfect track"}
        return cls(step, jac, dt, lateral_indices(model, "wheelset", rate=True)[0], MPH, (Zx, model.nonlinearity_inputs),
                   model.states, threads, inputs)

    @classmethod
    def from_rhs(cls, rhs, dt: float, section_index: int = 0, threads: int = 1) -> "PeriodMap":
        """The period map of ``x' = rhs(x, V)`` discretized by classical RK4 with step ``dt``.

        Parameters
        ----------
        rhs : casadi.Function
            ``rhs(x, V) -> xdot`` (V in the unit the continuation reports as ``speed_mph``).
        dt : float
        section_index : int

        Returns
        -------
        PeriodMap
        """
        import casadi as ca
        if not dt > 0:
            raise ValueError(f"dt must be positive, got {dt}")
        n = rhs.size1_in(0)
        x, V = ca.MX.sym("x", n), ca.MX.sym("V")
        k1 = rhs(x, V)
        k2 = rhs(x + dt / 2 * k1, V)
        k3 = rhs(x + dt / 2 * k2, V)
        k4 = rhs(x + dt * k3, V)
        xn = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        step = ca.Function("rk4_step", [x, V], [xn])
        jac = ca.Function("rk4_step_jac", [x, V], [xn, ca.jacobian(xn, ca.vertcat(x, V))])
        return cls(step, jac, dt, section_index, 1.0, None, None, threads, {"rhs": rhs.name(), "dt": dt})

    # -- integration -----------------------------------------------------------------------------------------------
    def _run(self, n_steps: int):
        if n_steps not in self._runs:
            self._runs[n_steps] = self.step.mapaccum("orbit", n_steps, 1, {})
        return self._runs[n_steps]

    def _jacobians(self, X, v):
        n_pts = X.shape[1]
        if n_pts not in self._maps:
            self._maps[n_pts] = (self.step_jac.map(n_pts, "thread", self.threads) if self.threads > 1
                                 else self.step_jac.map(n_pts))
        J = np.array(self._maps[n_pts](X, np.full((1, n_pts), v))[1])
        return J.reshape(self.n, n_pts, self.n + 1).transpose(1, 0, 2)       # (points, n, n + 1)

    def trajectory(self, x0, speed_mph: float, n_steps: int) -> np.ndarray:
        """States x_0 .. x_N of ``n_steps`` steps at a constant speed: shape (n, N + 1)."""
        v = speed_mph * self.speed_scale
        n_steps = int(n_steps)
        X = np.array(self._run(n_steps)(np.asarray(x0, float), np.full((1, n_steps), v)))
        return np.hstack([np.asarray(x0, float)[:, None], X])

    def settle(self, x0, speed_mph: float, duration_s: float):
        """Run ``duration_s`` from ``x0`` and return the state at the last downward section crossing and the time
        between the last two crossings (a starting guess for :func:`shoot`), or (None, None) without two
        crossings."""
        X = self.trajectory(x0, speed_mph, int(round(duration_s / self.dt)))
        if not np.all(np.isfinite(X)):
            return None, None
        g = X[self.section_index]
        idx = np.where((g[:-1] > 0) & (g[1:] <= 0))[0]
        if len(idx) < 2:
            return None, None
        k = idx[-1]
        theta = g[k] / (g[k] - g[k + 1])
        return X[:, k] + theta * (X[:, k + 1] - X[:, k]), (idx[-1] - idx[-2]) * self.dt

    def section_return(self, x0, speed_mph: float, period_guess: float, derivatives: bool = True):
        """The first downward return to the section after half ``period_guess``.

        Returns
        -------
        dict or None
            ``x`` (the return state), ``period``, with ``derivatives``: ``P_x`` (n x n), ``P_v`` (n, per mph),
            ``T_x``, ``T_v``; ``X`` the states of the steps (n, k + 3).  None when the trajectory does not return
            within 2.5 ``period_guess`` or blows up.
        """
        dt, c = self.dt, self.section_index
        n_max = int(np.ceil(2.5 * period_guess / dt)) + 4
        n_max = int(16 * np.ceil(n_max / 16))                    # a few cached lengths only
        X = self.trajectory(x0, speed_mph, n_max)
        if not np.all(np.isfinite(X)) or np.max(np.abs(X)) > 1e6:
            return None
        g = X[c]
        k_min = max(1, int(0.5 * period_guess / dt))
        idx = np.where((g[k_min:-3] > 0) & (g[k_min + 1:-2] <= 0))[0]
        if len(idx) == 0:
            return None
        k = k_min + int(idx[0])
        nodes = X[:, k - 1:k + 3]
        gn = nodes[c]
        theta = g[k] / (g[k] - g[k + 1])
        for _ in range(20):                                      # the cubic's root in [0, 1]
            w, dw = _lagrange(theta)
            step = (gn @ w) / (gn @ dw)
            theta -= step
            if abs(step) < 1e-14:
                break
        w, dw = _lagrange(theta)
        out = {"x": nodes @ w, "period": (k + theta) * dt, "X": X[:, :k + 3]}
        if not derivatives:
            return out
        J = self._jacobians(X[:, :k + 2], speed_mph * self.speed_scale)
        n = self.n
        # S_j = d x_j / d (x0, V): S_{j+1} = Jx_j S_j + JV_j e_V^T = J_j [S_j; e_V^T]
        S = np.zeros((n + 1, n + 1))
        S[:n, :n] = np.eye(n)
        S[n, n] = 1.0
        sens = []                                                # j = k - 1 .. k + 2
        for j in range(k + 2):
            if j >= k - 1:
                sens.append(S[:n].copy())
            S[:n] = J[j] @ S
        sens.append(S[:n].copy())
        sens = np.array(sens)                                    # (4, n, n + 1)
        xdot = nodes @ dw                                        # d x / d theta
        A = np.tensordot(w, sens, axes=1)                        # (n, n + 1): sum w_j S_j
        dtheta = -A[c] / xdot[c]
        D = A + np.outer(xdot, dtheta)
        out.update({"P_x": D[:, :n], "P_v": D[:, n] * self.speed_scale, "T_x": dt * dtheta[:n],
                    "T_v": dt * dtheta[n] * self.speed_scale})
        return out


# --- shooting ---------------------------------------------------------------------------------------------------
def _scale_of(X) -> np.ndarray:
    """Per-state scale of the unknowns: the largest |x| along a trajectory (a floor for states that stay ~0)."""
    s = np.max(np.abs(X), axis=1)
    return np.maximum(s, 1e-6 * max(float(np.max(s)), 1e-300) + 1e-300)


def _residual(pm: PeriodMap, x, ret, s):
    c = pm.section_index
    return np.concatenate([(ret["x"] - x) / s, [x[c] / s[c]]])


def _jacobian(pm: PeriodMap, ret, s):
    """d residual / d (xi, v), xi = x / s, v in mph: shape (n + 1, n + 1)."""
    n, c = pm.n, pm.section_index
    J = np.zeros((n + 1, n + 1))
    J[:n, :n] = (ret["P_x"] - np.eye(n)) * s[None, :] / s[:, None]
    J[:n, n] = ret["P_v"] / s
    J[n, c] = 1.0
    return J


def _extreme(y, sign):
    """The largest (sign=1) or smallest (sign=-1) value of samples, refined by a parabola through three."""
    k = int(np.argmax(sign * y))
    if 0 < k < len(y) - 1:
        a, b, c = y[k - 1], y[k], y[k + 1]
        den = a - 2 * b + c
        if den != 0:
            return float(b - (a - c) ** 2 / (8 * den))
    return float(y[k])


def _summary(pm: PeriodMap, x, speed_mph, ret, iterations, residual, status) -> PeriodicOrbit:
    T = float(ret["period"])
    X = ret["X"]
    k = X.shape[1] - 3                                     # the crossing lies between steps k and k + 1
    samples = np.hstack([X[:, :k + 1], ret["x"][:, None]])  # t = 0, dt, .., k dt, T (the last = the first)
    times = np.append(np.arange(k + 1) * pm.dt, T)
    Zs = pm.Z @ samples
    amp, first = {}, {}
    w = 2 * np.pi / T
    Zu = pm.Z @ X[:, :k + 2]                               # uniform samples over a little more than a period
    for name, zz, zu in zip(pm.output_names, Zs, Zu):
        amp[name] = 0.5 * (_extreme(zu, 1) - _extreme(zu, -1))
        e = zz * np.exp(-1j * w * times)
        first[name] = float(abs(2 / T * np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(times))))
    mult = np.array([])
    if "P_x" in ret:
        ev = np.linalg.eigvals(ret["P_x"])
        ev = ev[np.argsort(-np.abs(ev))]
        mult = ev[:-1]                                       # drop the trivial 0 of the flow direction
    active = mult[np.abs(mult - 1.0) > 1e-6]                 # the neutral multipliers of a family do not decide
    stable = bool(len(mult) and (not len(active) or np.max(np.abs(active)) < 1.0))
    return PeriodicOrbit(float(speed_mph), T, 1.0 / T, np.asarray(x, float).copy(), mult, stable, amp, first,
                         float(residual), int(iterations), status)


def shoot(period_map: PeriodMap, x0, period_guess: float, speed_mph: float, *, tol: float = 1e-9,
          max_iter: int = 25, scale=None, min_amplitude: float = 1e-8) -> PeriodicOrbit:
    """A periodic orbit at one speed by Newton on the period map (see the module docstring).

    Parameters
    ----------
    period_map : PeriodMap
    x0 : array_like
        A state near the orbit (best: on the section, from :meth:`PeriodMap.settle`).
    period_guess : float
        Roughly the period [s] (the return is searched after half of it).
    speed_mph : float
    tol : float
        Largest scaled residual: ``|P(x0) - x0| / scale`` per state (the scale: each state's largest value along the
        orbit).
    max_iter : int
    scale : array_like, optional
        The states' scales (default from the first return trajectory).
    min_amplitude : float
        An orbit whose largest output amplitude is below this (or whose states shrank below 1e-4 of the first
        guess's) is the equilibrium, not a limit cycle: status ``equilibrium``.

    Returns
    -------
    PeriodicOrbit
        ``status`` tells whether it converged; an unconverged orbit carries the last iterate.
    """
    if not period_guess > 0:
        raise ValueError(f"period_guess must be positive [s], got {period_guess}")
    if not tol > 0 or int(max_iter) < 1:
        raise ValueError("tol must be positive and max_iter at least 1")
    pm = period_map
    x = np.asarray(x0, float).copy()
    if x.shape != (pm.n,):
        raise ValueError(f"x0 must hold the {pm.n} states of the period map, got shape {x.shape}")
    ret = pm.section_return(x, speed_mph, period_guess)
    if ret is None:
        return PeriodicOrbit(float(speed_mph), float("nan"), float("nan"), x, np.array([]), False, {}, {},
                             float("inf"), 0, OrbitStatus.no_return)
    s = _scale_of(ret["X"]) if scale is None else np.asarray(scale, float)
    r = _residual(pm, x, ret, s)
    it = 0
    while np.max(np.abs(r)) >= tol and it < max_iter:
        it += 1
        J = _jacobian(pm, ret, s)[:, :pm.n]
        dxi = np.linalg.lstsq(J, -r, rcond=None)[0]
        lam, accepted = 1.0, False
        for _ in range(10):                                  # backtracking on the residual norm
            xt = x + lam * dxi * s
            rt_ret = pm.section_return(xt, speed_mph, ret["period"])
            if rt_ret is not None:
                rt = _residual(pm, xt, rt_ret, s)
                if np.linalg.norm(rt) < np.linalg.norm(r):
                    x, ret, r, accepted = xt, rt_ret, rt, True
                    break
            lam /= 2
        if not accepted:
            break
    status = OrbitStatus.converged if np.max(np.abs(r)) < tol else OrbitStatus.not_converged
    orbit = _summary(pm, x, speed_mph, ret, it, np.max(np.abs(r)), status)
    if _size(ret, s) < 1e-4 or max(orbit.amplitudes.values(), default=0.0) < min_amplitude:
        orbit = PeriodicOrbit(orbit.speed_mph, orbit.period_s, orbit.frequency_hz, orbit.state, orbit.multipliers,
                              False, orbit.amplitudes, orbit.first_harmonic, orbit.residual, orbit.iterations,
                              OrbitStatus.equilibrium)
    return orbit


# --- continuation -----------------------------------------------------------------------------------------------
def _family(J, rtol: float = 1e-9) -> np.ndarray:
    """Directions (rows, in the unknowns (xi, v)) along which orbits of one speed form a continuous family: the
    null space of the periodicity Jacobian at fixed speed.  A stuck Coulomb centreplate holds the bolster at any
    angle (a Floquet multiplier exactly 1), so the orbits come in families; the continuation moves orthogonally
    to them."""
    n = J.shape[1] - 1
    _, sv, vt = np.linalg.svd(J[:, :n])
    null = vt[sv < rtol * sv[0]]
    return np.hstack([null, np.zeros((len(null), 1))])


def _tangent(J, previous=None, family=None):
    A = J if family is None or not len(family) else np.vstack([J, family])
    t = np.linalg.svd(A)[2][-1]
    if previous is not None and t @ previous < 0:
        t = -t
    return t


def _size(ret, s) -> float:
    """The largest scaled state along a return trajectory (1 for the orbit the scales were taken from)."""
    return float(np.max(np.abs(ret["X"] / s[:, None])))


def _correct(pm, y_pred, t, s, period, tol, family=None, max_iter=12, min_size=1e-4):
    """Chord Newton on [R(y); t . (y - y_pred)] = 0 from the predictor, with the Jacobian of the predictor
    (refreshed once if the chord iteration is slow) and the Jacobian at the converged point for the tangent.

    Returns (y, ret, iterations, residual) or None.  An iterate whose whole trajectory is below ``min_size`` times
    the scales is the equilibrium (every speed's zero state is a trivial solution of the periodicity equations),
    not an orbit: a failure."""
    n = pm.n
    y = y_pred.copy()
    ret = pm.section_return(y[:n] * s, y[n], period)
    if ret is None or _size(ret, s) < min_size:
        return None
    F = np.zeros((0, n + 1)) if family is None else family
    A = np.vstack([_jacobian(pm, ret, s), F, t])
    fresh = True
    for it in range(max_iter + 1):
        r = np.concatenate([_residual(pm, y[:n] * s, ret, s), F @ (y - y_pred), [t @ (y - y_pred)]])
        if np.max(np.abs(r)) < tol:
            if not fresh:
                ret = pm.section_return(y[:n] * s, y[n], period)
            return y, ret, it, float(np.max(np.abs(r)))
        if it == max_iter:
            return None
        if it == max_iter // 2 and not fresh:                 # slow chord: one refresh of the Jacobian
            ret = pm.section_return(y[:n] * s, y[n], period)
            A = np.vstack([_jacobian(pm, ret, s), F, t])
        y = y + np.linalg.lstsq(A, -r, rcond=None)[0]
        ret = pm.section_return(y[:n] * s, y[n], period, derivatives=False)
        fresh = False
        if ret is None or _size(ret, s) < min_size or not np.isfinite(y).all():
            return None
    return None


def continue_orbits(period_map: PeriodMap, orbit: PeriodicOrbit, stop_mph: float, step: float = 0.5,
                    min_step: float = 1e-3, max_step: float = 2.0, max_points: int = 200,
                    points_after_fold: int = 3, tol: float = 1e-9, fold_rtol: float = 1e-4,
                    min_amplitude: float = 0.02) -> OrbitBranch:
    """Continue a periodic orbit in speed by pseudo-arclength; find the fold.

    Parameters
    ----------
    period_map : PeriodMap
    orbit : PeriodicOrbit
        A converged orbit (from :func:`shoot`).
    stop_mph : float
        Continue towards this speed; the branch ends when it passes it.
    step, min_step, max_step : float
        Arclength steps in the scaled unknowns (states over their scales, speed in mph): a step of 1 is about
        1 mph where the branch is flat in speed.
    max_points : int
    points_after_fold : int
        Points computed beyond the first fold (on the branch that turns back), then the continuation stops.
    tol : float
        Residual tolerance of the corrector (as :func:`shoot`).
    fold_rtol : float
        The fold is bisected on the arclength to this share of the step that crossed it (the speed error is
        second order in it).
    min_amplitude : float
        The branch ends (``vanished``) when the orbit's largest scaled state falls below this share of the first
        orbit's.

    Returns
    -------
    OrbitBranch
    """
    if orbit.status != OrbitStatus.converged:
        raise ValueError(f"continue_orbits needs a converged orbit, got status {orbit.status.value}")
    if not 0 < min_step <= step <= max_step:
        raise ValueError("the steps must satisfy 0 < min_step <= step <= max_step")
    pm, n = period_map, period_map.n
    ret = pm.section_return(orbit.state, orbit.speed_mph, orbit.period_s)
    s = _scale_of(ret["X"])
    y = np.append(orbit.state / s, orbit.speed_mph)
    direction = np.sign(stop_mph - orbit.speed_mph) or -1.0
    J0 = _jacobian(pm, ret, s)
    fam = _family(J0)
    t = _tangent(J0, None, fam)
    if t[n] * direction < 0:
        t = -t
    orbits, ys, h = [orbit], [y], float(step)
    fold, end, after = None, OrbitBranchEnd.max_points, 0
    while len(orbits) < max_points:
        got = _correct(pm, y + h * t, t, s, orbits[-1].period_s, tol, fam)
        if got is None:
            h /= 2
            if h < min_step:
                end = OrbitBranchEnd.corrector_failed
                break
            continue
        y_new, ret_new, iters, res = got
        J_new = _jacobian(pm, ret_new, s)
        fam_new = _family(J_new)
        t_new = _tangent(J_new, t, fam_new)
        if fold is None and np.sign(t_new[n]) != np.sign(t[n]) and t[n] != 0:
            fold = _bisect_fold(pm, y, t, h, s, orbits[-1].period_s, tol, fold_rtol, fam)
        fam = fam_new
        orbits.append(_summary(pm, y_new[:n] * s, y_new[n], ret_new, iters, res, OrbitStatus.converged))
        ys.append(y_new)
        y, t = y_new, t_new
        h = min(h * 1.5, max_step) if iters <= 3 else max(h / 1.5, min_step)
        if fold is not None:
            after += 1
            if after >= points_after_fold:
                end = OrbitBranchEnd.fold
                break
        if (y[n] - stop_mph) * direction >= 0:
            end = OrbitBranchEnd.reached_stop
            break
        if _size(ret_new, s) < min_amplitude:
            end = OrbitBranchEnd.vanished
            break
    table = []
    for o in orbits:
        row = {"speed_mph": o.speed_mph, "period_s": o.period_s, "frequency_hz": o.frequency_hz,
               "stable": o.stable,
               "max_multiplier": float(np.max(np.abs(o.multipliers))) if len(o.multipliers) else None}
        row.update({f"amplitude_{k}": v for k, v in o.amplitudes.items()})
        table.append(row)
    method = ("shooting on the compiled RK4 step (Newton on the return map to the section "
              f"{pm.state_names[pm.section_index]} = 0, Jacobian by CasADi AD), pseudo-arclength continuation in "
              "speed; the fold is the nonlinear critical speed")
    inputs = {**pm.inputs, "start_mph": orbit.speed_mph, "stop_mph": float(stop_mph), "tol": tol}
    return OrbitBranch(inputs, method, orbits, fold, end, float(min(o.speed_mph for o in orbits)), table)


def _bisect_fold(pm, y, t, h, s, period, tol, fold_rtol, family=None):
    """The fold between y (tangent t) and its successor at arclength h: bisection on the arclength for the sign
    change of the tangent's speed component.  The speed is quadratic in the arclength at a fold, so the extreme
    speed of the points met is the fold's to second order in the bracket."""
    n = pm.n
    lo, hi = 0.0, h
    speeds = [y[n]]
    while True:
        mid = 0.5 * (lo + hi)
        got = _correct(pm, y + mid * t, t, s, period, tol, family)
        if got is None:
            break
        ym, retm = got[0], got[1]
        Jm = _jacobian(pm, retm, s)
        tm = _tangent(Jm, t, _family(Jm))
        speeds.append(ym[n])
        if np.sign(tm[n]) == np.sign(t[n]):
            lo = mid
        else:
            hi = mid
        if hi - lo < fold_rtol * h:
            break
    return float(min(speeds) if t[n] < 0 else max(speeds))


def orbit_branch(model, geometry, start_mph: float, stop_mph: float, *, x0=None, initial_excursion: float = 0.2,
                 settle_s: float = 30.0, dt: float = 0.002, parameters=None, flange_clearance: float | None = None,
                 compile_jacobian: bool = False, threads: int = 1, **continuation) -> OrbitBranch:
    """The limit cycle of a generated model at ``start_mph`` by shooting, continued in speed towards ``stop_mph``.

    The orbit's first guess is the state the simulation settles on after ``settle_s`` from ``x0`` (default: every
    wheelset displaced by ``initial_excursion``).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table on its own grid, or an array on the model's grid).
    start_mph, stop_mph : float
    x0 : array_like, optional
    initial_excursion, settle_s : float
        The disturbance [in] and the settling time [s].
    dt, parameters, flange_clearance, compile_jacobian, threads
        See :meth:`PeriodMap.from_model`.
    **continuation
        Passed to :func:`continue_orbits`.

    Returns
    -------
    OrbitBranch

    Raises
    ------
    ValueError
        When the settled motion does not oscillate (no limit cycle to start from) or shooting does not converge.
    """
    if not start_mph > 0 or not stop_mph > 0:
        raise ValueError("start_mph and stop_mph must be positive")
    pm = PeriodMap.from_model(model, geometry, dt, parameters, flange_clearance, compile_jacobian, threads)
    if x0 is None:
        x0 = np.zeros(pm.n)
        x0[lateral_indices(model, "wheelset")] = initial_excursion
    xs, T = pm.settle(x0, start_mph, settle_s)
    if xs is None:
        raise ValueError(f"no oscillation at {start_mph} mph after {settle_s} s from the initial state: start the "
                         "branch at a speed where the vehicle hunts, or with a larger initial_excursion")
    orbit = shoot(pm, xs, T, start_mph)
    if orbit.status != OrbitStatus.converged:
        raise ValueError(f"shooting did not converge at {start_mph} mph (status {orbit.status.value}, residual "
                         f"{orbit.residual:.3g}); for models with a slipping Coulomb centreplate use the ramp "
                         "(railgen.solvers.stability.hunting.ramp_bifurcation)")
    branch = continue_orbits(pm, orbit, stop_mph, **continuation)
    inputs = {**branch.inputs, "initial_excursion_in": initial_excursion, "settle_s": settle_s}
    return OrbitBranch(inputs, branch.method, branch.orbits, branch.fold_speed_mph, branch.end,
                       branch.lowest_speed_mph, branch.table)
