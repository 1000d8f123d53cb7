"""Figures of the statistical linearization: its PSDs, its branch in speed, the equivalent gains (Figures 5.1-5.3)
and the SL against simulation (Figures 5.4-5.24 style) (:mod:`railgen.solvers.sl`)."""
from __future__ import annotations

import numpy as np

from ._figures import _draws, _finish_panels, _grid_axes, _shared_docstring, unit_of

__all__ = ["plot_statlin_psd", "plot_sl_branch", "plot_describing_functions", "plot_psd_comparison",
           "plot_pdf_comparison"]


@_draws(figsize=(6, 4))
def plot_statlin_psd(result, names=None, ax=None):
    """Log-log PSDs of the nonlinearity inputs of a statistical linearization (Figures 5.4-5.9 style).

    Parameters
    ----------
    result : railgen.solvers.sl.statlin.StatlinResult
    names : list of str, optional
        Nonlinearity inputs (default: the excursions).
    {ax}

    Returns
    -------
    matplotlib.axes.Axes
    """
    for k in (names or [n for n in result.psd if n.startswith("excursion")]):
        ax.loglog(result.frequencies_hz, result.psd[k], label=k)
    ax.set_xlabel("frequency [Hz]")
    u = unit_of((names or ["excursion_1"])[0])
    ax.set_ylabel(f"PSD [{u}^2/Hz]")
    ax.set_title(f"{result.inputs.get('model', '')} {result.inputs.get('speed_mph', '')} mph, "
                 f"{result.inputs.get('pdf')} ({result.status})")
    ax.legend()
    return ax


@_draws(figsize=(7, 4.5))
def plot_sl_branch(sweep, ax=None, names=None):
    """The bifurcation diagram of the SL: the rms of the nonlinearity inputs along the branch against speed, stable
    parts solid and unstable dashed, folds and the critical speed marked.

    Parameters
    ----------
    sweep : StabilitySweep
    ax : matplotlib axes, optional
    names : list of str, optional
        Nonlinearity inputs (default: the excursions).

    Returns
    -------
    matplotlib axes
    """
    b = sweep.branch
    v = np.array(b.get("speed_mph", []), float)
    stable = np.array(b.get("stable", []), bool)
    for k, name in enumerate(names or [n for n in b.get("rms", {}) if n.startswith("excursion")]):
        y = np.array(b["rms"][name], float)
        ys, yu = y.copy(), y.copy()
        ys[~stable], yu[stable] = np.nan, np.nan
        line, = ax.plot(v, ys, "-", color=f"C{k}", label=name)
        ax.plot(v, yu, "--", color=line.get_color(), lw=0.9)
        h = b.get("hysteresis", {})
        if h.get("speed_mph"):
            ax.plot(h["speed_mph"], h["rms"][name], ":", color=line.get_color(), lw=0.9)
    for f in sweep.folds:
        ax.axvline(f["speed_mph"], color="0.7", lw=0.5, ls=":")
    c = sweep.critical
    if c:
        ax.axvline(c["speed_mph"], color="r", ls="--", lw=1, label=f"critical {c['speed_mph']:.2f} mph ({c['kind']})")
    ax.set_xlabel("speed [mph]")
    ax.set_ylabel(f"rms [{unit_of((names or ['excursion_1'])[0])}]")
    ax.set_title("SL branch (solid: stable equivalent system, dashed: unstable)")
    ax.legend(fontsize=7)
    return ax


def _first_element(model, kind):
    """The parameters (role -> value) of the model's first nonlinear element of a kind, or None."""
    if model is None:
        return None
    P = dict(zip(model.parameter_names, model.parameters()))
    for info in model.manifest["nonlinear_elements"].values():
        if info["kind"] == kind:
            return {role: float(P[name]) for role, name in info.get("parameters", {}).items()}
    return None


