"""Ride comfort of a railgen vehicle: EN 12299 lateral comfort and Sperling's Wz at carbody points, from the
statistical linearization's spectra (analytically) and from simulated traces (SI units).

Units: SI in every result -- accelerations in m/s^2, positions in m, speeds in m/s (and mph), frequencies in Hz.
railgen's internal units are lb, in, s: an acceleration in in/s^2 times :data:`M_PER_IN` is in m/s^2.

**Points.**  The lateral acceleration at a point of the carbody at the height of its centre of mass, x ahead of the
centre of mass (forward positive, the truck centres' sign convention of the description)::

    a(x) = y_c'' + x psi_c''

in the track's axes: the absolute lateral acceleration of that point, with no roll term (a point at height h above
the centre of mass would add -h phi_c'') and no gravity component (g phi_c, which a body-fixed accelerometer would
also read).  This is the definition of docs/accelerations.md and of the SL's ``acceleration_psd_g["carbody"]``,
extended along the carbody by its yaw.  The points (:func:`ride_comfort_points`): ``carbody`` (x = 0, every model)
and, for a model whose carbody yaws (the full carbody), ``carbody_over_truck_N`` at each truck centre's x (from the
vehicle description's ``truck.centres`` evaluated at the model's parameters, checked against the model's axle
delays).  The half carbody has no yaw: its only point is the centre.  A floor point (h below the centre of mass)
would need the roll term; it is not computed here.

**Indices** (reusing :mod:`railgen.solvers.standards.comfort`): the Wd-weighted rms (EN 12299 weighting Wd), the lateral part
of the comfort index N_MV, 6 a_YP95^Wd (95th percentile of the rms values of the Wd-weighted acceleration over
consecutive 5 s blocks), and Sperling's ride index Wz with the lateral weighting.

**From the SL** (:func:`sl_ride_comfort`): the point's one-sided PSD S(f) = 2 pi abs(omega^2 (H_y + x H_psi))^2
S_u(omega) [per Hz], H_y and H_psi the transfer functions of the carbody's lateral and yaw coordinates of the
equivalent linear system at the SL's fixed point (statlin's own construction of ``acceleration_psd_g``: the cross
spectrum of lateral and yaw is kept; PSDs of the two are not summed).  The StatlinResult keeps the transfer
functions of the nonlinearity inputs only, so those of the coordinates are formed again from the result's gains
(the model's ``eqlin`` or ``eqlin_elements`` at the result's speed, the axle delays, the track's temporal PSD),
and checked against the result: the mass, damping and stiffness matrices and the carbody's and trucks'
acceleration PSDs must be reproduced (else the result was made with parameters or a track that must be given).
Then Wd rms = sqrt(int abs(Wd)^2 S df) (:func:`~railgen.solvers.standards.comfort.weighted_rms_from_psd`), a_YP95 by a
chi-square model of the 5-s mean square of a stationary Gaussian response
(:func:`~railgen.solvers.standards.comfort.lateral_comfort_index_from_psd`: by default with the exact variance of a 5-s mean
square; its long-block limit nu = 2 B_e T, ``block_model="asymptotic"``, puts a_YP95 3-10 % high for a carbody's
narrow-band sway) and Wz
by :func:`~railgen.solvers.standards.comfort.sperling_from_psd` over 0.5-30 Hz.  The integrals run over the SL's grid: the
dense grid (0.05-40 Hz, ``statlin(..., grid="dense")``) covers Wd, whose band limiting starts at 0.4 Hz and which
falls as 1/f above 2 Hz, and Sperling's 0.5-30 Hz; the thesis grid (0.4-10 Hz) cuts both (the result records the
band).

**From simulations** (:func:`simulation_ride_comfort`): the point's acceleration at every saved sample is
y_c'' + x psi_c'' from the model's own rhs rows at the simulated state where those rows read only the state
(neither the track input, nor the geometry table, nor a centreplate friction, whose stick/slip the simulation
imposes outside the rhs: checked structurally); a row that does read one of them (the full carbody's yaw with a
Coulomb centreplate) is the central difference of the simulated rate instead (``numpy.gradient``; it attenuates
by sin(omega h)/(omega h), 1.6 % at 5 Hz for h = 0.01 s).  The rhs route is checked against the simulated
velocities (Simpson's rule over two samples must give the velocity's increments).  Each run is weighted from its
start (causal digital filters, :func:`~railgen.solvers.standards.comfort.weight_trace`) and the first ``discard_s`` seconds
dropped (the vehicle's start from rest and the filters' transients).  Several runs (seeds) are pooled
(:func:`comfort_from_traces`): the mean squares averaged, the 5-s blocks of all runs together for the 95th
percentile, Sperling from each run's Welch PSD (10 s Hann segments,
:func:`~railgen.solvers.standards.comfort.sperling_from_trace`) with the weighted mean squares averaged.

**Intervals** (two or more runs; level 1 - ``alpha``): for the Wd rms and Wz, Student's t over the runs' mean
squares (independent realizations), mapped through the square root and Wz = (2e4 ms)^(1/6.67); for N_MV the
distribution-free interval of the 95th percentile from the order statistics of the pooled block rms values
(binomial), which takes the blocks as independent (adjacent 5-s blocks of one run are slightly correlated: the
lag-one correlation of the block mean squares is reported in ``details``).
"""
from __future__ import annotations

