"""Kurtosis of the simulated inputs to the nonlinearities and the implied share of the trapezoidal density (issue 10).

The ``trapezoidal_gaussian`` density of Section 5.3.2 is "Gaussian density function at low speed, trapezoidal
density function at high speed with a smoothing of the describing function table at intermediate speeds".  Where a
speed sits between the two is measured here from the simulation: the kurtosis kappa = E[x^4]/E[x^2]^2 of every
wheelset excursion and primary lateral and yaw stroke of ``sdp40_half_thesis`` on the recovered Heumann geometry,
track class 6, and the share w of the trapezoid in a mixture of the Gaussian and the trapezoid of Figure 5.12 with
the same variance that has this kurtosis:

    kappa = (1 - w) 3 + w kappa_T   =>   w = (3 - kappa) / (3 - kappa_T),

kappa_T the kurtosis of the trapezoid at the simulated rms (:func:`trapezoid_kurtosis`).  The trapezoid's fixed
parameter is the one the SL uses for that input: the axle clearance (``delta_y_i``, the dead band of the primary
lateral spring of the same axle) for the excursion and the lateral stroke, the linear range of the primary yaw
spring (``delta_psi_i``) for the yaw stroke.  w = 0 is Gaussian, w = 1 trapezoidal; w < 0 means tails heavier than
the Gaussian's (a mixture of the two cannot have it), w > 1 lighter than the trapezoid's.

Every case: 100 s after a 5 s transient (dt 0.002 s, samples every 0.01 s), seeds 0..N-1; the point value is the
mean of the seeds' kurtoses and its 90 % interval Student's t over the seeds (the seeds' runs are independent);
w and its interval follow from kappa's (kappa_T at the rms pooled over the seeds, whose own spread moves kappa_T by
less than the kappa interval).

Run ``python docs/scripts/density_kurtosis.py`` (30-70 mph, seeds 0-7: about 35 s; the tables of
docs/density_blend.md); ``--help`` for options.
"""
from __future__ import annotations

import argparse

import numpy as np
from scipy import stats

from railgen.models import load_model
from railgen.solvers.sl.describing import trapezoid_shape
from railgen.solvers.simulation.simulate import simulate
from railgen.studies.specs import geometry_from_spec
from railgen.solvers.simulation.statistics import remove_transient

SPEEDS = (30.0, 40.0, 50.0, 60.0, 70.0)


def trapezoid_kurtosis(sigma: float, a: float) -> float:
    """Kurtosis of the trapezoidal density of Figure 5.12 (fixed parameter ``a``) at rms ``sigma``.

    The trapezoid flat on [-c, c] with ramps to +-b is the density of the sum of two independent uniform variables
    of half-widths p = (b + c)/2 and q = (b - c)/2; their cumulants add (variance p^2/3 + q^2/3 = (b^2 + c^2)/6,
    fourth cumulant -2 (p^4 + q^4)/15), so

        kappa_T = 3 - (6/5) (p^4 + q^4) / (p^2 + q^2)^2 = 3 - (3/5) (b^4 + 6 b^2 c^2 + c^4) / (b^2 + c^2)^2,

    2.4 for the triangle (c = 0, sigma <= a/sqrt(6)), 1.8 for the uniform (c = b, sigma = a/sqrt(3)), back towards
    2.4 as the flat part is held at a and the ramps grow (case 5).
    """
    c, b = trapezoid_shape(sigma, a)
    return 3.0 - 0.6 * (b**4 + 6 * b**2 * c**2 + c**4) / (b**2 + c**2) ** 2


def kurtosis(x) -> float:
    """E[(x - m)^4] / E[(x - m)^2]^2 of a trace (3 for a Gaussian)."""
    x = np.asarray(x, float) - np.mean(x)
    return float(np.mean(x**4) / np.mean(x**2) ** 2)


def fixed_parameters(model) -> dict:
    """Input name -> the trapezoid's fixed parameter (as the SL uses it): the dead band's clearance for a lateral
    stroke and for the excursion of the same axle, the hardening spring's linear range for a yaw stroke."""
    P = dict(zip(model.parameter_names, model.parameters()))
    els = model.manifest["nonlinear_elements"]
    clearance = {z.rsplit("_", 1)[1]: P[i["parameters"]["clearance"]] for z, i in els.items()
                 if i["kind"] == "deadband_spring"}
    out = {}
    for z, i in els.items():
        if i["kind"] == "wheel_rail_geometry":
            out[z] = float(clearance[z.rsplit("_", 1)[1]])
        elif i["kind"] == "deadband_spring":
            out[z] = float(P[i["parameters"]["clearance"]])
        elif i["kind"] == "hardening_spring":
            out[z] = float(P[i["parameters"]["linear_range"]])
    return out


