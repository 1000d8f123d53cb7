"""Linear stability: the eigenvalues of a model linearized at its equilibrium on a wheel/rail geometry, against speed,
and the linear critical speed.

At each speed the stationary state on straight, perfect track is found (the centred position, or the offset mean
position of an asymmetric geometry: Newton on the accelerations and the internal rates of the nonlinear model),
the model's right-hand side is linearized there by CasADi AD (:meth:`railgen.models.ModelOnGeometry.rhs_jacobian`,
the table read as its own interpolation reads it), and the eigenvalues of that Jacobian are its modes.  Everything
the nonlinear model holds at rest enters: a saturated creep law's state at the centred position (the spin creep
force of a coned wheel's contact angle), creep coefficients that follow the contact, the gravitational stiffness of
the normal loads.  This is the classic linear stability analysis of the field (Wickens; True), and the limit of the
statistical linearization at a vanishing track amplitude.

The modes are tracked from speed to speed by their shapes and named from them
(:func:`railgen.solvers.modes.label_tracked_modes`: the kinematic mode by its wheelsets' rolling without lateral
creep).  The critical speed is the first loss of stability, where the rightmost eigenvalue's real part crosses zero
(Brent's root finding on it, between the last stable and the first unstable speed of the grid), whatever the mode
labels do; the crossing mode is named, with its frequency and shape.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.optimize import brentq

from .._plotting import face_plot
from ..sl.fixed_point import SLStatus
from ..modes import label_tracked_modes, mac, track_modes

__all__ = ["LinearStability", "linear_stability", "equilibrium_state", "linearized_modes", "IN_S_PER_MPH"]

#: in/s per mph
IN_S_PER_MPH = 17.6

#: a real part below this [1/s] counts as stable (the rounding of the eigenvalues of a model at rest)
_STABLE_BELOW = 1e-9

#: a rightmost real part farther than this [1/s] from zero on both sides of the located critical speed (within
#: twice its accuracy) is a jump across the axis, not a continuous crossing
_JUMP_REAL = 0.05

#: in a curve, the largest change of a lateral coordinate [in] and of an angle [rad] in one Newton step (a step of
#: the linearization beyond them is shortened to them)
_MAX_STEP = {"lateral": 0.05, "angle": 0.005}


def _speeds(speeds_mph) -> np.ndarray:
    v = np.atleast_1d(np.asarray(speeds_mph, dtype=float))
    if v.size < 1 or np.any(~np.isfinite(v)) or np.any(v <= 0):
        raise ValueError(f"speeds_mph must be positive speeds, got {list(v)}")
    if v.size > 1 and np.any(np.diff(v) <= 0):
        raise ValueError(f"speeds_mph must increase, got {list(v)}")
    return v


class _Linearizer:
    """The model on its geometry at given parameters: equilibrium, Jacobian and modes at any speed; on tangent
    track, or in a constant curve (``curve``: the curve input c = (kappa, kappadot, phi_se, phidot_se) of
    :meth:`railgen.models.ModelOnGeometry.curve_function`)."""

    def __init__(self, model, geometry, parameters=None, curve=None):
        self.model = model
        self.bound = model.on_geometry(geometry)
        self.table = self.bound.table
        self.p = model.parameters(**(parameters or {}))
        self.curve = None if curve is None else np.asarray(curve, dtype=float)
        self.entered_in_steps = False
        if self.curve is None:
            self.jac, self._rhs = self.bound.rhs_jacobian(), self.bound.rhs
        else:
            jac, rhs = self.bound.curve_jacobian(), self.bound.curve_function("rhs_curve")
            self.jac = lambda x, u, p, V: jac(x, u, self.curve, p, V)               # noqa: E731
            self._rhs = lambda x, u, p, V: rhs(x, u, self.curve, p, V)              # noqa: E731
        roles = model.state_roles
        self.n = len(roles)
        self.nu = len(model.manifest["inputs"])
        # the unknowns of the equilibrium: displacements and internal states; the equations: their rows' rates
        disp = [k for k, r in enumerate(roles) if not r.rate]
        self.disp = disp
        self.rate_rows = [k for k, r in enumerate(roles) if r.rate or r.dof == "internal"]
        # the modes' shapes on the coordinates (the displacement states, in the order of model.coordinates)
        names = model.states
        self.coord_rows = [names.index(c) for c in model.coordinates]
        self.coordinate_roles = model.coordinate_roles
        self.mass = self._mass()

    def _mass(self) -> np.ndarray:
        try:
            f = self.model.function("eqlin_elements")
        except Exception:                                          # an old model without the element form
            return np.ones(len(self.coord_rows))
        M = np.asarray(f(np.zeros(f.size1_in(0)), self.p, 1000.0)[0])
        return np.abs(np.diag(M))

    def equilibrium(self, V_in_s: float, x0=None, tol: float = 1e-10, max_iter: int = 40):
        """The stationary state (rates zero) at speed V [in/s]: (x, converged, residual).  In a curve: damped
        Newton, and where that fails the curve entered in steps (:meth:`_curve_equilibrium`)."""
        if self.curve is not None:
            return self._curve_equilibrium(V_in_s, x0, tol)
        x = np.zeros(self.n) if x0 is None else np.array(x0, dtype=float)
        u = np.zeros(self.nu)
        for k in range(self.n):
            if self.model.state_roles[k].rate:
                x[k] = 0.0
        scale = 1.0
        res = np.inf
        for _ in range(max_iter):
            f = np.asarray(self._rhs(x, u, self.p, V_in_s)).ravel()[self.rate_rows]
            res = float(np.max(np.abs(f))) if f.size else 0.0
            if res <= tol * scale:
                return x, True, res
            A = np.asarray(self.jac(x, u, self.p, V_in_s)[0])
            J = A[np.ix_(self.rate_rows, self.disp)]
            try:
                dx = np.linalg.lstsq(J, -f, rcond=None)[0]
            except np.linalg.LinAlgError:
                return x, False, res
            x[self.disp] += dx
            scale = max(1.0, float(np.max(np.abs(np.asarray(self._rhs(x, u, self.p, V_in_s))))))
        return x, False, res

    def _damped_newton(self, V_in_s: float, x0, tol: float, max_iter: int = 200):
        """Newton on the accelerations and internal rates in the displacements (rates zero), each step limited to
        :data:`_MAX_STEP` and shortened until the residual's norm decreases: in a curve the start (the centred
        state) is far from the equilibrium, and the piecewise-linear springs (a dead band not yet closed) and the
        creep law's saturation make its linearization a poor guide there.  Returns (x, converged, residual)."""
        x = np.zeros(self.n) if x0 is None else np.array(x0, dtype=float)
        roles = self.model.state_roles
        x[[k for k, r in enumerate(roles) if r.rate]] = 0.0
        limit = np.array([_MAX_STEP["lateral"] if roles[k].dof == "lateral" else
                          _MAX_STEP["angle"] if roles[k].dof in ("yaw", "roll") else np.inf for k in self.disp])
        u = np.zeros(self.nu)

        def residual(xx):
            return np.asarray(self._rhs(xx, u, self.p, V_in_s)).ravel()[self.rate_rows]

        f = residual(x)
        res = float(np.max(np.abs(f))) if f.size else 0.0
        for _ in range(max_iter):
            if res <= tol:
                return x, True, res
            J = np.asarray(self.jac(x, u, self.p, V_in_s)[0])[np.ix_(self.rate_rows, self.disp)]
            if not np.all(np.isfinite(J)):
                return x, False, res
            dx = np.linalg.lstsq(J, -f, rcond=None)[0]
            big = float(np.max(np.abs(dx) / limit))
            if big > 1.0:
                dx = dx / big
            norm = float(np.linalg.norm(f))
            for _ in range(30):
                trial = x.copy()
                trial[self.disp] += dx
                ft = residual(trial)
                if np.all(np.isfinite(ft)) and np.linalg.norm(ft) < norm:
                    break
                dx = 0.5 * dx
            else:
                return x, False, res
            x, f = trial, ft
            res = float(np.max(np.abs(f)))
        return x, res <= tol, res

    def _curve_equilibrium(self, V_in_s: float, x0, tol: float, min_fraction: float = 1.0 / 64):
        """The equilibrium in the curve: damped Newton from ``x0`` (default the centred state), and where that fails
        the curve entered in steps (curvature and cant scaled from the fraction solved so far, the step halved down
        to ``min_fraction``); :attr:`entered_in_steps` says whether it was.  Returns (x, converged, residual)."""
        target = self.curve
        self.entered_in_steps = False
        x, ok, res = self._damped_newton(V_in_s, x0, tol)
        if ok:
            return x, ok, res
        done, step = 0.0, 0.5
        x = None if x0 is None else np.array(x0, dtype=float)
        try:
            while done < 1.0:
                s = min(1.0, done + step)
                self.curve = s * target
                xs, ok, res = self._damped_newton(V_in_s, x, tol)
                if ok:
                    x, done = xs, s
                    step = min(2.0 * step, 1.0)
                else:
                    step *= 0.5
                    if step < min_fraction:
                        return (xs if x is None else x), False, res
        finally:
            self.curve = target
        self.entered_in_steps = True
        return x, True, res

    def modes_at(self, V_in_s: float, x=None):
        """(eigenvalues, coordinate shapes, state matrix) of the model linearized at x (default the centred
        state)."""
        x = np.zeros(self.n) if x is None else x
        A = np.asarray(self.jac(x, np.zeros(self.nu), self.p, V_in_s)[0])
        lam, vec = np.linalg.eig(A)
        return lam, vec[self.coord_rows], A


