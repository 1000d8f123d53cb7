"""Studies made of SL branches in speed: the speed sweep, profiles, breakout torque, hardening, clearances,
track classes, half against full carbody (Chapter 6 of the seed)."""
from __future__ import annotations

import numpy as np

from railgen.solvers.sl.fixed_point import SLStatus
from railgen.solvers.stability.sweep import speed_range
from railgen.solvers.parallel import run_cases
from railgen.solvers.simulation.track import track_class as _track_class

from railgen.solvers._compat import UNSET, renamed

from .cases import _critical_summary, _statlin_task, _ld, _run_statlin, _run_sweeps, _sl_options
from .result import StudyResult

__all__ = ["sweep_curves", "speed_sweep", "profile_comparison", "breakout_study", "hardening_study",
           "clearance_study", "TABLE_6_2_CASES", "track_class_study", "half_vs_full"]


def sweep_curves(sw) -> dict:
    """The figure data of a :class:`railgen.solvers.stability.sweep.StabilitySweep`: least damped mode against speed, the root
    locus, the least damped mode's shape at the last stable speed, and the tracked modes along the branch."""
    speeds = list(sw.speeds_mph)
    stable = [k for k, s in enumerate(sw.status) if s == "stable"]
    near = stable[-1] if stable else None
    return {"speeds_mph": speeds,
            "damping_ratio": [r["damping_ratio"] for r in sw.least_damped],
            "frequency_hz": [r["frequency_hz"] for r in sw.least_damped],
            "converged": [s in ("stable", "unstable") for s in sw.status],
            "status": list(sw.status),
            "critical_speed_mph": sw.critical_speed_mph,
            "critical": sw.critical,
            "eigenvalues": [None if e is None else np.column_stack([e.real, e.imag]) for e in sw.eigenvalues],
            "mode_shape": None if near is None else sw.mode_shapes[near],
            "mode_shape_speed_mph": None if near is None else speeds[near],
            "modes": sw.modes,
            "branch": sw.branch}


def _gains_or_geometry(label, geometry) -> dict:
    """The inputs' ``gains`` (the Appendix D tables) or ``geometry`` (the label of a geometry table), one of them."""
    return {"gains": None, "geometry": label} if geometry is not None else {"gains": label, "geometry": None}


def speed_sweep(model, speeds_mph, gains="heumann", pdf="trapezoidal", track_class=6, grid="thesis", *,
                parameters=None, workers=None, scheduler=None, progress=None, label=None, sweep=None,
                geometry=None, geometry_label=None, profile=UNSET) -> StudyResult:
    """The SL branch against speed: status, least damped and tracked modes, rms, and the critical speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
        Increasing speeds (at least two).
    gains, pdf, track_class, grid, parameters
        The case (:class:`railgen.solvers.sl.statlin.StatisticalLinearization`): ``gains`` the Appendix D gain tables.
    workers, scheduler, progress
        Where the sweep runs (:func:`railgen.solvers.parallel.run_cases`; one branch is one task).
    label : str, optional
        The case's name in the table.
    sweep : StabilitySweep, optional
        An already computed sweep of this case (the multi-case studies pass theirs).
    geometry : numpy.ndarray, optional
        A wheel/rail geometry table (:func:`railgen.studies.specs.geometry_from_spec`) whose describing functions
        replace the Appendix D tables: needed by a vehicle whose wheelsets are not those of Appendix D.
    geometry_label : str, optional
        How the geometry is named in the tables (default ``custom geometry``).

    profile : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
        Table rows {case, speed_mph, status, least damped mode (name, real, imag, damping ratio, frequency), the
        kinematic modes' real parts, excursion rms}; summary {case, critical speed, its kind and mode, hysteresis};
        curves with the root locus, the mode shape and the branch.
    """
    profile = renamed("profile", "gains", profile, gains, "heumann")
    speeds = speed_range(speeds_mph)
    opts = _sl_options(profile, pdf, track_class, grid, parameters, geometry=geometry)
    if geometry is not None:
        profile = geometry_label or "custom geometry"
    if sweep is None:
        (sweep,) = _run_sweeps(model, speeds, [opts], workers, scheduler, progress, f"{model.name} branch")
    sw = sweep
    label = label or f"{model.name} {profile} {pdf} class {track_class}"
    kin = [k for k in sw.modes if k.startswith("kinematic")]
    rows = []
    for k, (v, st, r) in enumerate(zip(speeds, sw.status, sw.least_damped)):
        row = {"case": label, "speed_mph": v, "status": st, "least_damped_mode": r["mode"],
               **{key: r[key] for key in ("real", "imag", "damping_ratio", "frequency_hz")}}
        row.update({f"real_{m}": sw.modes[m]["real"][k] for m in kin})
        row.update({f"rms_{z}": sw.rms[z][k] for z in sw.rms if z.startswith("excursion")})
        rows.append(row)
    curves = {"sweeps": {label: sweep_curves(sw)}}
    inputs = {"model": model.name, **_gains_or_geometry(profile, geometry),
              "profile": profile, "pdf": pdf, "track_class": track_class, "grid": grid,
              "parameters": parameters or {}, "speeds_mph": speeds, "start_mph": sw.inputs.get("start_mph")}
    summary = [{"case": label, **_critical_summary(sw), "mode_changes_mph": sw.mode_changes}]
    return StudyResult("speed_sweep", inputs, rows, summary, curves)


