"""``railgen reproduce``: the thesis's cases of Chapters 3, 5 and 6 run end to end, written up as a report.

The report (``report.md`` with the figures and CSV tables beside it) puts railgen's numbers next to the numbers of
the seed that are visible in this copy (``railgen/data/thesis_visible_results.csv``) with their differences; every
railgen number in it comes from the run.  Held-out results of the seed are neither shown nor guessed.
"""
from __future__ import annotations

import csv
import time
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

__all__ = ["Report", "reproduce", "vehicle_report", "thesis_visible_results", "SDP40_ONLY"]

#: the parts of the thesis report that belong to the SDP40 alone, and why (``reproduce`` for another vehicle skips
#: them and says so)
SDP40_ONLY = {
    "Tables 5.1, 5.2 and Figures 5.4-5.24": "the thesis's SL and simulation numbers are the SDP40's, with the "
                                           "Appendix D gain tables of its wheels",
    "Table 6.1 (half against full carbody)": "the thesis's numbers of the SDP40",
    "Table 6.2 (axle clearances)": "needs dead-band primary lateral springs (lateral_stroke_i)",
    "6.2.4 (centreplate breakout torque)": "needs a centreplate Coulomb element (bolster_yaw_rate_t)",
    "6.2.2 hardening primary yaw spring": "needs hardening primary yaw springs (yaw_stroke_i)",
    "6.2.1 Heumann against new AAR": "the Appendix D tables belong to the SDP40's wheels",
}


@dataclass(frozen=True)
class Report:
    """What ``reproduce`` wrote.

    Attributes
    ----------
    report : str
        Path of report.md.
    figures, tables : list of str
        Paths of the figures (PNG; each has an SVG twin) and CSV tables.
    comparisons : list of dict
        Every railgen number set against a visible thesis number: {key, thesis, railgen, difference_pct}.
    seconds : float
        Wall time of the run.
    """

    report: str
    figures: list
    tables: list
    comparisons: list = field(default_factory=list)
    seconds: float = 0.0
    quick: bool = False

    def to_dict(self) -> dict:
        return {"report": self.report, "figures": self.figures, "tables": self.tables,
                "comparisons": self.comparisons, "seconds": self.seconds, "quick": self.quick}


def thesis_visible_results() -> dict:
    """The seed's visible result numbers: key -> (value, unit, source)."""
    text = resources.files("railgen").joinpath("data/thesis_visible_results.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    return {r["key"]: (float(r["value"]), r["unit"], r["source"]) for r in rows}


def _md_table(rows, cols=None, fmt="{:.5g}") -> str:
    if not rows:
        return "(no rows)\n"
    cols = cols or list(dict.fromkeys(k for r in rows for k in r))

    def cell(v):
        if v is None or (isinstance(v, float) and not np.isfinite(v)):
            return "-"
        if isinstance(v, (float, np.floating)):
            return fmt.format(v)
        return str(v)

    out = "| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n"
    for r in rows:
        out += "| " + " | ".join(cell(r.get(c)) for c in cols) + " |\n"
    return out


class _Writer:
    """A report being written to ``out``: report.md, figures/ and tables/."""

    def __init__(self, out):
        self.out = Path(out)
        self.figures_dir = self.out / "figures"
        self.figures_dir.mkdir(parents=True, exist_ok=True)
        self.md, self.figures, self.tables, self.comparisons = [], [], [], []
        self.ref = thesis_visible_results()

    def finish(self, seconds: float, quick: bool) -> Report:
        report = self.out / "report.md"
        report.write_text("".join(self.md))
        return Report(str(report), self.figures, self.tables, self.comparisons, seconds, quick)

    def h(self, text, level=2):
        self.md.append(f"\n{'#' * level} {text}\n")

    def p(self, text):
        self.md.append(text + "\n")

    def table(self, rows, cols=None):
        self.md.append(_md_table(rows, cols))

    def csv(self, result_or_rows, stem):
        path = self.out / "tables" / f"{stem}.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        if hasattr(result_or_rows, "to_csv"):
            result_or_rows.to_csv(path)
        else:
            rows = result_or_rows
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(dict.fromkeys(k for r in rows for k in r)), lineterminator="\n")
                w.writeheader()
                w.writerows(rows)
        self.tables.append(str(path))
        self.p(f"Table: [`tables/{stem}.csv`](tables/{stem}.csv)")

    def figures_of(self, paths, caption):
        for p in paths:
            p = Path(p)
            if p.suffix == ".png":
                rel = p.relative_to(self.out)
                self.figures.append(str(p))
                self.md.append(f"![{caption}: {p.stem}]({rel})\n")

    def compare(self, key, value, label=None):
        ref = self.ref[key][0]
        diff = None if value is None else 100.0 * (value - ref) / ref
        row = {"quantity": label or key, "thesis": ref, "railgen": value, "difference_%": diff,
               "source": self.ref[key][2]}
        self.comparisons.append({"key": key, "thesis": ref, "railgen": value, "difference_pct": diff})
        return row


