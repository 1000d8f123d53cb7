"""Truck and carbody lateral acceleration rms: the statistical linearization against the simulation (issue 10).

Both sides refer to the same points and the same band:

* points: the second derivatives of the coordinates ``y_tN`` (truck N's frame, lateral displacement of its centre
  of mass) and ``y_c`` (carbody, lateral displacement of its centre of mass), in the track's axes; these are the
  ones the SL reports as ``truck_N`` and ``carbody`` (and the Appendix C listing's TRA(7), TRA(10));
* band: the thesis grid's, 0.4-10 Hz (the SL on the thesis grid integrates 50 log points over it by the
  trapezoidal rule); the table adds the dense grid restricted to 0.4-10 Hz and the dense grid's own 0.05-40 Hz.

The simulation side: the acceleration at every saved sample is the model's own ``rhs`` evaluated at the simulated
state (exact for that state: the rows of y_tN'' and y_c'' do not depend on the track input nor on the centreplate
friction, whose stick/slip the simulation imposes outside the rhs; :func:`acceleration_rows_are_state_only`
checks it structurally), restricted to the band by zeroing the Fourier coefficients of each run outside it (the
band's share of the periodogram, Parseval), and its rms and 90 % interval by batch means
(:func:`railgen.solvers.simulation.statistics.trace_statistics`) over the runs of all seeds, concatenated (20 batches of 5 s
per run, none straddling two seeds).

The SL side: ``statlin(model, ..., geometry=table)`` with the describing functions of the same recovered geometry
the simulation runs on, the in-band rms from its ``acceleration_psd_g`` by the trapezoidal rule over the grid points
inside the band (on the thesis grid and band this is ``acceleration_rms_g`` itself), solved directly at the speed
(``start_mph=None``; ``--branch`` prints its difference from statlin's default branch from 30 mph).

Run ``python docs/scripts/accelerations.py [--branch]`` (half and full carbody, 40 and 60 mph, seeds 0-5 and 0-3:
the tables of docs/accelerations.md); ``--help`` for the options.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from railgen.models import load_model
from railgen.solvers.simulation.simulate import simulate
from railgen.studies.specs import geometry_from_spec
from railgen.solvers.simulation.statistics import remove_transient, trace_statistics
from railgen.solvers.sl.statlin import G, statlin
from railgen.solvers.simulation.track import MPH

THESIS_BAND = (0.4, 10.0)
DENSE_BAND = (0.05, 40.0)


def acceleration_points(model) -> dict:
    """SL label -> index of the velocity state whose derivative is the acceleration (truck_N: y_tN, carbody: y_c),
    the labels and coordinates of :class:`railgen.solvers.sl.statlin.StatisticalLinearization`."""
    out = {}
    for nm in model.coordinates:
        if nm.startswith("y_t") or nm == "y_c":
            out[f"truck_{nm[3:]}" if nm.startswith("y_t") else "carbody"] = model.states.index(f"{nm}_dot")
    return out


def acceleration_rows_are_state_only(model) -> bool:
    """Whether the rhs rows of the accelerations depend neither on the track input u nor on a centreplate friction
    parameter (then rhs(x, 0, p) is the acceleration of the simulated state x, whatever the stick/slip)."""
    import casadi as ca
    rows = list(acceleration_points(model).values())
    x = ca.SX.sym("x", len(model.states))
    u = ca.SX.sym("u", len(model.manifest["inputs"]))
    P = ca.SX.sym("p", len(model.parameter_names))
    table = ca.DM(np.zeros((len(model.geometry_grid()), len(model.manifest["geometry_columns"]))))
    f = model.rhs(x, u, P, ca.SX.sym("V"), table)[rows]
    friction = [model.parameter_names.index(i["parameters"]["breakout"])
                for i in model.manifest["nonlinear_elements"].values() if i["kind"] == "coulomb"]
    return not ca.depends_on(f, u) and not any(ca.depends_on(f, P[k]) for k in friction)


def _acceleration_function(model, table):
    """The acceleration rows of the rhs alone as a CasADi Function of (x, p, V), the input at zero (not read)."""
    import casadi as ca
    rows = list(acceleration_points(model).values())
    x, P, V = ca.SX.sym("x", len(model.states)), ca.SX.sym("p", len(model.parameter_names)), ca.SX.sym("V")
    f = model.rhs(x, ca.DM.zeros(len(model.manifest["inputs"])), P, V, ca.DM(np.asarray(table, float)))[rows]
    return ca.Function("accelerations", [x, P, V], [f])


def simulated_accelerations(model, sim, table, parameters=None) -> dict:
    """Lateral acceleration traces [g] of the SL's points: the rhs rows of y_t'' and y_c'' at every saved state
    (the input set to zero, which these rows do not read); ``parameters`` the simulation's overrides."""
    N = len(sim.t)
    f = _acceleration_function(model, table)
    a = np.array(f.map(N)(sim.states.T, model.parameters(**(parameters or {})), sim.inputs["speed_mph"] * MPH))
    return {k: a[j] / G for j, k in enumerate(acceleration_points(model))}


