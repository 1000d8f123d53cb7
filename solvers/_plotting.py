"""The one way a solver result draws itself: by name, through the face's plotting module.

Result objects of the solvers (:class:`railgen.solvers.sl.statlin.StatlinResult`,
:class:`railgen.solvers.stability.sweep.StabilitySweep`, ...) keep a ``plot()`` convenience, but the solvers layer does not
import the face (:mod:`railgen.plots`): the layers contract forbids it.  :func:`face_plot` is the single, deliberate
runtime call from a result object up to the face, by module name, as pandas' ``DataFrame.plot`` looks up its
plotting backend module by name.  Every solver module draws through it; none imports :mod:`railgen.plots`.
"""
from __future__ import annotations

import importlib

__all__ = ["face_plot", "PLOTTING_MODULE"]

#: the face's plotting module, looked up by name when a result is drawn
PLOTTING_MODULE = "railgen.plots"


def face_plot(name: str, *args, **kwargs):
    """Call the plotting function ``name`` of :data:`PLOTTING_MODULE` with the given arguments.

    Parameters
    ----------
    name : str
        A function of :mod:`railgen.plots` (``plot_statlin_psd``, ``plot_tracked_modes``, ...).
    *args, **kwargs
        Passed on (the result object first).

    Returns
    -------
    object
        What the plotting function returns (the axes, an array of axes, or written paths).

    Raises
    ------
    ImportError
        When the plotting module (or matplotlib) cannot be imported.
    AttributeError
        When the plotting module has no function ``name``.
    """
    module = importlib.import_module(PLOTTING_MODULE)
    try:
        func = getattr(module, name)
    except AttributeError:
        raise AttributeError(f"{PLOTTING_MODULE} has no plotting function {name!r}") from None
    return func(*args, **kwargs)
