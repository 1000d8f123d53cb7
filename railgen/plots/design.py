"""Figures of design: sensitivity tornado charts and optimization histories (:mod:`railgen.solvers.design`)."""
from __future__ import annotations

import numpy as np

from ._figures import _draws, _new_axes

__all__ = ["plot_sensitivity_tornado", "plot_optimization_history"]


def plot_sensitivity_tornado(sensitivity, output, ax=None, top: int = 15):
    """Tornado chart of the normalized sensitivities p/y dy/dp of one output of a
    :class:`railgen.solvers.design.sensitivity.SLSensitivity`: the ``top`` largest in magnitude, largest at the top.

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


@_draws(shape=(2, 1), figsize=(6.5, 6), sharex=True)
def plot_optimization_history(optimum, axes=None):
    """The objective and the design parameters over the evaluations of a
    :class:`railgen.solvers.design.optimize.DesignOptimum`.

    Parameters
    ----------
    optimum : DesignOptimum
    {axes}

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
    """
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
