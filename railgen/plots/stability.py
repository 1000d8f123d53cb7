"""Figures of stability: tracked modes and the critical speed, least damped modes, root loci, mode shapes,
the levels' linear stability, and the bifurcation diagrams and disturbed runs of the nonlinear critical speed
(:mod:`railgen.solvers.stability`)."""
from __future__ import annotations

import numpy as np

from ._figures import _draws, _nan, _new_axes, _unique_legend

__all__ = ["plot_tracked_modes", "plot_linear_stability", "plot_least_damped", "plot_root_locus", "plot_mode_shape",
           "plot_level_stability", "plot_bifurcation", "plot_disturbed_runs"]


def _draw_tracked_modes(axes, speeds, modes, names):
    """Real part (upper panel) and frequency (lower) of tracked modes against speed, a colour per mode; ``names``
    None: the kinematic modes and every body mode that comes within 5 1/s of the axis (the lightly damped)."""
    a1, a2 = axes
    names = names or [k for k, m in modes.items() if k.startswith("kinematic") or
                      ((k.startswith("carbody") or k.startswith("truck")) and max(m["real"]) > -5.0)]
    for name in names:
        m = modes[name]
        line, = a1.plot(speeds, m["real"], "-", lw=1.2, label=name)
        a2.plot(speeds, m["frequency_hz"], "-", lw=1.2, color=line.get_color())
    return a1, a2


def _finish_tracked_modes(a1, a2, speed_label, title):
    a1.axhline(0.0, color="k", lw=0.5)
    a1.set_ylabel("real part [1/s]")
    a2.set_ylabel("frequency [Hz]")
    a2.set_xlabel(speed_label)
    a1.legend(fontsize=7)
    a1.set_title(title)
    return np.array([a1, a2])


@_draws(shape=(2, 1), figsize=(7, 6.5), sharex=True)
def plot_tracked_modes(sweep, axes=None, modes=None):
    """Real part and frequency of the tracked modes along the SL branch against speed, through zero, with the
    critical speed and the folds marked (a :class:`railgen.solvers.stability.sweep.StabilitySweep`).

    Parameters
    ----------
    sweep : StabilitySweep
    axes : pair of matplotlib axes, optional
    modes : list of str, optional
        The tracked modes to draw (default: the kinematic modes and every body mode that comes within 5 1/s of the
        axis).

    Returns
    -------
    numpy.ndarray of matplotlib axes
    """
    b = sweep.branch
    a1, a2 = _draw_tracked_modes(axes, np.array(b.get("speed_mph", []), float), b.get("modes", {}), modes)
    for f in sweep.folds:
        a1.axvline(f["speed_mph"], color="0.7", lw=0.5, ls=":")
    c = sweep.critical
    if c:
        a1.axvline(c["speed_mph"], color="r", ls="--", lw=1,
                   label=f"critical {c['speed_mph']:.2f} mph ({c['kind']}{', ' + c['mode'] if c.get('mode') else ''})")
    return _finish_tracked_modes(a1, a2, "speed [mph]",
                                 f"tracked modes along the SL branch: {sweep.inputs.get('model', '')}, "
                                 f"{sweep.inputs.get('gains', sweep.inputs.get('profile'))}, "
                                 f"{sweep.inputs.get('pdf')}")


