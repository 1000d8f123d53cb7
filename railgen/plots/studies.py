"""The figures a study's data allows (:class:`railgen.studies.StudyResult`)."""
from __future__ import annotations

import numpy as np

from ._figures import _new_axes, save_figure
from .contact import plot_effective_conicity
from .simulation import plot_acceleration_psd, plot_monte_carlo, plot_stroke_psd
from .sl import plot_pdf_comparison, plot_psd_comparison
from .stability import (plot_bifurcation, plot_disturbed_runs, plot_least_damped, plot_level_stability,
                        plot_mode_shape, plot_root_locus)

__all__ = ["plot_study"]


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
        return save_figure(ax, folder, name)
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