def reproduce(out, *, quick: bool = False, workers=None, scheduler=None, progress=None) -> Report:
    """Run the thesis's cases and write the report to ``out``.

    Parameters
    ----------
    out : path
        Report folder (report.md, figures/, tables/).
    quick : bool
        Coarser speed grids (10 mph) and shorter simulations (60 s); finishes in a few minutes.
    workers, scheduler, progress
        Where the cases run (:func:`railgen.solvers.parallel.run_cases`).

    Returns
    -------
    Report
    """
    from railgen.models import default_model_name, load_model
    from railgen.plots import plot_describing_functions
    from railgen import studies as S
    from railgen.studies.specs import geometry_from_spec
    from railgen.solvers.sl.statlin import statlin

    t0 = time.perf_counter()
    W = _Writer(out)
    out, figs = W.out, W.figures_dir
    par = {"workers": workers, "scheduler": scheduler, "progress": progress}
    half, full = load_model(default_model_name("half")), load_model(default_model_name("full"))
    step = 10.0 if quick else 5.0
    speeds = list(np.arange(30.0, 130.0 + step / 2, step))
    sim_40, sim_60 = (60.0, 60.0) if quick else (100.0, 84.0)

    W.md.append("# railgen reproduces Arslan (MIT 1980)\n")
    W.p(f"Generated by `railgen reproduce{' --quick' if quick else ''}`. Models: `{half.name}`, `{full.name}` "
        "(thesis level). Every railgen number below comes from this run; the thesis's numbers are those visible "
        "in the seed (its held-out results are not shown). Speeds of sweeps: "
        f"{speeds[0]:g}-{speeds[-1]:g} mph by {step:g}; frequency grid: the thesis's (0.4-10 Hz, 50 points).")

    # --- Chapter 5: Gaussian SL ---------------------------------------------------------------------------------
    W.h("Chapter 5: Gaussian statistical linearization (Tables 5.1, 5.2)")
    names = ["excursion_1", "excursion_2", "excursion_3", "lateral_stroke_1", "lateral_stroke_2", "lateral_stroke_3"]
    sl = {}
    for v, tab in ((40, "table_5_1"), (60, "table_5_2")):
        for pdf in ("gaussian", "trapezoidal", "trapezoidal_gaussian"):
            sl[(v, pdf)] = statlin(half, gains="heumann", pdf=pdf, speed_mph=v, track_class=6, grid="thesis")
        r = sl[(v, "gaussian")]
        rows = [W.compare(f"{tab}_gaussian_{n}", r.rms.get(n), n) for n in names]
        rows.append(W.compare(f"iterations_gaussian_{v}", float(r.iterations), "iterations"))
        W.p(f"\n**{v} mph**, Heumann wheel, class 6, Gaussian densities ({r.message}):\n")
        W.table(rows, ["quantity", "thesis", "railgen", "difference_%", "source"])
        W.csv(rows, f"{tab}_gaussian")
    W.p("\nrailgen solves the SL condition sigma = S(sigma) by Newton's method with the exact Jacobian (to 1e-9 in "
        "log sigma), reaching each speed along the branch of fixed points from 30 mph; its iteration counts are "
        "Newton steps at the speed.  The thesis's scheme (4.26)-(4.27), as its listing has it, for comparison:\n")
    rows = []
    for v in (40, 60):
        th = statlin(half, gains="heumann", pdf="gaussian", speed_mph=v, track_class=6, grid="thesis",
                     scheme="thesis", max_iterations=200)
        rows.append({"speed_mph": v, "scheme": "thesis (listing)", "status": str(th.status), "iterations": th.iterations,
                     "newton_iterations": sl[(v, "gaussian")].iterations,
                     "max_rms_difference_pct": max(abs(th.rms[n] / sl[(v, "gaussian")].rms[n] - 1) * 100 for n in names)
                     if th.converged else None})
    W.table(rows)
    W.csv(rows, "iteration_schemes")
    rows = []
    for (v, pdf), r in sl.items():
        rows.append({"speed_mph": v, "pdf": pdf, "status": str(r.status), "iterations": r.iterations,
                     **{n: r.rms.get(n) for n in names}})
    W.p("\nAll three densities (Tables 5.3-5.5 of the thesis are held out; railgen's numbers only):\n")
    W.table(rows)
    W.csv(rows, "sl_densities")
    W.figures_of(plot_describing_functions(figs, model=half), "describing functions (Figures 5.1-5.3)")

    # --- Chapters 3 and 5: simulation against SL ------------------------------------------------------------------
    W.h("Chapters 3 and 5: time simulation against statistical linearization")
    try:
        geometry, label = geometry_from_spec(half, "heumann")
    except ValueError as exc:
        geometry, label = None, str(exc)
    if geometry is None:
        W.p(f"Not run: {label}")
    else:
        W.p(f"Simulation: RK4 with flange half steps on the recovered Heumann geometry ({label}), class 6, seed 0, "
            f"{sim_40:g} s at 40 mph and {sim_60:g} s at 60 mph, 5 s transient dropped. SL: Appendix D tables of "
            "the same wheel, thesis grid.")
        for v, dur in ((40, sim_40), (60, sim_60)):
            res = S.sl_vs_simulation(half, geometry, v, "heumann", ("gaussian", "trapezoidal", "trapezoidal_gaussian"),
                                     6, dur, (0,), grid="thesis", profile_label=label, **par)
            W.p(f"\n**{v} mph**:\n")
            W.table(res.table, ["quantity", "simulation_rms", "simulation_ci_low", "simulation_ci_high",
                                "gaussian_rms", "gaussian_difference_pct", "trapezoidal_rms",
                                "trapezoidal_difference_pct", "trapezoidal_gaussian_rms",
                                "trapezoidal_gaussian_difference_pct"])
            W.csv(res, f"sl_vs_simulation_{v}")
            peaks = [W.compare(f"peak_{v}_excursion_{i}", next(r["simulation_peak"] for r in res.table
                                                               if r["quantity"] == f"excursion_{i}"),
                               f"peak excursion_{i}") for i in (1, 2, 3)]
            W.p("\nPeak excursions of the simulation against the thesis's digital simulation (another realization "
                "of the same spectrum, so only the size is comparable):\n")
            W.table(peaks, ["quantity", "thesis", "railgen", "difference_%", "source"])
            W.figures_of(S.StudyResult.plot(res, figs / f"sim_{v}"), f"{v} mph")

    # --- 6.1 half against full ------------------------------------------------------------------------------------
    W.h("6.1 Half against full carbody (Table 6.1)")
    W.p("At 95 mph, as the thesis (new AAR wheel, trapezoidal densities, class 6), each model's speed reached along "
        "its branch of fixed points from 30 mph:\n")
    hf = S.half_vs_full(half, full, 95.0, "new_aar", "trapezoidal", 6, "thesis", **par)
    W.table(hf.table)
    W.table(hf.summary, ["model", "status", "real", "imag", "damping_ratio", "frequency_hz"])
    W.csv(hf, "table_6_1")
    W.figures_of(hf.plot(figs), "Figure 6.1")

    # --- 6.2.1 profiles ---------------------------------------------------------------------------------------
    W.h("6.2.1 Wheel profiles (Figures 6.2, 6.3)")
    pc = S.profile_comparison(half, speeds, ("new_aar", "heumann"), "trapezoidal", 6, "thesis", **par)
    W.p("Each profile's branch of SL fixed points is followed in speed (pseudo-arclength continuation through its "
        "folds), its modes tracked by shape; the critical speed is the first loss of stability on the path an "
        "accelerating vehicle takes: a tracked mode crossing zero, or a fold of the stable branch from which the "
        "solution jumps to an unstable one (then the hysteresis interval is given).\n")
    W.table(pc.summary, ["case", "critical_speed_mph", "critical_kind", "critical_mode", "critical_frequency_hz",
                         "hysteresis_mph"])
    W.csv(pc, "profiles")
    W.figures_of(pc.plot(figs), "profiles")

    # --- 6.2.2 track classes, hardening -------------------------------------------------------------------------
    W.h("6.2.2 Track roughness (Figure 6.4) and the hardening yaw spring")
    W.p("Heumann wheel (the kinematic frequency of 4.02 Hz the thesis quotes for this figure needs its "
        "conicity), trapezoidal densities, 60 mph.")
    tc = S.track_class_study(half, 60.0, (6, 5, 4), "heumann", "trapezoidal", "thesis", **par)
    W.table(tc.table)
    W.table(tc.summary)
    W.csv(tc, "track_classes")
    W.figures_of(tc.plot(figs), "Figure 6.4")
    r6 = statlin(half, gains="heumann", pdf="trapezoidal", speed_mph=60.0, track_class=6, grid="thesis")
    if r6.status == "stable":
        lam = r6.gains[half.manifest["nonlinear_elements"][half.nonlinearity_inputs[0]]["gains"][0]]
        a, r0 = half.parameter_of("half_gauge"), half.parameter_of("rolling_radius")
        f_kin = 60.0 * 17.6 * np.sqrt(lam / (a * r0)) / (2 * np.pi)
        W.p("\nKinematic frequency of the leading wheelset at 60 mph, class 6, from its converged equivalent "
            "conicity (Heumann wheel):\n")
        W.table([W.compare("kinematic_frequency_60_class_6", float(f_kin), "V sqrt(lambda_1/(a r0)) / 2 pi [Hz]")],
                ["quantity", "thesis", "railgen", "difference_%", "source"])
    ratios = []
    r80 = {c: statlin(half, gains="new_aar", pdf="trapezoidal", speed_mph=80.0, track_class=c, grid="thesis")
           for c in (6, 4)}
    if all(r.status == "stable" for r in r80.values()):
        g6, g4 = r80[6].gains, r80[4].gains
        for key, gain in (("longitudinal_stiffness", "k_yaw_stroke_1"), ("lateral_stiffness", "k_lateral_stroke_1"),
                          ("gravitational_stiffness", "k_g_1"), ("effective_conicity", "lambda_1")):
            ratios.append(W.compare(f"class_4_over_6_80mph_{key}", g4[gain] / g6[gain], f"{gain}: class 4 / 6"))
        W.p("\nEquivalent gains of the leading axle at 80 mph, class 4 over class 6 (Section 6.2.2):\n")
        W.table(ratios, ["quantity", "thesis", "railgen", "difference_%", "source"])
    else:
        W.p("\n80 mph: " + "; ".join(f"class {c}: {r.message}" for c, r in r80.items()))
    hs = S.hardening_study(half, speeds, (6, 4), "new_aar", "trapezoidal", "thesis", **par)
    W.table(hs.summary, ["case", "spring", "track_class", "critical_speed_mph", "critical_kind", "critical_mode"])
    W.csv(hs, "hardening")
    W.figures_of(hs.plot(figs), "hardening")

    # --- 6.2.3 clearances -------------------------------------------------------------------------------------
    W.h("6.2.3 Axle clearances (Table 6.2, Figure 6.7)")
    cl = S.clearance_study(half, 80.0, None, "new_aar", "trapezoidal", 6, "thesis", speeds_mph=speeds, **par)
    W.table(cl.table, ["case", "factor_axle_1", "factor_axle_2", "factor_axle_3", "status", "critical_mode",
                       "damping_ratio", "frequency_hz", "critical_speed_mph", "critical_kind"])
    for n in cl.notes:
        W.p(f"Note: {n}.")
    W.csv(cl, "table_6_2")
    W.figures_of(cl.plot(figs), "Figure 6.7")

    # --- 6.2.4 breakout ---------------------------------------------------------------------------------------
    W.h("6.2.4 Centreplate breakout torque")
    bo = S.breakout_study(half, speeds, (1.0e5, 1.0e4), "new_aar", "trapezoidal", 6, "thesis", **par)
    W.table(bo.summary, ["case", "breakout_torque_lbin", "critical_speed_mph", "critical_kind", "critical_mode"])
    W.csv(bo, "breakout")
    W.figures_of(bo.plot(figs), "breakout")

    # --- the nonlinear critical speed from the simulation ------------------------------------------------------
    W.h("Nonlinear critical speed from the simulation (the ramping method)")
    rate = 0.1 if quick else 0.05
    W.p("Every wheelset released from 0.2 in on a perfect track at a high speed, settled 30 s onto its limit cycle, "
        f"the speed ramped down at {rate:g} mph/s; the limit-cycle amplitude of every wheelset against speed is the "
        "bifurcation diagram, and the nonlinear critical speed is where the limit cycle disappears, refined by "
        "200 s constant-speed runs from the ramp's hunting states (docs/nonlinear_critical_speed.md). Next to it the "
        "SL critical speed of the same wheel (trapezoidal, class 6). The thesis gives no nonlinear critical speed; "
        "the two answer different questions: the SL's is where the stationary random response on class 6 track "
        "loses stability, the ramp's the lowest speed at which a hunting limit cycle on a perfect track survives.")
    rows = []
    sl_crit = {s["case"]: s["critical_speed_mph"] for s in pc.summary}
    for prof, hi, lo in (("heumann", 90.0, 25.0), ("new_aar", 100.0, 30.0)):
        try:
            geo, _ = geometry_from_spec(half, prof)
        except ValueError as exc:
            W.p(f"{prof}: {exc}")
            continue
        hs = S.hunting_study(half, geo, [lo, hi], initial_excursion=0.2, method="ramp", rate_mph_per_s=rate,
                             profile_label=prof, **par)
        rows.append({"profile": prof, "ramp_mph": f"{hi:g} -> {lo:g}", "rate_mph_per_s": rate,
                     "nonlinear_critical_speed_mph": hs.summary[0]["critical_speed_mph"],
                     "outcome": hs.summary[0]["outcome"], "SL_critical_speed_mph": sl_crit.get(prof)})
        W.csv(hs, f"bifurcation_{prof}")
        W.figures_of(hs.plot(figs / f"bifurcation_{prof}"), f"bifurcation diagram, {prof}")
    W.table(rows)
    W.csv(rows, "nonlinear_critical_speed")

    # --- levels ------------------------------------------------------------------------------------------------
    W.h("Simplification levels compared")
    if quick:
        W.p("The quick report compares two levels with linear creep, without their SL; the full report has the "
            "general and linear-creep levels too, the saturated creep law and the SL per "
            "level.")
    # the SL per level and the saturated creep law: the full report
    lv = S.levels_study("linear:0.05,0.6,0.012",
                        ("thesis", "small_angle") if quick else ("general", "linear_creep", "thesis", "small_angle"),
                        ("linear_kalker",) if quick else ("linear_kalker", "heuristic_saturation"), 40.0,
                        duration_s=20.0 if quick else 60.0, sl=not quick, **par)
    W.table(lv.summary, ["level", "creep_law", "hunting_speed_mph", "linear_critical_speed_mph", "terms_not_in_thesis",
                         "thesis_terms_not_here", "rms_excursion_1", "rms_lateral_stroke_1"])
    for n in lv.notes:
        W.p(f"Note: {n}.")
    W.csv(lv, "levels")
    W.figures_of(lv.plot(figs), "levels")

    seconds = time.perf_counter() - t0
    W.h("Run")
    W.p(f"{len(W.figures)} figures, {len(W.tables)} tables, {seconds:.0f} s.")
    return W.finish(seconds, quick)


