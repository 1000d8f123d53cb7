"""Figures of steady-state curving (:mod:`railgen.solvers.curving`)."""
from __future__ import annotations

import numpy as np

from ._figures import _new_axes

__all__ = ["plot_curving"]


def plot_curving(results, system: str = "us", axes=None):
    """Every wheelset's lateral displacement, angle of attack and rail force against speed, one line per curve and
    wheelset (a list of :class:`railgen.solvers.curving.CurvingResult`).

    Parameters
    ----------
    results : list of CurvingResult
        Cases over speeds (and radii); the unconverged ones are left out.
    system : {"us", "si"}
        Units of the axes.
    axes : three matplotlib axes, optional

    Returns
    -------
    numpy.ndarray of matplotlib axes
    """
    from railgen.units import curving_units
    u = curving_units(system)
    if axes is None:
        axes = _new_axes((3, 1), figsize=(7, 8.5), sharex=True)
    axes = np.ravel(axes)
    curves = {}
    for r in results:
        if str(r.status) != "converged":
            continue
        cv = r.inputs["curve"]
        key = (cv["radius_in"], cv["cant_rad"])
        curves.setdefault(key, []).append(r)
    for (radius, cant), rs in curves.items():
        v = [u["to_speed"](r.inputs["speed_mph"]) for r in rs]
        tag = f"R {u['to_long'](radius):.0f} {u['length_long']}, cant {1e3 * cant:.1f} mrad"
        for i in range(len(rs[0].lateral_in)):
            style = {"marker": "o", "ms": 3, "label": f"{tag}, wheelset {i + 1}"}
            axes[0].plot(v, [u["to_length"](r.lateral_in[i]) for r in rs], **style)
            axes[1].plot(v, [1e3 * r.angle_of_attack_rad[i] for r in rs], **style)
            axes[2].plot(v, [u["to_force"](r.wheel_rail_force_lbf[i]) for r in rs], **style)
    axes[0].set_ylabel(f"lateral displacement [{u['length']}]")
    axes[1].set_ylabel("angle of attack [mrad]")
    axes[2].set_ylabel(f"rails' lateral force Y [{u['force']}]")
    axes[2].set_xlabel(f"speed [{u['speed']}]")
    axes[0].set_title("steady-state curving" + (f": {results[0].inputs.get('model', '')}" if results else ""))
    for ax in axes:
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=6)
    axes[0].figure.tight_layout()
    return axes
