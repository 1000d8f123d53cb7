"""Statistical linearization (Chapter 4): the self-consistent equivalent-linear response to random alignment.

Every nonlinearity is replaced by a gain that depends on the rms of its input (4.17); the equivalent-linear model
``eqlin(gains, p, V)`` gives the transfer functions
H(jw) = [K - w^2 M + jw C]^-1 [B0 + jw B1] e^{-jw tau}  (4.22), (4.63), with the exact axle delays,
the variances of the inputs z follow by integrating |H_z|^2 S_u over frequency (4.23)-(4.25), and the gains are
re-evaluated until the rms values agree (4.26)-(4.27).  All frequencies of an iteration are solved at once (stacked
complex solves).  A converged result whose equivalent system is unstable is reported as hunting, without numbers.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from functools import lru_cache

import numpy as np

from .describing import (blend_weight, coulomb_gain, deadband_gain, describing_gain, hardening_force,
                         hardening_gain, trapezoidal_deadband_gain, trapezoidal_density)
from .stability import modes, least_damped_mode
from .track import MPH, alignment_psd, alignment_variance
from .track import track_class as _track_class
from .wheel_rail_gains import GAIN_COLUMNS, geometry_gains

__all__ = ["StatlinResult", "EquivalentLinearization", "StatisticalLinearization", "statlin", "thesis_grid", "default_grid", "G", "PDFS"]

#: densities of the inputs to the nonlinearities (DESIGN.md names)
PDFS = ("gaussian", "trapezoidal", "trapezoidal_gaussian")

G = 386.4                     # in/s^2
_GEOMETRY_ORDER = ("lambda", "k_phi", "k_g", "k_Delta1", "k_Delta2")
_TABLE_INDEX = {g: GAIN_COLUMNS.index(c) for g, c in zip(_GEOMETRY_ORDER, ("lambda", "k_phi", "k_g", "k_delta1",
                                                                            "k_delta2"))}


def thesis_grid() -> tuple[np.ndarray, str]:
    """Chapter 5's grid: 0.4-10 Hz, 50 points equally spaced in log10, trapezoidal rule."""
    return np.logspace(np.log10(0.4), np.log10(10.0), 50), "thesis"


def default_grid() -> tuple[np.ndarray, str]:
    """A dense log grid 0.05-40 Hz (800 points); the error of the quadrature is estimated against every other point."""
    return np.logspace(np.log10(0.05), np.log10(40.0), 801), "dense"


