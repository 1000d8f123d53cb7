"""Figures of simulations: acceleration and stroke PSDs (Figures 6.1, 6.4) and the spread of Monte Carlo runs
(:mod:`railgen.solvers.simulation`)."""
from __future__ import annotations

import numpy as np

from ._figures import _draws, unit_of

__all__ = ["plot_acceleration_psd", "plot_stroke_psd", "plot_monte_carlo"]


@_draws(figsize=(6.5, 4.5))
def plot_acceleration_psd(psds: dict, folder=None, stem="acceleration_psd", *, ax=None):
    """Truck (and carbody) lateral acceleration PSDs per case (Figure 6.4).

    Parameters
    ----------
    psds : dict
        The curves to draw.
    {folder}
    {stem}
    {ax}

    Returns
    -------
    matplotlib.axes.Axes, {saved}
    """
    for label, d in psds.items():
        f = np.asarray(d["frequency_hz"])
        for k, v in d.items():
            if k.startswith("truck"):
                ax.loglog(f, v, label=f"{label} {k}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [g^2/Hz]")
    ax.set_title("lateral truck acceleration")
    ax.legend(fontsize=7)
    return ax


@_draws(figsize=(6, 4))
def plot_stroke_psd(curves: dict, folder=None, stem="lateral_stroke_1_psd", *, ax=None):
    """PSD of the leading lateral primary stroke, half against full carbody (Figure 6.1).

    Parameters
    ----------
    curves : dict
        The curves to draw.
    {folder}
    {stem}
    {ax}

    Returns
    -------
    matplotlib.axes.Axes, {saved}
    """
    for label, d in curves.items():
        ax.loglog(d["frequency_hz"], d["psd"], label=label)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [in^2/Hz]")
    ax.legend()
    return ax


@_draws(figsize=(7, 4))
def plot_monte_carlo(summary: list, folder=None, stem="monte_carlo_spread", *, ax=None):
    """rms of each quantity over the realizations: mean with min-max range.

    Parameters
    ----------
    summary : list
        The curves to draw.
    {folder}
    {stem}
    {ax}

    Returns
    -------
    matplotlib.axes.Axes, {saved}
    """
    names = [r["quantity"] for r in summary]
    m = np.array([r["rms_mean"] for r in summary])
    lo, hi = np.array([r["rms_min"] for r in summary]), np.array([r["rms_max"] for r in summary])
    ax.errorbar(range(len(names)), m, yerr=[m - lo, hi - m], fmt="o", capsize=3)
    ax.set_xticks(range(len(names)), [f"{nm} [{unit_of(nm)}]" for nm in names], rotation=60)
    ax.set_yscale("log")
    ax.set_xlabel("quantity [its unit]")
    ax.set_ylabel("rms (min-max over realizations) [unit of the quantity]")
    return ax