def band_limited(x, fs: float, band) -> np.ndarray:
    """The trace with its Fourier coefficients outside ``band`` [Hz] set to zero (and its mean removed)."""
    X = np.fft.rfft(np.asarray(x, float) - np.mean(x))
    f = np.fft.rfftfreq(len(x), 1.0 / fs)
    X[(f < band[0]) | (f > band[1])] = 0.0
    return np.fft.irfft(X, len(x))


def simulation_runs(model, table, speed_mph, seeds, duration_s=100.0, transient_s=5.0, track=6, parameters=None):
    """Acceleration traces [g] after the transient, per seed: list of dicts label -> trace, and the sample rate."""
    runs, fs = [], None
    for seed in seeds:
        sim = simulate(model, table, speed_mph=speed_mph, track_class=track, duration_s=duration_s + transient_s,
                       seed=seed, parameters=parameters)
        fs = 1.0 / (sim.t[1] - sim.t[0])
        runs.append({k: remove_transient(sim.t, a, transient_s)[1] for k, a in
                     simulated_accelerations(model, sim, table, parameters).items()})
    return runs, fs


def simulation_band_statistics(runs, fs, band, alpha=0.10, batches_per_run=20) -> dict:
    """label -> TraceStatistics of the in-band acceleration, batch means over all runs (each run band-limited
    alone, then concatenated; the batches do not straddle runs)."""
    out = {}
    for k in runs[0]:
        parts = [band_limited(r[k], fs, band) for r in runs]
        L = min(len(p) for p in parts) // batches_per_run * batches_per_run
        out[k] = trace_statistics(np.concatenate([p[:L] for p in parts]), alpha=alpha,
                                  n_batches=batches_per_run * len(parts))
    return out


def sl_band_rms(result, band) -> dict:
    """label -> in-band rms [g] of an SL result (:meth:`railgen.solvers.sl.statlin.StatlinResult.acceleration_rms_in_band`)."""
    return result.acceleration_rms_in_band(*band)


def sl_results(model, table, speed_mph, pdfs=("gaussian", "trapezoidal"), grid="thesis", track=6,
               start_mph="default", parameters=None) -> dict:
    """pdf -> StatlinResult with a stationary solution on the simulation's geometry (describing functions of
    ``table``).  ``start_mph=None`` solves directly at the speed instead of following the branch from statlin's
    default start (the same fixed point at 40 and 60 mph: :func:`main` prints the difference)."""
    out = {}
    kw = {} if start_mph == "default" else {"start_mph": start_mph}
    if parameters:
        kw["parameters"] = parameters
    for pdf in pdfs:
        r = statlin(model, gains="heumann", pdf=pdf, speed_mph=speed_mph, track_class=track, grid=grid,
                    geometry=table, **kw)
        if not (r.converged and r.stable):
            raise RuntimeError(f"SL {model.name} {pdf} {speed_mph} mph: {r.message}")
        out[pdf] = r
    return out


def response_band_edge(result, point, band=THESIS_BAND, share=0.99) -> float:
    """The frequency below which the SL has ``share`` of its in-band mean square of ``point`` [Hz]."""
    f = result.frequencies_hz
    sel = (f >= band[0]) & (f <= band[1])
    f, s = f[sel], np.asarray(result.acceleration_psd_g[point])[sel]
    c = np.concatenate([[0.0], np.cumsum(np.diff(f) * 0.5 * (s[1:] + s[:-1]))])
    return float(np.interp(share, c / c[-1], f))


