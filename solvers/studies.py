"""Parametric studies of Chapter 6 (and the comparisons of Chapters 3 and 5) as functions with tidy results.

Every study wraps the solvers it is made of (:func:`railgen.solvers.sweep.stability_sweep`,
:class:`railgen.solvers.statlin.StatisticalLinearization`, :func:`railgen.solvers.simulate.simulate`) and runs its
independent cases through :func:`railgen.solvers.parallel.run_cases`: in this process, on local processes (the
default, ``workers=None``) or on a Dask cluster (``scheduler=``), with the same results.  A study returns a
:class:`StudyResult`: a tidy ``table`` (one row per case and quantity, for CSV), a short ``summary``, and ``curves``
for the plots (:mod:`railgen.plots`).

Studies (Section of the seed):

* :func:`speed_sweep` -- least damped mode against speed, critical speed (6.2, Figures 6.3, 6.7);
* :func:`profile_comparison` -- Heumann against new AAR (6.2.1, Figures 6.2, 6.3);
* :func:`track_class_study` -- classes 4-6: truck/carbody acceleration rms and PSDs (6.2.2, Figure 6.4);
* :func:`clearance_study` -- the seven axle-clearance cases of Table 6.2 at 80 mph (6.2.3);
* :func:`breakout_study` -- centreplate breakout torque (6.2.4);
* :func:`hardening_study` -- hardening against linear primary yaw spring (6.2.2);
* :func:`half_vs_full` -- Table 6.1 and Figure 6.1 (6.1);
* :func:`levels_study` -- the same case at several derivation levels and creep laws;
* :func:`monte_carlo` -- simulations on several track realizations, with their spread;
* :func:`sl_vs_simulation` -- SL (Gaussian, trapezoidal) next to the simulation (Chapter 5, Figures 5.4-5.24).
"""
from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .parallel import cached_model, run_cases
from .geometry_gains import axle_clearance
from .fixed_point import SLStatus
from .statlin import statlin
from .sweep import speed_range, stability_sweep
from .track import MPH
from .track import track_class as _track_class

__all__ = ["StudyResult", "STUDIES", "speed_sweep", "profile_comparison", "track_class_study", "clearance_study",
           "TABLE_6_2_CASES", "breakout_study", "hardening_study", "half_vs_full", "levels_study", "monte_carlo",
           "hunting_study", "sweep_curves",
           "sl_vs_simulation"]


