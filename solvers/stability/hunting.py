"""The nonlinear critical speed by time simulation: the judge of a motion, disturbed runs, and the ramping method.

The judge (:func:`judge_motion`).  A motion is cut into cycles at the upward zero crossings of a wheelset's
excursion (on a perfect straight track the vehicle oscillates about the centred position); each cycle's amplitude
is half its peak-to-peak value.  The logarithm of the amplitudes of the cycles in the final window is fitted by a
straight line against the cycle number: its slope b is the relative growth per cycle (for a linear mode
b = Re(s) / f = -2 pi zeta, zeta its damping ratio).  The motion is

* ``growing`` when b > tolerance, ``decaying`` when b < -tolerance (and in both cases the slope is at least three
  of its standard errors: an irregular limit cycle whose amplitudes scatter is not a trend), otherwise a
  sustained ``limit_cycle``;
* ``decaying`` also when it has died out (every amplitude of the window below ``floor_in``), ``diverged`` when the
  run blew up or left the wheel/rail table, ``undetermined`` with fewer than ``min_cycles`` cycles in the window.

One ratio of two envelopes cannot tell a slow decay from a limit cycle; the trend over many cycles can, down to its
tolerance (0.002 per cycle by default: a linear motion with |Re(s)| < 0.002 f is called a limit cycle).

Disturbed runs (:func:`hunting_speed`).  Every wheelset is displaced by ``initial_excursion`` and released on a
perfect track; at each speed of the scan the judge reads the final window; the lowest speed whose motion is not
decaying is bisected.  The result depends on the disturbance.

The ramping method (:func:`ramp_bifurcation`), as the field does it (e.g. Polach's ramp; the "bifurcation
diagram from the time simulation"): the vehicle is brought into a hunting state at a high speed (released from a
large disturbance and run until its motion settles), then the speed is ramped down slowly on a perfect track.
Every cycle of every wheelset gives a point (speed, amplitude, frequency) of the bifurcation diagram.  The local
trend of each cycle (the judge's fit over the ``window_cycles`` cycles around it) tells where a limit cycle is
followed (a trend within the tolerance: the ramp is slow enough for the motion to stay on the limit cycle of the
current speed) and where it disappears: below the nonlinear critical speed the motion decays at the rate of the
stable equilibrium, so the trend falls below -tolerance and stays there.  The ramp's collapse speed is where the
trend of the wheelset that hunts longest last crosses -tolerance, interpolated between cycles.

The collapse lags the disappearance of the limit cycle: near a fold the motion lingers ("slow passage"), and the
collapse speed converges only slowly as the rate decreases.  So the critical speed is pinned down by
constant-speed runs started from the hunting states the ramp passed through (every 0.25 mph): bisection between
the collapse speed and a speed above it where the motion is sustained, each run judged over its second half with
a fine tolerance (5e-4 per cycle).  The refined speed does not depend on the ramp rate (tested, and shown for the
SDP40 in docs/nonlinear_critical_speed.md); the rate only places the bracket.

A linear model has no limit cycle: its motion grows above the eigenvalue critical speed and decays below it, so
the ramp finds the speed where Re(s) / f equals minus the judge's tolerance, just below the eigenvalue critical
speed (tested).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from ..sl.fixed_point import ValueEnum
from ..parallel import cached_model, run_cases
from ..roles import lateral_indices
from ..standards.running_stability import simulation_running_stability
from ..simulation.simulate import simulate, simulate_varying_speed
from .sweep import speed_range

__all__ = ["limit_cycle_shape", "MotionVerdict", "MotionJudgement", "judge_motion", "cycles", "HuntingSpeed", "hunting_speed",
           "en14363_judgement",
           "RampOutcome", "BifurcationDiagram", "ramp_bifurcation"]


class MotionVerdict(ValueEnum):
    """What a motion does over the judged window."""

    decaying = "decaying"
    growing = "growing"
    limit_cycle = "limit_cycle"
    diverged = "diverged"            # the run blew up or left the wheel/rail table: grew beyond the model's range
    undetermined = "undetermined"    # too few cycles to fit a trend

    @property
    def hunting(self) -> bool:
        """A motion that does not die out: growing, a limit cycle, or diverged."""
        return self in (MotionVerdict.growing, MotionVerdict.limit_cycle, MotionVerdict.diverged)


@dataclass(frozen=True)
class MotionJudgement:
    """The result of :func:`judge_motion`.

    Attributes
    ----------
    verdict : MotionVerdict
    trend_per_cycle : float or None
        Slope of log(amplitude) against the cycle number over the window (relative growth per cycle).
    trend_stderr : float or None
        Its standard error.
    amplitude_in : float or None
        The fitted amplitude at the last cycle (half the peak-to-peak value) [in].
    frequency_hz : float or None
        Cycles per second over the window.
    n_cycles : int
        Cycles in the window.
    tolerance : float
    """

    verdict: MotionVerdict
    trend_per_cycle: float | None
    trend_stderr: float | None
    amplitude_in: float | None
    frequency_hz: float | None
    n_cycles: int
    tolerance: float

    def to_dict(self) -> dict:
        d = asdict(self)
        d["verdict"] = self.verdict.value
        return d


def cycles(t, y, hysteresis: float = 0.0) -> dict:
    """The cycles of an oscillation about zero: between successive upward zero crossings.

    Parameters
    ----------
    t, y : array_like
        Times [s] and values.
    hysteresis : float
        A crossing counts once the signal has gone below ``-hysteresis`` since the previous one (suppresses
        chatter of a signal at rest).

    Returns
    -------
    dict
        Arrays over the cycles: ``start`` and ``end`` (interpolated crossing times), ``t_peak`` (time of the
        maximum), ``amplitude`` (half the peak-to-peak value), ``period`` (end - start).
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    if t.shape != y.shape or t.ndim != 1:
        raise ValueError("t and y must be 1-D arrays of the same length")
    up = np.where((y[:-1] < 0) & (y[1:] >= 0))[0]
    if hysteresis > 0 and len(up):
        keep, armed = [], True
        below = y < -hysteresis
        last = 0
        for k in up:
            armed = armed or bool(np.any(below[last:k + 1]))
            if armed:
                keep.append(k)
                armed, last = False, k + 1
        up = np.array(keep, dtype=int)
    tc = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    starts, ends, peaks, amps = [], [], [], []
    for a, b, ta, tb in zip(up[:-1], up[1:], tc[:-1], tc[1:]):
        seg = y[a + 1:b + 1]
        if len(seg) < 2:
            continue
        k = int(np.argmax(seg))
        starts.append(ta)
        ends.append(tb)
        peaks.append(t[a + 1 + k])
        amps.append(0.5 * (seg.max() - seg.min()))
    starts, ends = np.array(starts), np.array(ends)
    return {"start": starts, "end": ends, "t_peak": np.array(peaks), "amplitude": np.array(amps),
            "period": ends - starts}


