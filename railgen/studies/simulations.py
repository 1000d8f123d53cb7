"""Studies made of time simulations: Monte Carlo over track realizations, SL next to the simulation, hunting."""
from __future__ import annotations

import numpy as np

from railgen.solvers.parallel import run_cases
from railgen.solvers.sl.fixed_point import SLStatus
from railgen.solvers.sl.geometry_gains import axle_clearance
from railgen.solvers.stability.sweep import speed_range

from railgen.solvers._compat import UNSET, renamed

from .cases import _run_statlin, _simulate_task, _sl_options
from .result import StudyResult

__all__ = ["monte_carlo", "sl_vs_simulation", "hunting_study"]


def monte_carlo(model, geometry, seeds=(0, 1, 2, 3), speed_mph=40.0, track_class=6, duration_s=60.0, *, dt=0.002,
                transient_s=5.0, parameters=None, profile_label="custom", workers=None, scheduler=None,
                progress=None) -> StudyResult:
    """Simulations on several track realizations (one per seed) and the spread of their statistics.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : numpy.ndarray
        Wheel/rail table on the model's grid.
    seeds : sequence of int
        One realization per seed (at least one).
    speed_mph, track_class, duration_s, dt, transient_s, parameters
        As in :func:`railgen.solvers.simulation.simulate.simulate`; ``transient_s`` is dropped before the statistics.
    workers, scheduler, progress
        Where the simulations run (:func:`railgen.solvers.parallel.run_cases`).

    Returns
    -------
    StudyResult
        Rows {seed, quantity, rms, rms_ci_low, rms_ci_high, mean, peak}; summary per quantity: mean, standard
        deviation, minimum and maximum of the rms over the realizations.
    """
    sims = _run_simulations(model, geometry, seeds, speed_mph, track_class, duration_s, dt, transient_s, parameters,
                            workers, scheduler, progress)
    rows = []
    for s in sims:
        for k, st in s["stats"].items():
            rows.append({"seed": s["seed"], "quantity": k, "rms": st["rms"], "rms_ci_low": st["rms_ci"][0],
                         "rms_ci_high": st["rms_ci"][1], "mean": st["mean"], "peak": st["peak"]})
    summary = []
    for k in sims[0]["stats"]:
        v = np.array([s["stats"][k]["rms"] for s in sims])
        summary.append({"quantity": k, "rms_mean": float(v.mean()), "rms_std": float(v.std(ddof=1)) if len(v) > 1
                        else 0.0, "rms_min": float(v.min()), "rms_max": float(v.max())})
    inputs = {"model": model.name, "profile": profile_label, "seeds": list(seeds), "speed_mph": float(speed_mph),
              "track_class": track_class, "duration_s": duration_s, "dt": dt, "transient_s": transient_s}
    return StudyResult("monte_carlo", inputs, rows, summary, {"simulations": sims})


def _run_simulations(model, geometry, seeds, speed_mph, track_class, duration_s, dt, transient_s, parameters,
                     workers, scheduler, progress):
    if not list(seeds):
        raise ValueError("a Monte Carlo study needs at least one seed")
    cases = [{"model": str(model.folder), "geometry": np.asarray(geometry, float), "speed_mph": float(speed_mph),
              "track_class": track_class, "duration_s": float(duration_s), "seed": int(s), "dt": dt,
              "transient_s": transient_s, "parameters": parameters} for s in seeds]
    return run_cases(_simulate_task, cases, workers=workers, scheduler=scheduler, progress=progress,
                     desc="simulations")