def _sweeps(model, speeds_mph, labels, option_list, workers, scheduler, progress, desc):
    """Several cases' branches (in parallel), each as a :func:`speed_sweep` result."""
    speeds = speed_range(speeds_mph)
    sweeps = _run_sweeps(model, speeds, option_list, workers, scheduler, progress, desc)
    return [speed_sweep(model, speeds, o["gains"], o["pdf"], o["track_class"], o["grid"], parameters=o.get("parameters"),
                        label=lab, sweep=sw) for lab, o, sw in zip(labels, option_list, sweeps)]


def _merge(name, inputs, results, notes=(), extra_curves=None, summary_extra=None):
    """Several sweeps as one study: tables concatenated, summaries listed, curves merged."""
    table, summary, sweeps = [], [], {}
    for r in results:
        table += r.table
        summary += r.summary
        sweeps.update(r.curves["sweeps"])
    if summary_extra:
        for s, extra in zip(summary, summary_extra):
            s.update(extra)
    curves = {"sweeps": sweeps, **(extra_curves or {})}
    return StudyResult(name, inputs, table, summary, curves, list(notes))


def profile_comparison(model, speeds_mph, gains=("new_aar", "heumann"), pdf="trapezoidal", track_class=6,
                       grid="thesis", *, workers=None, scheduler=None, progress=None, profiles=UNSET) -> StudyResult:
    """Least damped mode against speed for several wheel profiles (Section 6.2.1, Figures 6.2 and 6.3).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
    gains : sequence of str
        Profiles with Appendix D tables (``heumann``, ``new_aar``).
    pdf, track_class, grid
        The case, as in :func:`speed_sweep`.
    workers, scheduler, progress
        Where the cases run (:func:`railgen.solvers.parallel.run_cases`).

    profiles : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
        The sweeps' rows (``case`` = profile), the critical speed per profile, and in the curves the statistically
        linearized effective conicity lambda(sigma) of each profile (Figure 6.2).
    """
    profiles = renamed("profiles", "gains", profiles, gains, ("new_aar", "heumann"))
    from railgen.solvers.sl.wheel_rail_gains import geometry_gains
    results = _sweeps(model, speeds_mph, list(profiles), [_sl_options(p, pdf, track_class, grid) for p in profiles],
                      workers, scheduler, progress, "profiles")
    conicity = {}
    for p in profiles:
        t = geometry_gains(p, "gaussian" if pdf == "gaussian" else "trapezoidal")
        conicity[p] = {"sigma_in": t.sigma, "lambda": t.gains[:, 0]}
    inputs = {"model": model.name, "gains": list(profiles), "profiles": list(profiles), "pdf": pdf, "track_class": track_class, "grid": grid,
              "speeds_mph": speed_range(speeds_mph)}
    return _merge("profile_comparison", inputs, results, extra_curves={"effective_conicity": conicity})