@_draws(shape=(2, 4), figsize=(13, 6))
def plot_describing_functions(folder=None, gains=("heumann", "new_aar"), model=None, stem="describing_functions",
                              *, axes=None, sigma_low=1e-3, profiles=None):
    """Equivalent gains against sigma (Figures 5.1-5.3): the wheel/rail gains of Appendix D for both densities, and
    the suspension describing functions (dead band, hardening spring, Coulomb) Gaussian against trapezoidal, with
    the parameters of the model's elements.

    Parameters
    ----------
    {folder}
    gains : sequence of str
        The Appendix D gain tables to draw.
    model : railgen.models.GeneratedModel, optional
        Its first dead-band, hardening and Coulomb elements (``manifest["nonlinear_elements"]``, parameters by role)
        give the suspension panels; without the model, or for an element kind it does not have, the panel is
        left empty.
    {stem}
    axes : (2, 4) array of matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's).
    sigma_low : float
        The Coulomb gain's lock-up rate [rad/s] (the SL's default).
    profiles : sequence of str, optional
        Deprecated name of ``gains``.

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, {saved}
    """
    from railgen.solvers.sl.describing import (coulomb_gain, deadband_gain, hardening_gain,
                                               trapezoidal_deadband_gain, trapezoidal_hardening_gain)
    from railgen.solvers.sl.wheel_rail_gains import GAIN_COLUMNS, geometry_gains
    if profiles is not None:
        import warnings
        warnings.warn("profiles= is deprecated, use gains=", DeprecationWarning, stacklevel=2)
        gains = profiles
    axes = np.asarray(axes).reshape(2, 4)
    fig = axes[0, 0].figure
    for j, col in enumerate(GAIN_COLUMNS[:3]):
        ax = axes[0, j]
        for p in gains:
            for pdf, ls in (("gaussian", "-"), ("trapezoidal", "--")):
                t = geometry_gains(p, pdf)
                ax.plot(t.sigma, t.gains[:, j], ls, label=f"{p} {pdf}")
        ax.set_title(col)
        ax.set_xlabel("sigma excursion [in]")
        ax.set_ylabel(f"{col} [-]")
    axes[0, 0].legend(fontsize=6)
    ax = axes[0, 3]
    for p in gains:
        for pdf, ls in (("gaussian", "-"), ("trapezoidal", "--")):
            t = geometry_gains(p, pdf)
            ax.plot(t.sigma, t.gains[:, 3], ls, label=f"{p} {pdf} k_delta1")
    ax.set_title("k_delta1")
    ax.set_xlabel("sigma excursion [in]")
    ax.set_ylabel("k_delta1 [-]")
    ax = axes[1, 0]
    dead = _first_element(model, "deadband_spring")
    if dead:
        k, d = dead["stiffness"], dead["clearance"]
        s = np.linspace(0.01, 0.6, 120) * max(d / 0.2, 1e-3)
        ax.plot(s, deadband_gain(k, d, s) / k, label="Gaussian (4.53)")
        ax.plot(s, trapezoidal_deadband_gain(k, d, s) / k, "--", label="trapezoidal (5.6)")
        ax.set_title("dead band k_eq / k")
        ax.set_xlabel("sigma lateral stroke [in]")
        ax.set_ylabel("k_eq / k [-]")
        ax.legend(fontsize=7)
    else:
        ax.axis("off")
    ax = axes[1, 1]
    hard = _first_element(model, "hardening_spring")
    if hard:
        k1, k2, dl = hard["stiffness"], hard["stiffness_outside"], hard["linear_range"]
        sp = np.linspace(0.02, 4.0, 120) * dl
        ax.plot(sp, hardening_gain(k1, k2, dl, sp) / k1, label="Gaussian (4.55)")
        ax.plot(sp, [trapezoidal_hardening_gain(k1, k2, dl, x) / k1 for x in sp], "--", label="trapezoidal")
        ax.set_title("hardening yaw spring k_eq / k1")
        ax.set_xlabel("sigma yaw stroke [rad]")
        ax.set_ylabel("k_eq / k1 [-]")
        ax.legend(fontsize=7)
    else:
        ax.axis("off")
    ax = axes[1, 2]
    coul = _first_element(model, "coulomb")
    if coul:
        T = coul["breakout"]
        sr = np.logspace(-1, 2, 120) * sigma_low
        ax.loglog(sr, coulomb_gain(T, sr, sigma_low), label=f"Gaussian (4.58), lock-up below {sigma_low:g} rad/s")
        ax.set_title("Coulomb centreplate c_eq")
        ax.set_xlabel("sigma bolster yaw rate [rad/s]")
        ax.set_ylabel("c_eq [lb in s]")
        ax.legend(fontsize=7)
    else:
        ax.axis("off")
    axes[1, 3].axis("off")
    fig.tight_layout()
    return axes


