"""Figures of the analyses and studies (matplotlib), in the style of the seed's Chapters 5 and 6.

As in python-control, an analysis returns an object and ``plot_*(result, ax=None, ...)`` draws it and returns the
axes (or an array of axes); drawing never switches the matplotlib backend (pyplot is used as configured).  Saving
is the face's job: :func:`save_figure` writes ``<stem>.png`` and ``<stem>.svg`` byte-reproducibly (fixed SVG hash
salt, no dates in the metadata), and the functions that take a ``folder`` (the face's conveniences, used by the CLI
and the report) draw and then save there, returning the paths.  :func:`plot_study` draws and saves the figures a
:class:`railgen.studies.StudyResult` has data for.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_study", "save_figure", "unit_of", "plot_statlin_psd", "plot_tracked_modes", "plot_linear_stability", "plot_sl_branch", "plot_least_damped", "plot_root_locus", "plot_mode_shape", "plot_describing_functions",
           "plot_psd_comparison", "plot_pdf_comparison", "plot_acceleration_psd", "plot_effective_conicity",
           "plot_stroke_psd", "plot_level_stability", "plot_monte_carlo"]


def _plt():
    """matplotlib.pyplot as it is configured (library code never switches the backend)."""
    import matplotlib.pyplot as plt
    return plt


def _save(fig, folder, stem) -> list:
    import matplotlib
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / f"{stem}.png", folder / f"{stem}.svg"]
    with matplotlib.rc_context({"svg.hashsalt": "railgen"}):
        fig.savefig(paths[0], dpi=110, bbox_inches="tight", metadata={"Software": None})
        fig.savefig(paths[1], bbox_inches="tight", metadata={"Date": None, "Creator": None})
    _plt().close(fig)
    return paths


def _figure_of(obj):
    first = np.ravel(obj)[0] if isinstance(obj, (np.ndarray, list, tuple)) else obj
    return first.figure if hasattr(first, "figure") and not hasattr(first, "savefig") else first


def _done(axes, folder, stem):
    """The drawn axes, or (with a folder: the face's convenience) the paths of the saved figure."""
    return axes if folder is None else _save(_figure_of(axes), folder, stem)


def _grid_axes(n, axes=None):
    """Axes for n panels: the given ones, or a new figure's in three columns (as a 2-D array)."""
    if axes is not None:
        axes = np.atleast_2d(np.asarray(axes, dtype=object))
        if axes.size < n:
            raise ValueError(f"{n} panels need at least {n} axes, got {axes.size}")
        return axes
    cols = 3
    rows = max(1, int(np.ceil(n / cols)))
    return _new_axes((rows, cols), figsize=(12, 3 * rows), squeeze=False)


def _new_axes(shape=None, figsize=(6.5, 4.5), **kw):
    plt = _plt()
    if shape is None:
        return plt.subplots(figsize=figsize, **kw)[1]
    return plt.subplots(*shape, figsize=figsize, **kw)[1]


def save_figure(fig_or_axes, folder, stem) -> list:
    """Write a figure (or the figure of an axes or an array of axes) as ``<stem>.png`` and ``<stem>.svg``,
    byte-reproducibly; returns the paths."""
    return _save(_figure_of(fig_or_axes), folder, stem)


def plot_statlin_psd(result, names=None, ax=None):
    """Log-log PSDs of the nonlinearity inputs of a statistical linearization (Figures 5.4-5.9 style).

    Parameters
    ----------
    result : railgen.solvers.statlin.StatlinResult
    names : list of str, optional
        Nonlinearity inputs (default: the excursions).
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        ax = _new_axes(figsize=(6, 4))
    for k in (names or [n for n in result.psd if n.startswith("excursion")]):
        ax.loglog(result.frequencies_hz, result.psd[k], label=k)
    ax.set_xlabel("frequency [Hz]")
    u = unit_of((names or ["excursion_1"])[0])
    ax.set_ylabel(f"PSD [{u}^2/Hz]")
    ax.set_title(f"{result.inputs.get('model', '')} {result.inputs.get('speed_mph', '')} mph, "
                 f"{result.inputs.get('pdf')} ({result.status})")
    ax.legend()
    return ax


def plot_tracked_modes(sweep, axes=None, modes=None):
    """Real part and frequency of the tracked modes along the SL branch against speed, through zero, with the
    critical speed and the folds marked (a :class:`railgen.solvers.sweep.StabilitySweep`).

    Parameters
    ----------
    sweep : StabilitySweep
    axes : pair of matplotlib axes, optional
    modes : list of str, optional
        The tracked modes to draw (default: the kinematic modes and the carbody and truck lateral modes).

    Returns
    -------
    numpy.ndarray of matplotlib axes
    """
    if axes is None:
        axes = _new_axes((2, 1), figsize=(7, 6.5), sharex=True)
    a1, a2 = axes
    b = sweep.branch
    # default: the kinematic modes and every body mode that comes within 5 1/s of the axis (the lightly damped)
    names = modes or [k for k, m in b.get("modes", {}).items() if k.startswith("kinematic") or
                      ((k.startswith("carbody") or k.startswith("truck")) and max(m["real"]) > -5.0)]
    v = np.array(b.get("speed_mph", []), float)
    for name in names:
        m = b["modes"][name]
        line, = a1.plot(v, m["real"], "-", lw=1.2, label=name)
        a2.plot(v, m["frequency_hz"], "-", lw=1.2, color=line.get_color())
    for f in sweep.folds:
        a1.axvline(f["speed_mph"], color="0.7", lw=0.5, ls=":")
    c = sweep.critical
    if c:
        a1.axvline(c["speed_mph"], color="r", ls="--", lw=1,
                   label=f"critical {c['speed_mph']:.2f} mph ({c['kind']}{', ' + c['mode'] if c.get('mode') else ''})")
    a1.axhline(0.0, color="k", lw=0.5)
    a1.set_ylabel("real part [1/s]")
    a2.set_ylabel("frequency [Hz]")
    a2.set_xlabel("speed [mph]")
    a1.legend(fontsize=7)
    a1.set_title(f"tracked modes along the SL branch: {sweep.inputs.get('model', '')}, "
                 f"{sweep.inputs.get('gains', sweep.inputs.get('profile'))}, "
                 f"{sweep.inputs.get('pdf')}")
    return np.array([a1, a2])


def plot_linear_stability(result, axes=None, modes=None, speed_unit: str = "mph"):
    """Real part and frequency of the tracked modes of a linear stability analysis against speed, the critical
    speed marked (a :class:`railgen.solvers.linear_stability.LinearStability`).

    Parameters
    ----------
    result : LinearStability
    axes : pair of matplotlib axes, optional
    modes : list of str, optional
        The tracked modes to draw (default: the kinematic modes and every body mode that comes within 5 1/s of the
        axis).
    speed_unit : {"mph", "km/h", "m/s"}
        The unit of the speed axis.

    Returns
    -------
    numpy.ndarray of matplotlib axes
    """
    factor = {"mph": 1.0, "km/h": 1.609344, "m/s": 0.44704}
    if speed_unit not in factor:
        raise ValueError(f"speed_unit {speed_unit!r}: use {', '.join(factor)}")
    if axes is None:
        axes = _new_axes((2, 1), figsize=(7, 6.5), sharex=True)
    a1, a2 = axes
    names = modes or [k for k, m in result.modes.items() if k.startswith("kinematic") or
                      ((k.startswith("carbody") or k.startswith("truck")) and max(m["real"]) > -5.0)]
    v = np.array(result.speeds_mph, float) * factor[speed_unit]
    for name in names:
        m = result.modes[name]
        line, = a1.plot(v, m["real"], "-", lw=1.2, label=name)
        a2.plot(v, m["frequency_hz"], "-", lw=1.2, color=line.get_color())
    c = result.critical
    if c and c.get("speed_mph"):
        vc = c["speed_mph"] * factor[speed_unit]
        a1.axvline(vc, color="r", ls="--", lw=1, label=f"critical {vc:.2f} {speed_unit} ({c['mode']}, "
                   f"{c['frequency_hz']:.3f} Hz)")
    a1.axhline(0.0, color="k", lw=0.5)
    a1.set_ylabel("real part [1/s]")
    a2.set_ylabel("frequency [Hz]")
    a2.set_xlabel(f"speed [{speed_unit}]")
    a1.legend(fontsize=7)
    a1.set_title(f"linear stability at the equilibrium: {result.inputs.get('model', '')}")
    return np.array([a1, a2])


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
    if ax is None:
        ax = _new_axes(figsize=(7, 4.5))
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


def unit_of(name: str) -> str:
    """The unit of a nonlinearity input or simulated quantity by its name (DESIGN.md names; railgen's internal
    units): excursions and lateral strokes in, yaw strokes rad, the bolster yaw rate rad/s."""
    kind = name.rsplit("_", 1)[0] if name[-1:].isdigit() else name
    return {"excursion": "in", "lateral_stroke": "in", "yaw_stroke": "rad", "bolster_yaw_rate": "rad/s"}.get(kind, "-")


def _nan(v):
    return np.array([np.nan if x is None else x for x in v], dtype=float)


def plot_least_damped(sweeps: dict, folder=None, stem="least_damped_mode", title="", *, axes=None):
    """Damping ratio and frequency against speed (Figures 6.3, 6.7), one colour per sweep: markers for the least
    damped mode at the requested speeds, a line for the tracked mode that crosses (the kinematic mode when none
    does) along the branch, through zero; critical speeds marked.

    Parameters
    ----------
    sweeps : dict
        Label -> a sweep's curves (:func:`railgen.studies.sweep_curves`).
    folder : path, optional
        Save the figure there (``<stem>.png``, ``<stem>.svg``) and return the paths.
    stem : str
        File name stem.
    title : str
        Title of the upper panel.
    axes : pair of matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, or list of paths with ``folder``
    """
    if axes is None:
        axes = _new_axes((2, 1), figsize=(6.5, 6), sharex=True)
    a1, a2 = axes
    for k, (label, s) in enumerate(sweeps.items()):
        v = np.array(s["speeds_mph"], float)
        ok = np.array(s.get("converged", [True] * len(v)), bool)
        z, f = _nan(s["damping_ratio"]), _nan(s["frequency_hz"])
        z[~ok], f[~ok] = np.nan, np.nan
        crit = s.get("critical_speed_mph")
        kind = (s.get("critical") or {}).get("kind", "")
        line, = a1.plot(v, z, "o", ms=3, label=label + (f" (critical {crit:.1f} mph, {kind})" if crit else ""))
        a2.plot(v, f, "o", ms=3, color=line.get_color())
        b = s.get("branch") or {}
        modes = b.get("modes") or {}
        name = (s.get("critical") or {}).get("mode") or next((m for m in modes if m.startswith("kinematic")), None)
        if name in modes:
            re, fr = np.array(modes[name]["real"], float), np.array(modes[name]["frequency_hz"], float)
            zeta = -re / np.sqrt(re**2 + (2 * np.pi * fr) ** 2)
            a1.plot(b["speed_mph"], zeta, "-", lw=0.9, color=line.get_color())
            a2.plot(b["speed_mph"], fr, "-", lw=0.9, color=line.get_color())
        if crit:
            a1.axvline(crit, color=line.get_color(), ls="--", lw=0.8)
    a1.axhline(0.0, color="k", lw=0.5)
    a1.set_ylabel("damping ratio [-]")
    a2.set_ylabel("frequency [Hz]")
    a2.set_xlabel("speed [mph]")
    a1.legend(fontsize=7)
    a1.set_title(title or "least damped mode (markers) and the crossing mode along the branch (lines)")
    return _done(np.array([a1, a2]), folder, stem)


def plot_root_locus(sweeps: dict, folder=None, stem="root_locus", *, ax=None):
    """Eigenvalues of the equivalent-linear system over speed (root locus), coloured by speed.

    Parameters
    ----------
    sweeps : dict
        Label -> a sweep's curves with ``speeds_mph`` and ``eigenvalues``.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).

    Returns
    -------
    matplotlib.axes.Axes, or list of paths with ``folder``
    """
    if ax is None:
        ax = _new_axes(figsize=(6.5, 4.5))
    fig = ax.figure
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
    return _done(ax, folder, stem)


def plot_mode_shape(shape: dict, folder=None, stem="mode_shape", title="", *, axes=None):
    """Magnitude and phase of each degree of freedom in a mode shape (least damped mode).

    Parameters
    ----------
    shape : dict
        Degree of freedom -> {magnitude, phase_deg}.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    title : str
        Title of the upper panel.
    axes : pair of matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, or list of paths with ``folder``
    """
    names = list(shape)
    mag = [shape[n]["magnitude"] for n in names]
    ph = [shape[n]["phase_deg"] for n in names]
    if axes is None:
        axes = _new_axes((2, 1), figsize=(7, 5), sharex=True)
    a1, a2 = axes
    a1.bar(names, mag)
    a2.bar(names, ph, color="C1")
    a1.set_ylabel("magnitude [-] (largest = 1)")
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("degree of freedom [in or rad]")
    a2.tick_params(axis="x", rotation=60)
    a1.set_title(title or "least damped mode shape")
    return _done(np.array([a1, a2]), folder, stem)


def _first_element(model, kind):
    """The parameters (role -> value) of the model's first nonlinear element of a kind, or None."""
    if model is None:
        return None
    P = dict(zip(model.parameter_names, model.parameters()))
    for info in model.manifest["nonlinear_elements"].values():
        if info["kind"] == kind:
            return {role: float(P[name]) for role, name in info.get("parameters", {}).items()}
    return None


def plot_describing_functions(folder=None, gains=("heumann", "new_aar"), model=None, stem="describing_functions",
                              *, axes=None, sigma_low=1e-3, profiles=None):
    """Equivalent gains against sigma (Figures 5.1-5.3): the wheel/rail gains of Appendix D for both densities, and
    the suspension describing functions (dead band, hardening spring, Coulomb) Gaussian against trapezoidal, with
    the parameters of the model's elements.

    Parameters
    ----------
    folder : path, optional
        Save the figure there and return the paths.
    gains : sequence of str
        The Appendix D gain tables to draw.
    model : railgen.models.GeneratedModel, optional
        Its first dead-band, hardening and Coulomb elements (``manifest["nonlinear_elements"]``, parameters by role)
        give the suspension panels; without the model, or for an element kind it does not have, the panel is
        left empty.
    stem : str
        File name stem.
    axes : (2, 4) array of matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's).
    sigma_low : float
        The Coulomb gain's lock-up rate [rad/s] (the SL's default).
    profiles : sequence of str, optional
        Deprecated name of ``gains``.

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, or list of paths with ``folder``
    """
    from railgen.solvers.describing import (coulomb_gain, deadband_gain, hardening_gain,
                                            trapezoidal_deadband_gain, trapezoidal_hardening_gain)
    from railgen.solvers.wheel_rail_gains import GAIN_COLUMNS, geometry_gains
    if profiles is not None:
        import warnings
        warnings.warn("profiles= is deprecated, use gains=", DeprecationWarning, stacklevel=2)
        gains = profiles
    if axes is None:
        axes = _new_axes((2, 4), figsize=(13, 6))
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
    return _done(axes, folder, stem)


def plot_psd_comparison(psd: dict, folder=None, stem="psd_sl_vs_simulation", names=None, *, axes=None):
    """PSDs of the SL (each density) against the simulation with its 90 % band (Figures 5.4-5.9 style); an entry
    ``simulation`` of None draws the SL alone.

    Parameters
    ----------
    psd : dict
        Quantity -> {density: {frequency_hz, psd}, "simulation": {frequency_hz, psd, lower90, upper90} or None}.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    names : list of str, optional
        The quantities (default: all, one panel each).
    axes : array of matplotlib.axes.Axes, optional
        At least one per quantity (default: a new figure's, three columns).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, or list of paths with ``folder``
    """
    names = names or list(psd)
    axes = _grid_axes(len(names), axes)
    fig = axes.ravel()[0].figure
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
        ax.set_ylabel(f"PSD [{unit_of(k)}^2/Hz]")
    axes.ravel()[0].legend(fontsize=6)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    fig.tight_layout()
    return _done(axes, folder, stem)


def plot_pdf_comparison(pdf: dict, folder=None, clearance=None, stem="pdf_sl_vs_simulation", names=None, *,
                        axes=None):
    """Histogram densities of the simulation against the Gaussian and trapezoidal densities of the same rms
    (Figures 5.13-5.24 style); the trapezoid's fixed parameter is the axle clearance for excursions and strokes.

    Parameters
    ----------
    pdf : dict
        Quantity -> {"simulation": {x, density}, "rms": float}.
    folder : path, optional
        Save the figure there and return the paths.
    clearance : float, optional
        The trapezoid's fixed parameter [in] (no trapezoid without it).
    stem : str
        File name stem.
    names : list of str, optional
        The quantities (default: all, one panel each).
    axes : array of matplotlib.axes.Axes, optional
        At least one per quantity (default: a new figure's, three columns).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, or list of paths with ``folder``
    """
    from railgen.solvers.describing import GAUSSIAN, trapezoidal_density
    names = names or list(pdf)
    axes = _grid_axes(len(names), axes)
    fig = axes.ravel()[0].figure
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
    axes.ravel()[0].legend(fontsize=6)
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    fig.tight_layout()
    return _done(axes, folder, stem)


def plot_acceleration_psd(psds: dict, folder=None, stem="acceleration_psd", *, ax=None):
    """Truck (and carbody) lateral acceleration PSDs per case (Figure 6.4).

    Parameters
    ----------
    psds : dict
        The curves to draw.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).

    Returns
    -------
    matplotlib.axes.Axes, or list of paths with ``folder``
    """
    if ax is None:
        ax = _new_axes(figsize=(6.5, 4.5))
    for label, d in psds.items():
        f = np.asarray(d["frequency_hz"])
        for k, v in d.items():
            if k.startswith("truck"):
                ax.loglog(f, v, label=f"{label} {k}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [g^2/Hz]")
    ax.set_title("lateral truck acceleration")
    ax.legend(fontsize=7)
    return _done(ax, folder, stem)


def plot_effective_conicity(conicity: dict, folder=None, stem="effective_conicity", *, ax=None):
    """The statistically linearized effective conicity lambda against the rms excursion (Figure 6.2).

    Parameters
    ----------
    conicity : dict
        The curves to draw.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).

    Returns
    -------
    matplotlib.axes.Axes, or list of paths with ``folder``
    """
    if ax is None:
        ax = _new_axes(figsize=(6, 4))
    for p, d in conicity.items():
        ax.plot(d["sigma_in"], d["lambda"], label=p)
    ax.set_xlabel("rms wheelset excursion [in]")
    ax.set_ylabel("effective conicity lambda [-]")
    ax.legend()
    return _done(ax, folder, stem)


def plot_stroke_psd(curves: dict, folder=None, stem="lateral_stroke_1_psd", *, ax=None):
    """PSD of the leading lateral primary stroke, half against full carbody (Figure 6.1).

    Parameters
    ----------
    curves : dict
        The curves to draw.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).

    Returns
    -------
    matplotlib.axes.Axes, or list of paths with ``folder``
    """
    if ax is None:
        ax = _new_axes(figsize=(6, 4))
    for label, d in curves.items():
        ax.loglog(d["frequency_hz"], d["psd"], label=label)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [in^2/Hz]")
    ax.legend()
    return _done(ax, folder, stem)


def plot_level_stability(sweeps: dict, folder=None, stem="levels_stability", *, ax=None):
    """Largest real part of the linearized (at rest) eigenvalues against speed, one curve per level.

    Parameters
    ----------
    sweeps : dict
        The curves to draw.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).

    Returns
    -------
    matplotlib.axes.Axes, or list of paths with ``folder``
    """
    if ax is None:
        ax = _new_axes(figsize=(6.5, 4.5))
    for label, s in sweeps.items():
        crit = s.get("critical_speed_mph")
        ax.plot(s["speeds_mph"], s["max_real"], "o-", ms=3,
                label=label + (f" (critical {crit:.1f} mph)" if crit else ""))
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("speed [mph]")
    ax.set_ylabel("largest real part [1/s]")
    ax.legend(fontsize=7)
    return _done(ax, folder, stem)


def plot_monte_carlo(summary: list, folder=None, stem="monte_carlo_spread", *, ax=None):
    """rms of each quantity over the realizations: mean with min-max range.

    Parameters
    ----------
    summary : list
        The curves to draw.
    folder : path, optional
        Save the figure there and return the paths.
    stem : str
        File name stem.
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).

    Returns
    -------
    matplotlib.axes.Axes, or list of paths with ``folder``
    """
    if ax is None:
        ax = _new_axes(figsize=(7, 4))
    names = [r["quantity"] for r in summary]
    m = np.array([r["rms_mean"] for r in summary])
    lo, hi = np.array([r["rms_min"] for r in summary]), np.array([r["rms_max"] for r in summary])
    ax.errorbar(range(len(names)), m, yerr=[m - lo, hi - m], fmt="o", capsize=3)
    ax.set_xticks(range(len(names)), [f"{nm} [{unit_of(nm)}]" for nm in names], rotation=60)
    ax.set_yscale("log")
    ax.set_xlabel("quantity [its unit]")
    ax.set_ylabel("rms (min-max over realizations) [unit of the quantity]")
    return _done(ax, folder, stem)


def plot_study(result, folder) -> list:
    """Every figure the study's data allows; returns the paths written."""
    c, name, out = result.curves, result.name, []
    sweeps = c.get("sweeps") or {}
    if name == "levels_study":
        return plot_level_stability(sweeps, folder, f"{name}_stability")
    if name == "hunting_study":
        from types import SimpleNamespace
        if "diagram" in c:
            d = c["diagram"]
            cyc = {w: {k: np.array([np.nan if x is None else x for x in v], float) for k, v in cw.items()}
                   for w, cw in d["cycles"].items()}
            ax = plot_bifurcation(SimpleNamespace(cycles=cyc, critical_speed_mph=d["critical_speed_mph"],
                                                  inputs=d["inputs"], rate_mph_per_s=d["rate_mph_per_s"]),
                                  _new_axes(figsize=(7, 4.5)))
        else:
            ax = plot_disturbed_runs(SimpleNamespace(**c["disturbed"]), _new_axes(figsize=(6, 4)))
        return _save(ax.figure, folder, name)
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
    for key in (k for k in c if k.startswith("psd_") and k.endswith("_1")):
        out += plot_stroke_psd(c[key], folder, f"{name}_{key[4:]}_psd")
    if "psd" in c and "pdf" in c:
        out += plot_psd_comparison(c["psd"], folder, f"{name}_psd")
        out += plot_pdf_comparison(c["pdf"], folder, result.inputs.get("axle_clearance_in"), f"{name}_pdf")
    if name == "monte_carlo":
        out += plot_monte_carlo(result.summary, folder, f"{name}_spread")
    return out


# --- bifurcation diagrams of the nonlinear critical speed (railgen.solvers.hunting, railgen.solvers.periodic) -------
__all__ += ["plot_bifurcation", "plot_disturbed_runs"]


def plot_bifurcation(diagram, ax=None, branches=(), wheelsets=None, output="excursion_1", log=True):
    """The bifurcation diagram of a ramp: every cycle's amplitude of each wheelset against speed, the nonlinear
    critical speed marked; optionally shooting branches on top (stable solid, unstable dashed).

    Parameters
    ----------
    diagram : railgen.solvers.hunting.BifurcationDiagram
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).
    branches : sequence of railgen.solvers.periodic.OrbitBranch
        Periodic orbits from shooting, drawn by their ``output`` amplitude.
    wheelsets : sequence of str, optional
        Which ``excursion_i`` to draw (default: all).
    output : str
        The branches' output to draw.
    log : bool
        Logarithmic amplitude axis (shows the decay below the critical speed).

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        ax = _new_axes(figsize=(7, 4.5))
    names = list(wheelsets) if wheelsets is not None else sorted(diagram.cycles)
    for k, name in enumerate(names):
        c = diagram.cycles[name]
        ax.plot(c["speed_mph"], c["amplitude_in"], ".", ms=1.5, color=f"C{k}",
                label=f"ramp, wheelset {name.rsplit('_', 1)[1]}")
    for b in branches:
        for stable in (True, False):
            pts = [(o.speed_mph, o.amplitudes[output]) for o in b.orbits if o.stable == stable]
            if pts:
                v, a = zip(*sorted(pts))
                ax.plot(v, a, "-" if stable else "--", color="k", lw=1.5, zorder=3,
                        label=f"shooting, {'stable' if stable else 'unstable'}")
        if b.fold_speed_mph is not None:
            a_fold = min((o for o in b.orbits), key=lambda o: abs(o.speed_mph - b.fold_speed_mph)).amplitudes[output]
            ax.plot([b.fold_speed_mph], [a_fold], "kv", ms=6, zorder=4, label="fold (shooting)")
    if diagram.critical_speed_mph is not None:
        ax.axvline(diagram.critical_speed_mph, color="r", ls="--", lw=1.0,
                   label=f"nonlinear critical speed {diagram.critical_speed_mph:.1f} mph")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("speed [mph]")
    ax.set_ylabel("limit-cycle amplitude of the excursion [in]")
    ax.set_title(f"{diagram.inputs.get('model', '')}: ramp {diagram.rate_mph_per_s:g} mph/s", fontsize=9)
    from matplotlib.lines import Line2D
    handles, labels = ax.get_legend_handles_labels()
    seen = {}
    for h, lb in zip(handles, labels):
        if lb.startswith("ramp,"):                       # the ramp's dots, drawn larger in the legend
            h = Line2D([], [], marker=".", ls="", ms=8, color=h.get_color())
        seen.setdefault(lb, h)
    ax.legend(seen.values(), seen.keys(), fontsize=7)
    return ax


def plot_disturbed_runs(result, ax=None):
    """Disturbed runs (:func:`railgen.solvers.hunting.hunting_speed`): the judge's trend per cycle against speed,
    coloured by verdict, the tolerance band and the hunting speed.

    Parameters
    ----------
    result : railgen.solvers.hunting.HuntingSpeed
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    if ax is None:
        ax = _new_axes(figsize=(6, 4))
    colours = {"decaying": "C0", "limit_cycle": "C2", "growing": "C3", "diverged": "C3", "undetermined": "0.5"}
    tol = result.inputs.get("tolerance_per_cycle", 0.0)
    for v, d, b in zip(result.speeds_mph, result.verdicts, result.trend_per_cycle):
        y = b if b is not None else (10 * tol if d == "diverged" else 0.0)
        ax.plot([v], [y], "o", color=colours.get(d, "k"), label=d)
    ax.axhspan(-tol, tol, color="C2", alpha=0.15)
    ax.axhline(0.0, color="k", lw=0.5)
    if result.hunting_speed_mph:
        ax.axvline(result.hunting_speed_mph, color="r", ls="--",
                   label=f"hunting from {result.hunting_speed_mph:.1f} mph")
    ax.set_yscale("symlog", linthresh=max(tol, 1e-6))
    ax.set_xlabel("speed [mph]")
    ax.set_ylabel("trend of log(amplitude) [1/cycle]")
    handles, labels = ax.get_legend_handles_labels()
    seen = {}
    for h, lb in zip(handles, labels):
        seen.setdefault(lb, h)
    ax.legend(seen.values(), seen.keys(), fontsize=7)
    return ax


def plot_conicity(report, axes=None):
    """The rolling-radius difference against the lateral displacement and the equivalent conicity against the
    amplitude (EN 15302) of a :class:`railgen.solvers.conicity.ConicityReport`.

    Parameters
    ----------
    report : ConicityReport
    axes : pair of matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
    """
    if axes is None:
        axes = _new_axes((1, 2), figsize=(10, 4))
    a0, a1 = axes
    a0.plot(report.y_mm, report.delta_r)
    a0.set_xlabel("lateral displacement y [mm]")
    a0.set_ylabel("rolling-radius difference [mm]")
    a1.plot(report.amplitude_mm, report.equivalent_conicity)
    a1.set_xlabel("amplitude [mm]")
    a1.set_ylabel("equivalent conicity [-]")
    return np.asarray([a0, a1])


__all__ += ["plot_conicity"]


def plot_sensitivity_tornado(sensitivity, output, ax=None, top: int = 15):
    """Tornado chart of the normalized sensitivities p/y dy/dp of one output of a
    :class:`railgen.solvers.sensitivity.SLSensitivity`: the ``top`` largest in magnitude, largest at the top.

    Parameters
    ----------
    sensitivity : SLSensitivity
    output : str
        One of ``sensitivity.outputs`` (``rms:excursion_1``, ``mode_real``, ``critical_speed_mph``, ...).
    ax : matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's axes).
    top : int
        How many parameters to show.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if output not in sensitivity.outputs:
        raise ValueError(f"unknown output {output!r}; known: {', '.join(sensitivity.outputs)}")
    norm = np.nan_to_num(sensitivity.normalized()[sensitivity.outputs.index(output)])
    order = np.argsort(-np.abs(norm))[:top][::-1]
    if ax is None:
        ax = _new_axes(figsize=(6.5, 0.3 * len(order) + 1.5))
    ax.barh(np.arange(len(order)), norm[order], color=["tab:red" if v > 0 else "tab:blue" for v in norm[order]])
    ax.set_yticks(np.arange(len(order)), [sensitivity.parameters[k] for k in order])
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel(f"normalized sensitivity (p/y) dy/dp of {output} [-]")
    ax.set_ylabel("parameter [-]")
    ax.set_title(f"{sensitivity.inputs.get('model', '')} {sensitivity.inputs.get('speed_mph', 0):.4g} mph, "
                 f"{sensitivity.inputs.get('pdf', '')}")
    return ax


__all__ += ["plot_sensitivity_tornado"]


def plot_optimization_history(optimum, axes=None):
    """The objective and the design parameters over the evaluations of a
    :class:`railgen.solvers.optimize.DesignOptimum`.

    Parameters
    ----------
    optimum : DesignOptimum
    axes : pair of matplotlib.axes.Axes, optional
        Drawn into (default: a new figure's).

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
    """
    if axes is None:
        axes = _new_axes((2, 1), figsize=(6.5, 6), sharex=True)
    a0, a1 = axes
    k = np.arange(1, len(optimum.history) + 1)
    label = "critical speed [mph]" if optimum.inputs.get("objective") == "critical_speed" else "weighted rms [-]"
    a0.plot(k, [h["objective"] for h in optimum.history], "o-")
    a0.set_ylabel(label)
    for p in optimum.parameters:
        a1.plot(k, [h["parameters"][p] for h in optimum.history], "o-", label=p)
    a1.set_xlabel("iteration [-]")
    a1.set_ylabel("parameter value [model units]")
    a1.legend()
    return np.asarray([a0, a1])


__all__ += ["plot_optimization_history"]
