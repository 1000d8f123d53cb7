"""The nonlinear critical speed by time simulation: the lowest speed at which a disturbed vehicle keeps hunting.

On a perfect track, every wheelset is displaced laterally by ``initial_excursion`` and released; at each speed the
simulation (:func:`railgen.solvers.simulate.simulate`, the full nonlinear model of any level) runs ``duration_s``
and the motion is judged by the excursion envelope: the largest |excursion| over the last ``window_s`` against
the initial one.  A ratio at or above ``threshold`` is hunting (a growing motion or a limit cycle), below it the
motion decays.  The hunting speed is found by bisection between the last decaying and the first hunting speed of
the scan.  This is the industry's "disturbed run" test; its result depends on the disturbance (a nonlinear vehicle
can have a limit cycle below its linear critical speed), so the disturbance is part of the result.

With a linear model the hunting speed equals the linear critical speed of the eigenvalues (tested).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from .parallel import cached_model, run_cases
from .simulate import simulate
from .sweep import speed_range

__all__ = ["HuntingSpeed", "hunting_speed"]


@dataclass(frozen=True)
class HuntingSpeed:
    """The result of :func:`hunting_speed`.

    Attributes
    ----------
    inputs : dict
    speeds_mph : list of float
        The scan.
    envelope_ratio : list of float
        Per speed: the largest |excursion| in the last window over the initial excursion.
    hunting : list of bool
    hunting_speed_mph : float or None
        The lowest hunting speed (bisected to ``xtol_mph``), None when no speed of the scan hunts (or all do).
    """

    inputs: dict
    speeds_mph: list
    envelope_ratio: list
    hunting: list
    hunting_speed_mph: float | None = None
    bisection: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return asdict(self)


def _run(case) -> float:
    model = cached_model(case["model"]) if isinstance(case["model"], str) else case["model"]
    n = len(model.coordinates)
    x0 = np.zeros(2 * n)
    lateral = [model.states.index(f"y_w{i}") for i in range(1, len(model.manifest["inputs"]) // 2 + 1)]
    x0[lateral] = case["initial_excursion"]
    try:
        sim = simulate(model, case["geometry"], case["speed_mph"], None, case["duration_s"], 0, dt=case["dt"],
                       save_every=1, parameters=case.get("parameters"), x0=x0)
    except ValueError:
        return float("inf")              # diverged or left the table: a growing motion
    keep = sim.t >= sim.t[-1] - case["window_s"]
    peak = max(np.max(np.abs(v[keep])) for k, v in sim.z.items() if k.startswith("excursion"))
    return float(peak / case["initial_excursion"])


def hunting_speed(model, geometry, speeds_mph, initial_excursion: float = 0.2, duration_s: float = 10.0,
                  window_s: float = 2.0, threshold: float = 0.5, dt: float = 0.002, xtol_mph: float = 0.5,
                  parameters=None, workers=1, scheduler=None, progress=None) -> HuntingSpeed:
    """The lowest speed at which the disturbed vehicle keeps hunting (see the module docstring).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level (the nonlinear rhs is simulated).
    geometry : numpy.ndarray
        Wheel/rail table on the model's grid.
    speeds_mph : sequence of float
        Increasing speeds to scan (at least two).
    initial_excursion : float
        Lateral displacement of every wheelset at release [in].
    duration_s, window_s : float
        Simulated time, and the final window in which the envelope is measured [s].
    threshold : float
        Envelope ratio at or above which the motion counts as hunting.
    dt, xtol_mph, parameters
        RK4 step, bisection tolerance, parameter overrides.
    workers, scheduler, progress
        Where the scan runs (:func:`railgen.solvers.parallel.run_cases`); the bisection runs here.

    Returns
    -------
    HuntingSpeed
    """
    speeds = speed_range(speeds_mph)
    if not (initial_excursion > 0 and 0 < window_s < duration_s and threshold > 0):
        raise ValueError("initial_excursion and threshold must be positive and 0 < window_s < duration_s")
    here = workers == 1 and scheduler is None
    base = {"model": model if here else str(model.folder), "geometry": np.asarray(geometry, float),
            "initial_excursion": float(initial_excursion), "duration_s": float(duration_s),
            "window_s": float(window_s), "dt": float(dt), "parameters": parameters}
    ratios = run_cases(_run, [{**base, "speed_mph": v} for v in speeds], workers=workers, scheduler=scheduler,
                       progress=progress, desc=f"{model.name} disturbed runs")
    hunting = [r >= threshold for r in ratios]
    crit, steps = None, []
    k = next((i for i, h in enumerate(hunting) if h), None)
    if k is not None and k > 0:
        lo, hi = speeds[k - 1], speeds[k]
        while hi - lo > xtol_mph:
            mid = 0.5 * (lo + hi)
            r = _run({**base, "model": model, "speed_mph": mid})
            steps.append([mid, r])
            lo, hi = (lo, mid) if r >= threshold else (mid, hi)
        crit = 0.5 * (lo + hi)
    inputs = {"model": model.name, "initial_excursion_in": initial_excursion, "duration_s": duration_s,
              "window_s": window_s, "threshold": threshold, "dt": dt, "parameters": parameters or {}}
    return HuntingSpeed(inputs, speeds, [float(min(r, 1e300)) for r in ratios], [bool(h) for h in hunting], crit,
                        steps)
