"""The independent cases studies run (module-level tasks, so that worker processes and Dask can run them)
and the summary columns they share."""
from __future__ import annotations

from railgen.solvers.parallel import cached_model, run_cases
from railgen.solvers.sl.statlin import statlin
from railgen.solvers.stability.sweep import stability_sweep


def _statlin_task(case):
    """One SL at one speed, reached along the branch (:func:`railgen.solvers.sl.statlin.statlin`)."""
    model = cached_model(case["model"])
    return statlin(model, **case["options"])


def _sweep_task(case):
    """One branch in speed with its critical speed (:func:`railgen.solvers.stability.sweep.stability_sweep`)."""
    model = cached_model(case["model"])
    return stability_sweep(model, case["speeds"], **case["options"])


def _simulate_task(case):
    """One simulation and its Chapter 3 statistics (the traces stay in the worker)."""
    from railgen.solvers.simulation.simulate import simulate
    from railgen.solvers.simulation.statistics import histogram_pdf, trace_psd, trace_statistics
    model = cached_model(case["model"])
    sim = simulate(model, case["geometry"], case["speed_mph"], case["track_class"], case["duration_s"],
                   case["seed"], dt=case.get("dt", 0.002), parameters=case.get("parameters"), save_every=1)
    dt = sim.inputs["dt"]
    start = int(round(case.get("transient_s", 5.0) / dt))
    out = {"seed": case["seed"], "stuck_fraction": sim.stuck_fraction, "stats": {}, "psd": {}, "pdf": {}}
    for k, v in sim.z.items():
        x = v[start:]
        s = trace_statistics(x)
        out["stats"][k] = {"rms": s.rms, "rms_ci": list(s.rms_ci), "mean": s.mean, "peak": s.peak,
                           "stationary": bool(s.stationary)}
        out["psd"][k] = trace_psd(x, dt)
        centres, dens, _ = histogram_pdf(x)
        out["pdf"][k] = {"x": centres, "density": dens}
    return out


def _sl_options(gains, pdf, track_class, grid, parameters=None, geometry=None, speed_mph=None):
    o = {"gains": gains, "pdf": pdf, "track_class": track_class, "grid": grid}
    if parameters:
        o["parameters"] = dict(parameters)
    if geometry is not None:
        o["geometry"] = geometry
    if speed_mph is not None:
        o["speed_mph"] = float(speed_mph)
    return o


def _run_statlin(model, option_list, workers, scheduler, progress, desc):
    cases = [{"model": str(model.folder), "options": o} for o in option_list]
    return run_cases(_statlin_task, cases, workers=workers, scheduler=scheduler, progress=progress, desc=desc)


def _run_sweeps(model, speeds, option_list, workers, scheduler, progress, desc):
    cases = [{"model": str(model.folder), "speeds": list(speeds), "options": o} for o in option_list]
    return run_cases(_sweep_task, cases, workers=workers, scheduler=scheduler, progress=progress, desc=desc)


def _ld(ld: dict) -> dict:
    keys = ("real", "imag", "damping_ratio", "frequency_hz")
    return {k: (ld.get(k) if ld else None) for k in keys}


def _critical_summary(sw) -> dict:
    """The critical speed of a sweep as summary columns: speed, kind (crossing or fold), the mode, its frequency."""
    c = sw.critical or {}
    return {"critical_speed_mph": sw.critical_speed_mph, "critical_kind": c.get("kind"), "critical_mode": c.get("mode"),
            "critical_frequency_hz": c.get("frequency_hz"),
            "hysteresis_mph": c.get("hysteresis_mph")}


# --- speed sweeps ---------------------------------------------------------------------------------------------------