def sl_vs_simulation(model, geometry, speed_mph=40.0, gains="heumann", pdfs=("gaussian", "trapezoidal"),
                     track_class=6, duration_s=100.0, seeds=(0,), *, dt=0.002, transient_s=5.0, grid="thesis",
                     workers=None, scheduler=None, progress=None, profile_label=None, profile=UNSET) -> StudyResult:
    """The statistical linearization (each density) next to the time simulation (Chapter 5).

    The simulation runs the nonlinear model on ``geometry`` (the wheel/rail table) and the SL uses the describing
    tables ``gains`` (Appendix D); both are the same wheel/rail pair when ``geometry`` is the recovered one.  With
    ``gains=None`` the SL uses the describing functions of ``geometry`` itself (a vehicle whose wheelsets are not
    those of Appendix D).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : numpy.ndarray
        Wheel/rail table of the simulation.
    speed_mph, gains, track_class, grid
        The SL case (``gains``: the Appendix D gain tables, or None for the describing functions of ``geometry``).
    pdfs : sequence of str
        The densities of the SL runs.
    duration_s, seeds, dt, transient_s
        The simulations (their rms pooled over the seeds).
    workers, scheduler, progress
        Where the cases run.
    profile_label : str, optional
        The label of the geometry in the inputs (default: ``gains``).
    profile : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
        Rows per quantity: simulated rms with its 90 % interval (pooled over the seeds), the SL rms per density and
        its difference from the simulation in %; curves: PSDs (SL, simulation with its band, Figures 5.4-5.9) and
        densities (simulation histogram, Gaussian and trapezoidal of the simulated rms, Figures 5.13-5.24).
    """
    profile = renamed("profile", "gains", profile, gains, "heumann")
    sims = _run_simulations(model, geometry, seeds, speed_mph, track_class, duration_s, dt, transient_s, None,
                            workers, scheduler, progress)
    own = {"geometry": geometry} if profile is None else {}
    sls = _run_statlin(model, [_sl_options(profile or "heumann", p, track_class, grid, speed_mph=speed_mph, **own)
                               for p in pdfs], workers, scheduler, progress, "statistical linearizations")
    rows = []
    for k in sims[0]["stats"]:
        st = [s["stats"][k] for s in sims]
        rms = float(np.sqrt(np.mean([x["rms"] ** 2 for x in st])))
        row = {"quantity": k, "simulation_rms": rms,
               "simulation_ci_low": float(np.sqrt(np.mean([x["rms_ci"][0] ** 2 for x in st]))),
               "simulation_ci_high": float(np.sqrt(np.mean([x["rms_ci"][1] ** 2 for x in st]))),
               "simulation_peak": float(max(x["peak"] for x in st))}
        for p, r in zip(pdfs, sls):
            v = r.rms.get(k) if r.status == SLStatus.STABLE else None
            row[f"{p}_rms"] = v
            row[f"{p}_difference_pct"] = None if (v is None or rms == 0) else 100.0 * (v - rms) / rms
        rows.append(row)
    summary = [{"pdf": p, "status": str(r.status), "iterations": r.iterations, "message": r.message,
                "max_abs_difference_pct": max((abs(row[f"{p}_difference_pct"]) for row in rows
                                               if row[f"{p}_difference_pct"] is not None), default=None)}
               for p, r in zip(pdfs, sls)]
    curves = {"psd": {}, "pdf": {}}
    for k in sims[0]["stats"]:
        s0 = sims[0]["psd"][k]
        curves["psd"][k] = {"simulation": s0, **{p: {"frequency_hz": r.frequencies_hz, "psd": r.psd[k]}
                                                 for p, r in zip(pdfs, sls) if r.status == SLStatus.STABLE}}
        curves["pdf"][k] = {"simulation": sims[0]["pdf"][k], "rms": sims[0]["stats"][k]["rms"]}
    clearance = axle_clearance(model)
    inputs = {"model": model.name, "gains": profile, "profile": profile_label or profile, "speed_mph": float(speed_mph),
              "pdfs": list(pdfs), "track_class": track_class, "duration_s": duration_s, "seeds": list(seeds),
              "dt": dt, "grid": grid, "axle_clearance_in": clearance}
    return StudyResult("sl_vs_simulation", inputs, rows, summary, curves)