def plot_linear_stability(result, axes=None, modes=None, speed_unit: str = "mph"):
    """Real part and frequency of the tracked modes of a linear stability analysis against speed, the critical
    speed marked (a :class:`railgen.solvers.stability.linear_stability.LinearStability`).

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
    a1, a2 = _draw_tracked_modes(axes, np.array(result.speeds_mph, float) * factor[speed_unit], result.modes, modes)
    c = result.critical
    if c and c.get("speed_mph"):
        vc = c["speed_mph"] * factor[speed_unit]
        a1.axvline(vc, color="r", ls="--", lw=1, label=f"critical {vc:.2f} {speed_unit} ({c['mode']}, "
                   f"{c['frequency_hz']:.3f} Hz)")
    return _finish_tracked_modes(a1, a2, f"speed [{speed_unit}]",
                                 f"linear stability at the equilibrium: {result.inputs.get('model', '')}")


@_draws(shape=(2, 1), figsize=(6.5, 6), sharex=True)
def plot_least_damped(sweeps: dict, folder=None, stem="least_damped_mode", title="", *, axes=None):
    """Damping ratio and frequency against speed (Figures 6.3, 6.7), one colour per sweep: markers for the least
    damped mode at the requested speeds, a line for the tracked mode that crosses (the kinematic mode when none
    does) along the branch, through zero; critical speeds marked.

    Parameters
    ----------
    sweeps : dict
        Label -> a sweep's curves (:func:`railgen.studies.sweep_curves`).
    {folder}
    {stem}
    title : str
        Title of the upper panel.
    {axes}

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, {saved}
    """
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
    return np.array([a1, a2])


@_draws(figsize=(6.5, 4.5))
def plot_root_locus(sweeps: dict, folder=None, stem="root_locus", *, ax=None):
    """Eigenvalues of the equivalent-linear system over speed (root locus), coloured by speed.

    Parameters
    ----------
    sweeps : dict
        Label -> a sweep's curves with ``speeds_mph`` and ``eigenvalues``.
    {folder}
    {stem}
    {ax}

    Returns
    -------
    matplotlib.axes.Axes, {saved}
    """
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
    return ax


@_draws(shape=(2, 1), figsize=(7, 5), sharex=True)
def plot_mode_shape(shape: dict, folder=None, stem="mode_shape", title="", *, axes=None):
    """Magnitude and phase of each degree of freedom in a mode shape (least damped mode).

    Parameters
    ----------
    shape : dict
        Degree of freedom -> {magnitude, phase_deg}.
    {folder}
    {stem}
    title : str
        Title of the upper panel.
    {axes}

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes, {saved}
    """
    names = list(shape)
    mag = [shape[n]["magnitude"] for n in names]
    ph = [shape[n]["phase_deg"] for n in names]
    a1, a2 = axes
    a1.bar(names, mag)
    a2.bar(names, ph, color="C1")
    a1.set_ylabel("magnitude [-] (largest = 1)")
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("degree of freedom [in or rad]")
    a2.tick_params(axis="x", rotation=60)
    a1.set_title(title or "least damped mode shape")
    return np.array([a1, a2])


@_draws(figsize=(6.5, 4.5))
def plot_level_stability(sweeps: dict, folder=None, stem="levels_stability", *, ax=None):
    """Largest real part of the linearized (at rest) eigenvalues against speed, one curve per level.

    Parameters
    ----------
    sweeps : dict
        The curves to draw.
    {folder}
    {stem}
    {ax}

    Returns
    -------
    matplotlib.axes.Axes, {saved}
    """
    for label, s in sweeps.items():
        crit = s.get("critical_speed_mph")
        ax.plot(s["speeds_mph"], s["max_real"], "o-", ms=3,
                label=label + (f" (critical {crit:.1f} mph)" if crit else ""))
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("speed [mph]")
    ax.set_ylabel("largest real part [1/s]")
    ax.legend(fontsize=7)
    return ax


@_draws(figsize=(7, 4.5))
def plot_bifurcation(diagram, ax=None, branches=(), wheelsets=None, output="excursion_1", log=True):
    """The bifurcation diagram of a ramp: every cycle's amplitude of each wheelset against speed, the nonlinear
    critical speed marked; optionally shooting branches on top (stable solid, unstable dashed).

    Parameters
    ----------
    diagram : railgen.solvers.stability.hunting.BifurcationDiagram
    {ax}
    branches : sequence of railgen.solvers.stability.periodic.OrbitBranch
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
    # the ramp's dots, drawn larger in the legend
    _unique_legend(ax, 7, lambda h, lb: Line2D([], [], marker=".", ls="", ms=8, color=h.get_color())
                   if lb.startswith("ramp,") else h)
    return ax


@_draws(figsize=(6, 4))
def plot_disturbed_runs(result, ax=None):
    """Disturbed runs (:func:`railgen.solvers.stability.hunting.hunting_speed`): the judge's trend per cycle against speed,
    coloured by verdict, the tolerance band and the hunting speed.

    Parameters
    ----------
    result : railgen.solvers.stability.hunting.HuntingSpeed
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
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
    _unique_legend(ax, 7)
    return ax
