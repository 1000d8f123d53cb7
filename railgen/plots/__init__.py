"""Figures of the analyses and studies (matplotlib), in the style of the seed's Chapters 5 and 6.

As in python-control, an analysis returns an object and ``plot_*(result, ax=None, ...)`` draws it and returns the
axes (or an array of axes); drawing never switches the matplotlib backend (pyplot is used as configured).  Saving
is the face's job: :func:`save_figure` writes ``<stem>.png`` and ``<stem>.svg`` byte-reproducibly (fixed SVG hash
salt, no dates in the metadata), and the functions that take a ``folder`` (the face's conveniences, used by the CLI
and the report) draw and then save there, returning the paths.  :func:`plot_study` draws and saves the figures a
:class:`railgen.studies.StudyResult` has data for.

One module per topic, as in :mod:`railgen.solvers`: :mod:`~railgen.plots.sl`, :mod:`~railgen.plots.stability`,
:mod:`~railgen.plots.simulation`, :mod:`~railgen.plots.contact`, :mod:`~railgen.plots.curving`, :mod:`~railgen.plots.design` and
:mod:`~railgen.plots.studies`; what they share (the axes made when none are given, saving, units) is in
``_figures``.  Every function is importable from here.
"""

from __future__ import annotations

from ._figures import save_figure, unit_of
from .contact import plot_conicity, plot_effective_conicity
from .curving import plot_curving
from .design import plot_optimization_history, plot_sensitivity_tornado
from .simulation import plot_acceleration_psd, plot_monte_carlo, plot_stroke_psd
from .sl import (plot_describing_functions, plot_pdf_comparison, plot_psd_comparison, plot_sl_branch,
                 plot_statlin_psd)
from .stability import (plot_bifurcation, plot_disturbed_runs, plot_least_damped, plot_level_stability,
                        plot_linear_stability, plot_mode_shape, plot_root_locus, plot_tracked_modes)
from .studies import plot_study

__all__ = ["plot_study", "save_figure", "unit_of", "plot_statlin_psd", "plot_tracked_modes", "plot_linear_stability",
           "plot_sl_branch", "plot_least_damped", "plot_root_locus", "plot_mode_shape", "plot_describing_functions",
           "plot_psd_comparison", "plot_pdf_comparison", "plot_acceleration_psd", "plot_effective_conicity",
           "plot_stroke_psd", "plot_level_stability", "plot_monte_carlo", "plot_bifurcation", "plot_disturbed_runs",
           "plot_conicity", "plot_sensitivity_tornado", "plot_optimization_history", "plot_curving"]