def breakout_study(model, speeds_mph, torques_lbin=(1.0e5, 1.0e4), gains="heumann", pdf="trapezoidal",
                   track_class=6, grid="thesis", *, workers=None, scheduler=None, progress=None,
                   profile=UNSET) -> StudyResult:
    """Critical speed against the centreplate breakout torque (Section 6.2.4: 100,000 and 10,000 lb-in).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
    torques_lbin : sequence of float
        Breakout torques [lb in], each positive.
    gains, pdf, track_class, grid, workers, scheduler, progress
        As in :func:`speed_sweep`.

    profile : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
        Sweep rows per torque (``case`` = "T = ... lb-in") and the critical speed per torque.
    """
    profile = renamed("profile", "gains", profile, gains, "heumann")
    names = {info["parameters"]["breakout"] for info in model.manifest["nonlinear_elements"].values()
             if info["kind"] == "coulomb"}
    if not names:
        raise ValueError(f"model {model.name} has no Coulomb centreplate: no breakout torque to vary")
    for T in torques_lbin:
        if not T > 0:
            raise ValueError(f"a breakout torque must be positive, got {T}")
    results = _sweeps(model, speeds_mph, [f"T = {T:g} lb-in" for T in torques_lbin],
                      [_sl_options(profile, pdf, track_class, grid, {n: float(T) for n in names}) for T in torques_lbin],
                      workers, scheduler, progress, "breakout torques")
    inputs = {"model": model.name, "torques_lbin": list(map(float, torques_lbin)), "gains": profile,
              "profile": profile, "pdf": pdf,
              "track_class": track_class, "grid": grid, "speeds_mph": speed_range(speeds_mph)}
    return _merge("breakout_study", inputs, results,
                  summary_extra=[{"breakout_torque_lbin": float(T)} for T in torques_lbin])


def hardening_study(model, speeds_mph, track_classes=(6, 4), gains="heumann", pdf="trapezoidal", grid="thesis", *,
                    workers=None, scheduler=None, progress=None, profile=UNSET) -> StudyResult:
    """Critical speed with the hardening primary yaw spring and with a linear one of stiffness k_psi1 (6.2.2).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
    track_classes : sequence of int
        FRA classes, each swept with both springs.
    gains, pdf, grid, workers, scheduler, progress
        As in :func:`speed_sweep`.

    profile : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
        Sweep rows per (spring, class) and the critical speed of each.
    """
    profile = renamed("profile", "gains", profile, gains, "heumann")
    springs = [info["parameters"] for info in model.manifest["nonlinear_elements"].values()
               if info["kind"] == "hardening_spring"]
    if not springs:
        raise ValueError(f"model {model.name} has no hardening spring")
    P = dict(zip(model.parameter_names, model.parameters()))
    linear = {s["stiffness_outside"]: float(P[s["stiffness"]]) for s in springs}
    labels, opts, extra = [], [], []
    for spring, params in (("hardening", None), ("linear", linear)):
        for c in track_classes:
            labels.append(f"{spring} yaw spring, class {c}")
            opts.append(_sl_options(profile, pdf, c, grid, params))
            extra.append({"spring": spring, "track_class": c})
    results = _sweeps(model, speeds_mph, labels, opts, workers, scheduler, progress, "yaw springs")
    inputs = {"model": model.name, "track_classes": list(track_classes), "gains": profile,
              "profile": profile, "pdf": pdf,
              "grid": grid, "speeds_mph": speed_range(speeds_mph)}
    return _merge("hardening_study", inputs, results, summary_extra=extra,
                  notes=["linear: the yaw spring's outer stiffness k_psi2 set to its inner one k_psi1 (the thesis's "
                         "'linear spring with a stiffness of k_psi1')"])