def hunting_study(model, geometry, speeds_mph, *, initial_excursion=0.2, method="ramp", rate_mph_per_s=0.05,
                  settle_s=30.0, refine=True, floor_in=1e-4, tolerance=0.005, duration_s=30.0,
                  profile_label="custom", parameters=None, workers=None, scheduler=None,
                  progress=None) -> StudyResult:
    """The nonlinear critical speed from the time simulation (docs/nonlinear_critical_speed.md).

    ``method="ramp"`` (default): the ramping method, :func:`railgen.solvers.stability.hunting.ramp_bifurcation`: every
    wheelset released from ``initial_excursion`` at the highest speed, settled onto its limit cycle, the speed ramped
    down slowly to the lowest; the limit-cycle amplitude of every wheelset against speed (the bifurcation diagram),
    and the critical speed where the limit cycle disappears, refined by constant-speed runs from the ramp's hunting
    states.  ``method="disturbed"``: disturbed runs at each speed judged by the trend of their cycle amplitudes
    (:func:`railgen.solvers.stability.hunting.hunting_speed`), bisected.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level.
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table on its own grid, read over its own range; or an array on the model's
        grid).
    speeds_mph : sequence of float
        Increasing speeds: the ramp runs from the last down to the first; the disturbed runs scan them.
    initial_excursion : float
        The disturbance of every wheelset [in].
    method : {"ramp", "disturbed"}
    rate_mph_per_s, settle_s, refine, floor_in, tolerance
        The ramp (:func:`railgen.solvers.stability.hunting.ramp_bifurcation`).
    duration_s : float
        Each disturbed run [s].
    profile_label : str
    parameters : dict, optional
    workers, scheduler, progress
        Where the disturbed runs run.

    Returns
    -------
    StudyResult
        ramp: rows per speed bin (amplitude and frequency per wheelset, verdict); summary {critical_speed_mph,
        collapse_speed_mph, outcome, start_verdict, critical_wheelset, method}; curves {"diagram": every cycle}.
        disturbed: rows per speed {speed_mph, verdict, trend_per_cycle, amplitude_in, frequency_hz, hunting};
        summary {hunting_speed_mph, method}.
    """
    from railgen.solvers.stability.hunting import hunting_speed, ramp_bifurcation
    speeds = speed_range(speeds_mph)
    if method == "ramp":
        d = ramp_bifurcation(model, geometry, speeds[-1], speeds[0], rate_mph_per_s=rate_mph_per_s,
                             initial_excursion=initial_excursion,
                             settle_s=settle_s, refine=refine, floor_in=floor_in, tolerance=tolerance,
                             parameters=parameters)
        inputs = {**d.inputs, "profile": profile_label, "speeds_mph": speeds, "method": "ramp"}
        summary = [{"critical_speed_mph": d.critical_speed_mph, "collapse_speed_mph": d.collapse_speed_mph,
                    "outcome": d.outcome.value, "start_verdict": d.start_verdict,
                    "critical_wheelset": d.critical_wheelset, "method": d.method}]
        dd = d.to_dict(cycles=True)
        return StudyResult("hunting_study", inputs, d.table, summary,
                           {"diagram": {"cycles": dd["cycles"], "critical_speed_mph": d.critical_speed_mph,
                                        "rate_mph_per_s": d.rate_mph_per_s, "inputs": dd["inputs"]},
                            "bisection": d.bisection, "cycle_shape": d.cycle_shape},
                           ["the ramping method on a perfect track: the limit cycle followed down in speed from a "
                            "hunting state; the result is the lowest speed at which that limit cycle exists"])
    if method != "disturbed":
        raise ValueError(f"unknown hunting method {method!r}; known: ramp, disturbed")
    h = hunting_speed(model, geometry, speeds, initial_excursion=initial_excursion, duration_s=duration_s,
                      parameters=parameters, workers=workers, scheduler=scheduler, progress=progress)
    inputs = {**h.inputs, "profile": profile_label, "speeds_mph": h.speeds_mph, "method": "disturbed"}
    return StudyResult("hunting_study", inputs, h.table, [{"hunting_speed_mph": h.hunting_speed_mph,
                                                           "method": h.method}],
                       {"disturbed": h.to_dict(), "bisection": h.bisection},
                       ["disturbed runs on a perfect track: the result depends on the disturbance (limit cycles of "
                        "a nonlinear vehicle can exist below its linear critical speed)"])