def _trend(amplitudes) -> tuple[float, float]:
    """Slope of log(amplitude) against the cycle number and its standard error."""
    a = np.asarray(amplitudes, float)
    k = np.arange(len(a), dtype=float)
    ly = np.log(a)
    A = np.column_stack([np.ones_like(k), k - k.mean()])
    coef, *_ = np.linalg.lstsq(A, ly, rcond=None)
    res = ly - A @ coef
    dof = max(len(a) - 2, 1)
    se = float(np.sqrt(np.sum(res ** 2) / dof / np.sum((k - k.mean()) ** 2))) if len(a) > 2 else float("inf")
    return float(coef[1]), se


def _verdict(b: float, se: float, tolerance: float) -> MotionVerdict:
    if b > tolerance and b > 3 * se:
        return MotionVerdict.growing
    if b < -tolerance and -b > 3 * se:
        return MotionVerdict.decaying
    return MotionVerdict.limit_cycle


def judge_motion(t, y, *, window_s: float | None = None, tolerance: float = 0.002, floor_in: float = 1e-5,
                 min_cycles: int = 6) -> MotionJudgement:
    """Decay, growth or a sustained limit cycle, from the trend of successive cycle amplitudes (module docstring).

    Parameters
    ----------
    t, y : array_like
        Times [s] and an oscillating signal (a wheelset's excursion [in]).
    window_s : float, optional
        The final window judged [s] (default: the second half of the trace).
    tolerance : float
        Largest ``|relative growth per cycle|`` of a limit cycle.
    floor_in : float
        Amplitudes all below it: the motion has died out (decaying).
    min_cycles : int
        Fewer cycles in the window: undetermined.

    Returns
    -------
    MotionJudgement
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    if not tolerance > 0 or not floor_in >= 0 or int(min_cycles) < 3:
        raise ValueError("tolerance must be positive, floor_in non-negative and min_cycles at least 3")
    if len(t) < 3:
        raise ValueError("judge_motion needs a trace of at least three samples")
    w = 0.5 * (t[-1] - t[0]) if window_s is None else float(window_s)
    if not 0 < w <= t[-1] - t[0]:
        raise ValueError(f"window_s must be in (0, {t[-1] - t[0]:g}] s (the trace's length), got {window_s}")
    keep = t >= t[-1] - w
    tw, yw = t[keep], y[keep]
    if np.max(np.abs(yw)) < floor_in:
        return MotionJudgement(MotionVerdict.decaying, None, None, float(np.max(np.abs(yw))), None, 0, tolerance)
    c = cycles(tw, yw, hysteresis=floor_in)
    n = len(c["amplitude"])
    freq = float(n / np.sum(c["period"])) if n else None
    if n < int(min_cycles):
        return MotionJudgement(MotionVerdict.undetermined, None, None, float(np.max(np.abs(yw))), freq, n,
                               tolerance)
    amps = np.maximum(c["amplitude"], 1e-300)
    if np.all(amps < floor_in):
        return MotionJudgement(MotionVerdict.decaying, None, None, float(amps[-1]), freq, n, tolerance)
    b, se = _trend(amps)
    k = np.arange(n) - (n - 1) / 2
    fitted_last = float(np.exp(np.mean(np.log(amps)) + b * k[-1]))
    return MotionJudgement(_verdict(b, se, tolerance), b, se, fitted_last, freq, n, tolerance)


def _combine(judgements) -> MotionVerdict:
    """The vehicle's verdict from its wheelsets': the most active one decides."""
    order = [MotionVerdict.diverged, MotionVerdict.growing, MotionVerdict.limit_cycle, MotionVerdict.undetermined,
             MotionVerdict.decaying]
    return min((j.verdict for j in judgements), key=order.index)


# --- disturbed runs ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class HuntingSpeed:
    """The result of :func:`hunting_speed`.

    Attributes
    ----------
    inputs : dict
    speeds_mph : list of float
        The scan.
    verdicts : list of str
        Per speed, the :class:`MotionVerdict` value of the vehicle (the most active wheelset).
    trend_per_cycle : list of float or None
        Per speed, the largest wheelset trend (relative amplitude growth per cycle) over the final window.
    amplitude_in : list of float or None
        Per speed, the largest wheelset amplitude at the end [in].
    frequency_hz : list of float or None
        Per speed, the first wheelset's frequency over the final window.
    hunting : list of bool
        Per speed, the verdict is growing, limit_cycle or diverged.
    envelope_ratio : list of float
        Per speed, the largest |excursion| over the final window / the initial excursion (information only: it
        decides nothing).
    hunting_speed_mph : float or None
        The lowest hunting speed (bisected to ``xtol_mph``); None when no speed of the scan hunts, or the first
        one already does.
    bisection : list
        [speed_mph, verdict] of every bisection run.
    method : str
    en14363 : list of dict
        Per speed, EN 14363's verdict on the judged window (:func:`en14363_judgement`): ``status`` (``stable``,
        ``unstable``, or ``undetermined`` when the window is shorter than the standard's 100 m), the deciding
        ``criterion`` and ``location``, its ``limit``, ``max_rms``, ``unit`` and ``ratio``.
    en14363_speed_mph : float or None
        With ``judge="en14363"``: the lowest speed EN 14363 calls unstable (bisected); else the lowest scanned one.
    judge : str
        Which judge decides ``hunting_speed_mph``: ``motion`` (the trend of the cycle amplitudes) or ``en14363``.
    """

    inputs: dict
    speeds_mph: list
    verdicts: list
    trend_per_cycle: list
    amplitude_in: list
    frequency_hz: list
    hunting: list
    envelope_ratio: list
    hunting_speed_mph: float | None = None
    bisection: list = field(default_factory=list)
    method: str = ""
    en14363: list = field(default_factory=list)
    en14363_speed_mph: float | None = None
    judge: str = "motion"

    def to_dict(self) -> dict:
        return asdict(self)

    @property
    def table(self) -> list:
        """Rows {speed_mph, verdict, hunting, trend_per_cycle, amplitude_in, frequency_hz, envelope_ratio,
        en14363} (the last: EN 14363's status)."""
        en = self.en14363 or [{}] * len(self.speeds_mph)
        return [{"speed_mph": v, "verdict": d, "hunting": h, "trend_per_cycle": b, "amplitude_in": a,
                 "frequency_hz": f, "envelope_ratio": r, "en14363": e.get("status")}
                for v, d, h, b, a, f, r, e in zip(self.speeds_mph, self.verdicts, self.hunting, self.trend_per_cycle,
                                                  self.amplitude_in, self.frequency_hz, self.envelope_ratio, en)]


def en14363_judgement(model, simulation, geometry, start_s: float = 0.0) -> dict:
    """EN 14363 as a judge of a run: both of its methods from ``start_s`` on (the normal one on every wheelset's
    sum Y, the simplified one on every truck frame's acceleration,
    :func:`railgen.solvers.standards.running_stability.simulation_running_stability`); the run is unstable when either
    exceeds its limit, and the one nearest to (or furthest over) its limit is reported.

    Returns
    -------
    dict
        ``status`` (``stable``, ``unstable``, ``undetermined``), ``criterion``, ``location``, ``limit``,
        ``max_rms``, ``unit``, ``ratio`` (max_rms / limit); ``undetermined`` with a ``message`` when the
        assessed part of the run is shorter than the 100 m window.
    """
    trucks = sorted({r.index for r in model.state_roles if r.body == "truck" and r.dof == "lateral"})
    try:
        results = [simulation_running_stability(model, simulation, method="normal", geometry=geometry,
                                                start_s=start_s)]
        results += [simulation_running_stability(model, simulation, t, start_s=start_s) for t in trucks]
    except ValueError as exc:
        return {"status": "undetermined", "criterion": None, "location": None, "limit": None, "max_rms": None,
                "unit": None, "ratio": None, "message": str(exc)}
    worst = max(results, key=lambda r: r.ratio)
    return {"status": worst.status.value, "criterion": worst.criterion, "location": worst.location,
            "limit": worst.limit, "max_rms": worst.max_rms, "unit": worst.unit, "ratio": worst.ratio}


def _lateral(model) -> list:
    """The wheelsets' lateral displacement states, by their roles."""
    return lateral_indices(model, "wheelset")


def _disturbed_run(case) -> dict:
    """One disturbed run, judged (a task of :func:`railgen.solvers.parallel.run_cases`)."""
    model = cached_model(case["model"]) if isinstance(case["model"], str) else case["model"]
    x0 = np.zeros(len(model.states))
    x0[_lateral(model)] = case["initial_excursion"]
    try:
        sim = simulate(model, case["geometry"], case["speed_mph"], None, case["duration_s"], 0, dt=case["dt"],
                       save_every=1, parameters=case.get("parameters"), x0=x0)
    except ValueError:
        return {"verdict": MotionVerdict.diverged.value, "trend": None, "amplitude": None, "frequency": None,
                "envelope": float("inf"), "en14363": {"status": "unstable", "criterion": "the run diverged",
                                                     "location": None, "limit": None, "max_rms": None,
                                                     "unit": None, "ratio": None}}
    window = case["window_s"] if case["window_s"] is not None else 0.5 * case["duration_s"]
    names = [k for k in sim.z if k.startswith("excursion_")]
    js = [judge_motion(sim.t, sim.z[k], window_s=window, tolerance=case["tolerance"]) for k in names]
    keep = sim.t >= sim.t[-1] - window
    peak = max(np.max(np.abs(sim.z[k][keep])) for k in names)
    trends = [j.trend_per_cycle for j in js if j.trend_per_cycle is not None]
    amps = [j.amplitude_in for j in js if j.amplitude_in is not None]
    return {"verdict": _combine(js).value, "trend": max(trends) if trends else None,
            "amplitude": max(amps) if amps else None, "frequency": js[0].frequency_hz,
            "envelope": float(peak / case["initial_excursion"]),
            "en14363": en14363_judgement(model, sim, case["geometry"], start_s=sim.t[-1] - window)}


def hunting_speed(model, geometry, speeds_mph, *, initial_excursion: float = 0.2, duration_s: float = 30.0,
                  window_s: float | None = None, tolerance: float = 0.002, dt: float = 0.002, xtol_mph: float = 0.5,
                  parameters=None, workers=1, scheduler=None, progress=None, judge: str = "motion") -> HuntingSpeed:
    """The lowest speed at which the disturbed vehicle keeps hunting, by the per-speed judge (module docstring).

    Two judges read every run's final window: the trend of its cycle amplitudes (:func:`judge_motion`) and EN
    14363's running-stability criterion (:func:`en14363_judgement`).  ``judge`` says which one is bisected into
    ``hunting_speed_mph``; the other's verdict is reported at every scanned speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level (the nonlinear rhs is simulated).
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table on its own grid, or an array on the model's grid).
    speeds_mph : sequence of float
        Increasing speeds to scan (at least two).
    initial_excursion : float
        Lateral displacement of every wheelset at release [in].
    duration_s : float
        Simulated time per speed [s].
    window_s : float, optional
        The final window the judge reads (default: the second half of the run).
    tolerance : float
        The judge's limit-cycle tolerance on the relative amplitude growth per cycle.
    dt, xtol_mph, parameters
        RK4 step, bisection tolerance [mph], parameter overrides.
    workers, scheduler, progress
        Where the scan runs (:func:`railgen.solvers.parallel.run_cases`); the bisection runs here.
    judge : {"motion", "en14363"}
        The judge of ``hunting_speed_mph``.

    Returns
    -------
    HuntingSpeed
    """
    speeds = speed_range(speeds_mph)
    if judge not in ("motion", "en14363"):
        raise ValueError(f"unknown judge {judge!r}; the judges are 'motion' (the cycle amplitudes' trend) and "
                         "'en14363' (EN 14363's running-stability criterion)")
    if not initial_excursion > 0:
        raise ValueError(f"initial_excursion must be positive [in], got {initial_excursion}")
    if not duration_s > 0 or (window_s is not None and not 0 < window_s <= duration_s):
        raise ValueError("duration_s must be positive and window_s (if given) in (0, duration_s]")
    if not xtol_mph > 0:
        raise ValueError(f"xtol_mph must be positive, got {xtol_mph}")
    here = workers == 1 and scheduler is None
    base = {"model": model if here else str(model.folder),
            "geometry": geometry if hasattr(geometry, "grid_in") else np.asarray(geometry, float),
            "initial_excursion": float(initial_excursion), "duration_s": float(duration_s),
            "window_s": None if window_s is None else float(window_s), "dt": float(dt), "tolerance": float(tolerance),
            "parameters": parameters}
    runs = run_cases(_disturbed_run, [{**base, "speed_mph": v} for v in speeds], workers=workers,
                     scheduler=scheduler, progress=progress, desc=f"{model.name} disturbed runs")
    hunting = [MotionVerdict(r["verdict"]).hunting for r in runs]
    flagged = [r["en14363"]["status"] == "unstable" for r in runs]

    def decided(r) -> bool:
        return MotionVerdict(r["verdict"]).hunting if judge == "motion" else r["en14363"]["status"] == "unstable"

    crit, steps = None, []
    by_judge = hunting if judge == "motion" else flagged
    k = next((i for i, h in enumerate(by_judge) if h), None)
    if k is not None and k > 0:
        lo, hi = speeds[k - 1], speeds[k]
        while hi - lo > xtol_mph:
            mid = 0.5 * (lo + hi)
            r = _disturbed_run({**base, "model": model, "speed_mph": mid})
            steps.append([mid, r["verdict"] if judge == "motion" else r["en14363"]["status"]])
            lo, hi = (lo, mid) if decided(r) else (mid, hi)
        crit = 0.5 * (lo + hi)
    first_flagged = next((v for v, f in zip(speeds, flagged) if f), None)
    inputs = {"model": model.name, "initial_excursion_in": initial_excursion, "duration_s": duration_s,
              "window_s": window_s if window_s is not None else 0.5 * duration_s, "tolerance_per_cycle": tolerance,
              "dt": dt, "xtol_mph": xtol_mph, "parameters": parameters or {}}
    method = (f"disturbed runs on a perfect track (every wheelset released from {initial_excursion:g} in), "
              f"{duration_s:g} s per speed; the judge fits log(cycle amplitude) against the cycle number over the "
              f"final {inputs['window_s']:g} s: hunting unless the trend is below -{tolerance:g} per cycle; EN 14363 "
              f"(sum Y and bogie-frame acceleration, band pass f0 +- 2 Hz, 100 m sliding rms) judges the same window"
              f"; {judge} decides the hunting speed")
    return HuntingSpeed(inputs, speeds, [r["verdict"] for r in runs], [r["trend"] for r in runs],
                        [r["amplitude"] for r in runs], [r["frequency"] for r in runs], hunting,
                        [float(min(r["envelope"], 1e300)) for r in runs], crit, steps, method,
                        [r["en14363"] for r in runs], crit if judge == "en14363" else first_flagged, judge)


# --- the ramping method -----------------------------------------------------------------------------------------
class RampOutcome(ValueEnum):
    """How a ramp ended."""

    critical_speed = "critical_speed"            # the limit cycle disappeared within the ramp
    hunting_at_stop = "hunting_at_stop"          # still hunting at the stop speed: the critical speed is lower
    no_hunting_at_start = "no_hunting_at_start"  # the disturbed vehicle did not hunt at the start speed
    diverged = "diverged"                        # the run blew up or left the wheel/rail table


@dataclass(frozen=True)
class BifurcationDiagram:
    """The result of :func:`ramp_bifurcation`: limit-cycle amplitude and frequency of every wheelset against speed.

    Attributes
    ----------
    inputs : dict
    method : str
        How the diagram and the critical speed were obtained.
    rate_mph_per_s : float
    start_verdict : str
        The :class:`MotionVerdict` value of the settled motion at the start speed.
    outcome : RampOutcome
    critical_speed_mph : float or None
        The nonlinear critical speed: where the limit cycle disappears (None unless ``outcome`` is
        ``critical_speed``); the refined value when the ramp was refined, else the ramp's collapse speed.
    critical_wheelset : str or None
        The wheelset that hunts down to the ramp's collapse (the last to stop).
    collapse_speed_mph : float or None
        Where the ramp's motion collapsed (a lower bound of the critical speed: the motion lags the ramp).
    bisection : list
        [speed_mph, verdict] of every refining run.
    table : list of dict
        Rows per speed bin of ``bin_mph`` (a CSV): speed_mph, n_cycles, trend_per_cycle (the most active
        wheelset's mean), verdict, and per wheelset ``amplitude_excursion_i`` [in] and ``frequency_hz_i``.
    cycles : dict
        Per wheelset (``excursion_i``): arrays over its cycles in the ramp's order, ``speed_mph``, ``time_s``,
        ``amplitude_in``, ``frequency_hz``, ``trend_per_cycle`` and ``trend_stderr`` (NaN where the window is
        incomplete).
    states : list
        [speed_mph, state] every 0.25 mph of the ramp: hunting states to restart from (constant-speed runs,
        shooting).
    cycle_shape : dict or None
        The settled limit cycle at the start speed: {speed_mph, frequency_hz, shape: {coordinate: {magnitude,
        phase_deg}}} (:func:`limit_cycle_shape`; None when the vehicle did not hunt there).
    """

    inputs: dict
    method: str
    rate_mph_per_s: float
    start_verdict: str
    outcome: RampOutcome
    critical_speed_mph: float | None
    critical_wheelset: str | None
    collapse_speed_mph: float | None
    bisection: list
    table: list = field(repr=False)
    cycles: dict = field(repr=False)
    states: list = field(default_factory=list, repr=False)
    cycle_shape: dict | None = None

    def to_dict(self, cycles: bool = False) -> dict:
        """JSON-ready dict; ``cycles`` adds every cycle (lists)."""
        d = {k: v for k, v in asdict(self).items() if k not in ("cycles", "states")}
        d["outcome"] = self.outcome.value
        if cycles:
            d["cycles"] = {w: {k: [None if not np.isfinite(x) else float(x) for x in v] for k, v in c.items()}
                           for w, c in self.cycles.items()}
        return d

    def to_xarray(self):
        """The binned diagram as an ``xarray.Dataset`` on ``speed_mph``."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("to_xarray needs xarray: pip install xarray (or railgen[test])") from None
        v = np.array([r["speed_mph"] for r in self.table])
        cols = [k for k in (self.table[0] if self.table else {}) if k not in ("speed_mph", "verdict")]
        data = {k: ("speed_mph", np.array([np.nan if r[k] is None else r[k] for r in self.table], float))
                for k in cols}
        return xr.Dataset(data, coords={"speed_mph": v},
                          attrs={"critical_speed_mph": self.critical_speed_mph if self.critical_speed_mph else -1,
                                 "method": self.method, "outcome": self.outcome.value})


def limit_cycle_shape(model, simulation, last_s: float | None = None) -> dict | None:
    """The shape of a settled periodic motion: every coordinate's first harmonic, relative to the largest.

    Over the last whole cycles of the run (of the first wheelset's excursion, within ``last_s``, default the second
    half), each coordinate's first Fourier coefficient at the motion's frequency, normalised by the largest one (as
    a mode shape: magnitude and phase, in the coordinate's own unit per the reference's).  The hunting cycle of a
    bogie reads like its kinematic mode: the wheelsets' yaw a quarter period behind their lateral motion.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    simulation : railgen.solvers.simulation.simulate.Simulation
        A run on a perfect track, settled onto its cycle.
    last_s : float, optional
        The window [s] (default: the second half of the run).

    Returns
    -------
    dict or None
        {frequency_hz, shape: {coordinate: {magnitude, phase_deg}}}; None with fewer than two cycles.
    """
    t = np.asarray(simulation.t)
    names = list(model.coordinates)
    cols = [model.states.index(c) for c in names]
    X = np.asarray(simulation.states)[:, cols]
    lat = model.wheelset_lateral_indices()
    ref = np.asarray(simulation.states)[:, lat]
    k_ref = int(np.argmax(np.max(np.abs(ref), axis=0)))
    y = ref[:, k_ref]
    window = (t >= t[-1] - (last_s if last_s is not None else 0.5 * (t[-1] - t[0])))
    c = cycles(t[window], y[window])
    if len(c["amplitude"]) < 2:
        return None
    t0, t1 = float(c["start"][0]), float(c["end"][-1])
    keep = (t >= t0) & (t <= t1)
    T = float(np.mean(c["period"]))
    w = 2 * np.pi / T
    tt = t[keep]
    basis = np.exp(-1j * w * tt)
    from scipy.integrate import trapezoid
    coef = trapezoid(X[keep] * basis[:, None], tt, axis=0) * 2 / (t1 - t0)
    big = int(np.argmax(np.abs(coef)))
    coef = coef / coef[big]
    return {"frequency_hz": 1.0 / T, "shape": {nm: {"magnitude": float(abs(v)),
                                                     "phase_deg": float(np.degrees(np.angle(v)))}
                                                for nm, v in zip(names, coef)}}


def _local_trends(amplitudes, window: int) -> np.ndarray:
    """The trend of each cycle: the judge's fit over the ``window`` cycles centred on it (NaN at the ends)."""
    a = np.maximum(np.asarray(amplitudes, float), 1e-300)
    out = np.full((len(a), 2), np.nan)
    h = window // 2
    for k in range(h, len(a) - (window - h) + 1):
        out[k] = _trend(a[k - h:k - h + window])
    return out


def _collapse(speeds, trends, stderr, amplitudes, tolerance, floor_in):
    """(critical speed, still hunting at the end) of one wheelset's ramp: the last crossing of -tolerance by the
    local trend before the motion decays for good."""
    ok = np.isfinite(trends)
    idx = np.where(ok)[0]
    if len(idx) == 0:
        return None, False
    sustained = [k for k in idx if amplitudes[k] >= floor_in
                 and _verdict(trends[k], stderr[k], tolerance) != MotionVerdict.decaying]
    if not sustained:
        return None, False
    j = sustained[-1]
    later = idx[idx > j]
    if len(later) == 0:
        return None, True
    j1 = later[0]
    bj, bj1 = trends[j], trends[j1]
    frac = (bj + tolerance) / (bj - bj1) if bj >= -tolerance and bj > bj1 else 0.0
    return float(speeds[j] + min(max(frac, 0.0), 1.0) * (speeds[j1] - speeds[j])), False


def _judge_vehicle(sim, names, window_s, tolerance, floor_in) -> MotionVerdict:
    return _combine([judge_motion(sim.t, sim.z[k], window_s=window_s, tolerance=tolerance, floor_in=floor_in)
                     for k in names])


def ramp_bifurcation(model, geometry, start_mph: float, stop_mph: float, rate_mph_per_s: float = 0.05, *,
                     initial_excursion: float = 0.2, x0=None, settle_s: float = 30.0, dt: float = 0.002,
                     tolerance: float = 0.005, window_cycles: int = 8, floor_in: float = 1e-4, bin_mph: float = 1.0,
                     refine: bool = True, refine_s: float = 200.0, xtol_mph: float = 0.1, margin_mph: float = 1.0,
                     judge_tolerance: float = 5e-4, segment_s: float = 100.0, parameters=None,
                     flange_clearance: float | None = None) -> BifurcationDiagram:
    """The bifurcation diagram by the ramping method, and the nonlinear critical speed (module docstring).

    The ramp's collapse lags the disappearance of the limit cycle (the motion lingers near a fold, and the collapse
    speed converges only slowly as the rate decreases), so with ``refine`` the critical speed
    is pinned down by constant-speed runs started from the hunting states the ramp passed through: bisection
    between the ramp's collapse speed (decaying) and ``margin_mph`` above it (hunting), each run ``refine_s``
    long and read by :func:`judge_motion` over its second half.  The refined speed does not depend on the ramp
    rate (the rate only places the bracket).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level (the nonlinear rhs is simulated, on a perfect track).
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table on its own grid, or an array on the model's grid).
    start_mph, stop_mph : float
        The ramp runs down from ``start_mph`` (where the vehicle should hunt) to ``stop_mph``.
    rate_mph_per_s : float
        The ramp's deceleration [mph/s].  Slow enough when the local trend stays inside ``tolerance`` along the
        limit cycles (the motion follows them) and halving it leaves the result unchanged.
    initial_excursion : float
        Lateral displacement of every wheelset at release [in] (ignored with ``x0``).
    x0 : array_like, optional
        A hunting state to start from.
    settle_s : float
        Time at the start speed before the ramp (the motion settles onto its limit cycle) [s]; the settled motion
        is judged (``start_verdict``).
    dt : float
        RK4 step [s].
    tolerance : float
        The ramp's local trend (relative amplitude change per cycle) below -tolerance is a decaying motion.
    window_cycles : int
        Cycles in each local trend fit.
    floor_in : float
        Amplitudes below it count as at rest [in]; the ramp stops early once every wheelset is below it.
    bin_mph : float
        Width of the speed bins of ``table``.
    refine : bool
        Refine the critical speed by constant-speed runs (above).
    refine_s, xtol_mph, margin_mph, judge_tolerance
        Length of each refining run [s], the bisection's tolerance [mph], the bracket above the ramp's collapse
        [mph], and the judge's tolerance in those runs.
    segment_s : float
        The ramp is simulated in segments of this length (memory; early stop).
    parameters : dict, optional
        Overrides of the model parameters.
    flange_clearance : float, optional
        Excursion [in] beyond which the RK4 step is halved (default: the model's flange clearance, as in
        :func:`railgen.solvers.simulation.simulate.simulate`).

    Returns
    -------
    BifurcationDiagram
    """
    if not (start_mph > stop_mph > 0):
        raise ValueError(f"the ramp runs down: need start_mph > stop_mph > 0, got {start_mph} and {stop_mph}")
    if not rate_mph_per_s > 0:
        raise ValueError(f"rate_mph_per_s must be positive, got {rate_mph_per_s}")
    if not settle_s >= 0 or not tolerance > 0 or int(window_cycles) < 4 or not bin_mph > 0 or not segment_s > 0:
        raise ValueError("settle_s must be non-negative, tolerance, bin_mph and segment_s positive, "
                         "window_cycles at least 4")
    if refine and not (refine_s > 0 and xtol_mph > 0 and margin_mph > 0 and judge_tolerance > 0):
        raise ValueError("refine_s, xtol_mph, margin_mph and judge_tolerance must be positive")
    elements = model.manifest["nonlinear_elements"]
    names = [z for z in model.nonlinearity_inputs if elements[z]["kind"] == "wheel_rail_geometry"]
    lateral = _lateral(model)
    if x0 is None:
        x = np.zeros(len(model.states))
        x[lateral] = initial_excursion
    else:
        x = np.asarray(x0, float).copy()
    inputs = {"model": model.name, "start_mph": float(start_mph), "stop_mph": float(stop_mph),
              "rate_mph_per_s": float(rate_mph_per_s), "initial_excursion_in": None if x0 is not None
              else float(initial_excursion), "settle_s": float(settle_s), "dt": float(dt),
              "tolerance_per_cycle": float(tolerance), "window_cycles": int(window_cycles),
              "floor_in": float(floor_in), "bin_mph": float(bin_mph), "refine": bool(refine),
              "refine_s": float(refine_s), "xtol_mph": float(xtol_mph), "margin_mph": float(margin_mph),
              "judge_tolerance_per_cycle": float(judge_tolerance), "parameters": parameters or {}}
    run = dict(parameters=parameters, flange_clearance=flange_clearance)
    outcome = None
    start_verdict = MotionVerdict.undetermined
    t_all, v_all, y_all, checkpoints = [], [], [], []
    cycle_shape = None
    try:
        if settle_s > 0:
            sim = simulate_varying_speed(model, geometry, lambda t: np.full_like(t, float(start_mph)), settle_s,
                                         dt=dt, x0=x, **run)
            start_verdict = _judge_vehicle(sim, names, None, tolerance, floor_in)
            if start_verdict.hunting:
                shape = limit_cycle_shape(model, sim)
                cycle_shape = None if shape is None else {"speed_mph": float(start_mph), **shape}
            x = sim.states[-1]
        T = (start_mph - stop_mph) / rate_mph_per_s
        t0 = 0.0
        every = max(1, int(round(0.25 / rate_mph_per_s / dt)))          # a state every 0.25 mph
        while t0 < T - 1e-9:
            seg = min(segment_s, T - t0)
            sim = simulate_varying_speed(model, geometry, lambda t, t0=t0: start_mph - rate_mph_per_s * (t + t0),
                                         seg, dt=dt, x0=x, **run)
            sl = slice(1, None) if t_all else slice(None)
            t_all.append(sim.t[sl] + t0)
            v_all.append(sim.speeds_mph[sl])
            y_all.append(np.array([sim.z[k][sl] for k in names]))
            checkpoints += [(float(sim.speeds_mph[i]), sim.states[i]) for i in range(0, len(sim.t), every)]
            x = sim.states[-1]
            t0 += seg
            recent = sim.t >= sim.t[-1] - min(5.0, sim.t[-1])
            if max(np.max(np.abs(sim.z[k][recent])) for k in names) < floor_in:
                break                                            # at rest: nothing more to record
    except ValueError:
        outcome = RampOutcome.diverged
    t = np.concatenate(t_all) if t_all else np.zeros(0)
    v = np.concatenate(v_all) if v_all else np.zeros(0)
    Y = np.hstack(y_all) if y_all else np.zeros((len(names), 0))
    per, crit, hunting_end = {}, {}, {}
    for name, y in zip(names, Y):
        c = cycles(t, y, hysteresis=floor_in) if len(t) > 2 else {"amplitude": np.zeros(0)}
        n = len(c["amplitude"])
        if n == 0:
            per[name] = {k: np.zeros(0) for k in ("speed_mph", "time_s", "amplitude_in", "frequency_hz",
                                                    "trend_per_cycle", "trend_stderr")}
            crit[name], hunting_end[name] = None, False
            continue
        tm = 0.5 * (c["start"] + c["end"])
        sp = np.interp(tm, t, v)
        tr = _local_trends(c["amplitude"], int(window_cycles))
        per[name] = {"speed_mph": sp, "time_s": tm, "amplitude_in": c["amplitude"], "frequency_hz": 1 / c["period"],
                     "trend_per_cycle": tr[:, 0], "trend_stderr": tr[:, 1]}
        crit[name], hunting_end[name] = _collapse(sp, tr[:, 0], tr[:, 1], c["amplitude"], tolerance, floor_in)
    found = {k: vc for k, vc in crit.items() if vc is not None}
    collapse, wheelset = None, None
    if outcome is None:
        if not start_verdict.hunting and settle_s > 0:
            outcome = RampOutcome.no_hunting_at_start
        elif any(hunting_end.values()):
            outcome = RampOutcome.hunting_at_stop
        elif found:
            wheelset = min(found, key=found.get)
            collapse, outcome = found[wheelset], RampOutcome.critical_speed
        else:
            outcome = RampOutcome.no_hunting_at_start
    critical, bisection = collapse, []
    if refine and collapse is not None:
        critical, bisection = _refine(model, geometry, collapse, checkpoints, names, dt, refine_s, xtol_mph,
                                      margin_mph, judge_tolerance, floor_in, run)
        method_refine = (f"; refined by constant-speed runs of {refine_s:g} s from the ramp's hunting states "
                         f"(bisection to {xtol_mph:g} mph, judge tolerance {judge_tolerance:g} per cycle)")
    else:
        method_refine = ""
    method = (f"ramping method: settled {settle_s:g} s at {start_mph:g} mph, then the speed ramped down at "
              f"{rate_mph_per_s:g} mph/s on a perfect track; per cycle of each wheelset the trend of log(amplitude) "
              f"over {int(window_cycles)} cycles; the limit cycle disappears where the trend of the last wheelset "
              f"to hunt falls below -{tolerance:g} per cycle for good" + method_refine)
    table = _bin_table(per, names, stop_mph, start_mph, bin_mph, tolerance)
    return BifurcationDiagram(inputs, method, float(rate_mph_per_s), start_verdict.value, outcome, critical, wheelset,
                              collapse, bisection, table, per, [[v_, x_] for v_, x_ in checkpoints], cycle_shape)


def _refine(model, geometry, collapse, checkpoints, names, dt, refine_s, xtol, margin, tolerance, floor_in, run):
    """Bisection of the critical speed by constant-speed runs from the ramp's states: (speed, [[speed, verdict]])."""
    speeds = np.array([c[0] for c in checkpoints])
    steps = []

    def hunts(speed, start_speed):
        k = int(np.argmin(np.where(speeds >= start_speed, speeds, np.inf)))
        try:
            sim = simulate_varying_speed(model, geometry, lambda t: np.full_like(t, speed), refine_s,
                                         dt=dt, x0=checkpoints[k][1], **run)
            verdict = _judge_vehicle(sim, names, 0.5 * refine_s, tolerance, floor_in)
        except ValueError:
            verdict = MotionVerdict.diverged
        steps.append([float(speed), verdict.value])
        return verdict.hunting

    top = float(speeds.max())
    hi = min(collapse + margin, top)
    while not hunts(hi, hi) and hi < top:                   # the bracket's upper end must hunt
        hi = min(hi + margin, top)
    if not steps or steps[-1][1] not in {MotionVerdict.growing.value, MotionVerdict.limit_cycle.value,
                                         MotionVerdict.diverged.value}:
        return collapse, steps
    lo = collapse
    while hunts(lo, hi) and lo > speeds.min():              # the lower end must not
        hi, lo = lo, max(lo - margin, float(speeds.min()))
    while hi - lo > xtol:
        mid = 0.5 * (lo + hi)
        if hunts(mid, hi):
            hi = mid
        else:
            lo = mid
    return float(0.5 * (lo + hi)), steps


def _bin_table(per, names, lo, hi, width, tolerance) -> list:
    edges = np.arange(lo, hi + width * 0.5, width)
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        row = {"speed_mph": float(0.5 * (a + b))}
        trends, n_cyc = [], 0
        for name in names:
            c = per[name]
            sel = (c["speed_mph"] >= a) & (c["speed_mph"] < b)
            i = name.rsplit("_", 1)[1]
            n_cyc = max(n_cyc, int(np.sum(sel)))
            row[f"amplitude_excursion_{i}"] = float(np.mean(c["amplitude_in"][sel])) if np.any(sel) else None
            row[f"frequency_hz_{i}"] = float(np.mean(c["frequency_hz"][sel])) if np.any(sel) else None
            tr = c["trend_per_cycle"][sel]
            tr = tr[np.isfinite(tr)]
            if len(tr):
                trends.append(float(np.mean(tr)))
        if n_cyc == 0:
            continue
        row["n_cycles"] = n_cyc
        row["trend_per_cycle"] = max(trends) if trends else None
        row["verdict"] = (_verdict(row["trend_per_cycle"], 0.0, tolerance).value if trends
                          else MotionVerdict.undetermined.value)
        rows.append(row)
    return rows