@dataclass(frozen=True)
class StatlinResult:
    """The converged statistical linearization (or why there is none).

    Attributes
    ----------
    inputs : dict
        The case (model, profile, pdf, speed, track class, grid, scheme).
    converged : bool
    stable : bool
        Whether the equivalent-linear system at the final gains is asymptotically stable.
    iterations : int
    message : str
    rms : dict
        rms of every nonlinearity input (DESIGN.md names) [in, rad, rad/s]; empty when not converged.
    rms_states : dict
        rms of every coordinate and rate.
    acceleration_rms_g : dict
        Lateral acceleration rms of trucks and carbody, in g.
    gains : dict
        The equivalent gains at convergence.
    least_damped : dict
        {real, imag, damping_ratio, frequency_hz, mode_shape}.
    residual_history : list of float
        max_i |sigma_c,i - sigma_i| / sigma_i per iteration.
    quadrature_error : float
        Estimated relative error of the variances from the frequency grid (0 for the thesis grid, not estimated).
    input_variance_outside_band : float
        Share of the alignment variance outside the frequency band.
    frequencies_hz : numpy.ndarray
    psd : dict
        One-sided PSD per Hz of every nonlinearity input at convergence.
    acceleration_psd_g : dict
        One-sided PSD per Hz of the truck and carbody lateral accelerations [g^2/Hz].
    """

    inputs: dict
    converged: bool
    stable: bool
    iterations: int
    message: str
    rms: dict = field(default_factory=dict)
    rms_states: dict = field(default_factory=dict)
    acceleration_rms_g: dict = field(default_factory=dict)
    gains: dict = field(default_factory=dict)
    least_damped: dict = field(default_factory=dict)
    residual_history: list = field(default_factory=list)
    quadrature_error: float = 0.0
    input_variance_outside_band: float = 0.0
    frequencies_hz: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    psd: dict = field(default_factory=dict, repr=False)
    acceleration_psd_g: dict = field(default_factory=dict, repr=False)
    transfer_functions: dict = field(default_factory=dict, repr=False)
    eigenvalues: list = field(default_factory=list, repr=False)
    matrices: dict = field(default_factory=dict, repr=False)

    def to_dict(self, spectra: bool = False) -> dict:
        """JSON-ready dict (DESIGN.md fields); ``spectra`` adds frequencies, PSDs, transfer functions (re, im) and
        the eigenvalues (re, im)."""
        heavy = ("frequencies_hz", "psd", "acceleration_psd_g", "matrices", "transfer_functions", "eigenvalues")
        d = {k: v for k, v in asdict(self).items() if k not in heavy}
        if spectra:
            d["frequencies_hz"] = self.frequencies_hz.tolist()
            d["psd"] = {k: np.asarray(v).tolist() for k, v in self.psd.items()}
            d["acceleration_psd_g"] = {k: np.asarray(v).tolist() for k, v in self.acceleration_psd_g.items()}
            d["transfer_functions"] = {k: [np.real(v).tolist(), np.imag(v).tolist()]
                                       for k, v in self.transfer_functions.items()}
            d["eigenvalues"] = [[float(np.real(e)), float(np.imag(e))] for e in self.eigenvalues]
        return d

    def to_xarray(self):
        """The spectra as an ``xarray.Dataset`` over frequency [Hz]: PSD per Hz and transfer function of each z."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("to_xarray needs xarray: pip install xarray (or railgen[test])") from None
        f = xr.DataArray(self.frequencies_hz, dims="frequency_hz")
        data = {f"psd_{k}": ("frequency_hz", np.asarray(v)) for k, v in self.psd.items()}
        data.update({f"H_{k}": ("frequency_hz", np.asarray(v)) for k, v in self.transfer_functions.items()})
        return xr.Dataset(data, coords={"frequency_hz": f}, attrs={k: str(v) for k, v in self.inputs.items()})

    def plot(self, names=None, ax=None):
        """Log-log PSDs of the nonlinearity inputs (Figures 5.4-5.9 style); returns the matplotlib axes."""
        import matplotlib
        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        for k in (names or [n for n in self.psd if n.startswith("excursion")]):
            ax.loglog(self.frequencies_hz, self.psd[k], label=k)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD [unit^2/Hz]")
        ax.set_title(f"{self.inputs.get('model', '')} {self.inputs.get('speed_mph', '')} mph, {self.inputs.get('pdf')}")
        ax.legend()
        return ax


class EquivalentLinearization:
    """The statistical linearization iteration on any equivalent-linear system (Section 4.3, 4.4).

    A subclass provides ``gains(sigma)``, ``matrices(gains) -> (M, C, K, B0, B1)``, ``initial_sigma()``, ``case()``
    and the attributes ``omega`` (grid, rad/s), ``f_hz``, ``grid``, ``S`` (one-sided input PSD per rad/s on the grid),
    ``tau`` (input delays), ``Zx``, ``Zu`` (the nonlinearity inputs' maps), ``n``, ``m``, ``z_names``,
    ``coordinate_names``, ``gain_names``, ``scheme``, ``tol``, ``max_iterations``.  The vehicle
    (:class:`StatisticalLinearization`) and the validation oscillators (:mod:`railgen.solvers.oscillators`) share it.
    """

    #: iterations without a new best residual after which the Anderson scheme gives up (and the thesis's scheme
    #: continues from the best iterate)
    stall_iterations = 20
    #: whether M is the same at every gain vector (then w^2 M is formed once per grid)
    mass_is_constant = False

    def case(self) -> dict:
        return {}

    def input_variance_outside_band(self) -> float:
        """Share of the input variance outside the frequency grid (0 when not defined, e.g. white noise)."""
        return 0.0

    # --- response -----------------------------------------------------------------------------------------------
    def _grid_constants(self):
        """Per-grid constants, made once: w^2, jw, the delay factors e^{-jw tau} and the z map of the input."""
        c = self.__dict__.get("_gc")
        if c is None or c[0] is not self.omega:
            w = self.omega
            e = np.exp(-1j * w[:, None] * self.tau[None, :])                            # (nw, m)
            jw = 1j * w[:, None]
            zin = e @ self.Zu[:, :self.m].T + (jw * e) @ self.Zu[:, self.m:].T
            c = (self.omega, (w**2)[:, None, None], w[:, None, None], e, jw, zin)
            self._gc = c
        return c[1:]

    def response(self, gains):
        """Transfer functions of the states and of z at every grid frequency (one stacked solve)."""
        M, C, K, B0, B1 = self.matrices(gains)
        w2, w3, e, jw, zin = self._grid_constants()
        A = np.empty((len(self.omega),) + K.shape, dtype=complex)    # K - w^2 M + jw C, real and imaginary parts
        w2M = self.__dict__.get("_w2M")
        if w2M is None or w2M[0] is not self.omega:
            # w^2 M once per grid when M does not depend on the gains (EquivalentLinearization subclasses that do
            # not say so recompute it)
            w2M = (self.omega, w2 * M[None]) if getattr(self, "mass_is_constant", False) else (None, w2 * M[None])
            if w2M[0] is not None:
                self._w2M = w2M
        np.subtract(K[None], w2M[1], out=A.real)
        np.multiply(w3, C[None], out=A.imag)
        rhs = e @ B0.T + jw * (e @ B1.T)
        Y = np.linalg.solve(A, rhs[..., None])[..., 0]                                  # (nw, n)
        n = self.n
        Hz = Y @ self.Zx[:, :n].T + (jw * Y) @ self.Zx[:, n:].T + zin
        return Y, Hz, (M, C, K, B0, B1)

    def _integrate(self, H2):
        """Variance from |H|^2 on the grid: the trapezoidal rule over omega of |H|^2 S (per rad/s)."""
        y = H2 * self.S[:, None]
        return np.trapezoid(y, self.omega, axis=0)

    def sigma_of(self, gains):
        """rms of the nonlinearity inputs of the equivalent system at these gains (the last response is kept)."""
        Y, Hz, mats = self.response(gains)
        self._last_response = (gains, Y, Hz, mats)
        return np.sqrt(self._integrate(np.abs(Hz) ** 2))

    # --- iteration ----------------------------------------------------------------------------------------------
    def solve(self, sigma0=None) -> StatlinResult:
        """Iterate to the self-consistent rms values; see :class:`StatlinResult`.

        With the Anderson scheme, a run that stalls (the equivalent system staying stable) is continued from its
        best point with the thesis's scheme, whose per-input step bounds do not cycle; the message says so.
        """
        return self._result(*self.fixed_point(sigma0))

    def fixed_point(self, sigma0=None):
        """The iteration alone: (sigma, converged, iterations, residual history, message), no result object."""
        sigma, converged, it, history, message = self._iterate(sigma0, self.scheme)
        if not converged and self.scheme == "anderson" and message.startswith("did not converge"):
            best = self._best
            sigma, converged, it2, history2, message = self._iterate(best, "thesis")
            it, history = it + it2, history + history2
            message = (message if not converged else "converged") + " (Anderson stalled; finished with the " \
                "thesis scheme (4.26)-(4.27))"
        return sigma, converged, it, history, message

    def _iterate(self, sigma0, scheme):
        sigma = np.array(self.initial_sigma() if sigma0 is None else sigma0, dtype=float)
        self._best, best_res, best_it, best_computed = sigma.copy(), np.inf, 0, sigma
        history, message = [], ""
        prev_s = prev_c = None
        anderson_x, anderson_f = [], []
        converged = False
        it = 0
        for it in range(1, self.max_iterations + 1):
            try:
                computed = self.sigma_of(self.gains(sigma))
            except ValueError as exc:
                message = f"no stationary solution: {exc}"
                break
            if not np.all(np.isfinite(computed)):
                message = "no stationary solution: the variance integral is not finite"
                break
            res = np.max(np.abs(computed - sigma) / np.maximum(sigma, 1e-300))
            history.append(float(res))
            if res < best_res:
                self._best, best_res, best_it = sigma.copy(), res, it
                best_computed = computed
            elif it >= 12 and it % 4 == 0 and not self._stable(sigma):
                message = ("no stationary solution: the equivalent linear system is unstable during the iteration "
                           f"(hunting; iteration {it})")
                break
            if res < self.tol:
                sigma = computed
                converged = True
                break
            if scheme == "thesis":
                eps = np.ones_like(sigma)
                if prev_s is not None:
                    ds = sigma - prev_s
                    ok = np.abs(ds) > 1e-14 * np.abs(sigma)
                    deriv = np.where(ok, (computed - prev_c) / np.where(ok, ds, 1.0), 0.0)
                    with np.errstate(divide="ignore"):
                        eps = np.where(ok, 1.0 / (1.0 - deriv), 1.0)
                    eps = np.clip(np.where(np.isfinite(eps), eps, 1.0), 0.1, 1.0)          # bounds of (4.27)
                diff = computed - sigma
                diff = np.clip(diff, -sigma, sigma)                                       # the listing's step bound
                prev_s, prev_c = sigma, computed
                sigma = sigma + eps * diff                                                # (4.26)
            elif res > 2.0 * best_res:
                # safeguard: an extrapolation that doubled the residual is dropped; restart from the best iterate
                # with a plain damped step (Anderson near a fold of the SL map otherwise wanders)
                anderson_x.clear()
                anderson_f.clear()
                if it - best_it > self.stall_iterations:
                    message = f"did not converge: no progress in {self.stall_iterations} iterations (residual " \
                              f"{best_res:.3g})"
                    break
                sigma = self._best * (best_computed / self._best) ** 0.5
            else:
                sigma = self._anderson_step(sigma, computed, anderson_x, anderson_f, history)
        else:
            message = f"did not converge in {self.max_iterations} iterations (residual {history[-1]:.3g})"
        return sigma, converged, it, history, message

    def _stable(self, sigma) -> bool:
        try:
            M, C, K = self.matrices(self.gains(sigma))[:3]
        except ValueError:
            return False
        return bool(np.max(modes(M, C, K)["eigenvalues"].real) < 0)

    @staticmethod
    def _anderson_step(sigma, computed, xs, fs, history, memory=3, beta=0.5):
        """Anderson acceleration (type II, mixing beta) of x -> log sigma_c(exp x), restarted when it stalls."""
        x, f = np.log(sigma), np.log(computed) - np.log(sigma)
        if len(history) > 1 and history[-1] > 2.0 * min(history[:-1]):
            xs.clear()
            fs.clear()
        xs.append(x)
        fs.append(f)
        del xs[:-memory], fs[:-memory]
        if len(fs) > 1:
            dF = np.diff(np.array(fs), axis=0).T
            dX = np.diff(np.array(xs), axis=0).T
            gamma = np.linalg.lstsq(dF, f, rcond=None)[0]
            x_new = x + beta * f - (dX + beta * dF) @ gamma
        else:
            x_new = x + beta * f
        return np.exp(x + np.clip(x_new - x, -0.7, 0.7))

    def _result(self, sigma, converged, iterations, history, message) -> StatlinResult:
        self._last_sigma = sigma
        inputs = self.case()
        last = self.__dict__.get("_last_response")
        if converged and last is not None:
            # converged: report the equivalent system of the last evaluation, whose rms values are within tol of
            # their own inputs (no extra solve)
            gains, Y, Hz, mats = last
        else:
            try:
                gains = self.gains(sigma)
            except ValueError as exc:
                return StatlinResult(inputs, False, False, iterations, message or str(exc), residual_history=history)
            Y, Hz, mats = self.response(gains)
        M, C, K = mats[:3]
        mds = modes(M, C, K, self.coordinate_names)
        ld = least_damped_mode(mds)
        stable = bool(np.max(mds["eigenvalues"].real) < 0)
        if converged and not stable:
            converged = False
            message = ("no stationary solution: the equivalent linear system is unstable at the converged gains "
                       f"(hunting; least damped mode {ld['frequency_hz']:.3g} Hz, real part {ld['real']:.3g})")
        if not converged:
            return StatlinResult(inputs, False, stable, iterations, message or "not converged", least_damped=ld,
                                 residual_history=history)
        names = self.coordinate_names
        w = self.omega[:, None]
        var_q = self._integrate(np.abs(Y) ** 2)
        var_v = self._integrate(np.abs(w * Y) ** 2)
        var_a = self._integrate(np.abs(w**2 * Y) ** 2)
        rms_states = {nm: float(np.sqrt(v)) for nm, v in zip(names, var_q)}
        rms_states.update({f"{nm}_dot": float(np.sqrt(v)) for nm, v in zip(names, var_v)})
        acc, acc_psd = {}, {}
        for k, nm in enumerate(names):
            if nm.startswith("y_t") or nm == "y_c":
                label = f"truck_{nm[3:]}" if nm.startswith("y_t") else "carbody"
                acc[label] = float(np.sqrt(var_a[k]) / G)
                acc_psd[label] = 2 * np.pi * np.abs(self.omega**2 * Y[:, k]) ** 2 * self.S / G**2
        var_z = self._integrate(np.abs(Hz) ** 2)
        err = 0.0
        if self.grid == "dense":
            coarse = np.trapezoid((np.abs(Hz) ** 2 * self.S[:, None])[::2], self.omega[::2], axis=0)
            err = float(np.max(np.abs(coarse - var_z) / np.maximum(var_z, 1e-300)) / 3.0)
        psd = {nm: 2 * np.pi * np.abs(Hz[:, k]) ** 2 * self.S for k, nm in enumerate(self.z_names)}
        return StatlinResult(
            inputs=inputs, converged=True, stable=stable, iterations=iterations, message="converged",
            rms={nm: float(np.sqrt(v)) for nm, v in zip(self.z_names, var_z)}, rms_states=rms_states,
            acceleration_rms_g=acc, gains=dict(zip(self.gain_names, map(float, gains))), least_damped=ld,
            residual_history=history, quadrature_error=err, input_variance_outside_band=self.input_variance_outside_band(),
            frequencies_hz=self.f_hz, psd=psd, acceleration_psd_g=acc_psd,
            transfer_functions={nm: Hz[:, k] for k, nm in enumerate(self.z_names)},
            eigenvalues=list(mds["eigenvalues"]), matrices={"M": M, "C": C, "K": K})




class StatisticalLinearization(EquivalentLinearization):
    """Statistical linearization of a generated model for one case.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        A model with ``eqlin`` (the thesis level).
    profile : {"heumann", "new_aar"}
        Wheel profile of the Appendix D gains (all wheelsets).
    pdf : {"gaussian", "trapezoidal", "trapezoidal_gaussian"}
        Density of the inputs to the nonlinearities (Sections 5.2, 5.3, 5.3.2); see :meth:`gains`.
    speed_mph : float
    track_class : int
        FRA class 1-6.
    grid : {"thesis", "dense"}
    scheme : {"anderson", "thesis"}
        Anderson acceleration of the fixed point in log sigma (default, robust), or the thesis's first-order
        gradient scheme (4.26)-(4.27) with its bounds [0.1, 1] on the step factor.
    sigma_low : float
        Bolster yaw-rate rms below which the Coulomb gain is held (lock-up, Section 4.4) [rad/s].
    parameters : dict, optional
        Overrides of the model's parameters by name.
    geometry : numpy.ndarray, optional
        A wheel/rail geometry table on the model's grid; its describing-function tables
        (:func:`railgen.solvers.geometry_gains.describing_table`) replace the Appendix D ones.
    """

    def __init__(self, model, profile="heumann", pdf="gaussian", speed_mph=40.0, track_class=6, grid="thesis",
                 scheme="anderson", sigma_low=1e-3, parameters=None, tol=1e-4, max_iterations=60, geometry=None):
        if "eqlin" not in model.manifest["functions"]:
            raise ValueError(f"model {model.name} has no equivalent-linear form (level {model.manifest['level']}); "
                             "statistical linearization needs the thesis level")
        if not np.isfinite(speed_mph) or speed_mph <= 0:
            raise ValueError(f"--speed-mph must be a positive speed, got {speed_mph}")
        if pdf not in PDFS:
            raise ValueError(f"unknown density {pdf!r}; known densities: {', '.join(PDFS)}")
        if scheme not in ("thesis", "anderson"):
            raise ValueError(f"unknown iteration scheme {scheme!r}; known schemes: thesis, anderson")
        self.model, self.profile, self.pdf = model, profile, pdf
        if geometry is None:
            self.table = geometry_gains(profile, "gaussian" if pdf == "gaussian" else "trapezoidal")
            self.table_gaussian = geometry_gains(profile, "gaussian")
        else:                           # describing-function tables of the user's geometry (4.47)-(4.51)
            from .geometry_gains import describing_table
            self.profile = profile = "custom geometry"
            clearance = self._axle_clearance(model)
            self.table_gaussian = describing_table(model, geometry, "gaussian", profile=profile)
            self.table = self.table_gaussian if pdf == "gaussian" else \
                describing_table(model, geometry, "trapezoidal", clearance=clearance, profile=profile)
        self.track = track_class if hasattr(track_class, "A_a") else _track_class(track_class)
        self.speed_mph, self.V = float(speed_mph), float(speed_mph) * MPH
        self.scheme, self.sigma_low, self.tol, self.max_iterations = scheme, sigma_low, tol, max_iterations
        self.f_hz, self.grid = {"thesis": thesis_grid, "dense": default_grid}[grid]() if isinstance(grid, str) \
            else (np.asarray(grid, float), "custom")
        self.p = model.parameters(**(parameters or {}))
        self._pmap = dict(zip(model.parameter_names, self.p))
        self.z_names = model.nonlinearity_inputs
        self.coordinate_names, self.gain_names = model.coordinates, model.gain_names
        self.n = len(model.coordinates)
        self.m = len(model.manifest["inputs"]) // 2
        self.tau = np.array(model.delays(self.p, self.V)).ravel()
        self.omega = 2 * np.pi * self.f_hz
        self.S = alignment_psd(self.omega, self.V, self.track)                        # per rad/s
        Zx, Zu = model.z_maps()(self.p)
        self.Zx, self.Zu = Zx.full(), Zu.full()
        self._eqlin = model.eqlin_stacked()
        form = model.eqlin_gain_form()
        if form is not None:              # affine in the gains: [M C K B0 B1] = base + J gains, made once per case
            from scipy.sparse import csc_matrix
            base, J = form(self.p, self.V)
            rows, cols = self._eqlin.size_out(0)
            b = np.zeros(rows * cols)
            b[np.array(base.sparsity().row(), dtype=int)] = base.nonzeros()
            sp = J.sparsity()
            j_rows = np.array(sp.row(), dtype=int)
            Js = csc_matrix((np.array(J.nonzeros()), j_rows, np.array(sp.colind(), dtype=int)), shape=J.shape)
            self._affine = (b, Js, (cols, rows))
            # M is the first n columns of [M C K B0 B1]: constant when no gain enters it
            self.mass_is_constant = not np.any(j_rows < rows * len(model.coordinates))
        else:
            self._affine = None
        self._gain_plan = self._plan()

    # --- gains ------------------------------------------------------------------------------------------------
    def _plan(self):
        """Index arrays that turn the rms vector into the gain vector in one vectorised pass."""
        elements = self.model.manifest["nonlinear_elements"]
        gi = {g: k for k, g in enumerate(self.model.gain_names)}
        P = self._pmap
        plan = {"geo_z": [], "geo_gain": [], "dead": [], "hard": [], "coul": []}
        for iz, zname in enumerate(self.z_names):
            info = elements[zname]
            kind, pr = info["kind"], info.get("parameters", {})
            if kind == "wheel_rail_geometry":
                plan["geo_z"].append(iz)
                plan["geo_gain"].append([gi[g] for g in info["gains"]])
            elif kind == "deadband_spring":
                plan["dead"].append((iz, gi[info["gain"]], P[pr["stiffness"]], P[pr["clearance"]]))
            elif kind == "hardening_spring":
                plan["hard"].append((iz, gi[info["gain"]], P[pr["stiffness"]], P[pr["stiffness_outside"]],
                                     P[pr["linear_range"]]))
            elif kind == "coulomb":
                plan["coul"].append((iz, gi[info["gain"]], P[pr["breakout"]]))
            else:
                raise ValueError(f"no describing function for a {kind} element ({info.get('element')})")
        clearance = {}
        for zname in self.z_names:
            info = elements[zname]
            if info["kind"] == "deadband_spring":
                clearance[zname.rsplit("_", 1)[1]] = P[info["parameters"]["clearance"]]
        plan["geo_a"] = np.array([clearance.get(self.z_names[iz].rsplit("_", 1)[1], np.nan) for iz in plan["geo_z"]])
        if self.pdf == "trapezoidal_gaussian" and np.any(np.isnan(plan["geo_a"])):
            raise ValueError("the trapezoidal_gaussian density needs an axle clearance (a dead-band primary lateral "
                             "spring) on every wheelset")
        order = [_TABLE_INDEX[g.rsplit("_", 1)[0]] for g in elements[self.z_names[plan["geo_z"][0]]]["gains"]] \
            if plan["geo_z"] else []
        plan["geo_cols"] = order
        for key in ("dead", "hard", "coul"):
            plan[key] = np.array(plan[key], dtype=float).reshape(len(plan[key]), -1)
        return plan

    def gains(self, sigma: np.ndarray) -> np.ndarray:
        """The gain vector at rms values ``sigma`` of the nonlinearity inputs (model order).

        ``gaussian``: Tables D.1/D.3 and (4.53), (4.55), (4.58).  ``trapezoidal``: Tables D.2/D.4, the dead band by
        (5.6) (corrected) with the clearance as fixed parameter, the hardening spring by quadrature with its linear
        range as fixed parameter; the Coulomb centreplate keeps the Gaussian form (its input, a rate, has no
        clearance to fix the trapezoid).  ``trapezoidal_gaussian``: the two blended by :func:`blend_weight`, with the
        axle clearance as the blend's scale for the excursions.
        """
        sigma = np.asarray(sigma, dtype=float)
        g = np.zeros(len(self.model.gain_names))
        pl = self._gain_plan
        pdf = self.pdf
        if pl["geo_z"]:
            s_ex = sigma[pl["geo_z"]]
            if pdf == "trapezoidal_gaussian":
                w = blend_weight(s_ex, pl["geo_a"])[:, None]
                table = (1 - w) * self.table_gaussian(s_ex) + w * self.table(s_ex)
            else:
                table = self.table(s_ex)                                  # (n_wheelsets, 5), errors outside
            g[np.array(pl["geo_gain"])] = table[:, pl["geo_cols"]]
        d, h, c = pl["dead"], pl["hard"], pl["coul"]
        if len(d):
            s_d = sigma[d[:, 0].astype(int)]
            kg = deadband_gain(d[:, 2], d[:, 3], s_d)
            if pdf != "gaussian":
                kt = trapezoidal_deadband_gain(d[:, 2], d[:, 3], s_d)
                kg = kt if pdf == "trapezoidal" else kg + blend_weight(s_d, d[:, 3]) * (kt - kg)
            g[d[:, 1].astype(int)] = kg
        if len(h):
            s_h = sigma[h[:, 0].astype(int)]
            kg = hardening_gain(h[:, 2], h[:, 3], h[:, 4], s_h)
            if pdf != "gaussian":
                kt = np.array([self._trapezoidal_hardening(*row[2:], s_) for row, s_ in zip(h, s_h)])
                kg = kt if pdf == "trapezoidal" else kg + blend_weight(s_h, h[:, 4]) * (kt - kg)
            g[h[:, 1].astype(int)] = kg
        if len(c):
            g[c[:, 1].astype(int)] = coulomb_gain(c[:, 2], sigma[c[:, 0].astype(int)], self.sigma_low)
        return g

    @staticmethod
    def _trapezoidal_hardening(k1, k2, d, sigma):
        """Hardening-spring gain with the trapezoidal density (fixed parameter: the linear range), interpolated in
        log sigma in a table of quadratures (4.17) made once per spring."""
        lg, vals = _hardening_table(float(k1), float(k2), float(d))
        ls = np.log(sigma)
        if not lg[0] <= ls <= lg[-1]:
            raise ValueError(f"yaw stroke rms {sigma:.3g} rad outside the trapezoidal gain table of the hardening "
                             f"spring ({np.exp(lg[0]):.3g} to {np.exp(lg[-1]):.3g})")
        return float(np.interp(ls, lg, vals))

    @staticmethod
    def _axle_clearance(model):
        """The first wheelset's primary lateral clearance: the trapezoid's fixed parameter for excursions."""
        P = dict(zip(model.parameter_names, model.parameters()))
        for info in model.manifest["nonlinear_elements"].values():
            if info["kind"] == "deadband_spring":
                return P[info["parameters"]["clearance"]]
        return None

    # --- the vehicle's side of the iteration -------------------------------------------------------------------
    def matrices(self, gains):
        """(M, C, K, B0, B1) of the generated model's ``eqlin`` at these gains."""
        if self._affine is not None:
            base, J, shape = self._affine
            big = (base + J @ gains).reshape(shape).T             # CasADi's vec is column-major
        else:
            big = self._eqlin(gains, self.p, self.V).full()
        n, m = self.n, self.m
        return [big[:, :n], big[:, n:2 * n], big[:, 2 * n:3 * n], big[:, 3 * n:3 * n + m], big[:, 3 * n + m:]]

    def initial_sigma(self) -> np.ndarray:
        """A starting point from the elements' own scales: 0.1 in of excursion, the dead band's clearance, half the
        hardening spring's linear range, ten times the Coulomb lock-up rate."""
        s0 = np.empty(len(self.z_names))
        elements = self.model.manifest["nonlinear_elements"]
        for k, name in enumerate(self.z_names):
            info = elements[name]
            pr, P = info.get("parameters", {}), self._pmap
            s0[k] = {"wheel_rail_geometry": lambda: 0.1,
                     "deadband_spring": lambda: P[pr["clearance"]],
                     "hardening_spring": lambda: 0.5 * P[pr["linear_range"]],
                     "coulomb": lambda: 10.0 * self.sigma_low}[info["kind"]]()
        return s0

    def case(self) -> dict:
        return {"model": self.model.name, "profile": self.profile, "pdf": self.pdf, "speed_mph": self.speed_mph,
                "track_class": self.track.number, "grid": self.grid, "scheme": self.scheme,
                "sigma_low": self.sigma_low}

    def input_variance_outside_band(self) -> float:
        total = alignment_variance(1e-9, 1e9, self.V, self.track)
        band = alignment_variance(self.omega[0], self.omega[-1], self.V, self.track)
        return float(1 - band / total)


@lru_cache(maxsize=64)
def _hardening_table(k1: float, k2: float, d: float):
    grid = np.logspace(np.log10(d) - 3, np.log10(d) + 3, 241)
    dens = trapezoidal_density(d)
    vals = [describing_gain(lambda x: hardening_force(x, k1, k2, d), s_, dens, kinks=[d]) for s_ in grid]
    return np.log(grid), np.array(vals)


def statlin(model, **options) -> StatlinResult:
    """Statistical linearization of a generated model for one case (see :class:`StatisticalLinearization`).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    **options
        ``profile``, ``pdf``, ``speed_mph``, ``track_class``, ``grid``, ``scheme``, ``sigma_low``,
        ``parameters``, ``tol``, ``max_iterations``.

    Returns
    -------
    StatlinResult
    """
    return StatisticalLinearization(model, **options).solve()
