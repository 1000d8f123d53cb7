"""Statistical linearization at any level, from the generated model's own elements (issue 12).

The thesis's SL (:class:`railgen.solvers.statlin.StatisticalLinearization`) needs the thesis level, whose
wheel/rail terms are odd functions of the excursion with one gain each (4.42)-(4.46).  At the other levels the
wheel/rail terms are products of even and odd functions of the excursion with the motion (``Delta_3(y) psi``, the
creepages' geometric coefficients, a saturated creep force of two creepages), and a scalar describing function
cannot take them.  Here every wheel/rail element ``h(z)`` that the derivation identified (one per wheelset, its
inputs ``z``: the excursion and the motion variables its terms hold, manifest ``elements``) is replaced by

    h(z) ~ E[h] + G (z - E z),   G = E[dh/dz]    (Atalik and Utku; Kazakov for one input),

with the expectations over the joint Gaussian of the element's inputs (means and covariances from the spectral
integral (4.23)-(4.25)), by Gauss-Hermite quadrature of the generated element function
(:func:`railgen.solvers.gaussian_gains.gaussian_expectation`: Stein's form, the motion inputs in which the element is
a polynomial integrated exactly, a stated order in the excursion and an error estimate at the solution).  The
suspension elements keep their describing functions (4.53), (4.55), (4.58).  The equivalent linear system is the
generated ``eqlin_elements`` with these gains.

The self-consistency condition is now one on the joint statistics of the inputs: the rms of every input, and the
correlation of every pair of inputs of one element, must reproduce themselves.  In the solvers' coordinates the
unknowns are ``x = [log sigma; atanh rho]`` (and the means, where a mean exists), so the Newton solver, the
continuation in speed and the stability analysis of the thesis's SL (:mod:`railgen.solvers.fixed_point`,
:mod:`railgen.solvers.continuation`, :mod:`railgen.solvers.sweep`) take this problem as they take that one; its
Jacobian is by differences (the gains are integrals of tables, not closed forms).
"""
from __future__ import annotations

import numpy as np
from scipy import special

from .describing import coulomb_gain, deadband_gain, hardening_gain
from .gaussian_gains import gaussian_expectation
from .statlin import StatisticalLinearization, default_grid, thesis_grid
from .track import track_class as _track_class
from .wheel_rail_gains import OutOfTableError

__all__ = ["ElementStatisticalLinearization", "DEFAULT_ORDER", "TABLE_TAIL"]

#: the Gauss-Hermite order in each input other than the excursion in which an element is not a polynomial (the
#: creepages' variables of a saturated creep force), capped so that a rule has at most about 65536 nodes (the
#: excursion takes the geometry table's knots, the polynomial inputs their exact order)
DEFAULT_ORDER = 48
#: the largest share of an excursion's Gaussian allowed beyond the geometry table (as for the tables route)
TABLE_TAIL = 0.02
_MAX_NODES = 4096            # times 16: the node budget of one element's rule


