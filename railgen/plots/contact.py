"""Figures of contact: the SL's effective conicity against the rms excursion (Figure 6.2) and the EN 15302
equivalent conicity (:mod:`railgen.solvers.contact`)."""
from __future__ import annotations

import numpy as np

from ._figures import _draws

__all__ = ["plot_effective_conicity", "plot_conicity"]


@_draws(figsize=(6, 4))
def plot_effective_conicity(conicity: dict, folder=None, stem="effective_conicity", *, ax=None):
    """The statistically linearized effective conicity lambda against the rms excursion (Figure 6.2).

    Parameters
    ----------
    conicity : dict
        The curves to draw.
    {folder}
    {stem}
    {ax}

    Returns
    -------
    matplotlib.axes.Axes, {saved}
    """
    for p, d in conicity.items():
        ax.plot(d["sigma_in"], d["lambda"], label=p)
    ax.set_xlabel("rms wheelset excursion [in]")
    ax.set_ylabel("effective conicity lambda [-]")
    ax.legend()
    return ax


@_draws(shape=(1, 2), figsize=(10, 4))
def plot_conicity(report, axes=None):
    """The rolling-radius difference against the lateral displacement and the equivalent conicity against the
    amplitude (EN 15302) of a :class:`railgen.solvers.contact.conicity.ConicityReport`.

    Parameters
    ----------
    report : ConicityReport
    {axes}

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
    """
    a0, a1 = axes
    a0.plot(report.y_mm, report.delta_r)
    a0.set_xlabel("lateral displacement y [mm]")
    a0.set_ylabel("rolling-radius difference [mm]")
    a1.plot(report.amplitude_mm, report.equivalent_conicity)
    a1.set_xlabel("amplitude [mm]")
    a1.set_ylabel("equivalent conicity [-]")
    return np.asarray([a0, a1])