import ast
import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from railgen.units import G_IN_S2, M_PER_IN, M_S_PER_MPH

from .comfort import (ComfortIndex, SperlingIndex, block_rms, lateral_comfort_index_from_psd, sperling_from_psd,
                      sperling_from_trace, weight_trace, weighted_rms_from_psd)
from .._checks import positive as _positive
from ..sl.sl_response import CENTRE, coordinate_response
from ..simulation.track import MPH

__all__ = ["CENTRE", "POINT_DEFINITION", "ride_comfort_points", "PointComfort",
           "RideComfortResult", "sl_point_psd", "sl_ride_comfort",
           "simulated_point_accelerations", "comfort_from_traces", "simulation_ride_comfort"]

#: the definition of the points' acceleration, stored in every result
POINT_DEFINITION = ("a(x) = y_c'' + x psi_c'': absolute lateral acceleration in track axes of the carbody point at "
                    "the height of its centre of mass, x ahead of it; no roll (-h phi_c'') and no gravity (g phi_c) "
                    "terms")
_PREFIX = "carbody_over_truck_"


# --- points ------------------------------------------------------------------------------------------------------
def _description_raw(model) -> dict:
    """The vehicle description a model was generated from; without one, the points must be given."""
    from railgen.models import ModelError
    try:
        return model.description_raw()
    except ModelError as exc:
        raise ValueError(f"{exc}; the trucks' positions are unknown: give the points as {{label: x_m}}") from None


def _evaluate(expr: str, values: dict, entry: str) -> float:
    """A position expression of the description (numbers, parameter names, + - * / **, parentheses) at
    ``values``."""
    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name):
            if node.id not in values:
                raise ValueError(f"{entry}: {expr!r} uses {node.id!r}, which is not a scalar parameter of the model")
            return float(values[node.id])
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
            a, b = ev(node.left), ev(node.right)
            return {ast.Add: a + b, ast.Sub: a - b, ast.Mult: a * b,
                    ast.Div: a / b if b else math.nan, ast.Pow: a ** b}[type(node.op)]
        raise ValueError(f"{entry}: cannot evaluate the position {expr!r} (numbers, parameter names and + - * / ** "
                         "only)")
    try:
        tree = ast.parse(str(expr).strip(), mode="eval")
    except SyntaxError:
        raise ValueError(f"{entry}: cannot parse the position {expr!r}") from None
    return ev(tree)


def _carbody_yaws(model) -> bool:
    return any(r.body == "carbody" and r.dof == "yaw" and not r.rate for r in model.state_roles)


def _truck_positions_in(model, p) -> dict:
    """truck number -> x of its centre ahead of the carbody's centre of mass [in], from the description, checked
    against the model's axle delays (x_1 - x_i = V tau_i for the first axle of every truck)."""
    raw = _description_raw(model)
    centres = raw.get("truck", {}).get("centres")
    n_trucks = model.n_trucks
    if not isinstance(centres, list) or len(centres) < n_trucks:
        raise ValueError(f"model {model.name}: its description has no truck.centres for its {n_trucks} trucks")
    values = dict(zip(model.parameter_names, np.asarray(p, float)))
    X = {t: _evaluate(centres[t - 1], values, f"truck.centres[{t - 1}]") for t in range(1, n_trucks + 1)}
    per_truck = model.n_axles // n_trucks
    tau = np.asarray(model.delays(p, 1.0)).ravel()                 # at V = 1 in/s: x_1 - x_i [in]
    for t in range(2, n_trucks + 1):
        d = float(tau[(t - 1) * per_truck])
        if not math.isclose(d, X[1] - X[t], rel_tol=1e-9, abs_tol=1e-9 * max(1.0, abs(d))):
            raise ValueError(f"model {model.name}: the description's truck centres ({X[1]:g}, {X[t]:g} in) do not "
                             f"match its axle delays (x_1 - x_first axle of truck {t} = {d:g} in)")
    return X