class ElementStatisticalLinearization(StatisticalLinearization):
    """Statistical linearization of a generated model at any level, by its wheel/rail elements (Gaussian inputs).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Any level and creep law (the model must have the element form: ``eqlin_elements``).
    geometry : numpy.ndarray
        The wheel/rail geometry table on the model's grid (columns r_L, r_R, delta_L, delta_R, phi) that the
        element functions read; the Appendix D gain tables do not apply here.
    speed_mph : float
    track_class : int
        FRA class 1-6.
    grid : {"thesis", "dense"} or array_like
        Frequency grid [Hz].
    scheme : {"newton", "anderson", "thesis"}
        As for :class:`~railgen.solvers.statlin.StatisticalLinearization` (the thesis scheme steps every unknown,
        correlations included, by its own secant).
    sigma_low : float
        Bolster yaw-rate rms below which the Coulomb gain is held (Section 4.4) [rad/s].
    parameters : dict, optional
        Overrides of the model's parameters by name.
    tol, max_iterations
        Of the fixed-point solver.
    order : int, optional
        Gauss-Hermite order in each non-polynomial input of an element (default :data:`DEFAULT_ORDER`, lowered for
        an element with several such inputs so that its rule has at most 4096 nodes).
    thesis_bounds : (float, float)
        Bounds on the thesis scheme's step factor.
    label : str
        What ``geometry`` is (reported as the case's ``gains``).

    Notes
    -----
    The Gaussian assumption is the method's: the excursions are far from Gaussian once the flanges are reached
    (Section 3.4), and there this SL underestimates the rms (docs/levels.md compares it with simulations).
    """

    def __init__(self, model, geometry, speed_mph=40.0, track_class=6, grid="thesis", *, scheme="newton",
                 sigma_low=1e-3, parameters=None, tol=None, max_iterations=60, order=None,
                 thesis_bounds=(0.01, 1.0), label="custom geometry"):
        from .fixed_point import SCHEMES
        if "eqlin_elements" not in model.manifest["functions"]:
            raise ValueError(f"model {model.name} has no element form (eqlin_elements); regenerate it with this "
                             "railgen (railgen generate)")
        if geometry is None:
            raise ValueError("the element route reads the wheel/rail geometry through the generated element "
                             "functions: give a geometry table (geometry=..., --geometry heumann, conical:0.1, ...)")
        if scheme not in SCHEMES:
            raise ValueError(f"unknown iteration scheme {scheme!r}; known schemes: {', '.join(SCHEMES)}")
        geometry = np.asarray(geometry, dtype=float)
        grid_x = model.geometry_grid()
        if geometry.shape != (len(grid_x), len(model.manifest["geometry_columns"])):
            raise ValueError(f"geometry must be a table of shape ({len(grid_x)}, "
                             f"{len(model.manifest['geometry_columns'])}) on the model's excursion grid, got "
                             f"{geometry.shape}")
        self.model, self.pdf, self.density, self.blend_speeds_mph = model, "gaussian", None, (40.0, 60.0)
        self.geometry = geometry
        self.table_reach = float(min(-grid_x[0], grid_x[-1]))
        self.knots = grid_x
        self.gain_tables = self.profile = label
        self.p = model.parameters(**(parameters or {}))
        self._pmap = dict(zip(model.parameter_names, self.p))
        self.track = track_class if hasattr(track_class, "A_a") else _track_class(track_class)
        self.scheme, self.sigma_low, self.tol, self.max_iterations = scheme, sigma_low, tol, max_iterations
        self.thesis_bounds = tuple(thesis_bounds)
        self.f_hz, self.grid = {"thesis": thesis_grid, "dense": default_grid}[grid]() if isinstance(grid, str) \
            else (np.asarray(grid, float), "custom")
        self.omega = 2 * np.pi * self.f_hz
        self.coordinate_names, self.coordinate_roles = model.coordinates, model.coordinate_roles
        self.n = len(model.coordinates)
        self.m = len(model.manifest["inputs"]) // 2
        self.gain_names = list(model.manifest["element_gains"])
        # the inputs: the nonlinearity inputs (reported as by the thesis's SL), then the elements' other inputs
        reported = list(model.nonlinearity_inputs)
        extra = [c for c in model.manifest["element_inputs"] if c not in reported]
        self.z_names = reported + extra
        Zx1, Zu1 = model.z_maps()(self.p)
        Zx2, Zu2 = model.z_maps("element_inputs")(self.p)
        ch = list(model.manifest["element_inputs"])
        pick = [ch.index(c) for c in extra]
        self.Zx = np.vstack([Zx1.full(), Zx2.full()[pick]])
        self.Zu = np.vstack([Zu1.full(), Zu2.full()[pick]])
        self._eqlin = model.eqlin_stacked("eqlin_elements")
        self._form = model.eqlin_gain_form("eqlin_elements")
        self._shared = {}
        self.order = order
        self._plan_elements()
        self.gain_owner = np.zeros(len(self.gain_names), dtype=int)      # not separable: see log_jacobian
        self._set_speed(float(speed_mph))

    # --- the unknowns ---------------------------------------------------------------------------------------------
    def _plan_elements(self):
        m = self.model
        zi = {z: k for k, z in enumerate(self.z_names)}
        gi = {g: k for k, g in enumerate(self.gain_names)}
        self.elements = []
        pairs = []
        for el in m.manifest["elements"]:
            idx = np.array([zi[c] for c in el["inputs"]])
            exact = [k for k, dg in enumerate(el["degrees"]) if dg is not None]
            n_gh = len(idx) - len(exact) - 1          # non-polynomial inputs besides the excursion (on its knots)
            budget = _MAX_NODES * 16 // ((el["polynomial_degree"] + 3) // 2) ** len(exact) // len(self.knots)
            order = self.order or (min(DEFAULT_ORDER, max(3, int(budget ** (1.0 / n_gh)))) if n_gh else
                                   DEFAULT_ORDER)
            rows = len(el["rows"])
            g_idx = np.array([gi[g] for g in el["gains"]]).reshape(rows, len(idx))
            c_idx = np.array([gi[c] for c in el["constants"]])
            self.elements.append({"name": el["name"], "z": idx, "exact": exact, "degree": el["polynomial_degree"],
                                  "order": order, "gains": g_idx, "constants": c_idx,
                                  "function": m.function(el["function"])})
            pairs += [(a, b) for k, a in enumerate(idx) for b in idx[k + 1:]]
        self.pairs = sorted(set((min(a, b), max(a, b)) for a, b in pairs))
        self.n_sigma = len(self.z_names)
        self.unknown_names = [f"sigma:{z}" for z in self.z_names] + \
            [f"rho:{self.z_names[a]},{self.z_names[b]}" for a, b in self.pairs]
        suspension = []
        P = self._pmap
        for zname, info in m.manifest["nonlinear_elements"].items():
            kind = info["kind"]
            if kind == "wheel_rail_geometry":
                continue
            pr = {r: P[v] for r, v in info.get("parameters", {}).items()}
            suspension.append((kind, zi[zname], gi[info["gain"]], pr))
        self.suspension = suspension

    def statistics(self, s):
        """The rms vector and the covariance matrix of the inputs from the solver's positive unknowns ``s``."""
        x = np.log(np.asarray(s, dtype=float))
        sigma = np.exp(x[:self.n_sigma])
        C = np.diag(sigma ** 2)
        for (a, b), xr in zip(self.pairs, x[self.n_sigma:]):
            C[a, b] = C[b, a] = np.tanh(xr) * sigma[a] * sigma[b]
        return sigma, C

    def unknowns(self, C) -> np.ndarray:
        """The solver's positive unknowns of a covariance matrix of the inputs: exp([log sigma; atanh rho])."""
        sigma = np.sqrt(np.diag(C))
        rho = np.array([C[a, b] / (sigma[a] * sigma[b]) for a, b in self.pairs])
        rho = np.clip(rho, -1 + 1e-15, 1 - 1e-15)     # round-off of an exact correlation; |rho| <= 1 by Cauchy-Schwarz
        return np.exp(np.concatenate([np.log(sigma), np.arctanh(rho)]))

    # --- gains ----------------------------------------------------------------------------------------------------
    def _element_gain(self, e, C, estimate=False):
        idx = e["z"]
        S = _realisable(C[np.ix_(idx, idx)])
        s_dy = float(np.sqrt(S[0, 0]))
        tail = float(special.erfc(self.table_reach / (np.sqrt(2.0) * s_dy))) if s_dy > 0 else 0.0
        if tail > TABLE_TAIL:
            raise OutOfTableError(f"{self.z_names[idx[0]]}: rms {s_dy:.3g} in puts {tail:.2g} of its Gaussian "
                                  f"beyond the geometry table (+-{self.table_reach:g} in)", s_dy, 0.0,
                                  self.table_reach)
        return gaussian_expectation(self._element_values(e), np.zeros(len(idx)), S, e["order"], method="stein",
                                    exact_inputs=e["exact"], exact_degree=e["degree"], estimate=estimate,
                                    table_input=0, table_knots=self.knots)

    def _element_values(self, e):
        """The element's outputs on a batch of input rows, by its generated function mapped over the batch (the
        mapped Functions made once per batch size)."""
        maps = e.setdefault("maps", {})
        p, V = self.p, self.V

        def values(Z):
            n = Z.shape[0]
            f = maps.get(n)
            if f is None:
                f = maps[n] = e["function"].map(n)
            return np.asarray(f(Z.T, self.geometry_at(Z[:, 0]).T, p, V)).T
        return values

    def geometry_at(self, dy) -> np.ndarray:
        """The geometry (r_L, r_R, delta_L, delta_R, phi, d phi / d dy) at excursions ``dy``, by the generated
        ``geometry_at`` (the rhs's lookup); on the table's knots, where the rule's nodes lie, from a table of it
        made once."""
        dy = np.asarray(dy, dtype=float)
        at_knots = self.__dict__.get("_at_knots")
        if at_knots is None:
            f = self.model.function("geometry_at")
            at_knots = self._at_knots = np.asarray(f.map(len(self.knots))(self.knots[None, :],
                                                                          self.geometry)).T
        k = np.clip(np.searchsorted(self.knots, dy), 1, len(self.knots) - 1)
        k = np.where(np.abs(self.knots[k - 1] - dy) < np.abs(self.knots[k] - dy), k - 1, k)     # the nearest knot
        if np.all(np.abs(self.knots[k] - dy) <= 1e-9 * max(1.0, self.table_reach)):
            return at_knots[k]
        f = self.model.function("geometry_at")
        return np.asarray(f.map(len(dy))(dy[None, :], self.geometry)).T

    def gains(self, s) -> np.ndarray:
        """The gain vector (manifest ``element_gains``) at the solver's unknowns ``s``: every wheel/rail element's
        G and c by quadrature, every suspension element's describing gain (4.53), (4.55), (4.58)."""
        key = np.asarray(s, dtype=float).tobytes()
        cache = self.__dict__.setdefault("_gain_cache", {})
        if key in cache:
            return cache[key].copy()
        sigma, C = self.statistics(s)
        g = np.zeros(len(self.gain_names))
        per_element = self.__dict__.setdefault("_element_cache", {})
        if len(per_element) > 4096:
            per_element.clear()
        for k, e in enumerate(self.elements):
            S = C[np.ix_(e["z"], e["z"])]
            ek = (k, S.tobytes())                     # a difference step moves one element's statistics only
            r = per_element.get(ek)
            if r is None:
                r = per_element[ek] = self._element_gain(e, C)
            g[e["gains"]] = r.gain
            g[e["constants"]] = r.mean_value          # zero means: c = E[h]
        for kind, iz, ig, pr in self.suspension:
            if kind == "deadband_spring":
                g[ig] = deadband_gain(pr["stiffness"], pr["clearance"], sigma[iz])
            elif kind == "hardening_spring":
                g[ig] = hardening_gain(pr["stiffness"], pr["stiffness_outside"], pr["linear_range"], sigma[iz])
            elif kind == "coulomb":
                g[ig] = coulomb_gain(pr["breakout"], sigma[iz], self.sigma_low)
            else:
                raise ValueError(f"no describing function for a {kind} element")
        if len(cache) > 512:
            cache.clear()
        cache[key] = g
        return g.copy()

    def quadrature_report(self, s) -> dict:
        """Per wheel/rail element at the unknowns ``s``: order, error estimate (against order 2n + 1), nodes."""
        _, C = self.statistics(s)
        out = {}
        for e in self.elements:
            r = self._element_gain(e, C, estimate=True)
            out[e["name"]] = {"order": int(r.orders[0]), "error_estimate": float(r.error_estimate),
                              "estimated_against_order": int(r.orders[-1]), "n_evaluations": int(r.n_evaluations),
                              "method": r.method, "largest_gain": float(np.max(np.abs(r.gain)))}
        return out

    def _check_means(self, s):
        """A mean response exists when an element's mean output at zero-mean inputs does not vanish (an
        asymmetric geometry); this route solves for zero-mean inputs and says so rather than dropping it."""
        g = self.gains(s)
        for e in self.elements:
            c = g[e["constants"]]
            scale = np.max(np.abs(g[e["gains"]])) * max(np.sqrt(self.statistics(s)[1][e["z"][0], e["z"][0]]), 1e-12)
            if np.max(np.abs(c)) > 1e-8 * max(scale, 1e-300):
                raise ValueError(f"element {e['name']}: its mean output at zero-mean inputs is "
                                 f"{np.max(np.abs(c)):.3g} (relative {np.max(np.abs(c)) / scale:.2g}): the geometry "
                                 "is not mirror-symmetric, so the response has a mean; the element route solves "
                                 "for zero-mean responses only (use a symmetric geometry table)")

    # --- the condition ----------------------------------------------------------------------------------------------
    def covariance_of(self, gains) -> np.ndarray:
        """The covariance matrix of the inputs of the equivalent system at these gains (4.23)-(4.25)."""
        Y, Hz, mats = self.response(gains)
        self._last_response = (gains, Y, Hz, mats)
        y = Hz * np.sqrt(self.S)[:, None]
        integrand = np.real(y[:, :, None] * np.conj(y[:, None, :]))
        return np.trapezoid(integrand, self.omega, axis=0)

    def computed_sigma(self, s):
        """The unknowns that the equivalent system at the gains of ``s`` reproduces (positive coordinates)."""
        return self.unknowns(self.covariance_of(self.gains(s)))

    def sigma_of(self, gains):
        return np.sqrt(np.diag(self.covariance_of(gains)))

    def log_jacobian(self, x, side: int = 0):
        """F(x) = log S(exp x) - x and its Jacobian by forward differences (the gains are quadratures of tables)."""
        x = np.asarray(x, dtype=float)
        F0 = np.log(self.computed_sigma(np.exp(x))) - x
        J = np.empty((len(x), len(x)))
        for k in range(len(x)):
            h = 1e-6 * (1.0 if side >= 0 else -1.0)
            xp = x.copy()
            xp[k] += h
            J[:, k] = (np.log(self.computed_sigma(np.exp(xp))) - xp - F0) / h
        return F0, J

    def initial_sigma(self) -> np.ndarray:
        """A start: 0.1 in of excursion and the suspension elements' own scales (as the thesis's SL; 0.1 in for a
        dead band without clearance), the other
        inputs and the correlations from one pass of the equivalent system at those."""
        got = self._shared.get(("initial", self.V))
        if got is not None:
            return got.copy()
        s0 = np.ones(self.n_sigma)
        P = self._pmap
        for zname, info in self.model.manifest["nonlinear_elements"].items():
            pr = {r: P[v] for r, v in info.get("parameters", {}).items()}
            s0[self.z_names.index(zname)] = {"wheel_rail_geometry": lambda: 0.1,
                                             "deadband_spring": lambda: pr["clearance"] or 0.1,
                                             "hardening_spring": lambda: 0.5 * pr["linear_range"],
                                             "coulomb": lambda: 10.0 * self.sigma_low}[info["kind"]]()
        reported = set(self.model.nonlinearity_inputs)
        s = np.concatenate([s0, np.ones(len(self.pairs))])
        C = self.covariance_of(self.gains(s))
        s_new = self.unknowns(C)
        keep = [k for k, z in enumerate(self.z_names) if z in reported]
        s_new[keep] = s0[keep]
        self._check_means(s_new)
        self._shared[("initial", self.V)] = s_new
        return s_new.copy()

    def _set_speed(self, speed_mph):
        super()._set_speed(speed_mph)
        self.__dict__.pop("_gain_cache", None)
        self.__dict__.pop("_element_cache", None)

    def case(self) -> dict:
        return {"model": self.model.name, "route": "elements", "gains": self.gain_tables,
                "profile": self.gain_tables, "pdf": "gaussian", "speed_mph": self.speed_mph,
                "track_class": self.track.number, "grid": self.grid,
                "band_hz": [float(self.f_hz[0]), float(self.f_hz[-1])], "scheme": self.scheme,
                "sigma_low": self.sigma_low, "level": self.model.manifest["level"],
                "creep_law": self.model.manifest["creep_law"]}

    def result(self, fp, status=None, message=None, branch=None):
        """As :meth:`StatisticalLinearization.result`, the residual in the unknowns of this condition, and the
        quadrature's order and error estimate per element (``gain_quadrature``)."""
        import dataclasses
        res = super().result(fp, status, message, branch)
        if not res.converged:
            return res
        _, C = self.statistics(fp.sigma)
        corr = {f"{self.z_names[a]},{self.z_names[b]}": float(C[a, b] / np.sqrt(C[a, a] * C[b, b]))
                for a, b in self.pairs}
        return dataclasses.replace(res, gain_quadrature=self.quadrature_report(fp.sigma), correlations=corr)

    def _solution_residual(self, sigma, var_z) -> float:
        return float(np.max(np.abs(np.log(self.computed_sigma(sigma)) - np.log(sigma))))


def _realisable(S: np.ndarray) -> np.ndarray:
    """The element's covariance as a covariance: an iterate of the solver whose correlations are not jointly
    realisable (the unknowns move each correlation on its own, so an extrapolating step can make the matrix
    indefinite) is replaced by the nearest positive semidefinite matrix with the same variances.  At a solution
    the covariance comes from the spectral integral and is positive semidefinite already, so this never changes
    a reported result."""
    w, V = np.linalg.eigh(S)
    if w.min() >= -1e-12 * max(w.max(), 1e-300):
        return S
    P = (V * np.clip(w, 0.0, None)) @ V.T
    d = np.sqrt(np.diag(S) / np.maximum(np.diag(P), 1e-300))
    return P * d[:, None] * d[None, :]