# --- Table 6.2 ------------------------------------------------------------------------------------------------------
#: the axle-clearance factors (axle 1, 2, 3) of Table 6.2.  The scan's arrows are illegible; the text fixes case 1
#: (nominal 0.18756 in at every axle), case 7 (leading and trailing -50 %, middle +50 %) and that cases 4 and 7
#: differ in the third axle only.  The others are the single-axle variations, named here as the choice made.
TABLE_6_2_CASES = {1: (1.0, 1.0, 1.0), 2: (1.5, 1.0, 1.0), 3: (0.5, 1.0, 1.0), 4: (0.5, 1.5, 1.0),
                   5: (1.0, 1.5, 1.0), 6: (1.0, 1.0, 0.5), 7: (0.5, 1.5, 0.5)}


def _wheelsets_per_truck(model) -> int:
    return model.n_axles // max(model.n_trucks, 1)


def clearance_study(model, speed_mph=80.0, cases=None, gains="new_aar", pdf="trapezoidal", track_class=6,
                    grid="thesis", *, speeds_mph=None, workers=None, scheduler=None, progress=None,
                    profile=UNSET) -> StudyResult:
    """The axle-clearance cases of Table 6.2: "the damping value of the mode which becomes unstable at the critical
    speed", at one speed (80 mph), with each case's critical speed.

    Every case is followed as a branch in speed (``speeds_mph``, which must include ``speed_mph``); the tracked mode
    that crosses at the case's critical speed (or whose branch the solution jumps to at a fold) is the one whose
    damping is reported at ``speed_mph``, next to the least damped mode there.

    Parameters
    ----------
    cases : dict, optional
        case -> clearance factors per axle of a truck (default :data:`TABLE_6_2_CASES`).
    speeds_mph : sequence, optional
        The branch's speeds (default 30 to 130 mph by 5, with ``speed_mph``).

    profile : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
        Rows {case, factor_axle_i, clearance_axle_i, status, critical mode and its damping ratio and frequency at
        ``speed_mph``, least damped mode, critical speed and kind, excursion rms}; summary {case, damping_ratio,
        critical_speed_mph, status}.
    """
    profile = renamed("profile", "gains", profile, gains, "new_aar")
    cases = dict(TABLE_6_2_CASES if cases is None else cases)
    per_truck = _wheelsets_per_truck(model)
    names = {}
    for info in model.manifest["nonlinear_elements"].values():
        if info["kind"] == "deadband_spring":
            i = int(info["parameters"]["clearance"].rsplit("_", 1)[1])
            names[i] = info["parameters"]["clearance"]
    if not names:
        raise ValueError(f"model {model.name} has no dead-band primary lateral springs (axle clearances)")
    P = dict(zip(model.parameter_names, model.parameters()))
    speeds = sorted(set(np.round(np.arange(30.0, 130.1, 5.0), 10)) | {float(speed_mph)}) if speeds_mph is None \
        else speed_range(speeds_mph)
    if float(speed_mph) not in speeds:
        raise ValueError(f"speeds_mph must include speed_mph ({speed_mph:g} mph)")

    def overrides(factors):
        if len(factors) != per_truck:
            raise ValueError(f"a clearance case needs one factor per axle of a truck ({per_truck}), got {factors}")
        return {nm: float(P[nm] * factors[(i - 1) % per_truck]) for i, nm in names.items()}

    keys = sorted(cases)
    results = _sweeps(model, speeds, [f"case {c}" for c in keys],
                      [_sl_options(profile, pdf, track_class, grid, overrides(cases[c])) for c in keys],
                      workers, scheduler, progress, "clearance cases")
    rows, curves = [], {"sweeps": {}}
    at = speeds.index(float(speed_mph))
    for c, st in zip(keys, results):
        sc = st.curves["sweeps"][f"case {c}"]
        curves["sweeps"][f"case {c}"] = sc
        crit = sc["critical"] or {}
        mode = crit.get("mode")
        tracked = sc["modes"].get(mode) if mode else None
        r = st.table[at]
        row = {"case": c}
        row.update({f"factor_axle_{k + 1}": float(f) for k, f in enumerate(cases[c])})
        row.update({f"clearance_axle_{k + 1}_in": float(P[names[k + 1]] * f) for k, f in enumerate(cases[c])})
        row.update({"status": r["status"], "critical_mode": mode,
                    "damping_ratio": None if tracked is None else tracked["damping_ratio"][at],
                    "frequency_hz": None if tracked is None else tracked["frequency_hz"][at],
                    "least_damped_mode": r["least_damped_mode"], "least_damped_damping_ratio": r["damping_ratio"],
                    "critical_speed_mph": crit.get("speed_mph"), "critical_kind": crit.get("kind")})
        row.update({f"rms_excursion_{i}": r.get(f"rms_excursion_{i}") for i in sorted(names)})
        rows.append(row)
    summary = [{"case": r["case"], "damping_ratio": r["damping_ratio"], "critical_mode": r["critical_mode"],
                "critical_speed_mph": r["critical_speed_mph"], "status": r["status"]} for r in rows]
    inputs = {"model": model.name, "speed_mph": float(speed_mph), "gains": profile,
              "profile": profile, "pdf": pdf,
              "track_class": track_class, "grid": grid, "speeds_mph": speeds,
              "cases": {str(k): list(v) for k, v in cases.items()}}
    return StudyResult("clearance_study", inputs, rows, summary, curves,
                       ["Table 6.2's arrows are illegible in the scan: cases 1, 4 and 7 follow the text, the others "
                        "are single-axle +-50 % variations (railgen.studies.TABLE_6_2_CASES)",
                        "damping_ratio: the tracked mode that becomes unstable at the case's critical speed, at "
                        f"{speed_mph:g} mph (Table 6.2's column)"])