def equilibrium_state(model, geometry, speed_mph: float, *, parameters=None, tol: float = 1e-10):
    """The stationary state of a model on straight, perfect track at one speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table, or the base columns on the model's default grid).
    speed_mph : float
    parameters : dict, optional
        Parameter overrides by name.
    tol : float
        Residual of the accelerations (relative to the largest rate).

    Returns
    -------
    (numpy.ndarray, bool, float)
        The state (rates zero), whether Newton converged, and the residual.
    """
    lin = _Linearizer(model, geometry, parameters)
    return lin.equilibrium(float(speed_mph) * IN_S_PER_MPH, tol=tol)


def linearized_modes(model, geometry, speed_mph: float, *, parameters=None) -> dict:
    """Eigenvalues and mode shapes of the model linearized at its equilibrium at one speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry (a table, or the base columns on the model's default grid).
    speed_mph : float
    parameters : dict, optional
        Parameter overrides by name.

    Returns
    -------
    dict
        ``eigenvalues``, ``shapes`` (coordinates x modes), ``names`` (the coordinates), ``state_matrix`` (the
        Jacobian of the right-hand side in the states), ``state`` (the equilibrium), ``converged``.
    """
    lin = _Linearizer(model, geometry, parameters)
    x, ok, _ = lin.equilibrium(float(speed_mph) * IN_S_PER_MPH)
    lam, shapes, A = lin.modes_at(float(speed_mph) * IN_S_PER_MPH, x)
    return {"eigenvalues": lam, "shapes": shapes, "names": list(model.coordinates), "state_matrix": A, "state": x,
            "converged": ok}


