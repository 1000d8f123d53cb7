"""Suspension design optimization through the SL fixed point, with its exact gradients (issue 13).

The objective is the SL critical speed (maximized) or a weighted sum of rms values at a speed (minimized); the
constraints are bounds on the parameters, optionally a fixed sum of them (e.g. the total axle clearance of the
seed's Case 7, Table 6.2), and bounds on any output of :func:`railgen.solvers.design.sensitivity.sl_sensitivity` (a critical
speed at least a value, a lateral stroke rms at most a fraction of a clearance).  Every function value comes with
its gradient from the implicit differentiation of the fixed point, and scipy's SLSQP takes both.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from .sensitivity import SLSensitivity, critical_speed_sensitivity, sl_sensitivity

__all__ = ["OptimizationStatus", "OutputConstraint", "DesignOptimum", "optimize"]


class OptimizationStatus(str, enum.Enum):
    """How an optimization ended: ``converged`` (SLSQP's optimality test met), ``not_converged`` (iteration
    limit or a line search that failed), ``failed`` (a function value could not be computed)."""

    CONVERGED = "converged"
    NOT_CONVERGED = "not_converged"
    FAILED = "failed"

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class OutputConstraint:
    """``output op bound`` on an output of :class:`~railgen.solvers.design.sensitivity.SLSensitivity`.

    Attributes
    ----------
    output : str
        ``critical_speed_mph``, ``rms:<input>``, ``mode_real`` or ``mode_frequency_hz``.
    op : {">=", "<="}
    bound : float
        The bound, or the factor of ``relative_to``.
    relative_to : str, optional
        A parameter: the bound is then ``bound * parameter`` (e.g. a stroke rms at most 0.9 times its clearance).
    speed_mph : float, optional
        The speed at which an output other than the critical speed is taken (default: the first of the
        optimization's ``speed_mph``).
    """

    output: str
    op: str
    bound: float
    relative_to: str | None = None
    speed_mph: float | None = None

    def __post_init__(self):
        if self.op not in (">=", "<="):
            raise ValueError(f"constraint on {self.output}: op must be '>=' or '<=', got {self.op!r}")

    @property
    def name(self) -> str:
        rhs = f"{self.bound:g}" + (f" {self.relative_to}" if self.relative_to else "")
        at = f" at {self.speed_mph:g} mph" if self.speed_mph is not None else ""
        return f"{self.output} {self.op} {rhs}{at}"


@dataclass(frozen=True)
class DesignOptimum:
    """The result of :func:`optimize`.

    Attributes
    ----------
    inputs : dict
        The case and the problem: objective, parameters, bounds, constraints.
    status : OptimizationStatus
    message : str
    parameters : list of str
    start, optimum : dict
        Parameter name -> value.
    objective : float
        At the optimum: the critical speed [mph], or the weighted rms.
    iterations, evaluations : int
    history : list of dict
        Per evaluation: parameters, objective, constraint values.
    active_constraints : list of str
        Bounds and output constraints active at the optimum (within 1e-6 relative), and ``fixed_sum``.
    sensitivity : SLSensitivity
        Every output's derivatives with respect to every parameter of the model at the optimum.
    """

    inputs: dict
    status: OptimizationStatus
    message: str
    parameters: list
    start: dict
    optimum: dict
    objective: float
    iterations: int
    evaluations: int
    history: list = field(default_factory=list)
    active_constraints: list = field(default_factory=list)
    sensitivity: SLSensitivity | None = field(default=None, repr=False)

    @property
    def converged(self) -> bool:
        return self.status == OptimizationStatus.CONVERGED

    def to_dict(self) -> dict:
        return {"inputs": self.inputs, "status": str(self.status), "converged": self.converged,
                "message": self.message, "parameters": self.parameters, "start": self.start,
                "optimum": self.optimum, "objective": self.objective, "iterations": self.iterations,
                "evaluations": self.evaluations, "history": self.history,
                "active_constraints": self.active_constraints,
                "sensitivity": None if self.sensitivity is None else self.sensitivity.to_dict()}


def optimize(model, parameters, bounds, *, objective="critical_speed", speeds_mph=None, speed_mph=None,
                    rms_weights=None, fixed_sum=False, constraints=(), start=None, gains="heumann", pdf="gaussian",
                    track_class=6, grid="thesis", start_mph=30.0, tol=1e-7, max_iterations=40, model_parameters=None,
                    callback=None) -> DesignOptimum:
    """Optimize chosen parameters of a model for its SL critical speed or its rms response, with exact gradients.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        The thesis level (the tables route).
    parameters : sequence of str
        The design parameters (model names).
    bounds : sequence of (float, float)
        Lower and upper bound of each.
    objective : {"critical_speed", "rms"}
        Maximize the critical speed located in ``speeds_mph``, or minimize sum_V sum_k w_k y_k(V) / y_k(V, start)
        over the speeds ``speed_mph`` (weights ``rms_weights`` by output).
    speeds_mph : sequence of float, optional
        The stability sweep that brackets the crossing (objective or constraints on ``critical_speed_mph``).
    speed_mph : float or sequence of float, optional
        The speed(s) of the rms objective and of constraints on other outputs.
    rms_weights : dict, optional
        Output -> weight, for ``objective="rms"``: a nonlinearity input (``lateral_stroke_1``, its rms) or any
        output of the sensitivity (``acceleration_rms_g:carbody``, ``rms:excursion_1``).
    fixed_sum : bool
        Keep the sum of the design parameters at its start value (the total clearance of Case 7).
    constraints : sequence of OutputConstraint
    start : sequence of float, optional
        Start values (default: the model's).
    gains, pdf, track_class, grid, start_mph
        The case (as :func:`railgen.solvers.stability.sweep.stability_sweep`).
    tol : float
        SLSQP's ``ftol`` on the scaled objective.
    max_iterations : int
    model_parameters : dict, optional
        Other parameters' values (overrides of the model's).
    callback : callable, optional
        Called with each evaluation's history entry (a progress display).

    Returns
    -------
    DesignOptimum

    Raises
    ------
    ValueError
        For unknown parameters or outputs, bounds that do not hold the start, or an objective without its speeds.
    """
    from scipy.optimize import minimize

    names = list(model.parameter_names)
    params = list(parameters)
    for p in params:
        if p not in names:
            raise ValueError(f"model {model.name} has no parameter {p!r}")
    bounds = [tuple(map(float, b)) for b in bounds]
    if len(bounds) != len(params) or any(lo >= hi for lo, hi in bounds):
        raise ValueError("bounds: one (low, high) pair with low < high per design parameter")
    base = dict(model_parameters or {})
    P = dict(zip(names, model.parameters(**base)))
    x0 = np.array([P[p] for p in params] if start is None else start, dtype=float)
    if len(x0) != len(params):
        raise ValueError("start: one value per design parameter")
    if any(not lo <= v <= hi for v, (lo, hi) in zip(x0, bounds)):
        raise ValueError(f"start {dict(zip(params, map(float, x0)))} is outside the bounds "
                         f"{dict(zip(params, bounds))}")
    if objective not in ("critical_speed", "rms"):
        raise ValueError(f"unknown objective {objective!r}; known: critical_speed, rms")
    speeds = [] if speed_mph is None else [float(v) for v in np.atleast_1d(speed_mph)]
    needs_critical = objective == "critical_speed" or any(c.output == "critical_speed_mph" for c in constraints)
    needs_speed = objective == "rms" or any(c.output != "critical_speed_mph" for c in constraints)
    if needs_critical and speeds_mph is None:
        raise ValueError("speeds_mph: the sweep that brackets the critical speed is needed for this objective or "
                         "constraint")
    if needs_speed and speed_mph is None:
        raise ValueError("speed_mph: the speed of the rms objective (or of constraints on rms and modes) is needed")
    if objective == "rms" and not rms_weights:
        raise ValueError("rms_weights: give the weight of each rms in the objective, e.g. {'lateral_stroke_1': 1}")
    weights = {(k if ":" in k else f"rms:{k}"): float(v) for k, v in (rms_weights or {}).items()}
    scale = np.where(np.abs(x0) > 0, np.abs(x0), 1.0)                  # the optimizer works in p / |p0|
    columns = [names.index(p) for p in params]          # the sensitivities hold every parameter, in model order
    cache, history = {}, []
    case = {"gains": gains, "pdf": pdf, "track_class": track_class, "grid": grid}

    def evaluate(u):
        key = np.asarray(u, dtype=float).tobytes()
        if key in cache:
            return cache[key]
        values = dict(zip(params, np.asarray(u) * scale))
        over = {**base, **values}
        out = {}
        if needs_critical:
            out["critical"] = critical_speed_sensitivity(model, speeds_mph, model_parameters=over,
                                                         start_mph=start_mph, **case)
        if needs_speed:
            from ..sl.statlin import linearization, statlin
            for V in speeds:
                res = statlin(model, speed_mph=V, start_mph=start_mph, parameters=over, **case)
                if not res.converged:
                    raise ValueError(f"no SL fixed point at {V:g} mph for {values} ({res.status})")
                problem = linearization(model, speed_mph=V, parameters=over, **case)
                out[V] = sl_sensitivity(problem, [res.rms[z] for z in problem.z_names])
        cache[key] = out
        return out

    def output(u, name, V=None):
        ev = evaluate(u)
        s = ev["critical"] if name == "critical_speed_mph" else ev[speeds[0] if V is None else float(V)]
        if name not in s.outputs:
            raise ValueError(f"unknown output {name!r}; known: {', '.join(s.outputs)}")
        k = s.outputs.index(name)
        return float(s.values[k]), s.derivatives[k, columns] * scale

    ref = {}

    def f(u):
        if objective == "critical_speed":
            v, g = output(u, "critical_speed_mph")
            ref.setdefault("value", v)
            return -v / ref["value"], -g / ref["value"]
        total, grad = 0.0, np.zeros(len(u))
        for V in speeds:
            for name, w in weights.items():
                v, g = output(u, name, V)
                r = ref.setdefault((name, V), v)
                total += w * v / r
                grad += w * g / r
        return total, grad

    def record(u):
        entry = {"parameters": dict(zip(params, map(float, np.asarray(u) * scale)))}
        entry["objective"] = float(f(u)[0] * (-ref["value"] if objective == "critical_speed" else 1.0))
        for c in constraints:
            entry[c.name] = output(u, c.output, c.speed_mph)[0]
        history.append(entry)
        if callback is not None:
            callback(entry)

    cons = []
    for c in constraints:
        if c.output != "critical_speed_mph" and c.output.split(":")[0] not in (
                "rms", "acceleration_rms_g", "mode_real", "mode_frequency_hz"):
            raise ValueError(f"unknown output {c.output!r} in a constraint")
        if c.speed_mph is not None and float(c.speed_mph) not in speeds:
            raise ValueError(f"constraint {c.name}: its speed is not among speed_mph {speeds}")
        sign = 1.0 if c.op == ">=" else -1.0

        def fun(u, c=c, sign=sign):
            v, _ = output(u, c.output, c.speed_mph)
            bound = c.bound * (dict(zip(params, u * scale)).get(c.relative_to, P.get(c.relative_to, 1.0))
                               if c.relative_to else 1.0)
            return sign * (v - bound)

        def jac(u, c=c, sign=sign):
            _, g = output(u, c.output, c.speed_mph)
            if c.relative_to in params:
                g = g.copy()
                g[params.index(c.relative_to)] -= c.bound * scale[params.index(c.relative_to)]
            return sign * g
        cons.append({"type": "ineq", "fun": fun, "jac": jac})
    if fixed_sum:
        total = float(np.sum(x0))
        cons.append({"type": "eq", "fun": lambda u: (np.sum(u * scale) - total) / total,
                     "jac": lambda u: scale / total})
    u0 = x0 / scale
    try:
        res = minimize(lambda u: f(u)[0], u0, jac=lambda u: f(u)[1], method="SLSQP",
                       bounds=[(lo / s, hi / s) for (lo, hi), s in zip(bounds, scale)], constraints=cons,
                       callback=record, options={"ftol": tol, "maxiter": max_iterations})
    except ValueError as exc:
        return DesignOptimum(_inputs(objective, params, bounds, constraints, fixed_sum, case, speeds_mph, speed_mph),
                             OptimizationStatus.FAILED, str(exc), params, dict(zip(params, map(float, x0))), {},
                             float("nan"), len(history), len(cache), history)
    u = res.x
    status = OptimizationStatus.CONVERGED if res.success else OptimizationStatus.NOT_CONVERGED
    optimum = dict(zip(params, map(float, u * scale)))
    ev = evaluate(u)
    value = output(u, "critical_speed_mph")[0] if objective == "critical_speed" else f(u)[0]
    active = [f"{p} {'lower' if abs(v - lo) <= 1e-6 * max(abs(lo), 1e-12) else 'upper'} bound"
              for p, v, (lo, hi) in zip(params, u * scale, bounds)
              if abs(v - lo) <= 1e-6 * max(abs(lo), 1e-12) or abs(v - hi) <= 1e-6 * max(abs(hi), 1e-12)]
    active += [c.name for c, con in zip(constraints, cons) if abs(con["fun"](u)) <= 1e-6 * max(abs(c.bound), 1.0)]
    if fixed_sum:
        active.append("fixed_sum")
    sens = ev.get("critical") or ev.get(speeds[0] if speeds else None)
    return DesignOptimum(_inputs(objective, params, bounds, constraints, fixed_sum, case, speeds_mph, speed_mph),
                         status, str(res.message), params, dict(zip(params, map(float, x0))), optimum, float(value),
                         int(res.nit), len(cache), history, active, sens)


def _inputs(objective, params, bounds, constraints, fixed_sum, case, speeds_mph, speed_mph) -> dict:
    return {"objective": objective, "parameters": list(params), "bounds": [list(b) for b in bounds],
            "constraints": [c.name for c in constraints], "fixed_sum": bool(fixed_sum), **case,
            "speeds_mph": None if speeds_mph is None else [float(v) for v in speeds_mph],
            "speed_mph": None if speed_mph is None else [float(v) for v in np.atleast_1d(speed_mph)]}