def vehicle_report(vehicle, out, geometry_spec: str, quick: bool = False, *, speeds_mph=None, workers=None,
                   scheduler=None, progress=None) -> Report:
    """``railgen reproduce`` for a vehicle other than the SDP40: what of the thesis's analysis applies to it.

    It runs the half and full carbody's SL at two speeds, the SL branch in speed with its critical speed, a time
    simulation next to the SL, and writes them up; the parts of the thesis report that belong to the SDP40 alone
    (:data:`SDP40_ONLY`) are listed as skipped, with the reason.

    Parameters
    ----------
    vehicle : tuple of railgen.models.GeneratedModel
        The half and the full carbody model.
    out : path
        Report folder (report.md, figures/, tables/).
    geometry_spec : str
        The wheel/rail geometry (:func:`railgen.studies.specs.geometry_from_spec`): the Appendix D tables are the
        SDP40's.
    quick : bool
        Coarser speeds and a 60 s simulation instead of 100 s.
    speeds_mph : sequence of float, optional
        The speeds of the branch (default 40 to 440 mph by 20, or 40 by quick).
    workers, scheduler, progress
        Where the cases run (:func:`railgen.solvers.parallel.run_cases`).

    Returns
    -------
    Report
    """
    from railgen import studies as S
    from railgen.plots import plot_tracked_modes, save_figure
    from railgen.solvers.stability.sweep import stability_sweep
    from railgen.studies.specs import geometry_from_spec

    t0 = time.perf_counter()
    half, full = vehicle
    W = _Writer(out)
    figs = W.figures_dir
    par = {"workers": workers, "scheduler": scheduler, "progress": progress}
    speeds = list(speeds_mph) if speeds_mph is not None else list(np.arange(40.0, 440.1, 40.0 if quick else 20.0))
    duration = 60.0 if quick else 100.0
    geometry, label = geometry_from_spec(half, geometry_spec)
    W.md.append(f"# railgen: {half.manifest.get('title', half.manifest['vehicle'])}\n")
    W.p(f"Generated by `railgen reproduce --vehicle {half.manifest['vehicle']}{' --quick' if quick else ''}`. "
        f"Models: `{half.name}`, `{full.name}`; wheel/rail geometry `{label}` (its describing functions replace the "
        "Appendix D tables, which belong to the SDP40's wheels); Gaussian densities (the trapezoidal density's fixed "
        "parameter is a dead-band axle clearance).")
    W.h("Skipped: the parts of the thesis report that are the SDP40's")
    W.table([{"part": k, "why": v} for k, v in SDP40_ONLY.items()])

    W.h("Statistical linearization at two speeds, half against full carbody")
    for v in (speeds[0], speeds[min(2, len(speeds) - 1)]):
        hv = S.half_vs_full(half, full, v, pdf="gaussian", geometry=geometry, geometry_label=label, **par)
        W.p(f"{v:g} mph, class 6:")
        W.table(hv.table)
        W.csv(hv, f"half_vs_full_{v:g}mph")

    W.h("The SL branch in speed and the critical speed")
    for m in (half, full):
        sw = stability_sweep(m, speeds, pdf="gaussian", geometry=geometry)
        st = S.speed_sweep(m, speeds, pdf="gaussian", geometry=geometry, geometry_label=label, sweep=sw)
        W.table(st.summary)
        W.csv(st, f"speed_sweep_{m.name}")
        W.figures_of(save_figure(plot_tracked_modes(sw), figs, f"tracked_modes_{m.name}"),
                     f"tracked modes, {m.name}")

    W.h(f"SL against a {duration:g} s time simulation (half carbody)")
    sl = S.sl_vs_simulation(half, geometry, speeds[0], None, ("gaussian",), 6, duration, (0,), profile_label=label,
                            **par)
    W.table(sl.table)
    W.csv(sl, "sl_vs_simulation")
    seconds = time.perf_counter() - t0
    W.p(f"\nRun time {seconds:.0f} s.")
    return W.finish(seconds, quick)