def plot_psd_comparison(psd: dict, folder=None, stem="psd_sl_vs_simulation", names=None, *, axes=None):
    """PSDs of the SL (each density) against the simulation with its 90 % band (Figures 5.4-5.9 style); an entry
    ``simulation`` of None draws the SL alone.

    Parameters
    ----------
    psd : dict
        Quantity -> {density: {frequency_hz, psd}, "simulation": {frequency_hz, psd, lower90, upper90} or None}.
    {folder}
    {stem}
    names : list of str, optional
        The quantities (default: all, one panel each).
    axes : array of matplotlib.axes.Axes, optional
        At least one per quantity (default: a new figure's, three columns).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, {saved}
    """
    names = names or list(psd)
    axes = _grid_axes(len(names), axes)
    band = (0.3, 12.0)

    def shown(f):
        """The points inside the band shown and one on each side (the y axis scales to what is seen; a
        simulation's PSD up to its Nyquist frequency spans decades more than the band, and as many log ticks)."""
        f = np.asarray(f, dtype=float)
        inside = np.flatnonzero((f >= band[0]) & (f <= band[1]))
        if not len(inside):
            return slice(0, 0)
        return slice(max(inside[0] - 1, 0), inside[-1] + 2)

    for ax, k in zip(axes.ravel(), names):
        d = psd[k]
        sim = d.get("simulation")
        if sim is not None:
            f = np.asarray(sim["frequency_hz"])
            cut = shown(f)
            ax.fill_between(f[cut], np.asarray(sim["lower90"])[cut], np.asarray(sim["upper90"])[cut], color="0.8",
                            label="simulation 90 %")
            ax.loglog(f[cut], np.asarray(sim["psd"])[cut], "k", lw=0.8, label="simulation")
        for key, val in d.items():
            if key != "simulation":
                cut = shown(val["frequency_hz"])
                ax.loglog(np.asarray(val["frequency_hz"])[cut], np.asarray(val["psd"])[cut], label=f"SL {key}")
        ax.set_xlim(*band)
        ax.set_title(k, fontsize=9)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"PSD [{unit_of(k)}^2/Hz]")
    return _finish_panels(axes, len(names), folder, stem)


def plot_pdf_comparison(pdf: dict, folder=None, clearance=None, stem="pdf_sl_vs_simulation", names=None, *,
                        axes=None):
    """Histogram densities of the simulation against the Gaussian and trapezoidal densities of the same rms
    (Figures 5.13-5.24 style); the trapezoid's fixed parameter is the axle clearance for excursions and strokes.

    Parameters
    ----------
    pdf : dict
        Quantity -> {"simulation": {x, density}, "rms": float}.
    {folder}
    clearance : float, optional
        The trapezoid's fixed parameter [in] (no trapezoid without it).
    {stem}
    names : list of str, optional
        The quantities (default: all, one panel each).
    axes : array of matplotlib.axes.Axes, optional
        At least one per quantity (default: a new figure's, three columns).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, {saved}
    """
    from railgen.solvers.sl.describing import GAUSSIAN, trapezoidal_density
    names = names or list(pdf)
    axes = _grid_axes(len(names), axes)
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
        ax.set_xlabel(f"{k} [{unit_of(k)}]")
        ax.set_ylabel(f"density [1/{unit_of(k)}]")
    return _finish_panels(axes, len(names), folder, stem)


plot_psd_comparison.__doc__ = _shared_docstring(plot_psd_comparison.__doc__)
plot_pdf_comparison.__doc__ = _shared_docstring(plot_pdf_comparison.__doc__)