@dataclass(frozen=True)
class StudyResult:
    """The result of a study.

    Attributes
    ----------
    name : str
        The study (a key of :data:`STUDIES`).
    inputs : dict
        The case echoed (JSON-ready).
    table : list of dict
        Tidy rows (same keys in every row), the CSV of the study.
    summary : list of dict
        The few numbers the study is for (critical speeds, ratios), one row each.
    curves : dict
        Data of the study's figures (lists of numbers).
    notes : list of str
        What a reader needs to know to read the numbers (choices the seed leaves open).
    """

    name: str
    inputs: dict
    table: list
    summary: list = field(default_factory=list)
    curves: dict = field(default_factory=dict, repr=False)
    notes: list = field(default_factory=list)

    def to_dict(self, curves: bool = False) -> dict:
        """JSON-ready dict; ``curves`` adds the figure data."""
        d = asdict(self)
        if not curves:
            d.pop("curves")
        return _json_ready(d)

    def to_csv(self, path=None) -> str:
        """The table as CSV (written to ``path`` when given); returns the text."""
        buf = io.StringIO()
        cols = list(self.table[0]) if self.table else []
        w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        for row in self.table:
            w.writerow({k: _csv_value(v) for k, v in row.items()})
        text = buf.getvalue()
        if path is not None:
            Path(path).write_text(text)
        return text

    def to_xarray(self):
        """The table as an ``xarray.Dataset``: on the grid (case, speed_mph) for sweeps, else by row number."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("to_xarray needs xarray: pip install xarray (or railgen[test])") from None
        cols = list(self.table[0]) if self.table else []
        attrs = {"study": self.name, "inputs": json.dumps(_json_ready(self.inputs))}

        def num(v):
            return np.nan if v is None else float(v)

        if "case" in cols and "speed_mph" in cols:
            cases = list(dict.fromkeys(r["case"] for r in self.table))
            speeds = sorted({r["speed_mph"] for r in self.table})
            data = {}
            for c in cols:
                if c in ("case", "speed_mph"):
                    continue
                text = any(isinstance(r[c], str) for r in self.table)
                grid = np.full((len(cases), len(speeds)), "" if text else np.nan, dtype=object if text else float)
                for r in self.table:
                    v = r[c]
                    grid[cases.index(r["case"]), speeds.index(r["speed_mph"])] = \
                        ("" if v is None else str(v)) if text else num(v)
                data[c] = (("case", "speed_mph"), grid.astype(str) if text else grid)
            return xr.Dataset(data, coords={"case": [str(c) for c in cases], "speed_mph": speeds}, attrs=attrs)
        data = {}
        for c in cols:
            vals = [r[c] for r in self.table]
            data[c] = ("row", np.array([str(v) for v in vals]) if any(isinstance(v, str) for v in vals)
                       else np.array([num(v) for v in vals]))
        return xr.Dataset(data, attrs=attrs)

    def to_netcdf(self, path) -> str:
        """Write :meth:`to_xarray` as NetCDF (needs xarray; scipy provides the NetCDF-3 writer)."""
        self.to_xarray().to_netcdf(path)
        return str(path)

    def save(self, folder) -> list:
        """Write ``<name>.csv`` and ``<name>.json`` (with the curves) to ``folder``; returns the paths."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        paths = [folder / f"{self.name}.csv", folder / f"{self.name}.json"]
        self.to_csv(paths[0])
        paths[1].write_text(json.dumps(self.to_dict(curves=True), indent=1))
        return paths

    def plot(self, folder) -> list:
        """Write the study's figures (PNG and SVG) to ``folder``; returns the paths (see :mod:`railgen.plots`)."""
        from railgen.plots import plot_study
        return plot_study(self, folder)


def _csv_value(v):
    if isinstance(v, float):
        return "" if not np.isfinite(v) else repr(v)
    return "" if v is None else v