# --- one speed, several cases ---------------------------------------------------------------------------------------
def track_class_study(model, speed_mph=60.0, track_classes=(6, 5, 4), gains="heumann", pdf="trapezoidal",
                      grid="thesis", *, workers=None, scheduler=None, progress=None, geometry=None,
                      geometry_label=None, profile=UNSET) -> StudyResult:
    """Truck and carbody lateral acceleration rms and PSDs on several track classes (6.2.2, Figure 6.4).

    The summary compares the ratio of mean-square truck accelerations with the ratio of the roughness parameters
    A_a, which a linear model would give exactly.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speed_mph : float
    track_classes : sequence of int
        The first is the reference of the ratios.
    gains, pdf, grid, workers, scheduler, progress, geometry, geometry_label
        As in :func:`speed_sweep`.

    profile : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
    """
    profile = renamed("profile", "gains", profile, gains, "heumann")
    results = _run_statlin(model, [_sl_options(profile, pdf, c, grid, geometry=geometry, speed_mph=speed_mph)
                                   for c in track_classes], workers, scheduler, progress, "track classes")
    if geometry is not None:
        profile = geometry_label or "custom geometry"
    ref_class = track_classes[0]
    ref = results[0]
    rows, psds, summary = [], {}, []
    labels = [k for r in results for k in r.acceleration_rms_g] or ["truck_1", "carbody"]
    labels = list(dict.fromkeys(labels))
    for c, res in zip(track_classes, results):
        A = _track_class(c).A_a
        ok = res.status == SLStatus.STABLE
        row = {"track_class": c, "A_a": A, "status": str(res.status), **_ld(res.least_damped)}
        row.update({f"acceleration_rms_g_{k}": res.acceleration_rms_g.get(k) if ok else None for k in labels})
        rows.append(row)
        if ok:
            psds[f"class {c}"] = {"frequency_hz": res.frequencies_hz, **res.acceleration_psd_g}
        both = ok and ref.status == SLStatus.STABLE
        # every class shows in the summary: without a stationary solution its ratios are None, with its status
        summary.append({"track_class": c, "status": str(res.status),
                        "A_ratio_to_class_%d" % ref_class: A / _track_class(ref_class).A_a,
                        **{f"mean_square_ratio_{k}": ((res.acceleration_rms_g[k] / ref.acceleration_rms_g[k]) ** 2
                                                      if both else None) for k in labels}})
    inputs = {"model": model.name, "speed_mph": float(speed_mph), "track_classes": list(track_classes),
              **_gains_or_geometry(profile, geometry),
              "profile": profile, "pdf": pdf, "grid": grid}
    return StudyResult("track_class_study", inputs, rows, summary, {"acceleration_psd_g": psds})


