"""Plotting follows python-control: analyses return objects, ``plot_*(result, ax=None)`` draws and returns the axes,
only the face saves files, library code never switches the matplotlib backend, and solvers never import the face
(their results draw through :func:`railgen.solvers._plotting.face_plot`)."""
import ast
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = sorted((ROOT / "solvers").glob("*.py")) + sorted((ROOT / "railgen").rglob("*.py"))


def _calls_matplotlib_use(tree) -> bool:
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "use":
            v = node.func.value
            if isinstance(v, ast.Name) and v.id in ("matplotlib", "mpl"):
                return True
        if isinstance(node, ast.ImportFrom) and node.module == "matplotlib" and any(a.name == "use"
                                                                                   for a in node.names):
            return True
    return False


def test_library_never_switches_the_backend():
    bad = [str(p.relative_to(ROOT)) for p in LIBRARY if _calls_matplotlib_use(ast.parse(p.read_text()))]
    assert not bad, f"matplotlib.use(...) in {bad}"


def test_solvers_do_not_import_the_face():
    """Not at module level, not inside a function: the only way up is face_plot, by name."""
    bad = []
    for p in sorted((ROOT / "solvers").glob("*.py")):
        for node in ast.walk(ast.parse(p.read_text())):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            for mod in mods:
                if mod.startswith(("railgen.plots", "railgen.report", "railgen.cli", "railgen.bench",
                                   "railgen.studies")) or (isinstance(node, ast.ImportFrom) and node.level
                                                           and mod.split(".")[0] in ("plots", "report", "cli")):
                    bad.append(f"{p.name}:{node.lineno}: {mod}")
    assert not bad, bad


def test_plot_functions_draw_into_given_axes_and_return_them():
    import matplotlib.pyplot as plt
    import railgen.plots as P
    from railgen.models import load_model
    from railgen.solvers.sl.statlin import statlin
    model = load_model("sdp40_half_thesis")
    res = statlin(model, speed_mph=30.0)
    fig, ax = plt.subplots()
    assert P.plot_statlin_psd(res, ax=ax) is ax and ax.has_data()
    assert res.plot(ax=ax) is ax
    fig2, axes = plt.subplots(2, 4)
    out = P.plot_describing_functions(model=model, axes=axes)
    assert out.shape == (2, 4) and out[1, 0].has_data() and out[1, 2].has_data()
    coach = load_model("coach_half_thesis")
    out = P.plot_describing_functions(model=coach)                     # no suspension elements: panels off
    assert not out[1, 0].axison and out[0, 0].has_data()
    ax = P.plot_effective_conicity({"x": {"sigma_in": [0.1, 0.2], "lambda": [0.2, 0.15]}})
    assert ax.has_data()
    plt.close("all")


def test_face_plot_reaches_the_plotting_module_by_name():
    from railgen.solvers._plotting import face_plot
    with pytest.raises(AttributeError, match="no plotting function"):
        face_plot("plot_nothing")
    ax = face_plot("plot_effective_conicity", {"x": {"sigma_in": np.array([0.1, 0.2]), "lambda": [0.2, 0.1]}})
    assert ax.has_data()
