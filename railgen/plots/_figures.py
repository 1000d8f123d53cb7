"""What every figure shares: the axes made when none are given, byte-reproducible saving, units of names."""
from __future__ import annotations

import functools
import inspect
from pathlib import Path

import numpy as np

#: the parameters and returns the drawing functions share, written once (``{folder}`` etc. in their docstrings)
_SHARED_TEXT = {
    "{folder}": "folder : path, optional\n        Save the figure there (``<stem>.png``, ``<stem>.svg``) and return the "
                "paths.",
    "{stem}": "stem : str\n        File name stem.",
    "{ax}": "ax : matplotlib.axes.Axes, optional\n        Drawn into (default: a new figure's axes).",
    "{axes}": "axes : matplotlib.axes.Axes, optional\n        Drawn into (an array of the figure's shape; default: a "
              "new figure's).",
    "{saved}": "or list of paths with ``folder``",
}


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


def _new_axes(shape=None, figsize=(6.5, 4.5), **kw):
    plt = _plt()
    if shape is None:
        return plt.subplots(figsize=figsize, **kw)[1]
    return plt.subplots(*shape, figsize=figsize, **kw)[1]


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


def _finish_panels(axes, n, folder, stem):
    """A grid of ``n`` panels finished: the legend in the first, the unused ones blank, the layout tightened, the
    figure saved with a folder."""
    axes.ravel()[0].legend(fontsize=6)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    axes.ravel()[0].figure.tight_layout()
    return _done(axes, folder, stem)


def _unique_legend(ax, fontsize=7, restyle=None):
    """A legend with one entry per label (the first artist of each; ``restyle(handle, label)`` may replace it)."""
    handles, labels = ax.get_legend_handles_labels()
    seen = {}
    for h, lb in zip(handles, labels):
        seen.setdefault(lb, restyle(h, lb) if restyle else h)
    ax.legend(seen.values(), seen.keys(), fontsize=fontsize)


def _draws(figsize=(6.5, 4.5), shape=None, **subplots):
    """Decorator of a drawing function whose ``ax`` (or ``axes``) parameter is None by default: a new figure's axes
    (``shape``, ``figsize`` and ``subplots`` keywords of :func:`matplotlib.pyplot.subplots`) when none are given, and,
    for a function with a ``folder`` parameter, the figure saved there and the paths returned when one is given.
    The function draws and returns its axes; ``{folder}``, ``{stem}``, ``{ax}``, ``{axes}`` and ``{saved}`` in its
    docstring are the shared descriptions."""
    def decorate(f):
        sig = inspect.signature(f)
        target = "ax" if "ax" in sig.parameters else "axes"

        @functools.wraps(f)
        def draw(*args, **kwargs):
            bound = sig.bind(*args, **kwargs)
            bound.apply_defaults()
            if bound.arguments[target] is None:
                bound.arguments[target] = _new_axes(shape, figsize=figsize, **subplots)
            drawn = f(*bound.args, **bound.kwargs)
            if "folder" not in bound.arguments:
                return drawn
            return _done(drawn, bound.arguments["folder"], bound.arguments["stem"])

        draw.__doc__ = _shared_docstring(f.__doc__)
        return draw
    return decorate


def _shared_docstring(doc: str | None) -> str | None:
    if doc is None:
        return None
    for key, text in _SHARED_TEXT.items():
        doc = doc.replace(key, text)
    return doc


def save_figure(fig_or_axes, folder, stem) -> list:
    """Write a figure (or the figure of an axes or an array of axes) as ``<stem>.png`` and ``<stem>.svg``,
    byte-reproducibly; returns the paths.

    Parameters
    ----------
    fig_or_axes : matplotlib.figure.Figure, matplotlib.axes.Axes or array of them
        What to save (the figure of the first axes).
    folder : path
        Where (made if missing).
    stem : str
        File name stem.

    Returns
    -------
    list of pathlib.Path
        The PNG and the SVG.
    """
    return _save(_figure_of(fig_or_axes), folder, stem)


def unit_of(name: str) -> str:
    """The unit of a nonlinearity input or simulated quantity by its name (DESIGN.md names; railgen's internal
    units): excursions and lateral strokes in, yaw strokes rad, the bolster yaw rate rad/s.

    Parameters
    ----------
    name : str
        ``excursion_1``, ``lateral_stroke_2``, ``yaw_stroke_1``, ``bolster_yaw_rate``, ...

    Returns
    -------
    str
        The unit, or ``-`` for a name of no known kind.
    """
    kind = name.rsplit("_", 1)[0] if name[-1:].isdigit() else name
    return {"excursion": "in", "lateral_stroke": "in", "yaw_stroke": "rad", "bolster_yaw_rate": "rad/s"}.get(kind, "-")


def _nan(v):
    return np.array([np.nan if x is None else x for x in v], dtype=float)