#: the carbody's lateral (sway) mode band of Figure 6.4 where the half carbody's SL peak lies at 40 mph [Hz]
SWAY_BAND = (0.4, 1.0)


def compare(model, table, speed_mph, seeds, grid="thesis", band=THESIS_BAND, duration_s=100.0, runs=None,
            sl=None) -> list:
    """One record per (point, density): the SL and simulated in-band rms, the verdict and the three relations
    that explain a difference (see docs/accelerations.md):

    * ``harmonics``: sqrt(SL^2 + A^2) >= the interval's lower end, A the simulated rms above ``f_sl`` (the SL's own
      band edge, 99 % of its mean square below): the SL's deficit is no larger than what the simulation has where
      the equivalent linear system does not respond;
    * ``fundamental_low``: the SL below the simulation's interval also within [band start, f_sl];
    * ``sway_high``: the SL above the simulation's interval in the sway band 0.4-1 Hz.
    """
    if runs is None:
        runs, fs = simulation_runs(model, table, speed_mph, seeds, duration_s)
    else:
        runs, fs = runs
    sl = sl_results(model, table, speed_mph, grid=grid) if sl is None else sl
    total = simulation_band_statistics(runs, fs, band)
    sway = simulation_band_statistics(runs, fs, SWAY_BAND)
    rows = []
    for pdf, r in sl.items():
        v_sl, v_sway = sl_band_rms(r, band), sl_band_rms(r, SWAY_BAND)
        for k, st in total.items():
            f_sl = response_band_edge(r, k, band)
            below = simulation_band_statistics([{k: x[k]} for x in runs], fs, (band[0], f_sl))[k]
            above = simulation_band_statistics([{k: x[k]} for x in runs], fs, (f_sl, band[1]))[k]
            sl_below = sl_band_rms(r, (band[0], f_sl))[k]
            lo, hi = st.rms_ci
            verdict = "inside" if lo <= v_sl[k] <= hi else ("below" if v_sl[k] < lo else "above")
            rows.append({
                "model": model.name, "speed_mph": float(speed_mph), "point": k, "pdf": pdf, "grid": grid,
                "band_hz": tuple(band), "sl": v_sl[k], "simulation": st.rms, "ci": st.rms_ci, "verdict": verdict,
                "f_sl_hz": f_sl, "sl_below_f_sl": sl_below, "simulation_below_f_sl": below.rms,
                "ci_below_f_sl": below.rms_ci, "simulation_above_f_sl": above.rms, "ci_above_f_sl": above.rms_ci,
                "sl_sway": v_sway[k], "simulation_sway": sway[k].rms, "ci_sway": sway[k].rms_ci,
                "harmonics": bool(np.hypot(v_sl[k], above.rms) >= lo),
                "fundamental_low": bool(sl_below < below.rms_ci[0]),
                "sway_high": bool(v_sway[k] > sway[k].rms_ci[1]),
                "seeds": len(runs)})
    return rows