@dataclass(frozen=True)
class LinearStability:
    """Linear stability of a model at its equilibrium against speed (:func:`linear_stability`).

    Attributes
    ----------
    inputs : dict
        The model, the geometry (:meth:`railgen.geometry.WheelRailTable.describe`), the parameter overrides.
    speeds_mph : list of float
    status : list of str
        Per speed: ``stable``, ``unstable``, ``not_converged`` (no equilibrium found) or ``out_of_table`` (the
        equilibrium lies beyond the geometry table) (:class:`railgen.solvers.sl.fixed_point.SLStatus`).
    least_damped : list of dict
        Per speed the oscillatory mode of the smallest damping ratio: {real, imag, damping_ratio, frequency_hz,
        mode}.
    rightmost : list of dict
        Per speed the eigenvalue of the largest real part: {real, imag, frequency_hz, mode}.
    modes : dict
        Tracked oscillatory mode name -> {real, frequency_hz, damping_ratio}: lists over the speeds.
    critical_speed_mph : float or None
        The first loss of stability (None when the model stays stable over the range, or is unstable at its first
        speed).
    critical : dict or None
        {speed_mph, kind ("crossing", or "jump" where the rightmost real part jumps across zero: the equilibrium
        moves abruptly), mode, frequency_hz, damping_ratio_before, mode_shape}; for a model unstable
        at the first speed {kind: "unstable_at_first_speed", ...}.
    equilibrium_offset_in : list of float
        Per speed, the largest wheelset excursion of the equilibrium [in] (zero for a symmetric geometry).
    eigenvalues : list of numpy.ndarray
        Per speed every eigenvalue of the linearized model (the root locus).
    mode_shapes : list of dict
        Per speed the least damped mode's shape {coordinate: {magnitude, phase_deg}}.
    """

    inputs: dict
    speeds_mph: list
    status: list
    least_damped: list
    rightmost: list
    modes: dict
    critical_speed_mph: float | None
    critical: dict | None = None
    equilibrium_offset_in: list = field(default_factory=list)
    eigenvalues: list = field(default_factory=list, repr=False)
    mode_shapes: list = field(default_factory=list, repr=False)

    def to_dict(self, eigenvalues: bool = False) -> dict:
        """JSON-ready dict; ``eigenvalues`` adds every speed's eigenvalues as (re, im) pairs (the root locus)."""
        d = {k: v for k, v in asdict(self).items() if k not in ("eigenvalues", "mode_shapes")}
        d["converged"] = all(s in (str(SLStatus.STABLE), str(SLStatus.UNSTABLE)) for s in self.status)
        d["speeds_mph"] = list(self.speeds_mph)
        if eigenvalues:
            d["eigenvalues"] = [[[float(z.real), float(z.imag)] for z in e] for e in self.eigenvalues]
        return d

    def curves(self) -> dict:
        """The root locus as the face's figures read it: {speeds_mph, eigenvalues (re, im pairs), modes}."""
        return {"speeds_mph": list(self.speeds_mph),
                "eigenvalues": [[[float(z.real), float(z.imag)] for z in e] for e in self.eigenvalues],
                "modes": self.modes, "critical": self.critical,
                "mode_shape": (self.critical or {}).get("mode_shape")}

    def plot(self, axes=None, modes=None):
        """Real part and frequency of the tracked modes against speed, the critical speed marked.

        Drawn by :func:`railgen.plots.plot_linear_stability`.

        Parameters
        ----------
        axes : pair of matplotlib.axes.Axes, optional
        modes : list of str, optional
            The tracked modes to draw (default: the kinematic modes and every mode whose real part comes within
            a tenth of the least damped one's scale of zero).

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
        """
        return face_plot("plot_linear_stability", self, axes=axes, modes=modes)

    def to_xarray(self):
        """The speeds' least damped and rightmost modes, status and tracked modes as an ``xarray.Dataset``."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("to_xarray needs xarray: pip install xarray (or railgen[test])") from None

        def col(values):
            return ("speed_mph", np.array([np.nan if v is None else v for v in values], dtype=float))

        data = {f"least_damped_{k}": col([r[k] for r in self.least_damped])
                for k in ("real", "imag", "damping_ratio", "frequency_hz")}
        data["rightmost_real"] = col([r["real"] for r in self.rightmost])
        data["status"] = ("speed_mph", np.array(self.status))
        for name, m in self.modes.items():
            data[f"real_{name}"] = col(m["real"])
            data[f"frequency_hz_{name}"] = col(m["frequency_hz"])
        return xr.Dataset(data, coords={"speed_mph": np.array(self.speeds_mph)},
                          attrs={"critical_speed_mph": self.critical_speed_mph or -1.0})


def _shape(shape, names) -> dict:
    big = int(np.argmax(np.abs(shape)))
    s = shape / shape[big]
    return {str(nm): {"magnitude": float(abs(v)), "phase_deg": float(np.degrees(np.angle(v)))}
            for nm, v in zip(names, s)}


def linear_stability(model, geometry, speeds_mph, *, parameters=None, xtol_mph: float = 1e-4,
                     frequency_band_hz=None, curve=None, x0=None, equilibrium=None) -> LinearStability:
    """Eigenvalues of a model linearized at its equilibrium over a speed range, and the linear critical speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level and creep law; the linearization holds what the nonlinear model holds at rest.
    geometry : railgen.geometry.WheelRailTable or numpy.ndarray
        The wheel/rail geometry: a table on its own grid (``rsgeo:``, a profile pair, a CSV file, ``conical:``),
        or an array of the base columns on the model's default grid.
    speeds_mph : sequence of float
        Increasing positive speeds (one is enough for the modes at a speed; the critical speed needs a stable
        speed and an unstable one).
    parameters : dict, optional
        Parameter overrides by name (the model's defaults otherwise).
    xtol_mph : float
        Accuracy of the critical speed.
    frequency_band_hz : (float, float), optional
        Only oscillatory modes in this band decide stability and the least damped mode (e.g. (2, 20) for the
        lateral modes of a peer's comparison); default every mode.
    curve : railgen.solvers.simulation.route.Curve, optional
        A constant curve: the model is linearized at its steady-curving equilibrium at each speed (the linear
        critical speed in the curve); default the tangent track.
    x0 : array_like, optional
        Where the first speed's equilibrium is sought from (default the centred state); each next speed starts
        from the last.
    equilibrium : callable, optional
        ``equilibrium(V_in_s, x0) -> (x, converged, residual)``, the stationary state at a speed [in/s] from a
        start; default Newton on the model (:func:`railgen.solvers.curving.linear_stability_in_curve` gives
        steady curving's, which runs the vehicle into the curve where Newton alone finds no steady state).

    Returns
    -------
    LinearStability

    Raises
    ------
    ValueError
        Speeds that are not positive and increasing; a geometry that is not a table of the model's columns.
    """
    from railgen.geometry import GeometryTableError

    speeds = _speeds(speeds_mph)
    lin = _Linearizer(model, geometry, parameters, None if curve is None else curve.inputs())
    band = None if frequency_band_hz is None else (float(frequency_band_hz[0]), float(frequency_band_hz[1]))
    lat_idx = model.wheelset_lateral_indices()

    def in_band(lam):
        if band is None:
            return np.isfinite(lam)
        f = np.abs(lam.imag) / (2 * np.pi)
        return np.isfinite(lam) & (np.abs(lam.imag) > 1e-9) & (f >= band[0]) & (f <= band[1])

    find = lin.equilibrium if equilibrium is None else equilibrium

    def solve(v_mph, x0=None):
        x, ok, res = find(v_mph * IN_S_PER_MPH, x0)
        status = SLStatus.STABLE if ok else SLStatus.NOT_CONVERGED
        try:
            lin.table.check_excursions(x[lat_idx])
        except GeometryTableError:
            status = SLStatus.OUT_OF_TABLE
        lam, shapes, _ = lin.modes_at(v_mph * IN_S_PER_MPH, x)
        return x, status, lam, shapes

    def rightmost_real(v_mph, x0=None):
        x, status, lam, _ = solve(v_mph, x0)
        sel = in_band(lam)
        return float(np.max(lam[sel].real)) if np.any(sel) else -np.inf

    pts, xs = [], (None if x0 is None else np.asarray(x0, dtype=float))
    for v in speeds:
        x, status, lam, shapes = solve(v, xs)
        if status == SLStatus.STABLE:
            sel = in_band(lam)
            if np.any(sel) and np.max(lam[sel].real) > _STABLE_BELOW:
                status = SLStatus.UNSTABLE
            xs = x
        pts.append((x, status, lam, shapes))
    eigs = [p[2] for p in pts]
    shapes = [p[3] for p in pts]
    order = track_modes(eigs, shapes)
    roles = lin.coordinate_roles
    labels = label_tracked_modes(eigs, shapes, order, roles, lin.mass, speeds_in_s=speeds * IN_S_PER_MPH)
    lam_t = np.array([eigs[k][order[k]] for k in range(len(pts))])          # (speeds, tracked modes)
    oscill = [i for i in range(lam_t.shape[1]) if np.mean(lam_t[:, i].imag > 0) > 0.5]
    if band is not None:
        oscill = [i for i in oscill if np.any(in_band(lam_t[:, i]))]
    modes = {labels[i]: {"real": lam_t[:, i].real.tolist(),
                         "frequency_hz": (np.abs(lam_t[:, i].imag) / (2 * np.pi)).tolist(),
                         "damping_ratio": (-lam_t[:, i].real / np.maximum(np.abs(lam_t[:, i]), 1e-300)).tolist()}
             for i in oscill}
    names = list(model.coordinates)

    def label_of(k, j):
        return labels[int(np.flatnonzero(order[k] == j)[0])]

    least, right, shape_out = [], [], []
    for k, (x, status, lam, sh) in enumerate(pts):
        sel = np.flatnonzero(in_band(lam) & (lam.imag > 1e-9))
        if sel.size:
            zeta = -lam[sel].real / np.abs(lam[sel])
            j = int(sel[np.argmin(zeta)])
            least.append({"real": float(lam[j].real), "imag": float(lam[j].imag),
                          "damping_ratio": float(-lam[j].real / abs(lam[j])),
                          "frequency_hz": float(abs(lam[j].imag) / (2 * np.pi)), "mode": label_of(k, j)})
            shape_out.append(_shape(sh[:, j], names))
        else:
            least.append({"real": None, "imag": None, "damping_ratio": None, "frequency_hz": None, "mode": None})
            shape_out.append(None)
        allsel = np.flatnonzero(in_band(lam))
        j = int(allsel[np.argmax(lam[allsel].real)]) if allsel.size else int(np.argmax(lam.real))
        right.append({"real": float(lam[j].real), "imag": float(abs(lam[j].imag)),
                      "frequency_hz": float(abs(lam[j].imag) / (2 * np.pi)), "mode": label_of(k, j)})

    critical = None
    stat = [p[1] for p in pts]
    if stat and stat[0] == SLStatus.UNSTABLE:
        critical = {"speed_mph": None, "kind": "unstable_at_first_speed", "mode": right[0]["mode"],
                    "frequency_hz": right[0]["frequency_hz"],
                    "note": f"unstable at the first speed, {speeds[0]:g} mph: lower the range"}
    for k in range(len(pts) - 1):
        if critical is not None:
            break
        if stat[k] == SLStatus.STABLE and stat[k + 1] == SLStatus.UNSTABLE:
            x0 = pts[k][0]
            g = lambda v: rightmost_real(v, x0)                       # noqa: E731
            v_star = brentq(g, float(speeds[k]), float(speeds[k + 1]), xtol=xtol_mph)
            # a continuous crossing, or a jump of the rightmost real part across zero (the equilibrium moves
            # abruptly: a contact jump of the geometry under a wheelset in a curve): then the unstable side's mode
            below, above = (g(min(max(v_star + d, float(speeds[k])), float(speeds[k + 1])))
                            for d in (-2 * xtol_mph, 2 * xtol_mph))
            jump = below < -_JUMP_REAL and above > _JUMP_REAL
            x, _, lam, sh = solve(min(v_star + 2 * xtol_mph, float(speeds[k + 1])) if jump else v_star, x0)
            sel = np.flatnonzero(in_band(lam))
            j = int(sel[np.argmax(lam[sel].real)])
            # the tracked mode it is: the nearest in shape at the first unstable speed
            after = pts[k + 1][3]
            score = [mac(sh[:, j], after[:, i]) - abs(lam[j] - pts[k + 1][2][i]) /
                     (abs(lam[j]) + abs(pts[k + 1][2][i]) + 1e-12) for i in range(after.shape[1])]
            mode = label_of(k + 1, int(np.argmax(score)))
            before = next((m for m in (modes.get(mode),) if m), None)
            critical = {"speed_mph": float(v_star), "kind": "jump" if jump else "crossing", "mode": mode,
                        "frequency_hz": float(abs(lam[j].imag) / (2 * np.pi)),
                        "damping_ratio_before": (before["damping_ratio"][k] if before else None),
                        "mode_shape": _shape(sh[:, j], names)}
    offsets = [float(np.max(np.abs(p[0][lat_idx]))) if lat_idx else 0.0 for p in pts]
    inputs = {"model": model.name, "geometry": lin.table.describe(), "parameters": dict(parameters or {}),
              "frequency_band_hz": list(band) if band else None, "analysis": "linear"}
    if curve is not None:
        inputs["curve"] = curve.to_dict()
    return LinearStability(inputs, [float(v) for v in speeds], [str(s) for s in stat], least, right, modes,
                           critical["speed_mph"] if critical and critical["kind"] in ("crossing", "jump") else None,
                           critical, offsets, eigs, shape_out)
