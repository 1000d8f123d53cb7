"""Figures of the studies (matplotlib, PNG and SVG), in the style of the seed's Chapters 5 and 6.

Every function writes ``<stem>.png`` and ``<stem>.svg`` to a folder and returns the paths; :func:`plot_study`
draws the figures a :class:`railgen.solvers.studies.StudyResult` has data for.  The files are reproducible byte
for byte from the same data (fixed SVG hash salt, no dates in the metadata).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_study", "plot_least_damped", "plot_root_locus", "plot_mode_shape", "plot_describing_functions",
           "plot_psd_comparison", "plot_pdf_comparison", "plot_acceleration_psd", "plot_effective_conicity",
           "plot_stroke_psd", "plot_level_stability", "plot_monte_carlo", "plot_hunting"]


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "railgen"
    return plt


def _save(fig, folder, stem) -> list:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / f"{stem}.png", folder / f"{stem}.svg"]
    fig.savefig(paths[0], dpi=110, bbox_inches="tight", metadata={"Software": None})
    fig.savefig(paths[1], bbox_inches="tight", metadata={"Date": None, "Creator": None})
    _plt().close(fig)
    return paths


def _nan(v):
    return np.array([np.nan if x is None else x for x in v], dtype=float)


def plot_least_damped(sweeps: dict, folder, stem="least_damped_mode", title="") -> list:
    """Damping ratio and frequency of the least damped mode against speed (Figures 6.3, 6.7), one curve per sweep,
    critical speeds marked; speeds without a stationary solution are left out."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True)
    for k, (label, s) in enumerate(sweeps.items()):
        v = np.array(s["speeds_mph"], float)
        ok = np.array(s.get("converged", [True] * len(v)), bool)
        z, f = _nan(s["damping_ratio"]), _nan(s["frequency_hz"])
        z[~ok], f[~ok] = np.nan, np.nan
        crit = s.get("critical_speed_mph")
        line, = a1.plot(v, z, "o-", ms=3, label=label + (f" (critical {crit:.1f} mph)" if crit else ""))
        a2.plot(v, f, "o-", ms=3, color=line.get_color())
        if crit:
            a1.axvline(crit, color=line.get_color(), ls="--", lw=0.8)
    a1.axhline(0.0, color="k", lw=0.5)
    a1.set_ylabel("damping ratio")
    a2.set_ylabel("frequency [Hz]")
    a2.set_xlabel("speed [mph]")
    a1.legend(fontsize=7)
    a1.set_title(title or "least damped mode against speed")
    return _save(fig, folder, stem)