def closed_dead_bands(model, clearance=1e-4) -> dict:
    """Parameter overrides that close every dead band (its clearance to ``clearance`` in: a linear spring)."""
    return {i["parameters"]["clearance"]: clearance for i in model.manifest["nonlinear_elements"].values()
            if i["kind"] == "deadband_spring"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", nargs="+", default=["sdp40_half_thesis", "sdp40_full_thesis"])
    ap.add_argument("--speeds", nargs="+", type=float, default=[40.0, 60.0])
    ap.add_argument("--seeds", nargs="+", type=int, default=None,
                    help="seeds (default: those of tests/test_accelerations.py: 0-5 half, 0-3 full carbody)")
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--branch", action="store_true",
                    help="also solve the SL along statlin's default branch and print its largest difference from "
                         "the direct solve")
    ap.add_argument("--dead-band-closed", action="store_true",
                    help="close the primary lateral dead bands (clearance 1e-4 in) in both the simulation and the SL")
    ap.add_argument("--grids", nargs="+", default=["thesis", "dense", "dense-full"],
                    help="thesis (0.4-10 Hz), dense (dense grid, 0.4-10 Hz), dense-full (dense grid, 0.05-40 Hz)")
    args = ap.parse_args(argv)
    head = ("| model | mph | point | band [Hz] (SL grid) | SL gaussian | SL trapezoidal | simulation | 90 % interval |"
            " verdict G / T | f_sl G / T [Hz] | sim. above f_sl (T) | sim. 0.4-1 Hz | SL 0.4-1 G / T |")
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    relations = []
    for name in args.models:
        model = load_model(name)
        table, _ = geometry_from_spec(model, "heumann")
        seeds = args.seeds if args.seeds is not None else list(range(6 if "half" in name else 4))
        pars = closed_dead_bands(model) if args.dead_band_closed else None
        for v in args.speeds:
            t0 = time.time()
            runs = simulation_runs(model, table, v, seeds, args.duration, parameters=pars)
            grids = {"thesis": ("thesis", THESIS_BAND), "dense": ("dense", THESIS_BAND),
                     "dense-full": ("dense", DENSE_BAND)}
            for grid, band in (grids[g] for g in args.grids):
                sl = sl_results(model, table, v, grid=grid, start_mph=None, parameters=pars)
                if args.branch and grid == "thesis":
                    br = sl_results(model, table, v, grid=grid, parameters=pars)
                    d = max(abs(br[p].acceleration_rms_g[k] / sl[p].acceleration_rms_g[k] - 1)
                            for p in sl for k in sl[p].acceleration_rms_g)
                    print(f"<!-- {name} {v:g} mph: branch against direct solve, largest relative difference "
                          f"{d:.1e} -->")
                rows = compare(model, table, v, seeds, grid, band, runs=runs, sl=sl)
                for k in dict.fromkeys(r["point"] for r in rows):
                    g, t = (next(r for r in rows if r["point"] == k and r["pdf"] == p)
                            for p in ("gaussian", "trapezoidal"))
                    print(f"| {name} | {v:g} | {k} | {band[0]:g}-{band[1]:g} ({grid}) | {g['sl']:.4f} | "
                          f"{t['sl']:.4f} | {t['simulation']:.4f} | {t['ci'][0]:.4f}-{t['ci'][1]:.4f} | "
                          f"{g['verdict']} / {t['verdict']} | {g['f_sl_hz']:.2f} / {t['f_sl_hz']:.2f} | "
                          f"{t['simulation_above_f_sl']:.4f} | {t['simulation_sway']:.4f} "
                          f"({t['ci_sway'][0]:.4f}-{t['ci_sway'][1]:.4f}) | {g['sl_sway']:.4f} / {t['sl_sway']:.4f} |")
                    if grid == "thesis":
                        relations += [g, t]
            print(f"<!-- {name} {v:g} mph, seeds {seeds}: {time.time() - t0:.1f} s -->")
    print("\n| model | mph | point | pdf | verdict | harmonics | fundamental_low | sway_high | f_sl [Hz] | "
          "SL below f_sl | sim. below f_sl (90 %) | sim. above f_sl | sqrt(SL^2 + above^2) | SL 0.4-1 Hz | "
          "sim. 0.4-1 Hz (90 %) |")
    print("|" + "---|" * 15)
    for r in relations:
        print(f"| {r['model']} | {r['speed_mph']:g} | {r['point']} | {r['pdf']} | {r['verdict']} | {r['harmonics']} | "
              f"{r['fundamental_low']} | {r['sway_high']} | {r['f_sl_hz']:.2f} | {r['sl_below_f_sl']:.4f} | "
              f"{r['simulation_below_f_sl']:.4f} ({r['ci_below_f_sl'][0]:.4f}-{r['ci_below_f_sl'][1]:.4f}) | "
              f"{r['simulation_above_f_sl']:.4f} | {np.hypot(r['sl'], r['simulation_above_f_sl']):.4f} | "
              f"{r['sl_sway']:.4f} | {r['simulation_sway']:.4f} ({r['ci_sway'][0]:.4f}-{r['ci_sway'][1]:.4f}) |")


if __name__ == "__main__":
    main()