def _json_ready(obj):
    if isinstance(obj, dict):
        return {str(k): _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _json_ready(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    return obj



# --- tasks (module level, so that worker processes and Dask can run them) -----------------------------------------
def _statlin_task(case):
    """One SL at one speed, reached along the branch (:func:`railgen.solvers.statlin.statlin`)."""
    model = cached_model(case["model"])
    return statlin(model, **case["options"])


def _sweep_task(case):
    """One branch in speed with its critical speed (:func:`railgen.solvers.sweep.stability_sweep`)."""
    model = cached_model(case["model"])
    return stability_sweep(model, case["speeds"], **case["options"])


def _simulate_task(case):
    """One simulation and its Chapter 3 statistics (the traces stay in the worker)."""
    from .simulate import simulate
    from .statistics import histogram_pdf, psd, trace_statistics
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
        f, S, lo, hi = psd(x, 1.0 / dt, segment_s=min(10.24, len(x) * dt / 4), average=2)   # ~0.2 Hz bins
        keep = (f > 0) & (f <= 15.0)
        out["psd"][k] = {"frequency_hz": f[keep], "psd": S[keep], "lower90": lo[keep], "upper90": hi[keep]}
        centres, dens, _ = histogram_pdf(x)
        out["pdf"][k] = {"x": centres, "density": dens}
    return out


def _sl_options(profile, pdf, track_class, grid, parameters=None, geometry=None, speed_mph=None):
    o = {"profile": profile, "pdf": pdf, "track_class": track_class, "grid": grid}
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
def sweep_curves(sw) -> dict:
    """The figure data of a :class:`railgen.solvers.sweep.StabilitySweep`: least damped mode against speed, the root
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


def speed_sweep(model, speeds_mph, profile="heumann", pdf="trapezoidal", track_class=6, grid="thesis",
                parameters=None, workers=None, scheduler=None, progress=None, label=None, sweep=None) -> StudyResult:
    """The SL branch against speed: status, least damped and tracked modes, rms, and the critical speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
        Increasing speeds (at least two).
    profile, pdf, track_class, grid, parameters
        The case (:class:`railgen.solvers.statlin.StatisticalLinearization`).
    workers, scheduler, progress
        Where the sweep runs (:func:`railgen.solvers.parallel.run_cases`; one branch is one task).
    label : str, optional
        The case's name in the table.
    sweep : StabilitySweep, optional
        An already computed sweep of this case (the multi-case studies pass theirs).

    Returns
    -------
    StudyResult
        Table rows {case, speed_mph, status, least damped mode (name, real, imag, damping ratio, frequency), the
        kinematic modes' real parts, excursion rms}; summary {case, critical speed, its kind and mode, hysteresis};
        curves with the root locus, the mode shape and the branch.
    """
    speeds = speed_range(speeds_mph)
    opts = _sl_options(profile, pdf, track_class, grid, parameters)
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
    inputs = {"model": model.name, "profile": profile, "pdf": pdf, "track_class": track_class, "grid": grid,
              "parameters": parameters or {}, "speeds_mph": speeds, "start_mph": sw.inputs.get("start_mph")}
    summary = [{"case": label, **_critical_summary(sw), "mode_changes_mph": sw.mode_changes}]
    return StudyResult("speed_sweep", inputs, rows, summary, curves)


def _sweeps(model, speeds_mph, labels, option_list, workers, scheduler, progress, desc):
    """Several cases' branches (in parallel), each as a :func:`speed_sweep` result."""
    speeds = speed_range(speeds_mph)
    sweeps = _run_sweeps(model, speeds, option_list, workers, scheduler, progress, desc)
    return [speed_sweep(model, speeds, o["profile"], o["pdf"], o["track_class"], o["grid"], o.get("parameters"),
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


def profile_comparison(model, speeds_mph, profiles=("new_aar", "heumann"), pdf="trapezoidal", track_class=6,
                       grid="thesis", workers=None, scheduler=None, progress=None) -> StudyResult:
    """Least damped mode against speed for several wheel profiles (Section 6.2.1, Figures 6.2 and 6.3).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
    profiles : sequence of str
        Profiles with Appendix D tables (``heumann``, ``new_aar``).
    pdf, track_class, grid
        The case, as in :func:`speed_sweep`.
    workers, scheduler, progress
        Where the cases run (:func:`railgen.solvers.parallel.run_cases`).

    Returns
    -------
    StudyResult
        The sweeps' rows (``case`` = profile), the critical speed per profile, and in the curves the statistically
        linearized effective conicity lambda(sigma) of each profile (Figure 6.2).
    """
    from .wheel_rail_gains import geometry_gains
    results = _sweeps(model, speeds_mph, list(profiles), [_sl_options(p, pdf, track_class, grid) for p in profiles],
                      workers, scheduler, progress, "profiles")
    conicity = {}
    for p in profiles:
        t = geometry_gains(p, "gaussian" if pdf == "gaussian" else "trapezoidal")
        conicity[p] = {"sigma_in": t.sigma, "lambda": t.gains[:, 0]}
    inputs = {"model": model.name, "profiles": list(profiles), "pdf": pdf, "track_class": track_class, "grid": grid,
              "speeds_mph": speed_range(speeds_mph)}
    return _merge("profile_comparison", inputs, results, extra_curves={"effective_conicity": conicity})


def breakout_study(model, speeds_mph, torques_lbin=(1.0e5, 1.0e4), profile="heumann", pdf="trapezoidal",
                   track_class=6, grid="thesis", workers=None, scheduler=None, progress=None) -> StudyResult:
    """Critical speed against the centreplate breakout torque (Section 6.2.4: 100,000 and 10,000 lb-in).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
    torques_lbin : sequence of float
        Breakout torques [lb in], each positive.
    profile, pdf, track_class, grid, workers, scheduler, progress
        As in :func:`speed_sweep`.

    Returns
    -------
    StudyResult
        Sweep rows per torque (``case`` = "T = ... lb-in") and the critical speed per torque.
    """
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
    inputs = {"model": model.name, "torques_lbin": list(map(float, torques_lbin)), "profile": profile, "pdf": pdf,
              "track_class": track_class, "grid": grid, "speeds_mph": speed_range(speeds_mph)}
    return _merge("breakout_study", inputs, results,
                  summary_extra=[{"breakout_torque_lbin": float(T)} for T in torques_lbin])


def hardening_study(model, speeds_mph, track_classes=(6, 4), profile="heumann", pdf="trapezoidal", grid="thesis",
                    workers=None, scheduler=None, progress=None) -> StudyResult:
    """Critical speed with the hardening primary yaw spring and with a linear one of stiffness k_psi1 (6.2.2).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
    track_classes : sequence of int
        FRA classes, each swept with both springs.
    profile, pdf, grid, workers, scheduler, progress
        As in :func:`speed_sweep`.

    Returns
    -------
    StudyResult
        Sweep rows per (spring, class) and the critical speed of each.
    """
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
    inputs = {"model": model.name, "track_classes": list(track_classes), "profile": profile, "pdf": pdf,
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
    n_w = sum(1 for c in model.coordinates if c.startswith("y_w"))
    n_t = sum(1 for c in model.coordinates if c.startswith("y_t"))
    return n_w // max(n_t, 1)


def clearance_study(model, speed_mph=80.0, cases=None, profile="new_aar", pdf="trapezoidal", track_class=6,
                    grid="thesis", speeds_mph=None, workers=None, scheduler=None, progress=None) -> StudyResult:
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

    Returns
    -------
    StudyResult
        Rows {case, factor_axle_i, clearance_axle_i, status, critical mode and its damping ratio and frequency at
        ``speed_mph``, least damped mode, critical speed and kind, excursion rms}; summary {case, damping_ratio,
        critical_speed_mph, status}.
    """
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
    inputs = {"model": model.name, "speed_mph": float(speed_mph), "profile": profile, "pdf": pdf,
              "track_class": track_class, "grid": grid, "speeds_mph": speeds,
              "cases": {str(k): list(v) for k, v in cases.items()}}
    return StudyResult("clearance_study", inputs, rows, summary, curves,
                       ["Table 6.2's arrows are illegible in the scan: cases 1, 4 and 7 follow the text, the others "
                        "are single-axle +-50 % variations (railgen.solvers.studies.TABLE_6_2_CASES)",
                        "damping_ratio: the tracked mode that becomes unstable at the case's critical speed, at "
                        f"{speed_mph:g} mph (Table 6.2's column)"])


# --- one speed, several cases ---------------------------------------------------------------------------------------
def track_class_study(model, speed_mph=60.0, track_classes=(6, 5, 4), profile="heumann", pdf="trapezoidal",
                      grid="thesis", workers=None, scheduler=None, progress=None) -> StudyResult:
    """Truck and carbody lateral acceleration rms and PSDs on several track classes (6.2.2, Figure 6.4).

    The summary compares the ratio of mean-square truck accelerations with the ratio of the roughness parameters
    A_a, which a linear model would give exactly.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speed_mph : float
    track_classes : sequence of int
        The first is the reference of the ratios.
    profile, pdf, grid, workers, scheduler, progress
        As in :func:`speed_sweep`.

    Returns
    -------
    StudyResult
    """
    results = _run_statlin(model, [_sl_options(profile, pdf, c, grid, speed_mph=speed_mph) for c in track_classes],
                           workers, scheduler, progress, "track classes")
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
              "profile": profile, "pdf": pdf, "grid": grid}
    return StudyResult("track_class_study", inputs, rows, summary, {"acceleration_psd_g": psds})


def half_vs_full(half, full, speed_mph=95.0, profile="new_aar", pdf="trapezoidal", track_class=6, grid="thesis",
                 workers=None, scheduler=None, progress=None) -> StudyResult:
    """Half against full carbody at one speed, laid out as Table 6.1 (and the PSDs of Figure 6.1).

    Rows: excursions and lateral primary strokes of axles 1-3 (front truck; the full carbody's rear truck 4-6),
    the carbody and truck lateral accelerations [g]; columns half, full front, full rear and the differences in %
    relative to the half carbody.  The summary gives each model's least damped mode.

    Parameters
    ----------
    half, full : railgen.models.GeneratedModel
        The two variants of one description.
    speed_mph, profile, pdf, track_class, grid, workers, scheduler, progress
        The case, as in :func:`speed_sweep`.

    Returns
    -------
    StudyResult
    """
    cases = [{"model": str(m.folder), "options": _sl_options(profile, pdf, track_class, grid, speed_mph=speed_mph)}
             for m in (half, full)]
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
    for kind in ("excursion", "lateral_stroke"):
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
    curves = {"psd_lateral_stroke_1": {lab: {"frequency_hz": r.frequencies_hz, "psd": r.psd["lateral_stroke_1"]}
                                       for lab, r, ok in (("half", rh, ok_h), ("full", rf, ok_f)) if ok}}
    inputs = {"half": half.name, "full": full.name, "speed_mph": float(speed_mph), "profile": profile, "pdf": pdf,
              "track_class": track_class, "grid": grid}
    return StudyResult("half_vs_full", inputs, rows, summary, curves)


# --- simulations ------------------------------------------------------------------------------------------------------
def monte_carlo(model, geometry, seeds=(0, 1, 2, 3), speed_mph=40.0, track_class=6, duration_s=60.0, dt=0.002,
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
        As in :func:`railgen.solvers.simulate.simulate`; ``transient_s`` is dropped before the statistics.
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


def sl_vs_simulation(model, geometry, speed_mph=40.0, profile="heumann", pdfs=("gaussian", "trapezoidal"),
                     track_class=6, duration_s=100.0, seeds=(0,), dt=0.002, transient_s=5.0, grid="thesis",
                     workers=None, scheduler=None, progress=None, profile_label=None) -> StudyResult:
    """The statistical linearization (each density) next to the time simulation (Chapter 5).

    The simulation runs the nonlinear model on ``geometry`` (the wheel/rail table) and the SL uses the describing
    tables of ``profile`` (Appendix D); both are the same wheel/rail pair when ``geometry`` is the recovered one.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : numpy.ndarray
        Wheel/rail table of the simulation.
    speed_mph, profile, track_class, grid
        The SL case.
    pdfs : sequence of str
        The densities of the SL runs.
    duration_s, seeds, dt, transient_s
        The simulations (their rms pooled over the seeds).
    workers, scheduler, progress
        Where the cases run.

    Returns
    -------
    StudyResult
        Rows per quantity: simulated rms with its 90 % interval (pooled over the seeds), the SL rms per density and
        its difference from the simulation in %; curves: PSDs (SL, simulation with its band, Figures 5.4-5.9) and
        densities (simulation histogram, Gaussian and trapezoidal of the simulated rms, Figures 5.13-5.24).
    """
    sims = _run_simulations(model, geometry, seeds, speed_mph, track_class, duration_s, dt, transient_s, None,
                            workers, scheduler, progress)
    sls = _run_statlin(model, [_sl_options(profile, p, track_class, grid, speed_mph=speed_mph) for p in pdfs],
                       workers, scheduler, progress, "statistical linearizations")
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
    inputs = {"model": model.name, "profile": profile_label or profile, "speed_mph": float(speed_mph),
              "pdfs": list(pdfs), "track_class": track_class, "duration_s": duration_s, "seeds": list(seeds),
              "dt": dt, "grid": grid, "axle_clearance_in": clearance}
    return StudyResult("sl_vs_simulation", inputs, rows, summary, curves)


def hunting_study(model, geometry, speeds_mph, initial_excursion=0.2, method="ramp", rate_mph_per_s=0.05,
                  settle_s=30.0, refine=True, floor_in=1e-4, tolerance=0.005, duration_s=30.0,
                  profile_label="custom", parameters=None, workers=None, scheduler=None,
                  progress=None) -> StudyResult:
    """The nonlinear critical speed from the time simulation (docs/nonlinear_critical_speed.md).

    ``method="ramp"`` (default): the ramping method, :func:`railgen.solvers.hunting.ramp_bifurcation`: every
    wheelset released from ``initial_excursion`` at the highest speed, settled onto its limit cycle, the speed ramped
    down slowly to the lowest; the limit-cycle amplitude of every wheelset against speed (the bifurcation diagram),
    and the critical speed where the limit cycle disappears, refined by constant-speed runs from the ramp's hunting
    states.  ``method="disturbed"``: disturbed runs at each speed judged by the trend of their cycle amplitudes
    (:func:`railgen.solvers.hunting.hunting_speed`), bisected.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level.
    geometry : numpy.ndarray
        Wheel/rail table on the model's grid.
    speeds_mph : sequence of float
        Increasing speeds: the ramp runs from the last down to the first; the disturbed runs scan them.
    initial_excursion : float
        The disturbance of every wheelset [in].
    method : {"ramp", "disturbed"}
    rate_mph_per_s, settle_s, refine, floor_in, tolerance
        The ramp (:func:`railgen.solvers.hunting.ramp_bifurcation`).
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
    from .hunting import hunting_speed, ramp_bifurcation
    speeds = speed_range(speeds_mph)
    if method == "ramp":
        d = ramp_bifurcation(model, geometry, speeds[-1], speeds[0], rate_mph_per_s, initial_excursion,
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
                            "bisection": d.bisection},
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


def levels_study(geometry_spec="linear:0.05,0.6,0.012", levels=("general", "linear_creep", "thesis", "small_angle"),
                 creep_laws=("linear_kalker", "heuristic_saturation"), speed_mph=40.0, speeds_mph=None,
                 track_class=6, duration_s=30.0, seed=0, out=None, description=None, hunting_speeds_mph=None,
                 hunting_excursion=0.2, workers=None, scheduler=None, progress=None) -> StudyResult:
    """The same case at several derivation levels and creep laws: critical speed and rms per level.

    Each (level, creep law) model of the half carbody is generated (once; regenerated when stale) into ``out``.
    For every model: the nonlinear critical speed by disturbed runs (:func:`railgen.solvers.hunting.hunting_speed`,
    every wheelset released from ``hunting_excursion``), the linear critical speed, from the eigenvalues of the AD
    Jacobian of its nonlinear rhs at rest on the geometry (centred wheelsets: the dead-band springs inside their
    clearance, the centreplate at its zero-rate slope), and the rms of every nonlinearity input from a time
    simulation (same track realization for all).  The summary gives, next to each level, the number of terms its lateral and yaw equations have that the
    thesis level drops and the thesis level has that it drops (``railgen equations --diff LEVEL thesis``).

    Parameters
    ----------
    geometry_spec : str
        A geometry for every model (``conical:``, ``linear:``, a CSV file, or a profile name once recovered).
    levels, creep_laws
        The saturated creep law applies to the ``general`` level only (the other levels are linear in creep).
    hunting_speeds_mph : sequence, optional
        The scan of the disturbed runs (default 20-160 mph by 20).
    hunting_excursion : float
        The disturbance of the disturbed runs [in].
    speeds_mph : sequence, optional
        Speeds bracketing the linear critical speed (default 2-60 mph by 2).  At rest the primary lateral springs
        are inside their clearance and the bolster is free, so this linear critical speed is low; it compares the
        levels' wheel/rail terms, not the vehicle's hunting speed (use the SL sweep at the thesis level for that).

    Returns
    -------
    StudyResult
    """
    from railgen.derivation.compare import diff_levels
    from railgen.derivation.generate import generate
    from railgen.description import default_description
    from railgen.models import ModelError, load_model

    from .simulate import geometry_from_spec
    description = description or default_description()
    folder = Path(out) if out else _models_cache()
    speeds = speed_range(speeds_mph if speeds_mph is not None else np.arange(2.0, 60.1, 2.0))
    combos = [(lv, cl) for lv in levels for cl in (creep_laws if lv == "general" else ("linear_kalker",))]
    models = []
    for lv, cl in combos:
        name = f"{description.name}_half_{lv}" + ("_saturated" if cl == "heuristic_saturation" else "")
        try:
            m = load_model(name, folder=folder)
        except ModelError:
            generate(description, ("half",), lv, folder, creep_law=cl)
            m = load_model(name, folder=folder)
        models.append(m)
    geometry, label = geometry_from_spec(models[0], geometry_spec)
    rows, summary = [], []
    cases = [{"model": str(m.folder), "geometry": geometry, "speed_mph": float(speed_mph),
              "track_class": track_class, "duration_s": float(duration_s), "seed": int(seed), "dt": 0.002,
              "transient_s": 5.0, "parameters": None} for m in models]
    sims = run_cases(_simulate_task, cases, workers=workers, scheduler=scheduler, progress=progress,
                     desc="level simulations")
    curves = {"sweeps": {}}
    from .hunting import hunting_speed
    hunt_speeds = speed_range(hunting_speeds_mph if hunting_speeds_mph is not None else np.arange(20.0, 161.0, 20.0))
    for (lv, cl), m, sim in zip(combos, models, sims):
        crit, reals, _ = _linear_critical_speed(m, speeds, geometry, workers, scheduler, progress)
        hunt = hunting_speed(m, geometry, hunt_speeds, initial_excursion=hunting_excursion, workers=workers,
                             scheduler=scheduler, progress=progress)
        d = diff_levels(lv, "thesis") if lv != "thesis" else None
        count = lambda side: sum(len(v) for v in side.values())  # noqa: E731
        label_m = f"{lv}" + (" (saturated creep)" if cl == "heuristic_saturation" else "")
        s = {"level": lv, "creep_law": cl, "model": m.name, "hunting_speed_mph": hunt.hunting_speed_mph,
             "linear_critical_speed_mph": crit,
             "terms_not_in_thesis": count(d.only_first) if d else 0,
             "thesis_terms_not_here": count(d.only_second) if d else 0,
             "assumptions_differing": list(d.assumptions) if d else []}
        s.update({f"rms_{k}": v["rms"] for k, v in sim["stats"].items()})
        summary.append(s)
        for k, v in sim["stats"].items():
            rows.append({"level": lv, "creep_law": cl, "quantity": k, "rms": v["rms"], "rms_ci_low": v["rms_ci"][0],
                         "rms_ci_high": v["rms_ci"][1], "peak": v["peak"]})
        curves["sweeps"][label_m] = {"speeds_mph": speeds, "max_real": reals, "critical_speed_mph": crit}
    inputs = {"geometry": label, "levels": list(levels), "creep_laws": list(creep_laws), "speed_mph": float(speed_mph),
              "track_class": track_class, "duration_s": duration_s, "seed": seed, "models_folder": str(folder)}
    return StudyResult("levels_study", inputs, rows, summary, curves,
                       [f"hunting speeds: disturbed runs on a perfect track (every wheelset released from "
                        f"{hunting_excursion:g} in); linear critical speeds: eigenvalues of the rhs Jacobian at rest "
                        "(primary lateral springs inside their clearance, bolster free), far below the hunting speeds; "
                        "statistical linearization needs the thesis level, so the rms values come from simulation "
                        "for every level"])


def _models_cache() -> Path:
    import os
    base = Path(os.environ.get("RAILGEN_CACHE", Path.home() / ".cache" / "railgen"))
    return base / "models"


#: the studies by their CLI names
STUDIES = {"speed-sweep": speed_sweep, "profiles": profile_comparison, "track-classes": track_class_study,
           "clearances": clearance_study, "breakout": breakout_study, "hardening": hardening_study,
           "half-vs-full": half_vs_full, "levels": levels_study, "monte-carlo": monte_carlo, "hunting": hunting_study,
           "sl-vs-simulation": sl_vs_simulation}