def plot_root_locus(sweeps: dict, folder, stem="root_locus") -> list:
    """Eigenvalues of the equivalent-linear system over speed (root locus), coloured by speed."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    sc = None
    for s in sweeps.values():
        for v, e in zip(s["speeds_mph"], s.get("eigenvalues", [])):
            if e is None:
                continue
            e = np.asarray(e, float)
            e = e[(e[:, 1] > 0) & (e[:, 1] < 2 * np.pi * 15)]
            sc = ax.scatter(e[:, 0], e[:, 1] / (2 * np.pi), c=np.full(len(e), v), s=6, cmap="viridis",
                            vmin=min(s["speeds_mph"]), vmax=max(s["speeds_mph"]))
    ax.axvline(0.0, color="k", lw=0.5)
    ax.set_xlim(-40, 5)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("root locus over speed (oscillatory modes below 15 Hz)")
    if sc is not None:
        fig.colorbar(sc, ax=ax, label="speed [mph]")
    return _save(fig, folder, stem)


def plot_mode_shape(shape: dict, folder, stem="mode_shape", title="") -> list:
    """Magnitude and phase of each degree of freedom in a mode shape (least damped mode)."""
    plt = _plt()
    names = list(shape)
    mag = [shape[n]["magnitude"] for n in names]
    ph = [shape[n]["phase_deg"] for n in names]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
    a1.bar(names, mag)
    a2.bar(names, ph, color="C1")
    a1.set_ylabel("magnitude (largest = 1)")
    a2.set_ylabel("phase [deg]")
    a2.tick_params(axis="x", rotation=60)
    a1.set_title(title or "least damped mode shape")
    return _save(fig, folder, stem)


def plot_describing_functions(folder, profiles=("heumann", "new_aar"), model=None, stem="describing_functions") \
        -> list:
    """Equivalent gains against sigma (Figures 5.1-5.3): the wheel/rail gains of Appendix D for both densities, and
    the suspension describing functions (dead band, hardening spring, Coulomb) Gaussian against trapezoidal, with
    the SDP40's parameters."""
    from railgen.solvers.describing import (coulomb_gain, deadband_gain, hardening_gain,
                                            trapezoidal_deadband_gain)
    from railgen.solvers.statlin import StatisticalLinearization
    from railgen.solvers.wheel_rail_gains import GAIN_COLUMNS, geometry_gains
    plt = _plt()
    fig, axes = plt.subplots(2, 4, figsize=(13, 6))
    for j, col in enumerate(GAIN_COLUMNS[:3]):
        ax = axes[0, j]
        for p in profiles:
            for pdf, ls in (("gaussian", "-"), ("trapezoidal", "--")):
                t = geometry_gains(p, pdf)
                ax.plot(t.sigma, t.gains[:, j], ls, label=f"{p} {pdf}")
        ax.set_title(col)
        ax.set_xlabel("sigma excursion [in]")
    axes[0, 0].legend(fontsize=6)
    ax = axes[0, 3]
    for p in profiles:
        for pdf, ls in (("gaussian", "-"), ("trapezoidal", "--")):
            t = geometry_gains(p, pdf)
            ax.plot(t.sigma, t.gains[:, 3], ls, label=f"{p} {pdf} k_delta1")
    ax.set_title("k_delta1")
    P = {}
    if model is not None:
        P = dict(zip(model.parameter_names, model.parameters()))
    k, d = P.get("kpy_1", 14400.0), P.get("delta_y_1", 0.18756)
    s = np.linspace(0.01, 0.6, 120)
    ax = axes[1, 0]
    ax.plot(s, deadband_gain(k, d, s) / k, label="Gaussian (4.53)")
    ax.plot(s, trapezoidal_deadband_gain(k, d, s) / k, "--", label="trapezoidal (5.6)")
    ax.set_title("dead band k_eq / k")
    ax.set_xlabel("sigma lateral stroke [in]")
    ax.legend(fontsize=7)
    k1, k2, dl = P.get("kpsi1_1", 1.872e8), P.get("kpsi2_1", 1.248e9), P.get("delta_psi_1", 4.74e-3)
    sp = np.linspace(1e-4, 0.02, 120)
    ax = axes[1, 1]
    ax.plot(sp, hardening_gain(k1, k2, dl, sp) / k1, label="Gaussian (4.55)")
    ax.plot(sp, [StatisticalLinearization._trapezoidal_hardening(k1, k2, dl, x) / k1 for x in sp], "--",
            label="trapezoidal")
    ax.set_title("hardening yaw spring k_eq / k1")
    ax.set_xlabel("sigma yaw stroke [rad]")
    ax.legend(fontsize=7)
    T = P.get("Tcp", 1e5)
    sr = np.logspace(-4, -1, 120)
    ax = axes[1, 2]
    ax.loglog(sr, coulomb_gain(T, sr, 1e-3), label="Gaussian (4.58), lock-up below 1e-3 rad/s")
    ax.set_title("Coulomb centreplate c_eq [lb in s]")
    ax.set_xlabel("sigma bolster yaw rate [rad/s]")
    ax.legend(fontsize=7)
    axes[1, 3].axis("off")
    fig.tight_layout()
    return _save(fig, folder, stem)


