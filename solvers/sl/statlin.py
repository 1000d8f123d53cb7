"""Statistical linearization (Chapter 4) of a generated model at one speed: the route chosen, the speed reached.

:func:`linearization` chooses the route a model's level allows - the thesis's tables of describing functions
(:class:`~railgen.solvers.sl.equivalent_linear.StatisticalLinearization`) or Gaussian expectations of the generated
wheel/rail elements (:class:`~railgen.solvers.sl.element_sl.ElementStatisticalLinearization`) - and :func:`statlin`
solves it, reaching the speed along the branch of fixed points (:mod:`railgen.solvers.sl.continuation`).  The
classes and grids are re-exported here, where they were first documented.
"""
from __future__ import annotations

from .._compat import UNSET, renamed
from .element_sl import ElementStatisticalLinearization
from .equivalent_linear import (PDFS, EquivalentLinearization, G, SLStatus, StatisticalLinearization, StatlinResult,
                                default_grid, thesis_grid)

__all__ = ["StatlinResult", "EquivalentLinearization", "StatisticalLinearization", "statlin", "linearization",
           "ROUTES", "thesis_grid", "default_grid", "G", "PDFS", "SLStatus"]


def statlin(model, gains="heumann", pdf="gaussian", speed_mph=40.0, track_class=6, grid="thesis", *,
            start_mph: float | None = 30.0, profile=UNSET, **options) -> StatlinResult:
    """Statistical linearization of a generated model at one speed.

    The speed is reached along the branch of fixed points from ``start_mph`` (pseudo-arclength continuation in
    speed, :func:`railgen.solvers.sl.continuation.follow_branch`), so the solution is the one a stability sweep from
    the same start reports at this speed: where several fixed points coexist (past a fold), it is the first one the
    branch reaches.  At or below ``start_mph`` (or with ``start_mph=None``, or the ``anderson``/``thesis`` schemes)
    the condition is solved directly at the speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    gains : {"heumann", "new_aar"}
        The Appendix D wheel/rail gain tables (ignored with ``geometry``).
    pdf : str
        Density of the nonlinearity inputs (``gaussian``, ``trapezoidal``, ``trapezoidal_gaussian`` or a registered
        one).
    speed_mph : float
        Speed [mph].
    track_class : int
        FRA track class 1-6.
    grid : {"thesis", "dense"} or array_like
        Frequency grid [Hz].
    start_mph : float or None
        Where the branch starts (a speed with a single, stable fixed point); default 30 mph.
    profile : str, optional
        Deprecated name of ``gains``.
    **options
        Keyword options of :func:`linearization`: ``route``, and those of the route's class (``scheme``,
        ``sigma_low``, ``parameters``, ``tol``, ``max_iterations``, ``geometry``, ``blend_speeds_mph``,
        ``thesis_bounds``; ``order`` for the element route).

    Returns
    -------
    StatlinResult
        With ``status`` (:class:`SLStatus`); ``branch`` says how the speed was reached.
    """
    if start_mph is not None and not start_mph > 0:
        raise ValueError(f"start_mph must be a positive speed (where the branch starts), got {start_mph}")
    gains = renamed("profile", "gains", profile, gains, "heumann")
    sl = linearization(model, gains, pdf, speed_mph, track_class, grid, **options)
    if start_mph is None or speed_mph <= start_mph or sl.scheme != "newton":
        return sl.solve()
    from .continuation import follow_branch
    br = follow_branch(sl.with_speed(start_mph), [speed_mph])
    return br.result_at(speed_mph)


#: how the equivalent gains are obtained: ``tables`` (the thesis's describing functions of the thesis level's odd
#: geometric functions, from the Appendix D tables or a geometry's own tables; Chapter 4) or ``elements``
#: (every level: Gaussian gains of the generated wheel/rail elements by quadrature, :mod:`railgen.solvers.sl.element_sl`)
ROUTES = ("tables", "elements")


def linearization(model, gains="heumann", pdf="gaussian", speed_mph=40.0, track_class=6, grid="thesis", *,
                  route=None, **options) -> EquivalentLinearization:
    """The statistical-linearization problem of a model for one case, by the route its level allows.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    gains : {"heumann", "new_aar"}
        The Appendix D tables (tables route), or for the element route without ``geometry`` the geometry
        recovered from them (:func:`railgen.solvers.sl.geometry_recovery.load_geometry`).
    pdf, speed_mph, track_class, grid
        As for :func:`statlin`; the element route is Gaussian (``pdf="gaussian"``).
    route : {"tables", "elements"}, optional
        Default: ``tables`` for a model with the thesis level's ``eqlin`` and a mirror-symmetric (or no) geometry,
        ``elements`` otherwise (:data:`ROUTES`; an asymmetric geometry has a mean, which only the element route
        solves for).
    **options
        Keyword options of :class:`StatisticalLinearization` or
        :class:`railgen.solvers.sl.element_sl.ElementStatisticalLinearization`.

    Returns
    -------
    EquivalentLinearization
    """
    if route is None:
        route = "tables" if "eqlin" in model.manifest["functions"] else "elements"
        geometry = options.get("geometry")
        if route == "tables" and geometry is not None:
            from .geometry_gains import mirror_asymmetry
            if mirror_asymmetry(geometry) > 1e-9:
                route = "elements"           # the tables route takes odd functions; this geometry has a mean
    if route not in ROUTES:
        raise ValueError(f"unknown route {route!r}; known routes: {', '.join(ROUTES)}")
    if route == "tables":
        if options.pop("order", None) is not None:
            raise ValueError("order (the quadrature order) belongs to the element route (route='elements')")
        return StatisticalLinearization(model, gains, pdf, speed_mph, track_class, grid, **options)
    if pdf != "gaussian":
        raise ValueError(f"the element route's gains are Gaussian expectations (Atalik and Utku), so pdf must be "
                         f"'gaussian', got {pdf!r}; the other densities need the thesis level's tables route")
    if options.pop("blend_speeds_mph", None) is not None:
        raise ValueError("blend_speeds_mph belongs to the tables route (the trapezoidal_gaussian density)")
    geometry = options.pop("geometry", None)
    label = "custom geometry"
    if geometry is None:
        from .geometry_recovery import load_geometry
        from .wheel_rail_gains import check_tables_fit
        # the geometry recovered from the Appendix D tables is the SDP40's wheels: refused for other wheelsets
        check_tables_fit(model.parameter_of("half_gauge"), model.parameter_of("rolling_radius"), gains)
        geometry, label = load_geometry(gains, model), f"{gains} (geometry recovered from Appendix D)"
    return ElementStatisticalLinearization(model, geometry, speed_mph, track_class, grid, label=label, **options)