def ride_comfort_points(model, parameters=None) -> dict:
    """The model's ride-comfort points and their x ahead of the carbody's centre of mass [m].

    ``carbody`` (x = 0) always; for a model whose carbody yaws (the full carbody), ``carbody_over_truck_N`` at each
    truck centre (the description's ``truck.centres`` at the model's parameters).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    parameters : dict, optional
        Parameter overrides by name (a truck centre given by a parameter moves with it).

    Returns
    -------
    dict
        label -> x [m].
    """
    out = {CENTRE: 0.0}
    if _carbody_yaws(model):
        X = _truck_positions_in(model, model.parameters(**(parameters or {})))
        out.update({f"{_PREFIX}{t}": x * M_PER_IN for t, x in X.items()})
    return out


def _chosen_points(model, points, parameters) -> dict:
    """label -> x [m] of the points asked for (None: all of :func:`ride_comfort_points`; a sequence of labels; or
    a mapping label -> x [m])."""
    if isinstance(points, dict):
        out = {}
        for k, x in points.items():
            try:
                x = float(x)
            except (TypeError, ValueError):
                raise ValueError(f"points[{k!r}] must be a position x in m, got {x!r}") from None
            if not math.isfinite(x):
                raise ValueError(f"points[{k!r}] must be a finite position x in m, got {x!r}")
            out[str(k)] = x
        if any(x != 0.0 for x in out.values()) and not _carbody_yaws(model):
            raise ValueError(f"points: model {model.name} has no carbody yaw (a half carbody), so only x = 0 (the "
                             "centre) has an acceleration")
        if not out:
            raise ValueError("points is empty")
        return out
    known = ride_comfort_points(model, parameters)
    if points is None:
        return known
    if isinstance(points, str):
        points = [points]
    points = list(points)
    if not points:
        raise ValueError("points is empty")
    bad = [p for p in points if p not in known]
    if bad:
        raise ValueError(f"points: model {model.name} has no point {', '.join(map(repr, bad))}; its points: "
                         f"{', '.join(map(repr, known))} (or give {{label: x_m}})")
    return {p: known[p] for p in points}


# --- results -----------------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PointComfort:
    """Ride comfort at one point (SI units).

    Attributes
    ----------
    point : str
        Label.
    x_m : float or None
        Position ahead of the carbody's centre of mass [m] (None for a trace of unknown origin).
    wd_rms_m_s2 : float
        rms of the Wd-weighted lateral acceleration [m/s^2].
    comfort : ComfortIndex
        The lateral part of N_MV (``comfort.index`` = 6 a_YP95^Wd, ``comfort.a95_m_s2["y"]``).
    sperling : SperlingIndex
        Sperling's lateral ride index (``sperling.wz``).
    rms_m_s2 : float
        Unweighted rms of the lateral acceleration [m/s^2] (SL: over its grid; simulation: after ``discard_s``).
    intervals : dict
        Confidence intervals (lower, upper) of ``wd_rms_m_s2``, ``n_mv`` and ``wz`` (simulation with two runs or
        more; empty otherwise).
    details : dict
        How the values were obtained (runs, blocks, the block correlation, the acceleration's route).
    """

    point: str
    x_m: float | None
    wd_rms_m_s2: float
    comfort: ComfortIndex
    sperling: SperlingIndex
    rms_m_s2: float
    intervals: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)

    @property
    def n_mv(self) -> float:
        """The lateral part of N_MV, 6 a_YP95^Wd."""
        return self.comfort.index

    @property
    def a95_m_s2(self) -> float:
        """a_YP95^Wd [m/s^2]."""
        return self.comfort.a95_m_s2["y"]

    @property
    def wz(self) -> float:
        """Sperling's lateral Wz."""
        return self.sperling.wz

    def to_dict(self) -> dict:
        """JSON-ready dict (the block rms values left out).

        Returns
        -------
        dict
        """
        comfort = self.comfort.to_dict()
        comfort.pop("block_rms_m_s2", None)
        return {"point": self.point, "x_m": self.x_m, "wd_rms_m_s2": self.wd_rms_m_s2, "n_mv": self.n_mv,
                "a95_m_s2": self.a95_m_s2, "wz": self.wz, "rms_m_s2": self.rms_m_s2,
                "intervals": {k: list(v) for k, v in self.intervals.items()}, "comfort": comfort,
                "sperling": self.sperling.to_dict(), "details": dict(self.details)}