def plot_psd_comparison(psd: dict, folder, stem="psd_sl_vs_simulation", names=None) -> list:
    """PSDs of the SL (each density) against the simulation with its 90 % band (Figures 5.4-5.9 style); an entry
    ``simulation`` of None draws the SL alone."""
    plt = _plt()
    names = names or list(psd)
    n = len(names)
    cols = 3
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(12, 3 * rows), squeeze=False)
    for ax, k in zip(axes.ravel(), names):
        d = psd[k]
        sim = d.get("simulation")
        if sim is not None:
            f = np.asarray(sim["frequency_hz"])
            ax.fill_between(f, sim["lower90"], sim["upper90"], color="0.8", label="simulation 90 %")
            ax.loglog(f, sim["psd"], "k", lw=0.8, label="simulation")
        for key, val in d.items():
            if key != "simulation":
                ax.loglog(val["frequency_hz"], val["psd"], label=f"SL {key}")
        ax.set_xlim(0.3, 12)
        ax.set_title(k, fontsize=9)
        ax.set_xlabel("frequency [Hz]")
    axes.ravel()[0].legend(fontsize=6)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.tight_layout()
    return _save(fig, folder, stem)


def plot_pdf_comparison(pdf: dict, folder, clearance=None, stem="pdf_sl_vs_simulation", names=None) -> list:
    """Histogram densities of the simulation against the Gaussian and trapezoidal densities of the same rms
    (Figures 5.13-5.24 style); the trapezoid's fixed parameter is the axle clearance for excursions and strokes."""
    from railgen.solvers.describing import GAUSSIAN, trapezoidal_density
    plt = _plt()
    names = names or list(pdf)
    n = len(names)
    cols = 3
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(12, 3 * rows), squeeze=False)
    for ax, k in zip(axes.ravel(), names):
        d = pdf[k]
        x, dens, s = np.asarray(d["simulation"]["x"]), np.asarray(d["simulation"]["density"]), d["rms"]
        ax.step(x, dens, where="mid", color="k", lw=0.8, label="simulation")
        xx = np.linspace(x[0], x[-1], 400)
        ax.plot(xx, GAUSSIAN.pdf(xx, s), label="Gaussian")
        if clearance and (k.startswith("excursion") or k.startswith("lateral_stroke")):
            try:
                ax.plot(xx, trapezoidal_density(clearance).pdf(xx, s), "--", label="trapezoidal")
            except ValueError:
                pass
        ax.set_title(f"{k} (rms {s:.3g})", fontsize=9)
    axes.ravel()[0].legend(fontsize=6)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    fig.tight_layout()
    return _save(fig, folder, stem)


def plot_acceleration_psd(psds: dict, folder, stem="acceleration_psd") -> list:
    """Truck (and carbody) lateral acceleration PSDs per case (Figure 6.4)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, d in psds.items():
        f = np.asarray(d["frequency_hz"])
        for k, v in d.items():
            if k.startswith("truck"):
                ax.loglog(f, v, label=f"{label} {k}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [g^2/Hz]")
    ax.set_title("lateral truck acceleration")
    ax.legend(fontsize=7)
    return _save(fig, folder, stem)


def plot_effective_conicity(conicity: dict, folder, stem="effective_conicity") -> list:
    """The statistically linearized effective conicity lambda against the rms excursion (Figure 6.2)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for p, d in conicity.items():
        ax.plot(d["sigma_in"], d["lambda"], label=p)
    ax.set_xlabel("rms wheelset excursion [in]")
    ax.set_ylabel("effective conicity lambda")
    ax.legend()
    return _save(fig, folder, stem)