def measure(model, table, speeds, seeds, duration_s=100.0, transient_s=5.0, track=6) -> dict:
    """speed -> input -> {"kappa": per-seed kurtoses, "rms": per-seed rms} for every input with a trapezoid."""
    names = list(fixed_parameters(model))
    out = {}
    for v in speeds:
        per = {z: {"kappa": [], "rms": []} for z in names}
        for seed in seeds:
            sim = simulate(model, table, speed_mph=v, track_class=track, duration_s=duration_s + transient_s, seed=seed)
            for z in names:
                x = remove_transient(sim.t, sim.z[z], transient_s)[1]
                per[z]["kappa"].append(kurtosis(x))
                per[z]["rms"].append(float(np.std(x)))
        out[float(v)] = {z: {k: np.array(a) for k, a in d.items()} for z, d in per.items()}
    return out


def summarize(model, measured, alpha=0.10) -> list:
    """Rows {speed_mph, input, rms, kappa, kappa_ci, kappa_T, w, w_ci} (intervals over the seeds)."""
    fixed = fixed_parameters(model)
    rows = []
    for v, per in measured.items():
        for z, d in per.items():
            k = d["kappa"]
            n = len(k)
            half = stats.t.ppf(1 - alpha / 2, n - 1) * k.std(ddof=1) / np.sqrt(n) if n > 1 else np.nan
            rms = float(np.sqrt(np.mean(d["rms"] ** 2)))
            kT = trapezoid_kurtosis(rms, fixed[z])
            w = lambda kap: (3.0 - kap) / (3.0 - kT)                      # noqa: E731
            rows.append({"speed_mph": v, "input": z, "rms": rms, "kappa": float(k.mean()),
                         "kappa_ci": (float(k.mean() - half), float(k.mean() + half)), "kappa_T": kT,
                         "w": w(k.mean()), "w_ci": (w(k.mean() + half), w(k.mean() - half)), "seeds": n})
    return rows


def distance_difference(measured, z, low_mph, high_mph, alpha=0.10):
    """|3 - kappa| at ``high_mph`` minus at ``low_mph`` for input ``z`` (or ``"excursions"``: the per-seed mean of
    the excursions' kurtoses), with the half-width of its (1 - alpha) Welch interval over the seeds."""
    def dist(v):
        if z == "excursions":
            k = np.mean([d["kappa"] for n, d in measured[v].items() if n.startswith("excursion")], axis=0)
        else:
            k = measured[v][z]["kappa"]
        return np.abs(3.0 - k)
    a, b = dist(float(low_mph)), dist(float(high_mph))
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    dof = (va + vb) ** 2 / (va**2 / (len(a) - 1) + vb**2 / (len(b) - 1))
    return float(b.mean() - a.mean()), float(stats.t.ppf(1 - alpha / 2, dof) * np.sqrt(va + vb))