@dataclass(frozen=True, eq=False)
class RideComfortResult:
    """Ride comfort of a vehicle at one speed, per point (SI units).

    Attributes
    ----------
    method : str
        ``"sl"`` (from the statistical linearization's spectra) or ``"simulation"`` (from simulated traces).
    model : str
    speed_mph : float
    speed_m_s : float
    points : dict
        label -> :class:`PointComfort`.
    band_hz : tuple of float
        The frequencies the values cover [Hz]: the SL's grid band, or (0, fs/2) of the simulation's samples.
    grid : str
        The SL's grid (``dense``, ``thesis``, ``custom``) or ``"samples at <fs> Hz"``.
    definition : str
        The points' acceleration (:data:`POINT_DEFINITION`).
    details : dict
        The case: the SL's inputs (pdf, track, ...) or the runs (seeds, duration, discard_s, alpha).
    """

    method: str
    model: str
    speed_mph: float
    speed_m_s: float
    points: dict
    band_hz: tuple
    grid: str
    definition: str = POINT_DEFINITION
    details: dict = field(default_factory=dict)

    def __getitem__(self, point: str) -> PointComfort:
        try:
            return self.points[point]
        except KeyError:
            raise KeyError(f"no point {point!r}; the result has {', '.join(map(repr, self.points))}") from None

    def to_dict(self) -> dict:
        """JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"method": self.method, "model": self.model, "speed_mph": self.speed_mph, "speed_m_s": self.speed_m_s,
                "points": {k: v.to_dict() for k, v in self.points.items()}, "band_hz": list(self.band_hz),
                "grid": self.grid, "definition": self.definition, "details": dict(self.details)}


# --- the SL side -------------------------------------------------------------------------------------------------
def _check_result(model, result):
    """A stationary SL result of this model, with spectra."""
    for name in ("status", "inputs", "frequencies_hz", "acceleration_psd_g"):
        if not hasattr(result, name):
            raise ValueError(f"result must be a StatlinResult (railgen.solvers.sl.statlin.statlin); it has no {name!r}")
    if not (result.converged and result.stable):
        raise ValueError(f"result.status is {str(result.status)!r}: no stationary response, no spectrum to assess "
                         f"({result.message})")
    if result.inputs.get("model") != model.name:
        raise ValueError(f"model is {model.name!r} but result.inputs['model'] is {result.inputs.get('model')!r}")
    f = np.asarray(result.frequencies_hz, float)
    if f.ndim != 1 or len(f) < 2 or CENTRE not in result.acceleration_psd_g:
        raise ValueError("result has no spectra (frequencies_hz, acceleration_psd_g['carbody'])")
    return f


def sl_point_psd(model, result, points=None, *, parameters=None, track=None) -> dict:
    """One-sided lateral acceleration PSDs of carbody points from a statistical linearization [(m/s^2)^2/Hz].

    S(f) = 2 pi abs(omega^2 (H_y + x H_psi))^2 S_u(omega) on the result's frequencies, H_y and H_psi the transfer
    functions of the carbody's lateral and yaw coordinates (module docstring).  The centre is the result's
    ``acceleration_psd_g["carbody"]`` converted to SI.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    result : railgen.solvers.sl.statlin.StatlinResult
        A stationary SL result of ``model``.
    points : None, sequence of str or dict
        Labels of :func:`ride_comfort_points` (default: all), or {label: x_m}.
    parameters : dict, optional
        The parameter overrides the SL was solved with (checked: the result must be reproduced).
    track : optional
        The track the SL was solved with, when ``result.inputs["track"]`` does not name it.

    Returns
    -------
    dict
        label -> PSD array on ``result.frequencies_hz``.
    """
    _check_result(model, result)
    chosen = _chosen_points(model, points, parameters)
    g_si = G_IN_S2 * M_PER_IN
    out, Y = {}, None
    for label, x_m in chosen.items():
        if x_m == 0.0:
            out[label] = np.asarray(result.acceleration_psd_g[CENTRE], float) * g_si**2
            continue
        if Y is None:
            Y, w, S, _ = coordinate_response(model, result, parameters=parameters, track=track)
            iy = model.coordinate_index("carbody", "lateral")
            ip = model.coordinate_index("carbody", "yaw")
        H = Y[:, iy] + (x_m / M_PER_IN) * Y[:, ip]                  # [in] per unit input, x in in
        out[label] = 2 * np.pi * np.abs(w**2 * H) ** 2 * S * M_PER_IN**2
    return out


def _point_from_psd(label, x_m, f, S, block_model) -> PointComfort:
    comfort = lateral_comfort_index_from_psd(f, S, block_model=block_model)
    return PointComfort(label, x_m, weighted_rms_from_psd(f, S, "Wd"), comfort, sperling_from_psd(f, S, "lateral"),
                        float(np.sqrt(np.trapezoid(S, f))), {}, {"approximation": comfort.approximation})


def sl_ride_comfort(model, result, *, points=None, parameters=None, track=None,
                    block_model: str = "finite") -> RideComfortResult:
    """EN 12299 lateral comfort and Sperling's Wz at carbody points from a statistical linearization.

    The points' PSDs (:func:`sl_point_psd`) are weighted analytically: Wd rms, N_MV lateral = 6 a_YP95^Wd with the
    chi-square model of the 5-s block rms (:func:`~railgen.solvers.standards.comfort.lateral_comfort_index_from_psd`), Wz over
    0.5-30 Hz.  Solve the SL on the dense grid (``statlin(..., grid="dense")``, 0.05-40 Hz): the thesis grid's
    0.4-10 Hz cuts the weightings' bands (the result's ``band_hz`` and ``grid`` say which was used).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    result : railgen.solvers.sl.statlin.StatlinResult
        A stationary (converged, stable) SL result of ``model``.
    points : None, sequence of str or dict
        Labels of :func:`ride_comfort_points` (default: all of the model's), or {label: x_m}.
    parameters : dict, optional
        The parameter overrides the SL was solved with (needed for a point off the centre; checked).
    track : optional
        The SL's track when ``result.inputs["track"]`` does not name it (a point off the centre only).
    block_model : {"finite", "asymptotic", "none"}
        The model of the 5-s block rms for a_YP95
        (:func:`railgen.solvers.standards.comfort.lateral_comfort_index_from_psd`): the exact variance of a 5-s mean square
        (default), the long-block limit, or a_YP95 = the Wd rms.

    Returns
    -------
    RideComfortResult

    Raises
    ------
    ValueError
        An SL result that is not a stationary response (``result.status``), of another model, an unknown point
        (``points``), or a result that the model at ``parameters`` does not reproduce.
    """
    f = _check_result(model, result)
    psds = sl_point_psd(model, result, points, parameters=parameters, track=track)
    xs = _chosen_points(model, points, parameters)
    pts = {k: _point_from_psd(k, xs[k], f, S, block_model) for k, S in psds.items()}
    v = float(result.inputs["speed_mph"])
    details = {k: result.inputs.get(k) for k in ("pdf", "track", "track_class", "route", "gains", "scheme")
               if k in result.inputs}
    details["status"] = str(result.status)
    details["block_model"] = block_model
    return RideComfortResult("sl", model.name, v, v * M_S_PER_MPH, pts, (float(f[0]), float(f[-1])),
                             str(result.inputs.get("grid", "custom")), POINT_DEFINITION, details)


# --- the simulation side -----------------------------------------------------------------------------------------
def _rows_read_only_the_state(model, rows) -> list:
    """For each rhs row: whether it depends neither on the input, nor the geometry table, nor a Coulomb breakout."""
    import casadi as ca
    f = model.rhs
    x = ca.SX.sym("x", f.sparsity_in(0))
    u = ca.SX.sym("u", f.sparsity_in(1))
    P = ca.SX.sym("p", f.sparsity_in(2))
    V = ca.SX.sym("V")
    T = ca.SX.sym("T", f.sparsity_in(4))
    out = f(x, u, P, V, T)
    friction = [model.parameter_names.index(i["parameters"]["breakout"])
                for i in model.manifest["nonlinear_elements"].values() if i["kind"] == "coulomb"]
    return [not (ca.depends_on(out[r], u) or ca.depends_on(out[r], ca.vec(T))
                 or any(ca.depends_on(out[r], P[k]) for k in friction)) for r in rows]


def simulated_point_accelerations(model, simulation, points=None, *, parameters=None, check: bool = True) -> dict:
    """Lateral accelerations [m/s^2] of carbody points at the simulation's saved samples: y_c'' + x psi_c''.

    Each of y_c'' and psi_c'' is the model's rhs row at the saved states where that row reads only the state
    (module docstring), else the central difference of the simulated rate (``numpy.gradient``).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    simulation : railgen.solvers.simulation.simulate.Simulation
        Uniformly sampled.
    points : None, sequence of str or dict
        As for :func:`sl_ride_comfort`.
    parameters : dict, optional
        The parameter overrides the simulation ran with (the rhs rows read the suspension's parameters).
    check : bool
        Check the rhs route against the simulated velocities: Simpson's rule over two samples of the rhs
        acceleration must give the velocity's increments to 1 % of their rms (it does to 1e-4 or better with the
        right parameters); a mismatch is a ValueError (different parameters).

    Returns
    -------
    dict
        {"accelerations": {label: trace}, "x_m": {label: x}, "routes": {"lateral": ..., "yaw": ...}, "fs": fs}.
    """
    if simulation.inputs.get("model") not in (None, model.name):
        raise ValueError(f"model is {model.name!r} but simulation.inputs['model'] is "
                         f"{simulation.inputs.get('model')!r}")
    t = np.asarray(simulation.t, float)
    if len(t) < 3 or not np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9):
        raise ValueError("simulation must be sampled uniformly with at least three samples")
    h = float(t[1] - t[0])
    X = np.asarray(simulation.states, float)
    if X.shape != (len(t), len(model.states)):
        raise ValueError(f"simulation.states has shape {X.shape}; model {model.name} has {len(model.states)} states")
    chosen = _chosen_points(model, points, parameters)
    dofs = ["lateral"] + (["yaw"] if any(x != 0.0 for x in chosen.values()) else [])
    rates = {d: model.state_index("carbody", d, 0, rate=True) for d in dofs}
    state_only = dict(zip(dofs, _rows_read_only_the_state(model, [rates[d] for d in dofs])))
    acc, routes = {}, {}
    speed = simulation.inputs.get("speed_mph")
    if any(state_only.values()):
        if speed is None:
            raise ValueError("simulation has no single speed (inputs['speed_mph'])")
        import casadi as ca
        f = model.rhs
        xs = ca.SX.sym("x", f.sparsity_in(0))
        P, Vs = ca.SX.sym("p", f.sparsity_in(2)), ca.SX.sym("V")
        rows = [rates[d] for d in dofs if state_only[d]]
        F = ca.Function("acceleration_rows", [xs, P, Vs], [f(xs, ca.DM.zeros(f.sparsity_in(1)), P, Vs,
                                             ca.DM.zeros(f.sparsity_in(4)))[rows]])
        vals = np.array(F.map(len(t))(X.T, model.parameters(**(parameters or {})), float(speed) * MPH))
        for j, d in enumerate(d for d in dofs if state_only[d]):
            a = vals[j]
            if check:
                v = X[:, rates[d]]
                dv = v[2:] - v[:-2]
                simpson = h / 3 * (a[:-2] + 4 * a[1:-1] + a[2:])
                scale = float(np.sqrt(np.mean(dv**2)))
                err = float(np.sqrt(np.mean((dv - simpson) ** 2)))
                if scale > 0 and err > 0.01 * scale:
                    raise ValueError(f"the rhs row of the carbody's {d} acceleration does not integrate to the "
                                     f"simulated velocity ({err / scale:.2%} of its increments): the simulation ran "
                                     "with other parameters; pass parameters=")
            acc[d], routes[d] = a, "rhs rows at the saved states"
    for d in dofs:
        if not state_only[d]:
            acc[d] = np.gradient(X[:, rates[d]], h)
            routes[d] = "central difference of the simulated rate"
    out = {}
    for label, x_m in chosen.items():
        a = acc["lateral"] if x_m == 0.0 else acc["lateral"] + (x_m / M_PER_IN) * acc["yaw"]
        out[label] = a * M_PER_IN
    return {"accelerations": out, "x_m": chosen, "routes": routes, "fs": 1.0 / h}


def _quantile_interval(values, q: float, alpha: float):
    """Distribution-free (order statistics, binomial) interval of the q-quantile of i.i.d. ``values``; None when
    there are too few."""
    x = np.sort(np.asarray(values, float))
    n = len(x)
    lo_k = int(stats.binom.ppf(alpha / 2, n, q))            # P(B <= lo_k - 1) <= alpha/2 ...
    hi_k = int(stats.binom.ppf(1 - alpha / 2, n, q)) + 1
    if lo_k < 1 or hi_k > n:
        return None
    return float(x[lo_k - 1]), float(x[hi_k - 1])


def _t_interval(values, alpha: float):
    v = np.asarray(values, float)
    n = len(v)
    half = stats.t.ppf(1 - alpha / 2, n - 1) * np.std(v, ddof=1) / math.sqrt(n)
    return float(np.mean(v) - half), float(np.mean(v) + half)


def comfort_from_traces(traces, fs: float, *, discard_s: float = 0.0, alpha: float = 0.10,
                        sperling_segment_s: float = 10.0, point: str = "signal",
                        x_m: float | None = None) -> PointComfort:
    """Wd rms, N_MV lateral and Wz of one point from one or several lateral acceleration traces (runs), pooled.

    Each trace is weighted from its start and its first ``discard_s`` seconds dropped.  Pooled: the Wd mean
    square is the samples' mean over all runs; a_YP95 the 95th percentile of the 5-s block rms values of all runs
    (numpy's interpolation); Wz from the mean of the runs' B-weighted mean squares (each run's Welch PSD,
    :func:`~railgen.solvers.standards.comfort.sperling_from_trace`).  With two runs or more, intervals at level 1 - alpha
    (module docstring): Student's t over the runs' mean squares for the Wd rms and Wz, the binomial order-statistic
    interval of the pooled blocks for N_MV.

    Parameters
    ----------
    traces : array_like or sequence of array_like
        One trace or several [m/s^2], sampled at ``fs``.
    fs : float
        Sampling rate [Hz].
    discard_s : float
        Seconds dropped from the start of each trace after weighting.
    alpha : float
        1 - the intervals' level.
    sperling_segment_s : float
        Welch segment length of the Sperling route [s].
    point : str
        Label stored in the result.
    x_m : float, optional
        Position stored in the result [m].

    Returns
    -------
    PointComfort
    """
    fs = _positive(fs, "fs")
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must lie between 0 and 1, got {alpha}")
    if discard_s < 0:
        raise ValueError(f"discard_s must be >= 0, got {discard_s}")
    runs = [np.asarray(traces, float)] if np.ndim(traces[0]) == 0 else [np.asarray(x, float) for x in traces]
    start = int(round(discard_s * fs))
    ms_w, ms_b, ms_raw, lengths, blocks, lag1 = [], [], [], [], [], []
    band = None
    for k, x in enumerate(runs):
        if x.ndim != 1:
            raise ValueError(f"traces[{k}] must be one-dimensional")
        if start + int(round(5.0 * fs)) > len(x):
            raise ValueError(f"traces[{k}]: {len(x) / fs:.4g} s leave less than one 5 s block after discard_s = "
                             f"{discard_s} s")
        y = weight_trace(x, fs, "Wd")[start:]
        ms_w.append(float(np.mean(y**2)))
        ms_raw.append(float(np.mean(x[start:] ** 2)))
        lengths.append(len(y))
        r = block_rms(y, fs, 5.0)
        blocks.append(r)
        if len(r) > 2:
            lag1.append(float(np.corrcoef(r[:-1] ** 2, r[1:] ** 2)[0, 1]))
        sp = sperling_from_trace(x[start:], fs, "lateral", segment_s=sperling_segment_s)
        ms_b.append(sp.weighted_rms_m_s2 ** 2)
        band = sp.band_hz
    wts = np.asarray(lengths, float) / np.sum(lengths)
    wd_ms, b_ms = float(wts @ ms_w), float(wts @ ms_b)
    pooled = np.concatenate(blocks)
    a95 = float(np.percentile(pooled, 95.0))
    comfort = ComfortIndex(6.0 * a95, {"y": a95}, {"y": "Wd"}, "trace", 5.0, 95.0, len(pooled), "",
                           {"y": pooled})

    def wz_of(ms):
        return (2.0 * 1e4 * max(ms, 0.0)) ** (1.0 / 6.67)

    sperling = SperlingIndex(wz_of(b_ms), math.sqrt(b_ms), "lateral", band, "trace")
    intervals = {}
    if len(runs) >= 2:
        lo, hi = _t_interval(ms_w, alpha)
        intervals["wd_rms_m_s2"] = (math.sqrt(max(lo, 0.0)), math.sqrt(hi))
        lo, hi = _t_interval(ms_b, alpha)
        intervals["wz"] = (wz_of(lo), wz_of(hi))
        q = _quantile_interval(pooled, 0.95, alpha)
        if q is not None:
            intervals["n_mv"] = (6.0 * q[0], 6.0 * q[1])
    details = {"runs": len(runs), "blocks": len(pooled), "discard_s": float(discard_s), "alpha": float(alpha),
               "sperling_segment_s": float(sperling_segment_s),
               "block_mean_square_lag1_correlation": float(np.mean(lag1)) if lag1 else None,
               "run_wd_rms_m_s2": [math.sqrt(v) for v in ms_w]}
    return PointComfort(point, x_m, math.sqrt(wd_ms), comfort, sperling, math.sqrt(float(wts @ ms_raw)), intervals,
                        details)


def simulation_ride_comfort(model, simulation, *, points=None, discard_s: float = 5.0, parameters=None,
                            alpha: float = 0.10, sperling_segment_s: float = 10.0,
                            check: bool = True) -> RideComfortResult:
    """EN 12299 lateral comfort and Sperling's Wz at carbody points from one or several simulations (seeds).

    The points' accelerations (:func:`simulated_point_accelerations`) of every run, weighted from the start of the
    run, the first ``discard_s`` seconds dropped, pooled over the runs with intervals
    (:func:`comfort_from_traces`).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    simulation : railgen.solvers.simulation.simulate.Simulation or sequence of them
        Runs of ``model`` at one speed, one sampling rate (seeds of the same case).
    points : None, sequence of str or dict
        Labels of :func:`ride_comfort_points` (default: all of the model's), or {label: x_m}.
    discard_s : float
        Seconds dropped from the start of each run (the start from rest and the filters' transients; the 0.4 Hz
        high pass of Wd settles in about 3 s).
    parameters : dict, optional
        The parameter overrides the runs were made with.
    alpha : float
        1 - the intervals' level (intervals need two runs or more).
    sperling_segment_s : float
        Welch segment length for Wz [s].
    check : bool
        Check the rhs accelerations against the simulated velocities.

    Returns
    -------
    RideComfortResult

    Raises
    ------
    ValueError
        Runs of another model, of different speeds or sampling rates, an unknown point (``points``), runs too short
        for one 5 s block after ``discard_s``.
    """
    sims = list(simulation) if isinstance(simulation, (list, tuple)) else [simulation]
    if not sims:
        raise ValueError("simulation: no runs given")
    speeds = {s.inputs.get("speed_mph") for s in sims}
    if len(speeds) != 1 or None in speeds:
        raise ValueError("simulation: the runs must share one speed (inputs['speed_mph']), got "
                         f"{sorted(map(str, speeds))}")
    traces, fs, routes = {}, None, None
    for k, s in enumerate(sims):
        a = simulated_point_accelerations(model, s, points, parameters=parameters, check=check)
        if fs is not None and not math.isclose(a["fs"], fs, rel_tol=1e-9):
            raise ValueError(f"simulation[{k}] is sampled at {a['fs']:g} Hz, simulation[0] at {fs:g} Hz")
        fs, routes, xs = a["fs"], a["routes"], a["x_m"]
        for label, x in a["accelerations"].items():
            traces.setdefault(label, []).append(x)
    pts = {label: comfort_from_traces(tr, fs, discard_s=discard_s, alpha=alpha, sperling_segment_s=sperling_segment_s,
                                      point=label, x_m=xs[label]) for label, tr in traces.items()}
    pts = {k: dataclasses.replace(p, details={**p.details, "acceleration_routes": dict(routes)})
           for k, p in pts.items()}
    v = float(next(iter(speeds)))
    details = {"runs": len(sims), "seeds": [s.inputs.get("seed") for s in sims],
               "duration_s": [s.inputs.get("duration_s") for s in sims], "track": sims[0].inputs.get("track"),
               "discard_s": float(discard_s), "alpha": float(alpha), "fs_hz": fs, "acceleration_routes": routes}
    return RideComfortResult("simulation", model.name, v, v * M_S_PER_MPH, pts, (0.0, fs / 2),
                             f"samples at {fs:g} Hz", POINT_DEFINITION, details)