def plot_stroke_psd(curves: dict, folder, stem="lateral_stroke_1_psd") -> list:
    """PSD of the leading lateral primary stroke, half against full carbody (Figure 6.1)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    for label, d in curves.items():
        ax.loglog(d["frequency_hz"], d["psd"], label=label)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [in^2/Hz]")
    ax.legend()
    return _save(fig, folder, stem)


def plot_level_stability(sweeps: dict, folder, stem="levels_stability") -> list:
    """Largest real part of the linearized (at rest) eigenvalues against speed, one curve per level."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, s in sweeps.items():
        crit = s.get("critical_speed_mph")
        ax.plot(s["speeds_mph"], s["max_real"], "o-", ms=3,
                label=label + (f" (critical {crit:.1f} mph)" if crit else ""))
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("speed [mph]")
    ax.set_ylabel("largest real part [1/s]")
    ax.legend(fontsize=7)
    return _save(fig, folder, stem)


def plot_monte_carlo(summary: list, folder, stem="monte_carlo_spread") -> list:
    """rms of each quantity over the realizations: mean with min-max range."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    names = [r["quantity"] for r in summary]
    m = np.array([r["rms_mean"] for r in summary])
    lo, hi = np.array([r["rms_min"] for r in summary]), np.array([r["rms_max"] for r in summary])
    ax.errorbar(range(len(names)), m, yerr=[m - lo, hi - m], fmt="o", capsize=3)
    ax.set_xticks(range(len(names)), names, rotation=60)
    ax.set_yscale("log")
    ax.set_ylabel("rms (min-max over realizations)")
    return _save(fig, folder, stem)


def plot_hunting(rows: list, hunting_speed, threshold, folder, stem="hunting") -> list:
    """Envelope ratio of the disturbed runs against speed, with the threshold and the hunting speed."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    v = [r["speed_mph"] for r in rows]
    ax.semilogy(v, [min(r["envelope_ratio"], 1e3) for r in rows], "o-")
    ax.axhline(threshold, color="k", lw=0.5, label=f"threshold {threshold:g}")
    if hunting_speed:
        ax.axvline(hunting_speed, color="r", ls="--", label=f"hunting from {hunting_speed:.1f} mph")
    ax.set_xlabel("speed [mph]")
    ax.set_ylabel("final envelope / initial excursion")
    ax.legend(fontsize=7)
    return _save(fig, folder, stem)


def plot_study(result, folder) -> list:
    """Every figure the study's data allows; returns the paths written."""
    c, name, out = result.curves, result.name, []
    sweeps = c.get("sweeps") or {}
    if name == "levels_study":
        return plot_level_stability(sweeps, folder, f"{name}_stability")
    if name == "hunting_study":
        return plot_hunting(result.table, result.summary[0]["hunting_speed_mph"], result.inputs["threshold"], folder,
                            name)
    if sweeps:
        out += plot_least_damped(sweeps, folder, f"{name}_least_damped")
        if any(s.get("eigenvalues") for s in sweeps.values()):
            out += plot_root_locus(sweeps, folder, f"{name}_root_locus")
        shapes = [(lb, s) for lb, s in sweeps.items() if s.get("mode_shape")]
        if shapes:
            lb, s = shapes[0]
            out += plot_mode_shape(s["mode_shape"], folder, f"{name}_mode_shape",
                                   f"least damped mode, {lb}, {s['mode_shape_speed_mph']:g} mph")
    if "effective_conicity" in c:
        out += plot_effective_conicity(c["effective_conicity"], folder, f"{name}_effective_conicity")
    if "acceleration_psd_g" in c:
        out += plot_acceleration_psd(c["acceleration_psd_g"], folder, f"{name}_acceleration_psd")
    if "psd_lateral_stroke_1" in c:
        out += plot_stroke_psd(c["psd_lateral_stroke_1"], folder, f"{name}_lateral_stroke_1_psd")
    if "psd" in c and "pdf" in c:
        out += plot_psd_comparison(c["psd"], folder, f"{name}_psd")
        out += plot_pdf_comparison(c["pdf"], folder, result.inputs.get("axle_clearance_in"), f"{name}_pdf")
    if name == "monte_carlo":
        out += plot_monte_carlo(result.summary, folder, f"{name}_spread")
    return out