def sl_position(model, table, measured, alpha=0.10, grid="thesis") -> list:
    """Where the simulated rms sits between the Gaussian and the trapezoidal SL (same geometry, class 6):
    w_rms = (sigma_sim - sigma_G) / (sigma_T - sigma_G) per input and speed, its interval from the simulated
    mean square's t-interval over the seeds; None where an SL has no stationary solution, or where the two SL
    values differ by less than the simulation's interval (w_rms not defined by the data)."""
    from railgen.solvers.sl.statlin import statlin
    rows = []
    for v, per in measured.items():
        sl = {p: statlin(model, gains="heumann", pdf=p, speed_mph=v, track_class=6, grid=grid, geometry=table,
                         start_mph=None) for p in ("gaussian", "trapezoidal")}
        for z, d in per.items():
            ms = d["rms"] ** 2
            n = len(ms)
            half = stats.t.ppf(1 - alpha / 2, n - 1) * ms.std(ddof=1) / np.sqrt(n)
            sim, lo, hi = (float(np.sqrt(max(x, 0.0))) for x in (ms.mean(), ms.mean() - half, ms.mean() + half))
            ok = all(r.converged and r.stable for r in sl.values())
            g = sl["gaussian"].rms[z] if ok else None
            t = sl["trapezoidal"].rms[z] if ok else None
            w = w_ci = None
            if ok and abs(t - g) > (hi - lo):
                w = (sim - g) / (t - g)
                w_ci = tuple(sorted(((lo - g) / (t - g), (hi - g) / (t - g))))
            rows.append({"speed_mph": v, "input": z, "simulation": sim, "ci": (lo, hi), "sl_gaussian": g,
                         "sl_trapezoidal": t, "w_rms": w, "w_rms_ci": w_ci,
                         "sl_status": {p: str(r.status) for p, r in sl.items()}})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", nargs="+", type=float, default=list(SPEEDS))
    ap.add_argument("--seeds", type=int, default=8, help="number of seeds (default 8)")
    ap.add_argument("--first-seed", type=int, default=0, help="seeds first..first+N-1 (default 0)")
    ap.add_argument("--duration", type=float, default=100.0)
    args = ap.parse_args(argv)
    model = load_model("sdp40_half_thesis")
    table, _ = geometry_from_spec(model, "heumann")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    measured = measure(model, table, args.speeds, seeds, args.duration)
    rows = summarize(model, measured)
    print(f"seeds {seeds.start}-{seeds.stop - 1}, {args.duration:g} s each after a 5 s transient\n")
    print("| mph | input | rms | kurtosis | 90 % interval | kappa_T | w | 90 % interval of w |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        unit = "rad" if r["input"].startswith("yaw") else "in"
        print(f"| {r['speed_mph']:g} | {r['input']} | {r['rms']:.4g} {unit} | {r['kappa']:.3f} | "
              f"{r['kappa_ci'][0]:.3f}-{r['kappa_ci'][1]:.3f} | {r['kappa_T']:.3f} | {r['w']:.2f} | "
              f"{r['w_ci'][0]:.2f} to {r['w_ci'][1]:.2f} |")
    print("\n| mph | excursions | lateral strokes | yaw strokes |")
    print("|---|---|---|---|")
    for v in dict.fromkeys(r["speed_mph"] for r in rows):
        cells = []
        for g in ("excursion", "lateral_stroke", "yaw_stroke"):
            sel = [r for r in rows if r["speed_mph"] == v and r["input"].startswith(g)]
            cells.append(f"kappa {np.mean([r['kappa'] for r in sel]):.2f}, w {np.mean([r['w'] for r in sel]):.2f}")
        print(f"| {v:g} | " + " | ".join(cells) + " |")
    speeds = [float(v) for v in args.speeds]
    if 40.0 in speeds and 60.0 in speeds:
        print("\n|3 - kappa| at 60 mph minus at 40 mph (positive: closer to Gaussian at 40 mph), "
              "90 % Welch interval:\n")
        print("| input | difference | 90 % half-width |")
        print("|---|---|---|")
        for z in ("excursion_1", "excursion_2", "excursion_3", "excursions"):
            d, h = distance_difference(measured, z, 40.0, 60.0)
            print(f"| {z} | {d:+.3f} | {h:.3f} |")
    print("\nThe simulated rms between the Gaussian and the trapezoidal SL (thesis grid, same geometry): "
          "w_rms = (sim - G) / (T - G)\n")
    print("| mph | input | simulation (90 %) | SL gaussian | SL trapezoidal | w_rms (90 %) |")
    print("|---|---|---|---|---|---|")
    for r in sl_position(model, table, measured):
        if r["input"].startswith("yaw"):
            continue
        if r["sl_gaussian"] is None:
            sl_g = sl_t = "-"
            w = "no stationary SL (" + ", ".join(f"{p}: {s}" for p, s in r["sl_status"].items()) + ")"
        else:
            sl_g, sl_t = f"{r['sl_gaussian']:.4f}", f"{r['sl_trapezoidal']:.4f}"
            w = "-" if r["w_rms"] is None else f"{r['w_rms']:.2f} ({r['w_rms_ci'][0]:.2f} to {r['w_rms_ci'][1]:.2f})"
        print(f"| {r['speed_mph']:g} | {r['input']} | {r['simulation']:.4f} ({r['ci'][0]:.4f}-{r['ci'][1]:.4f}) | "
              f"{sl_g} | {sl_t} | {w} |")


if __name__ == "__main__":
    main()
