"""The same case at several derivation levels and creep laws (models regenerated as needed)."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from railgen.contract import models_cache_dir
from railgen.solvers.parallel import cached_model, run_cases
from railgen.solvers.stability.sweep import speed_range
from railgen.solvers.simulation.track import MPH

from .cases import _simulate_task
from .result import StudyResult

__all__ = ["levels_study", "profile_constants", "ALL_LEVELS"]


def _linear_modes_task(case):
    """Eigenvalues of the rhs Jacobian at rest (centred wheelsets, no input) at one speed."""
    model = cached_model(case["model"])
    jac = model.rhs_jacobian()
    n = len(model.states)
    A = np.array(jac(np.zeros(n), np.zeros(len(model.manifest["inputs"])), model.parameters(),
                     case["speed_mph"] * MPH, case["geometry"])[0])
    return np.linalg.eigvals(A)


def _linear_critical_speed(model, speeds, geometry, workers, scheduler, progress):
    from scipy.optimize import brentq
    cases = [{"model": str(model.folder), "speed_mph": v, "geometry": geometry} for v in speeds]
    eigs = run_cases(_linear_modes_task, cases, workers=workers, scheduler=scheduler, progress=progress,
                     desc=f"{model.name} linear modes")
    # the rigid-body modes of a model at rest (zero eigenvalues within round-off) are not instabilities
    tol = 1e-6

    def rightmost(e):
        e = e[np.abs(e) > tol]
        return float(np.max(e.real))

    reals = [rightmost(e) for e in eigs]
    for k in range(len(speeds) - 1):
        if reals[k] < 0 <= reals[k + 1]:
            f = lambda v: rightmost(_linear_modes_task({"model": str(model.folder), "speed_mph": v,  # noqa: E731
                                                        "geometry": geometry}))
            return float(brentq(f, speeds[k], speeds[k + 1], xtol=0.01)), reals, eigs
    return None, reals, eigs


#: the default levels of the study: the whole ladder of A.8
ALL_LEVELS = ("general", "linear_creep", "thesis", "small_angle", "linear_profile", "conical")


def profile_constants(model, geometry, sigma: float = 0.1) -> dict:
    """The constants of the linear-profile levels (A.8.17) of a geometry: its Gaussian describing gains at an rms
    excursion ``sigma`` [in] (4.47)-(4.51): ``lambda`` the gain of (r_L - r_R)/2, ``Delta`` that of a (delta_L -
    delta_R)/2 (k_Delta1 to first order in the contact angles) and ``a1`` that of a phi (k_phi): the equivalent
    (quasi-linear) profile at that amplitude."""
    from railgen.solvers.sl.geometry_gains import describing_table
    from railgen.solvers.sl.wheel_rail_gains import GAIN_COLUMNS
    t = describing_table(model, geometry, "gaussian", sigmas=[sigma])
    row = dict(zip(GAIN_COLUMNS, t.gains[0]))
    return {"lambda": float(row["lambda"]), "Delta": float(row["k_delta1"]), "a1": float(row["k_phi"])}


def _terms_against_thesis(level: str) -> dict:
    """The terms a level's lateral and yaw equations have that the thesis level drops, and the reverse
    (:func:`railgen.derivation.compare.diff_levels`), counted; and the assumptions they differ by.

    A symbolic derivation of both levels (half a minute): kept in the user cache by the derivation's source hash,
    so that a study, or the next one, derives each level once."""
    if level == "thesis":
        return {"terms_not_in_thesis": 0, "thesis_terms_not_here": 0, "assumptions_differing": []}
    import json

    from railgen.contract import cache_dir
    from railgen.models import derivation_sources_hash
    path = cache_dir() / "level_diffs" / f"{derivation_sources_hash()}.json"
    try:
        known = json.loads(path.read_text())
    except (OSError, ValueError):
        known = {}
    if level not in known:
        from railgen.derivation.compare import diff_levels
        d = diff_levels(level, "thesis")
        known[level] = {"terms_not_in_thesis": sum(len(v) for v in d.only_first.values()),
                        "thesis_terms_not_here": sum(len(v) for v in d.only_second.values()),
                        "assumptions_differing": list(d.assumptions)}
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps(known, indent=1, sort_keys=True))
            os.replace(tmp, path)
        except OSError:
            pass                                   # a read-only cache: derived again next time
    return dict(known[level])


def levels_study(geometry_spec="linear:0.05,0.6,0.012", levels=ALL_LEVELS,
                 creep_laws=("linear_kalker", "heuristic_saturation"), speed_mph=40.0, *, speeds_mph=None,
                 track_class=6, duration_s=30.0, seed=0, out=None, description=None, hunting_speeds_mph=None,
                 hunting_excursion=0.2, sl=True, sl_speeds_mph=None, profile_sigma=0.1, hunting=True,
                 workers=None, scheduler=None, progress=None) -> StudyResult:
    """The same case at several derivation levels and creep laws: SL and simulation, critical speeds, per level.

    Each (level, creep law) model of the half carbody is generated (once; regenerated when stale) into ``out``.
    For every model:

    * the statistical linearization at ``speed_mph`` by the element route (Gaussian gains of the generated
      wheel/rail elements, :mod:`railgen.solvers.sl.element_sl`) on the geometry, and its critical speed, where a
      tracked mode of the SL branch crosses zero (:func:`railgen.solvers.stability.sweep.stability_sweep` over
      ``sl_speeds_mph``);
    * the rms of every nonlinearity input from a time simulation (same track realization for all), with its 90 %
      confidence interval;
    * the nonlinear critical speed by disturbed runs (:func:`railgen.solvers.stability.hunting.hunting_speed`, every
      wheelset released from ``hunting_excursion``);
    * the linear critical speed, from the eigenvalues of the AD Jacobian of its nonlinear rhs at rest on the
      geometry (centred wheelsets: the dead-band springs inside their clearance, the centreplate at its zero-rate
      slope).

    The summary gives, next to each level, the number of terms its lateral and yaw equations have that the thesis
    level drops and the thesis level has that it drops (``railgen equations --diff LEVEL thesis``).

    Parameters
    ----------
    geometry_spec : str
        A geometry for every model (``conical:``, ``linear:``, ``heumann``, a CSV file, or ``pair:``).
    levels, creep_laws
        The nonlinear creep laws (``heuristic_saturation``, ``polach``) apply to the ``general`` level only (the
        other levels are linear in creep).
        A description without the linear-profile constants (``lambda``, ``Delta``, ``a1``) gets them from the
        geometry for the ``linear_profile`` and ``conical`` levels (:func:`profile_constants` at
        ``profile_sigma``; the values are in the study's inputs).
    sl : bool
        Run the SL and its stability sweep (default).
    hunting : bool
        Run the disturbed runs of the nonlinear critical speed (default); False leaves ``hunting_speed_mph`` None.
    sl_speeds_mph : sequence, optional
        The SL branch's speeds (default 30-140 mph by 10).
    hunting_speeds_mph : sequence, optional
        The scan of the disturbed runs (default 20-160 mph by 20).
    hunting_excursion : float
        The disturbance of the disturbed runs [in].
    speeds_mph : sequence, optional
        Speeds bracketing the linear critical speed at rest (default 2-60 mph by 2).  At rest the primary lateral
        springs are inside their clearance and the bolster is free, so this linear critical speed is low; it
        compares the levels' wheel/rail terms, not the vehicle's hunting speed.

    Returns
    -------
    StudyResult
    """
    from railgen.derivation.description import default_description, parse_description
    from railgen.derivation.generate import generate
    from railgen.models import ModelError, creep_law_suffix, load_model
    from railgen.solvers.sl.statlin import statlin
    from railgen.solvers.stability.sweep import stability_sweep

    from .specs import geometry_from_spec
    description = description or default_description()
    folder = Path(out) if out else models_cache_dir()
    speeds = speed_range(speeds_mph if speeds_mph is not None else np.arange(2.0, 60.1, 2.0))
    combos = [(lv, cl) for lv in levels for cl in (creep_laws if lv == "general" else ("linear_kalker",))]

    def model_of(desc, lv, cl):
        name = f"{desc.name}_half_{lv}" + creep_law_suffix(cl)
        try:
            m = load_model(name, folder=folder)
            if m.manifest["description_hash"] == desc.text_hash:
                return m
        except ModelError:
            pass
        generate(desc, ("half",), lv, folder, creep_law=cl)
        return load_model(name, folder=folder)

    first = model_of(description, "thesis", "linear_kalker")
    geometry, label = geometry_from_spec(first, geometry_spec)
    constants = None
    if any(lv in ("linear_profile", "conical") for lv, _ in combos) and not all(
            k in description.parameters for k in ("lambda", "Delta", "a1")):
        constants = profile_constants(first, geometry, profile_sigma)
        raw = dict(description.raw)
        raw["parameters"] = {**raw["parameters"], **{k: round(v, 6) for k, v in constants.items()}}
        profiled = parse_description(raw, f"{description.source} (linear-profile constants of {label})")
    models = [model_of(profiled if constants and lv in ("linear_profile", "conical") else description, lv, cl)
              for lv, cl in combos]
    rows, summary = [], []
    cases = [{"model": str(m.folder), "geometry": geometry, "speed_mph": float(speed_mph),
              "track_class": track_class, "duration_s": float(duration_s), "seed": int(seed), "dt": 0.002,
              "transient_s": 5.0, "parameters": None} for m in models]
    sims = run_cases(_simulate_task, cases, workers=workers, scheduler=scheduler, progress=progress,
                     desc="level simulations")
    curves = {"sweeps": {}, "sl_sweeps": {}}
    from railgen.solvers.stability.hunting import hunting_speed
    hunt_speeds = speed_range(hunting_speeds_mph if hunting_speeds_mph is not None else np.arange(20.0, 161.0, 20.0))
    sl_speeds = speed_range(sl_speeds_mph if sl_speeds_mph is not None else np.arange(30.0, 140.1, 10.0))
    from railgen.solvers.parallel import _progress
    bar = _progress(len(models), progress, "levels")
    for (lv, cl), m, sim in zip(combos, models, sims):
        bar.set_postfix_str(m.name)
        crit, reals, _ = _linear_critical_speed(m, speeds, geometry, workers, scheduler, progress)
        hunt = hunting_speed(m, geometry, hunt_speeds, initial_excursion=hunting_excursion, workers=workers,
                             scheduler=scheduler, progress=progress) if hunting else None
        terms = _terms_against_thesis(lv)
        label_m = lv + {"linear_kalker": "", "heuristic_saturation": " (saturated creep)"}.get(cl, f" ({cl} creep)")
        s = {"level": lv, "creep_law": cl, "model": m.name,
             "hunting_speed_mph": hunt.hunting_speed_mph if hunt is not None else None,
             "linear_critical_speed_mph": crit,
             **terms}
        sl_rms = {}
        if sl:
            res = statlin(m, speed_mph=speed_mph, geometry=geometry, track_class=track_class, route="elements")
            sw = stability_sweep(m, sl_speeds, geometry=geometry, track_class=track_class, route="elements")
            sl_rms = res.rms if res.converged else {}
            s.update({"sl_status": str(res.status), "sl_critical_speed_mph": sw.critical_speed_mph,
                      "sl_critical_mode": (sw.critical or {}).get("mode")})
            curves["sl_sweeps"][label_m] = {"speeds_mph": sl_speeds, "status": sw.status,
                                            "critical_speed_mph": sw.critical_speed_mph}
        s.update({f"rms_{k}": v["rms"] for k, v in sim["stats"].items()})
        s.update({f"sl_rms_{k}": sl_rms.get(k) for k in sim["stats"]} if sl else {})
        summary.append(s)
        for k, v in sim["stats"].items():
            row = {"level": lv, "creep_law": cl, "quantity": k, "rms": v["rms"], "rms_ci_low": v["rms_ci"][0],
                   "rms_ci_high": v["rms_ci"][1], "peak": v["peak"]}
            if sl:
                row["sl_rms"] = sl_rms.get(k)
            rows.append(row)
        curves["sweeps"][label_m] = {"speeds_mph": speeds, "max_real": reals, "critical_speed_mph": crit}
        bar.update()
    bar.close()
    inputs = {"geometry": label, "levels": list(levels), "creep_laws": list(creep_laws), "speed_mph": float(speed_mph),
              "track_class": track_class, "duration_s": duration_s, "seed": seed, "models_folder": str(folder),
              "profile_constants": constants, "sl": bool(sl), "hunting": bool(hunting)}
    notes = [(f"hunting speeds: disturbed runs on a perfect track (every wheelset released from "
              f"{hunting_excursion:g} in); " if hunting else "hunting speeds: not run (hunting=False); ") +
             "linear critical speeds: eigenvalues of the rhs Jacobian at rest "
             "(primary lateral springs inside their clearance, bolster free), far below the hunting speeds"]
    if sl:
        notes.append("SL: the element route (Gaussian gains of the generated wheel/rail elements), at every level; "
                     "its critical speed is where a tracked mode of the SL branch crosses zero.  The Gaussian SL "
                     "underestimates the rms once the flanges are reached (the excursions are then far from "
                     "Gaussian, Section 3.4): compare sl_rms with the simulation's rms and its interval")
    if constants:
        notes.append("linear_profile and conical: the description has no linear-profile constants, so they are the "
                     f"geometry's Gaussian describing gains at {profile_sigma:g} in: " +
                     ", ".join(f"{k} = {v:.4g}" for k, v in constants.items()))
    return StudyResult("levels_study", inputs, rows, summary, curves, notes)