def half_vs_full(half, full, speed_mph=95.0, gains="new_aar", pdf="trapezoidal", track_class=6, grid="thesis", *,
                 workers=None, scheduler=None, progress=None, geometry=None, geometry_label=None,
                 profile=UNSET) -> StudyResult:
    """Half against full carbody at one speed, laid out as Table 6.1 (and the PSDs of Figure 6.1).

    Rows: excursions and lateral primary strokes of axles 1-3 (front truck; the full carbody's rear truck 4-6),
    the carbody and truck lateral accelerations [g]; columns half, full front, full rear and the differences in %
    relative to the half carbody.  The summary gives each model's least damped mode.

    Parameters
    ----------
    half, full : railgen.models.GeneratedModel
        The two variants of one description.
    speed_mph, gains, pdf, track_class, grid, workers, scheduler, progress, geometry, geometry_label
        The case, as in :func:`speed_sweep`.

    profile : optional
        Deprecated name of ``gains``.

    Returns
    -------
    StudyResult
    """
    profile = renamed("profile", "gains", profile, gains, "new_aar")
    cases = [{"model": str(m.folder), "options": _sl_options(profile, pdf, track_class, grid, geometry=geometry,
                                                            speed_mph=speed_mph)} for m in (half, full)]
    if geometry is not None:
        profile = geometry_label or "custom geometry"
    rh, rf = run_cases(_statlin_task, cases, workers=workers, scheduler=scheduler, progress=progress,
                       desc="half and full carbody")
    per_truck = _wheelsets_per_truck(half)

    def pct(a, b):
        return None if (a is None or b is None or a == 0) else 100.0 * (b - a) / a

    rows = []
    ok_h, ok_f = rh.status == SLStatus.STABLE, rf.status == SLStatus.STABLE
    hr = rh.rms if ok_h else {}
    fr = rf.rms if ok_f else {}
    ha = rh.acceleration_rms_g if ok_h else {}
    fa = rf.acceleration_rms_g if ok_f else {}
    kinds = [k for k in ("excursion", "lateral_stroke") if f"{k}_1" in half.nonlinearity_inputs]
    for kind in kinds:
        for i in range(1, per_truck + 1):
            h, f1, f2 = hr.get(f"{kind}_{i}"), fr.get(f"{kind}_{i}"), fr.get(f"{kind}_{i + per_truck}")
            rows.append({"quantity": f"{kind}_{i} ({i + per_truck}) [in]", "half": h, "full_front": f1,
                         "full_rear": f2, "difference_front_pct": pct(h, f1), "difference_rear_pct": pct(h, f2)})
    h = ha.get("carbody")
    rows.append({"quantity": "carbody acceleration [g]", "half": h, "full_front": fa.get("carbody"),
                 "full_rear": None, "difference_front_pct": pct(h, fa.get("carbody")), "difference_rear_pct": None})
    h = ha.get("truck_1")
    f1, f2 = fa.get("truck_1"), fa.get("truck_2")
    rows.append({"quantity": "truck acceleration [g]", "half": h, "full_front": f1, "full_rear": f2,
                 "difference_front_pct": pct(h, f1), "difference_rear_pct": pct(h, f2)})
    summary = [{"model": m.name, "status": str(r.status), "message": r.message, **_ld(r.least_damped)}
               for m, r in ((half, rh), (full, rf))]
    shown = f"{kinds[-1]}_1"                  # Figure 6.1: the primary lateral stroke (or the excursion)
    curves = {f"psd_{shown}": {lab: {"frequency_hz": r.frequencies_hz, "psd": r.psd[shown]}
                               for lab, r, ok in (("half", rh, ok_h), ("full", rf, ok_f)) if ok}}
    inputs = {"half": half.name, "full": full.name, "speed_mph": float(speed_mph), **_gains_or_geometry(profile, geometry),
              "profile": profile, "pdf": pdf,
              "track_class": track_class, "grid": grid}
    return StudyResult("half_vs_full", inputs, rows, summary, curves)


# --- simulations ------------------------------------------------------------------------------------------------------
