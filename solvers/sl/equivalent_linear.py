"""The equivalent-linear system and its statistical linearization (Chapter 4), the base of both routes.

Every nonlinearity is replaced by a gain that depends on the rms of its input (4.17); the equivalent-linear model
``eqlin(gains, p, V)`` gives the transfer functions
H(jw) = [K - w^2 M + jw C]^-1 [B0 + jw B1] e^{-jw tau}  (4.22), (4.63), with the exact axle delays,
the variances of the inputs z follow by integrating ``|H_z|^2 S_u`` over frequency (4.23)-(4.25), and the rms values
must reproduce themselves, sigma = S(sigma) (4.26)-(4.27).  All frequencies are solved at once (stacked complex
solves).  The condition is solved as a system of equations (:mod:`railgen.solvers.sl.fixed_point`: Newton with the
exact Jacobian by default), and the stability of the equivalent system is judged at the solution only; a single
speed is reached by continuation along the branch in speed (:mod:`railgen.solvers.sl.continuation`), so that it is the
same stationary solution as the stability sweep's.

This module holds what both routes share (:class:`EquivalentLinearization`, the result :class:`StatlinResult`, the
frequency grids) and the thesis level's tables route (:class:`StatisticalLinearization`); the element route
(:mod:`railgen.solvers.sl.element_sl`) derives from it, and :mod:`railgen.solvers.sl.statlin` chooses between them.
"""
from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import numpy as np

from railgen.units import G_IN_S2

from .describing import (DENSITIES, Density, coulomb_gain, deadband_force, deadband_gain, describing_gain,
                         hardening_force, hardening_gain, speed_blend_weight, trapezoidal_deadband_gain,
                         trapezoidal_hardening_table)
from .._compat import UNSET, renamed
from .._plotting import face_plot
from .fixed_point import FixedPoint, SLStatus, solve_fixed_point
from ..modes import NEUTRAL_REAL_PART, asymptotically_stable, least_damped_mode, modes
from ..simulation.track import MPH
from ..simulation.track import track_input as _track_input
from .wheel_rail_gains import GAIN_COLUMNS, OutOfTableError, check_tables_fit, geometry_gains

__all__ = ["StatlinResult", "EquivalentLinearization", "StatisticalLinearization", "thesis_grid", "default_grid", "G",
           "PDFS", "SLStatus"]

#: the built-in densities of the inputs to the nonlinearities (DESIGN.md names); any density registered with
#: :func:`railgen.solvers.sl.describing.register_density` is accepted too
PDFS = ("gaussian", "trapezoidal", "trapezoidal_gaussian")

G = G_IN_S2                   # in/s^2, the thesis's g
_GEOMETRY_ORDER = ("lambda", "k_phi", "k_g", "k_Delta1", "k_Delta2")
_TABLE_INDEX = {g: GAIN_COLUMNS.index(c) for g, c in zip(_GEOMETRY_ORDER, ("lambda", "k_phi", "k_g", "k_delta1",
                                                                            "k_delta2"))}


#: grids of at least this many frequencies take the modal resolvent (the dense grid; the thesis grid's 50 points
#: are solved directly, as in every release before)
_MODAL_FROM = 200
#: the largest condition number of the eigenvectors for which the modal resolvent is used (its rounding error is
#: about this times the machine epsilon); beyond it, and for a singular mass matrix, the direct solve
_MODAL_COND = 1e8


class _Resolvent:
    """A(w)^-1 for A(w) = K - w^2 M + jw C at every grid frequency: ``solve(R)`` = A^-1 R and
    ``solve_transposed(R)`` = A^-T R for R of shape (nw, n, k).

    Direct: a stacked LU solve at every frequency (``A`` of shape (nw, n, n)).  Modal (:meth:`modal`): from one
    eigendecomposition of the first-order form, [[0, I], [-M^-1 K, -M^-1 C]] = V diag(lambda) V^-1, the resolvent
    is A(s)^-1 = Phi diag(1 / (s - lambda)) Psi with Phi = V[:n] and Psi = V^-1[:, n:] M^-1, so a grid of many
    frequencies costs one eigendecomposition and products instead of one solve per frequency."""

    def __init__(self, A=None, phi=None, psi=None, d=None):
        self.A, self.phi, self.psi, self.d = A, phi, psi, d

    @classmethod
    def modal(cls, M, C, K, s):
        """The modal resolvent at s = jw, or None where it would not be accurate (a singular mass matrix, or
        eigenvectors whose condition number exceeds :data:`_MODAL_COND`)."""
        n = K.shape[0]
        try:
            Mi = np.linalg.inv(M)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(Mi)) or np.linalg.cond(M) > 1e12:
            return None
        first = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
        lam, V = np.linalg.eig(first)
        try:
            Vi = np.linalg.inv(V)
        except np.linalg.LinAlgError:
            return None
        if np.linalg.norm(V, 1) * np.linalg.norm(Vi, 1) > _MODAL_COND:
            return None
        return cls(phi=V[:n], psi=Vi[:, n:] @ Mi, d=1.0 / (s[:, None] - lam[None, :]))

    def solve(self, R):
        if self.A is not None:
            return np.linalg.solve(self.A, R)
        return self.phi @ (self.d[:, :, None] * (self.psi @ R))

    def solve_transposed(self, R):
        if self.A is not None:
            return np.linalg.solve(np.swapaxes(self.A, 1, 2), R)
        return self.psi.T @ (self.d[:, :, None] * (self.phi.T @ R))


def thesis_grid() -> tuple[np.ndarray, str]:
    """Chapter 5's grid: 0.4-10 Hz, 50 points equally spaced in log10, trapezoidal rule."""
    return np.logspace(np.log10(0.4), np.log10(10.0), 50), "thesis"


def default_grid() -> tuple[np.ndarray, str]:
    """A dense log grid 0.05-40 Hz (800 points); the error of the quadrature is estimated against every other point."""
    return np.logspace(np.log10(0.05), np.log10(40.0), 801), "dense"


@dataclass(frozen=True)
class StatlinResult:
    """A statistical linearization at one speed: the fixed point, its status, and the response there.

    Attributes
    ----------
    inputs : dict
        The case (model, gains, pdf, speed, track class, grid, scheme); ``profile`` repeats ``gains``.
    status : SLStatus
        ``stable`` (a stationary response), ``unstable`` (a fixed point whose equivalent system is unstable: past
        the critical speed, not a stationary response; its numbers are reported and flagged), ``fold`` (no fixed
        point on the followed branch at this speed), ``not_converged``, ``out_of_table``.
    converged : bool
        Whether a fixed point was found (``stable`` or ``unstable``).
    stable : bool
        Whether the equivalent-linear system at the fixed point is asymptotically stable.
    iterations : int
    message : str
    residual : float
        ``max_i |log sigma_c,i - log sigma_i|`` at the reported rms values.
    rms : dict
        rms of every nonlinearity input (DESIGN.md names) [in, rad, rad/s]; empty without a fixed point.
    rms_states : dict
        rms of every coordinate and rate.
    acceleration_rms_g : dict
        Lateral acceleration rms of the truck frames' and the carbody's centres of mass, in g, over the grid's
        frequency band (``inputs["band_hz"]``): -w^2 H of the trucks' and the carbody's lateral coordinates (by
        their roles), keyed ``truck_<t>`` and ``carbody``, in track axes, without roll
        (-h phi) or gravity (g phi) terms; the equivalent system has no response above its band (see
        :meth:`acceleration_rms_in_band` and docs/accelerations.md).
    gains : dict
        The equivalent gains at the fixed point.
    least_damped : dict
        {real, imag, damping_ratio, frequency_hz, mode_shape} of the equivalent system at the fixed point (empty
        without one: an intermediate iterate's modes mean nothing).
    residual_history : list of float
        The residual per iteration.
    quadrature_error : float
        Estimated relative error of the variances from the frequency grid (0 for the thesis grid, not estimated).
    input_variance_outside_band : float
        Share of the alignment variance outside the frequency band.
    frequencies_hz : numpy.ndarray
    psd : dict
        One-sided PSD per Hz of every nonlinearity input at the fixed point.
    acceleration_psd_g : dict
        One-sided PSD per Hz of the truck and carbody lateral accelerations [g^2/Hz].
    branch : dict
        How the speed was reached: {start_mph, points, folds_mph} of the continuation (empty for a direct solve).
    gain_quadrature : dict
        The element route (:mod:`railgen.solvers.sl.element_sl`): per wheel/rail element, the Gauss-Hermite order,
        the error estimate of its gains against order 2n + 1, the nodes evaluated; empty for the tables route.
    correlations : dict
        The element route: the correlation of every pair of inputs of one element at the solution.
    means : dict
        The mean of every input (names as ``rms``) [in, rad, rad/s]: zero unless an element is not odd (an
        asymmetric geometry on the element route, :meth:`~railgen.solvers.sl.element_sl.ElementStatisticalLinearization.mean_response`);
        ``rms`` and the spectra are then of the fluctuation about it.
    mean_states : dict
        The mean of every coordinate.
    """

    inputs: dict
    status: SLStatus
    converged: bool
    stable: bool
    iterations: int
    message: str
    residual: float = float("nan")
    rms: dict = field(default_factory=dict)
    rms_states: dict = field(default_factory=dict)
    acceleration_rms_g: dict = field(default_factory=dict)
    gains: dict = field(default_factory=dict)
    least_damped: dict = field(default_factory=dict)
    residual_history: list = field(default_factory=list)
    quadrature_error: float = 0.0
    input_variance_outside_band: float = 0.0
    branch: dict = field(default_factory=dict)
    gain_quadrature: dict = field(default_factory=dict)
    correlations: dict = field(default_factory=dict)
    means: dict = field(default_factory=dict)
    mean_states: dict = field(default_factory=dict)
    frequencies_hz: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    psd: dict = field(default_factory=dict, repr=False)
    acceleration_psd_g: dict = field(default_factory=dict, repr=False)
    transfer_functions: dict = field(default_factory=dict, repr=False)
    eigenvalues: list = field(default_factory=list, repr=False)
    matrices: dict = field(default_factory=dict, repr=False)

    def to_dict(self, spectra: bool = False) -> dict:
        """JSON-ready dict (DESIGN.md fields, ``status`` as its name); ``spectra`` adds frequencies, PSDs, transfer
        functions (re, im) and the eigenvalues (re, im)."""
        heavy = ("frequencies_hz", "psd", "acceleration_psd_g", "matrices", "transfer_functions", "eigenvalues")
        d = {k: v for k, v in asdict(self).items() if k not in heavy}
        d["status"] = str(self.status)
        if spectra:
            d["frequencies_hz"] = self.frequencies_hz.tolist()
            d["psd"] = {k: np.asarray(v).tolist() for k, v in self.psd.items()}
            d["acceleration_psd_g"] = {k: np.asarray(v).tolist() for k, v in self.acceleration_psd_g.items()}
            d["transfer_functions"] = {k: [np.real(v).tolist(), np.imag(v).tolist()]
                                       for k, v in self.transfer_functions.items()}
            d["eigenvalues"] = [[float(np.real(e)), float(np.imag(e))] for e in self.eigenvalues]
        return d

    def acceleration_rms_in_band(self, low_hz: float, high_hz: float) -> dict:
        """Lateral acceleration rms [g] of the truck frames' and the carbody's centres of mass over
        [low_hz, high_hz]: the trapezoidal rule over the grid points inside the band (the grid's own band gives
        :attr:`acceleration_rms_g`; docs/accelerations.md compares both with the simulation)."""
        f = np.asarray(self.frequencies_hz)
        sel = (f >= low_hz * (1 - 1e-12)) & (f <= high_hz * (1 + 1e-12))
        if sel.sum() < 2:
            raise ValueError(f"the band {low_hz:g}-{high_hz:g} Hz holds fewer than two points of the grid "
                             f"({f[0]:g}-{f[-1]:g} Hz)" if len(f) else "the result has no spectra")
        return {k: float(np.sqrt(np.trapezoid(np.asarray(s)[sel], f[sel]))) for k, s in self.acceleration_psd_g.items()}

    def plot(self, names=None, ax=None):
        """Log-log PSDs of the nonlinearity inputs (Figures 5.4-5.9 style).

        Drawn by :func:`railgen.plots.plot_statlin_psd` (through :func:`railgen.solvers._plotting.face_plot`).

        Parameters
        ----------
        names : list of str, optional
            Nonlinearity inputs to draw (default: the excursions).
        ax : matplotlib.axes.Axes, optional
            Drawn into (default: a new figure's axes).

        Returns
        -------
        matplotlib.axes.Axes
        """
        return face_plot("plot_statlin_psd", self, names=names, ax=ax)

    def to_xarray(self):
        """The spectra as an ``xarray.Dataset`` over frequency [Hz]: PSD per Hz and transfer function of each z."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("to_xarray needs xarray: pip install xarray (or railgen[test])") from None
        f = xr.DataArray(self.frequencies_hz, dims="frequency_hz")
        data = {f"psd_{k}": ("frequency_hz", np.asarray(v)) for k, v in self.psd.items()}
        data.update({f"H_{k}": ("frequency_hz", np.asarray(v)) for k, v in self.transfer_functions.items()})
        return xr.Dataset(data, coords={"frequency_hz": f},
                          attrs={**{k: str(v) for k, v in self.inputs.items()}, "status": str(self.status)})


class EquivalentLinearization:
    """The statistical linearization condition on any equivalent-linear system (Sections 4.3, 4.4).

    A subclass provides ``gains(sigma)``, ``matrices(gains) -> (M, C, K, B0, B1)``, ``initial_sigma()``, ``case()``
    and the attributes ``omega`` (grid, rad/s), ``f_hz``, ``grid``, ``S`` (one-sided input PSD per rad/s on the grid),
    ``tau`` (input delays), ``Zx``, ``Zu`` (the nonlinearity inputs' maps), ``n``, ``m``, ``z_names``,
    ``coordinate_names``, ``gain_names``, ``gain_owner`` (for each gain, the index of the nonlinearity input whose rms
    it depends on: the gains are separable), ``scheme``, ``tol``, ``max_iterations``.  The vehicle
    (:class:`StatisticalLinearization`) and the validation oscillators (:mod:`railgen.solvers.sl.oscillators`) share it.
    """

    #: whether M is the same at every gain vector (then w^2 M is formed once per grid)
    mass_is_constant = False
    thesis_bounds = (0.01, 1.0)
    #: the coordinates' roles (:class:`railgen.contract.StateRole`); None for a generic system (the vehicle sets them)
    coordinate_roles = None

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

    def _z_split(self):
        """(Zq, Zv): the nonlinearity inputs' map on the coordinates and on their rates, z = Zq y + Zv y' + Zu u.
        A generic system's states are [y; y'] (Zx split in halves); the vehicle maps its states by their roles."""
        zs = self.__dict__.get("_zs")
        if zs is None or zs[0] is not self.Zx:
            maps = self.state_maps()
            if maps is None:
                n = self.n
                Zq, Zv = self.Zx[:, :n], self.Zx[:, n:]
            else:
                Zq, Zv = self.Zx @ maps[0], self.Zx @ maps[1]
            zs = self._zs = (self.Zx, Zq, Zv)
        return zs[1], zs[2]

    def state_maps(self):
        """(Pq, Pv) with x = Pq y + Pv y' (:func:`railgen.solvers.roles.coordinate_maps`), or None when the states
        are [y; y']."""
        return None

    def _system(self, gains):
        """The resolvent A^-1, A = K - w^2 M + jw C at every grid frequency (:class:`_Resolvent`), and the states'
        and z's transfer functions: ``(resolvent, Y, Hz, (M, C, K, B0, B1))``."""
        M, C, K, B0, B1 = self.matrices(gains)
        w2, w3, e, jw, zin = self._grid_constants()
        rhs = e @ B0.T + jw * (e @ B1.T)
        R = _Resolvent.modal(M, C, K, jw[:, 0]) if len(self.omega) >= _MODAL_FROM else None
        if R is None:
            A = np.empty((len(self.omega),) + K.shape, dtype=complex)
            w2M = self.__dict__.get("_w2M")
            if w2M is None or w2M[0] is not self.omega:
                # w^2 M once per grid when M does not depend on the gains
                w2M = (self.omega, w2 * M[None]) if self.mass_is_constant else (None, w2 * M[None])
                if w2M[0] is not None:
                    self._w2M = w2M
            np.subtract(K[None], w2M[1], out=A.real)
            np.multiply(w3, C[None], out=A.imag)
            R = _Resolvent(A)
        Y = R.solve(rhs[..., None])[..., 0]                                              # (nw, n)
        Zq, Zv = self._z_split()
        Hz = Y @ Zq.T + (jw * Y) @ Zv.T + zin
        return R, Y, Hz, (M, C, K, B0, B1)

    def response(self, gains):
        """Transfer functions of the states and of z at every grid frequency: (Y, Hz, (M, C, K, B0, B1))."""
        _, Y, Hz, mats = self._system(gains)
        return Y, Hz, mats

    def _trapezoid_weights(self) -> np.ndarray:
        """The trapezoidal rule's weights on the frequency grid (:meth:`_integrate`'s rule as a vector)."""
        got = self.__dict__.get("_trapezoid_q")
        if got is None or got[0] is not self.omega:
            h = np.diff(self.omega)
            q = np.zeros(len(self.omega))
            q[:-1] += 0.5 * h
            q[1:] += 0.5 * h
            got = self._trapezoid_q = (self.omega, q)
        return got[1]

    def _integrate(self, H2):
        """Variance from |H|^2 on the grid: the trapezoidal rule over omega of |H|^2 S (per rad/s)."""
        y = H2 * self.S[:, None]
        return np.trapezoid(y, self.omega, axis=0)

    def sigma_of(self, gains):
        """rms of the nonlinearity inputs of the equivalent system at these gains (the last response is kept)."""
        Y, Hz, mats = self.response(gains)
        self._last_response = (gains, Y, Hz, mats)
        return np.sqrt(self._integrate(np.abs(Hz) ** 2))

    def computed_sigma(self, sigma):
        """S(sigma): the rms values the equivalent system at the gains of ``sigma`` produces (4.25)."""
        return self.sigma_of(self.gains(np.asarray(sigma, dtype=float)))

    # --- derivatives --------------------------------------------------------------------------------------------
    def gain_derivative(self, sigma, h: float = 1e-6, side: int = 0) -> np.ndarray:
        """d gain_j / d sigma_owner(j) for every gain: central differences of the separable gains (one-sided at a
        table's end), or the right (``side=1``) or left (``side=-1``) derivative, which differ at a kink (a table
        row, the Coulomb lock-up at ``sigma_low``)."""
        sigma = np.asarray(sigma, dtype=float)
        owner = np.asarray(self.gain_owner)
        ds = sigma[owner] * h

        def at(s):
            try:
                return self.gains(s)
            except OutOfTableError:
                return None

        up = at(sigma * (1 + h)) if side >= 0 else None
        down = at(sigma * (1 - h)) if side <= 0 else None
        if up is not None and down is not None:
            return (up - down) / (2 * ds)
        g0 = self.gains(sigma)
        if up is not None:
            return (up - g0) / ds
        if down is not None:
            return (g0 - down) / ds
        raise OutOfTableError("no gain derivative: both sides of sigma are beyond a gain table", float(sigma.max()),
                              0.0, 0.0)

    def matrix_derivatives(self, gains):
        """d(M, C, K, B0, B1)/d gain_j, each of shape (n_gains, rows, cols); by differences of ``matrices`` unless a
        subclass knows them (the affine vehicle form does)."""
        base = self.matrices(gains)
        out = [np.zeros((len(gains),) + np.shape(b)) for b in base]
        for j in range(len(gains)):
            h = 1e-7 * max(abs(gains[j]), 1.0)
            g = np.array(gains, dtype=float)
            g[j] += h
            for k, mat in enumerate(self.matrices(g)):
                out[k][j] = (np.asarray(mat) - base[k]) / h
        return out

    def _stacked_derivatives(self, gains, used):
        """The matrix derivatives of the gains ``used`` as two sparse real blocks dq = [dK dC (dM)] and
        de = [dB0 dB1], each row (gain j, equation a): shapes (n_used * n, 2n or 3n) and (n_used * n, 2m)."""
        key = (tuple(used), self.mass_is_constant)
        cached = self.__dict__.get("_dstack")
        affine = getattr(self, "_affine", None) is not None
        if cached is not None and cached[0] == key and affine:
            return cached[1]
        if affine and len(used) == len(self.gain_owner):
            # every gain moves: the blocks' sparse structure is the affine form's, only its values change with speed
            tmpl = self._shared.get("dstack")
            if tmpl is None or tmpl[0] != key:
                tmpl = self._shared["dstack"] = (key, self._derivative_template())
            (dq0, pq), (de0, pe) = tmpl[1]
            dq, de = dq0.copy(), de0.copy()
            dq.data, de.data = self._affine_jvals[pq], self._affine_jvals[pe]
            self._dstack = (key, (dq, de))
            return dq, de
        dM, dC, dK, dB0, dB1 = self.matrix_derivatives(gains)
        n = self.n
        from scipy.sparse import csr_matrix
        if len(used) == 0:                  # no gain moves with sigma here (every one held, or at a table's end)
            return (csr_matrix((0, (2 if self.mass_is_constant else 3) * n)),
                    csr_matrix((0, dB0.shape[2] + dB1.shape[2])))
        blocks = [dK[used], dC[used]] + ([] if self.mass_is_constant else [dM[used]])
        dq = csr_matrix(np.concatenate(blocks, axis=2).reshape(len(used) * n, -1))
        de = csr_matrix(np.concatenate([dB0[used], dB1[used]], axis=2).reshape(len(used) * n, -1))
        if affine:
            self._dstack = (key, (dq, de))
        return dq, de

    def _derivative_template(self):
        """The sparse structure of dq = [dK dC (dM)] and de = [dB0 dB1] over all gains (rows gain j, equation a),
        and for each stored entry the index of its value among the affine form's J nonzeros."""
        from scipy.sparse import csr_matrix
        st = self._affine_structure()
        n, m = self.n, self.m
        k = np.arange(len(st["j_rows"]))
        c, a = np.divmod(st["j_rows"], n)                  # column of [M C K B0 B1], equation
        j = st["j_cols"]
        out = []
        for blocks, width in ((((2 * n, 0), (n, n)) + (() if self.mass_is_constant else ((0, 2 * n),)),
                               (2 if self.mass_is_constant else 3) * n),
                              (((3 * n, 0), (3 * n + m, m)), 2 * m)):
            rows, cols, idx = [], [], []
            for start, offset in blocks:
                size = n if start < 3 * n else m
                sel = (c >= start) & (c < start + size)
                rows.append(j[sel] * n + a[sel])
                cols.append(c[sel] - start + offset)
                idx.append(k[sel])
            rows, cols, idx = np.concatenate(rows), np.concatenate(cols), np.concatenate(idx)
            marker = csr_matrix((np.arange(1, len(idx) + 1, dtype=float), (rows, cols)),
                                shape=(len(self.gain_owner) * n, width))
            marker.sort_indices()
            perm = idx[marker.data.astype(int) - 1]
            out.append((csr_matrix((np.zeros(len(perm)), marker.indices, marker.indptr), shape=marker.shape), perm))
        return out

    def log_jacobian(self, x, side: int = 0):
        """F(x) = log S(exp x) - x and its exact Jacobian dF/dx (``side``: the gains' derivative, see
        :meth:`gain_derivative`).

        d var_i / d g_j = 2 Re sum_w q_w S_w lambda_i(w)^T r_j(w): one stacked adjoint solve per grid,
        A^T lambda_i = (conj(Hz_i) Z_i)^T with Z = Zx_q + jw Zx_v, and r_j = dB_j e - dA_j Y, dA_j = dK_j - w^2 dM_j
        + jw dC_j, dB_j = dB0_j + jw dB1_j (the derivative of Y = A^-1 b, dY = A^-1 (db - dA Y)).
        """
        x = np.asarray(x, dtype=float)
        sigma = np.exp(x)
        gains = self.gains(sigma)
        dg = self.gain_derivative(sigma, side=side)
        R, Y, Hz, mats = self._system(gains)
        self._last_response = (gains, Y, Hz, mats)
        var = self._integrate(np.abs(Hz) ** 2)
        F = 0.5 * np.log(var) - x
        used = np.flatnonzero(dg != 0)                          # gains that move with sigma
        dq, de = self._stacked_derivatives(gains, used)
        _, _, e, jw, _ = self._grid_constants()
        w = self.omega
        n = self.n
        # r_j = dB_j e - dA_j Y for all used gains at once: [B0 B1 K C M]-derivatives stacked as (n_used n) rows
        Yw = np.concatenate([Y, jw * Y] + ([] if self.mass_is_constant else [-(w**2)[:, None] * Y]), axis=1)
        ew = np.concatenate([e, jw * e], axis=1)
        Zw = self.__dict__.get("_Zw")
        if Zw is None or Zw[0] is not self.omega or Zw[1] is not self.Zx:
            Zq, Zv = self._z_split()
            Zw = self._Zw = (self.omega, self.Zx, np.swapaxes(Zq[None] + jw[:, :, None] * Zv[None], 1, 2))
        rhs = Zw[2] * np.conj(Hz)[:, None, :]                                             # (nw, n, nz)
        lam = R.solve_transposed(rhs)                                                     # (nw, n, nz)
        # sum_w q_w S_w lam_w^T r_w with r_w = dB_j e_w - dA_j Y_w: the sums over the frequencies first (two
        # products with the adjoint), then the derivative blocks (rows gain j, equation a)
        nz = len(var)
        Lq = (lam * (self._trapezoid_weights() * self.S)[:, None, None]).reshape(len(w), n * nz)
        P = (Lq.T @ ew).reshape(n, nz, -1)                                                # (a, i, c)
        Qy = (Lq.T @ Yw).reshape(n, nz, -1)
        de3 = de.toarray().reshape(len(used), n, P.shape[2])                              # (j, a, c)
        dq3 = dq.toarray().reshape(len(used), n, Qy.shape[2])
        dvar_dg = 2.0 * np.real(np.tensordot(P, de3, axes=([0, 2], [1, 2])) -
                                np.tensordot(Qy, dq3, axes=([0, 2], [1, 2])))             # (nz, n_used)
        D = np.zeros((nz, nz))
        np.add.at(D.T, np.asarray(self.gain_owner)[used], (dvar_dg * dg[used]).T)
        J = D * sigma[None, :] / (2.0 * var[:, None]) - np.eye(nz)
        return F, J

    # --- solution -----------------------------------------------------------------------------------------------
    def fixed_point(self, sigma0=None) -> FixedPoint:
        """The fixed point alone (no result object): :func:`railgen.solvers.sl.fixed_point.solve_fixed_point` with
        this case's scheme and tolerances."""
        s0 = self.initial_sigma() if sigma0 is None else sigma0
        return solve_fixed_point(self, s0, self.scheme, tol=self.tol, max_iterations=self.max_iterations,
                                 thesis_bounds=self.thesis_bounds)

    def solve(self, sigma0=None) -> StatlinResult:
        """Solve the SL condition at this case's speed directly (no continuation); see :class:`StatlinResult`."""
        return self.result(self.fixed_point(sigma0))

    def _solution_residual(self, sigma, var_z) -> float:
        """``max |log sigma_c - log sigma|`` at the solution (a condition on other unknowns overrides it)."""
        return float(np.max(np.abs(0.5 * np.log(var_z) - np.log(sigma))))

    def acceleration_outputs(self) -> list:
        """(coordinate index, label) of the lateral accelerations reported: none for a generic system; the vehicle
        (:class:`StatisticalLinearization`) gives its trucks' and carbody's lateral coordinates by role."""
        return []

    def equivalent_modes(self, gains) -> dict:
        """Eigenvalues and mode shapes of the equivalent-linear system at these gains
        (:func:`railgen.solvers.modes.modes`), with the mass matrix's diagonal for the modal energy shares."""
        M, C, K = self.matrices(gains)[:3]
        out = modes(M, C, K, self.coordinate_names)
        out["mass"] = np.diag(M).copy()
        out["roles"] = self.coordinate_roles
        return out

    def result(self, fp: FixedPoint, status: SLStatus | None = None, message: str | None = None,
               branch: dict | None = None) -> StatlinResult:
        """The result object of a fixed point: the response, modes and status at ``fp.sigma``.

        Parameters
        ----------
        fp : FixedPoint
        status : SLStatus, optional
            Imposed when the point was not reached (``fold``, ``out_of_table``, ``not_converged`` from a branch).
        message : str, optional
        branch : dict, optional
            How the speed was reached (continuation), stored in the result.
        """
        inputs = self.case()
        branch = branch or {}
        if status is None and not fp.converged:
            status = SLStatus.OUT_OF_TABLE if fp.out_of_table else SLStatus.NOT_CONVERGED
        if status is not None and status not in (SLStatus.STABLE, SLStatus.UNSTABLE):
            return StatlinResult(inputs, status, False, False, fp.iterations, message or fp.message, fp.residual,
                                 residual_history=list(fp.history), branch=branch)
        last = self.__dict__.get("_last_response")
        if last is not None and np.array_equal(last[0], self.gains(fp.sigma)):
            gains, Y, Hz, mats = last
        else:
            gains = self.gains(fp.sigma)
            Y, Hz, mats = self.response(gains)
        M, C, K = mats[:3]
        mds = modes(M, C, K, self.coordinate_names)
        ld = least_damped_mode(mds)
        stable = asymptotically_stable(mds["eigenvalues"])
        status = SLStatus.STABLE if stable else SLStatus.UNSTABLE
        var_z = self._integrate(np.abs(Hz) ** 2)
        residual = self._solution_residual(fp.sigma, var_z)
        if message is None:
            top = mds["eigenvalues"][int(np.argmax(mds["eigenvalues"].real))]
            neutral = " (zero to round-off: a neutral mode)" if top.real >= 0 and not top.real > \
                NEUTRAL_REAL_PART * max(1.0, float(np.max(np.abs(mds["eigenvalues"])))) else ""
            message = "converged: a stationary response" if stable else (
                "a fixed point exists, but the equivalent linear system is unstable (its rightmost eigenvalue "
                f"{top.real:.3g} 1/s at {abs(top.imag) / (2 * np.pi):.3g} Hz{neutral}): past the critical speed, the "
                "SL answer is not a stationary response")
        names = self.coordinate_names
        w = self.omega[:, None]
        var_q = self._integrate(np.abs(Y) ** 2)
        var_v = self._integrate(np.abs(w * Y) ** 2)
        var_a = self._integrate(np.abs(w**2 * Y) ** 2)
        rms_states = {nm: float(np.sqrt(v)) for nm, v in zip(names, var_q)}
        rms_states.update({f"{nm}_dot": float(np.sqrt(v)) for nm, v in zip(names, var_v)})
        acc, acc_psd = {}, {}
        for k, label in self.acceleration_outputs():
            acc[label] = float(np.sqrt(var_a[k]) / G)
            acc_psd[label] = 2 * np.pi * np.abs(self.omega**2 * Y[:, k]) ** 2 * self.S / G**2
        err = 0.0
        if self.grid == "dense":
            coarse = np.trapezoid((np.abs(Hz) ** 2 * self.S[:, None])[::2], self.omega[::2], axis=0)
            err = float(np.max(np.abs(coarse - var_z) / np.maximum(var_z, 1e-300)) / 3.0)
        psd = {nm: 2 * np.pi * np.abs(Hz[:, k]) ** 2 * self.S for k, nm in enumerate(self.z_names)}
        return StatlinResult(
            inputs=inputs, status=status, converged=True, stable=stable, iterations=fp.iterations, message=message,
            residual=residual, rms={nm: float(np.sqrt(v)) for nm, v in zip(self.z_names, var_z)},
            rms_states=rms_states, acceleration_rms_g=acc, gains=dict(zip(self.gain_names, map(float, gains))),
            least_damped=ld, residual_history=list(fp.history), quadrature_error=err,
            input_variance_outside_band=self.input_variance_outside_band(), branch=branch,
            means=dict.fromkeys(self.z_names, 0.0), mean_states=dict.fromkeys(names, 0.0),
            frequencies_hz=self.f_hz, psd=psd, acceleration_psd_g=acc_psd,
            transfer_functions={nm: Hz[:, k] for k, nm in enumerate(self.z_names)},
            eigenvalues=list(mds["eigenvalues"]), matrices={"M": M, "C": C, "K": K})


class StatisticalLinearization(EquivalentLinearization):
    """Statistical linearization of a generated model for one case.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        A model with ``eqlin`` (the thesis level).
    gains : {"heumann", "new_aar"}
        The Appendix D wheel/rail gain tables (one wheel profile, all wheelsets); ignored with ``geometry``.
    pdf : str
        Density of the inputs to the nonlinearities: ``gaussian``, ``trapezoidal``, ``trapezoidal_gaussian``
        (Sections 5.2, 5.3, 5.3.2; see :meth:`gains`) or the name of a density registered with
        :func:`railgen.solvers.sl.describing.register_density` (its gains by quadrature of (4.17); the wheel/rail gains
        then need ``geometry``, since Appendix D tabulates the Gaussian and trapezoidal gains only).
    speed_mph : float
    track_class : int
        FRA class 1-6.
    grid : {"thesis", "dense"} or array_like
        Frequency grid [Hz].
    scheme : {"newton", "anderson", "thesis"}
        How the condition sigma = S(sigma) is solved (:mod:`railgen.solvers.sl.fixed_point`): Newton with the exact
        Jacobian (default), safeguarded Anderson acceleration, or the listing's scheme (4.26)-(4.27).
    sigma_low : float
        Bolster yaw-rate rms below which the Coulomb gain is held (lock-up, Section 4.4) [rad/s].
    parameters : dict, optional
        Overrides of the model's parameters by name.
    tol : float, optional
        Convergence on ``max |log sigma_c - log sigma|`` (default 1e-9 for Newton, 1e-4 for the iterations).
    max_iterations : int
    geometry : numpy.ndarray, optional
        A wheel/rail geometry table on the model's grid; its describing-function tables
        (:func:`railgen.solvers.sl.geometry_gains.describing_table`) replace the Appendix D ones.
    blend_speeds_mph : (float, float)
        ``trapezoidal_gaussian`` only: the speeds up to which the Gaussian and from which the trapezoidal gains hold
        (:func:`railgen.solvers.sl.describing.speed_blend_weight`); default (40, 60), the seed's low- and high-speed
        cases (Section 3.4: the excursion PDFs at 40 mph are close to Gaussian, at 60 mph they are not).
    thesis_bounds : (float, float)
        Bounds on the thesis scheme's step factor (the listing's 0.01 and 1.00).
    profile : str, optional
        Deprecated name of ``gains``.
    """

    def __init__(self, model, gains="heumann", pdf="gaussian", speed_mph=40.0, track_class=6, grid="thesis", *,
                 scheme="newton", sigma_low=1e-3, parameters=None, tol=None, max_iterations=60, geometry=None,
                 blend_speeds_mph=(40.0, 60.0), thesis_bounds=(0.01, 1.0), profile=UNSET):
        profile = renamed("profile", "gains", profile, gains, "heumann")
        from .fixed_point import SCHEMES
        if "eqlin" not in model.manifest["functions"]:
            raise ValueError(f"model {model.name} has no equivalent-linear form (level {model.manifest['level']}); "
                             "statistical linearization needs the thesis level")
        if pdf not in PDFS and pdf not in DENSITIES:
            raise ValueError(f"unknown density {pdf!r}; known densities: "
                             f"{', '.join(dict.fromkeys((*PDFS, *DENSITIES)))} (register others with "
                             "railgen.solvers.sl.describing.register_density)")
        if scheme not in SCHEMES:
            raise ValueError(f"unknown iteration scheme {scheme!r}; known schemes: {', '.join(SCHEMES)}")
        self.model, self.pdf = model, pdf
        self.gain_tables = self.profile = profile
        self.density = None if pdf in PDFS else DENSITIES[pdf]
        self.blend_speeds_mph = tuple(float(v) for v in blend_speeds_mph)
        if pdf == "trapezoidal_gaussian":
            speed_blend_weight(0.0, *self.blend_speeds_mph)                  # checks the pair
        self.p = model.parameters(**(parameters or {}))
        self._pmap = dict(zip(model.parameter_names, self.p))
        clearance = self._clearance()
        if geometry is None:
            if self.density is not None:
                raise ValueError(f"density {pdf!r}: the Appendix D tables ({profile}) hold Gaussian and trapezoidal "
                                 "wheel/rail gains only; give a geometry (geometry=..., --geometry) to compute them for "
                                 "this density")
            self.table = geometry_gains(profile, "gaussian" if pdf == "gaussian" else "trapezoidal")
            self.table_gaussian = geometry_gains(profile, "gaussian")
            check_tables_fit(model.parameter_of("half_gauge", p=self.p), model.parameter_of("rolling_radius", p=self.p),
                             profile)
        else:                           # describing-function tables of the user's geometry (4.47)-(4.51)
            from .geometry_gains import describing_table
            self.gain_tables = self.profile = profile = "custom geometry"
            self.table_gaussian = describing_table(model, geometry, "gaussian", profile=profile)
            if pdf == "gaussian":
                self.table = self.table_gaussian
            elif self.density is not None:
                self.table = describing_table(model, geometry, self.density, profile=profile)
            else:
                self.table = describing_table(model, geometry, "trapezoidal", clearance=clearance, profile=profile)
        self.track = _track_input(track_class)
        self.scheme, self.sigma_low, self.tol, self.max_iterations = scheme, sigma_low, tol, max_iterations
        self.thesis_bounds = tuple(thesis_bounds)
        self.f_hz, self.grid = {"thesis": thesis_grid, "dense": default_grid}[grid]() if isinstance(grid, str) \
            else (np.asarray(grid, float), "custom")
        self.z_names = model.nonlinearity_inputs
        self.coordinate_names, self.gain_names = model.coordinates, model.gain_names
        self.coordinate_roles = model.coordinate_roles
        self.n = len(model.coordinates)
        self.m = len(model.manifest["inputs"]) // 2
        self.omega = 2 * np.pi * self.f_hz
        Zx, Zu = model.z_maps()(self.p)
        self.Zx, self.Zu = Zx.full(), Zu.full()
        self._eqlin = model.eqlin_stacked()
        self._form = model.eqlin_gain_form()
        self._shared = {}                           # speed-independent caches shared with with_speed copies
        self._gain_plan = self._plan()
        self._set_speed(float(speed_mph))

    def _set_speed(self, speed_mph: float):
        """The speed-dependent parts: V, delays, input PSD, the affine gain form, the density blend."""
        if not np.isfinite(speed_mph) or speed_mph <= 0:
            raise ValueError(f"speed_mph must be a positive speed, got {speed_mph}")
        self.speed_mph, self.V = speed_mph, speed_mph * MPH
        self.tau = self._delays(self.V)
        self.S = self.track.temporal_psd(self.omega, self.V)                         # per rad/s
        self.blend = float(speed_blend_weight(speed_mph, *self.blend_speeds_mph)) \
            if self.pdf == "trapezoidal_gaussian" else None
        for key in ("_gc", "_w2M", "_last_response", "_dmats", "_dstack"):
            self.__dict__.pop(key, None)
        if self._form is not None:       # affine in the gains: [M C K B0 B1] = base + J gains, made once per speed
            st = self._affine_structure()
            vals = self._affine_values(self.V)
            nb = len(st["base_rows"])
            b = np.zeros(st["size"])
            b[st["base_rows"]] = vals[:nb]
            Jd = np.zeros((st["size"], st["n_gains"]))
            Jd[st["j_rows"], st["j_cols"]] = vals[nb:]
            self._affine = (b, Jd, st["shape"])
            self._affine_jvals = vals[nb:]
            self.mass_is_constant = st["mass_is_constant"]
        else:
            self._affine = None

    def _affine_values(self, V):
        """The nonzeros of the affine form (base, then J) at speed V.  The equations are c0 + c1 V + c2 / V in the
        speed (creep damping over V, spin and gyroscopic terms times V), which three evaluations of the form fix;
        checked at a fourth speed, else the form is called at every speed."""
        shared = self._shared                       # one dict for the case and its with_speed copies
        coef = shared.get("affine_speed")
        if coef is None and "affine_first_speed" not in shared:
            shared["affine_first_speed"] = V        # a single speed: call the form (the fit pays from the second)
            base, J = self._form(self.p, V)
            return np.concatenate([np.array(base.nonzeros()), np.array(J.nonzeros())])
        if coef is None:
            def at(v):
                base, J = self._form(self.p, v)
                return np.concatenate([np.array(base.nonzeros()), np.array(J.nonzeros())])
            vs = np.array([300.0, 900.0, 2000.0])
            A = np.column_stack([np.ones(3), vs, 1.0 / vs])
            coef = np.linalg.solve(A, np.array([at(v) for v in vs]))
            v4 = 1300.0
            check = at(v4)
            if not np.allclose(coef[0] + coef[1] * v4 + coef[2] / v4, check, rtol=1e-9,
                               atol=1e-12 * max(np.abs(check).max(), 1.0)):
                coef = False
            shared["affine_speed"] = coef
        if coef is False:
            base, J = self._form(self.p, V)
            return np.concatenate([np.array(base.nonzeros()), np.array(J.nonzeros())])
        return coef[0] + coef[1] * V + coef[2] / V

    def _affine_structure(self):
        """Index arrays of the affine form's sparsity (the same at every speed), made once."""
        st = self.__dict__.get("_affine_st")
        if st is None:
            base, J = self._form(self.p, 1000.0)
            rows, cols = self._eqlin.size_out(0)
            sp = J.sparsity()
            j_rows = np.array(sp.row(), dtype=int)
            colind = np.array(sp.colind(), dtype=int)
            j_cols = np.repeat(np.arange(J.shape[1]), np.diff(colind))
            st = self._affine_st = {
                "size": rows * cols, "shape": (cols, rows), "base_rows": np.array(base.sparsity().row(), dtype=int),
                "j_rows": j_rows, "j_cols": j_cols, "n_gains": J.shape[1],
                # M is the first n columns of [M C K B0 B1]: constant when no gain enters it
                "mass_is_constant": not np.any(j_rows < rows * self.n)}
        return st

    def _delays(self, V):
        """The axle delays tau_i = (x_1 - x_i)/V: the generated ``delays`` once, then scaled with 1/V (checked at a
        second speed; a model whose delays are not inversely proportional to the speed is called every time)."""
        spacing = self.__dict__.get("_delay_spacing")
        if spacing is None:
            tau1 = np.array(self.model.delays(self.p, V)).ravel()
            tau2 = np.array(self.model.delays(self.p, 2.0 * V)).ravel()
            proportional = np.allclose(tau2 * 2.0, tau1, rtol=1e-12, atol=0.0)
            spacing = self._delay_spacing = (tau1 * V if proportional else False)
            return tau1
        if spacing is False:
            return np.array(self.model.delays(self.p, V)).ravel()
        return spacing / V

    def with_speed(self, speed_mph: float) -> "StatisticalLinearization":
        """The same case at another speed (shares the model, tables and gain plan; only the speed's parts are new)."""
        other = copy.copy(self)
        other._set_speed(float(speed_mph))
        return other

    def _clearance(self):
        from .geometry_gains import axle_clearance
        return axle_clearance(self.model)

    # --- gains ------------------------------------------------------------------------------------------------
    def _plan(self):
        """Index arrays that turn the rms vector into the gain vector in one vectorised pass."""
        elements = self.model.manifest["nonlinear_elements"]
        gi = {g: k for k, g in enumerate(self.model.gain_names)}
        P = self._pmap
        plan = {"geo_z": [], "geo_gain": [], "dead": [], "hard": [], "coul": []}
        owner = np.full(len(gi), -1)
        for iz, zname in enumerate(self.z_names):
            info = elements[zname]
            kind, pr = info["kind"], info.get("parameters", {})
            if kind == "wheel_rail_geometry":
                plan["geo_z"].append(iz)
                plan["geo_gain"].append([gi[g] for g in info["gains"]])
                owner[[gi[g] for g in info["gains"]]] = iz
            elif kind == "deadband_spring":
                plan["dead"].append((iz, gi[info["gain"]], P[pr["stiffness"]], P[pr["clearance"]]))
            elif kind == "hardening_spring":
                plan["hard"].append((iz, gi[info["gain"]], P[pr["stiffness"]], P[pr["stiffness_outside"]],
                                     P[pr["linear_range"]]))
            elif kind == "coulomb":
                plan["coul"].append((iz, gi[info["gain"]], P[pr["breakout"]]))
            else:
                raise ValueError(f"no describing function for a {kind} element ({info.get('element')})")
            if "gain" in info:
                owner[gi[info["gain"]]] = iz
        if np.any(owner < 0):
            missing = [g for g, k in gi.items() if owner[k] < 0]
            raise ValueError(f"model {self.model.name}: gains without a nonlinearity input: {', '.join(missing)}")
        self.gain_owner = owner
        order = [_TABLE_INDEX[g.rsplit("_", 1)[0]] for g in elements[self.z_names[plan["geo_z"][0]]]["gains"]] \
            if len(plan["geo_z"]) else []
        plan["geo_cols"] = order
        for key in ("dead", "hard", "coul"):
            width = {"dead": 4, "hard": 5, "coul": 3}[key]
            plan[key] = np.array(plan[key], dtype=float).reshape(len(plan[key]), width)
            plan[key + "_z"] = plan[key][:, 0].astype(int)
            plan[key + "_g"] = plan[key][:, 1].astype(int)
        plan["geo_gain"] = np.array(plan["geo_gain"], dtype=int)
        plan["geo_z"] = np.array(plan["geo_z"], dtype=int)
        return plan

    def gains(self, sigma: np.ndarray) -> np.ndarray:
        """The gain vector at rms values ``sigma`` of the nonlinearity inputs (model order).

        ``gaussian``: Tables D.1/D.3 and (4.53), (4.55), (4.58).  ``trapezoidal``: Tables D.2/D.4, the dead band by
        (5.6) (corrected) with the clearance as fixed parameter, the hardening spring by quadrature with its linear
        range as fixed parameter; the Coulomb centreplate keeps the Gaussian form (its input, a rate, has no
        clearance to fix the trapezoid).  ``trapezoidal_gaussian`` (Section 5.3.2): the wheel/rail tables and the
        hardening spring blended from Gaussian to trapezoidal by speed (:func:`speed_blend_weight` over
        ``blend_speeds_mph``); the dead band trapezoidal at every speed (Section 3.4: the lateral primary strokes are
        far from Gaussian already at low speed, flat within the clearance); the Coulomb centreplate Gaussian (its
        input is close to Gaussian, Section 3.4).  A registered density: every scalar element by quadrature of
        (4.17) with that density (the Coulomb gain held below ``sigma_low``), the wheel/rail gains from the geometry.
        """
        sigma = np.asarray(sigma, dtype=float)
        pl = self._gain_plan
        g = np.zeros(len(self.gain_owner))
        pdf = self.pdf
        if len(pl["geo_z"]):
            s_ex = sigma[pl["geo_z"]]
            if pdf == "trapezoidal_gaussian":
                w = self.blend
                table = self.table(s_ex) if w == 1.0 else self.table_gaussian(s_ex) if w == 0.0 else \
                    (1 - w) * self.table_gaussian(s_ex) + w * self.table(s_ex)
            else:
                table = self.table(s_ex)                                  # (n_wheelsets, 5), errors outside
            g[pl["geo_gain"]] = table[:, pl["geo_cols"]]
        d, h, c = pl["dead"], pl["hard"], pl["coul"]
        if self.density is not None:
            for rows, kind in ((d, "dead"), (h, "hard"), (c, "coul")):
                for row in rows:
                    g[int(row[1])] = _quadrature_gain(kind, tuple(row[2:]), self.density, float(sigma[int(row[0])]),
                                                      self.sigma_low)
            return g
        if len(d):
            s_d = sigma[pl["dead_z"]]
            g[pl["dead_g"]] = deadband_gain(d[:, 2], d[:, 3], s_d) if pdf == "gaussian" else \
                trapezoidal_deadband_gain(d[:, 2], d[:, 3], s_d)
        if len(h):
            s_h = sigma[pl["hard_z"]]
            kg = hardening_gain(h[:, 2], h[:, 3], h[:, 4], s_h)
            w = 1.0 if pdf == "trapezoidal" else (self.blend or 0.0)
            if w > 0.0:
                kg = kg + w * (self._trapezoidal_hardening(s_h) - kg)
            g[pl["hard_g"]] = kg
        if len(c):
            g[pl["coul_g"]] = coulomb_gain(c[:, 2], sigma[pl["coul_z"]], self.sigma_low)
        return g

    def _trapezoidal_hardening(self, sigma):
        """Hardening-spring gains with the trapezoidal density (fixed parameter: the linear range), interpolated
        linearly in log sigma in tables of quadratures (4.17) made once per spring
        (:func:`railgen.solvers.sl.describing.trapezoidal_hardening_table`)."""
        tabs = self._shared.get("hard_tabs")
        if tabs is None:
            rows = [trapezoidal_hardening_table(float(k1), float(k2), float(d))
                    for k1, k2, d in self._gain_plan["hard"][:, 2:]]
            tabs = self._shared["hard_tabs"] = (np.array([r[0][0] for r in rows]),
                                                np.array([r[0][1] - r[0][0] for r in rows]), np.array([r[1] for r in rows]))
        lg0, dlg, vals = tabs
        t = (np.log(sigma) - lg0) / dlg
        if np.any(~(t >= 0)) or np.any(t > vals.shape[1] - 1):
            bad = int(np.flatnonzero(~((t >= 0) & (t <= vals.shape[1] - 1)))[0])
            lo, hi = np.exp(lg0[bad]), np.exp(lg0[bad] + dlg[bad] * (vals.shape[1] - 1))
            raise OutOfTableError(f"yaw stroke rms {sigma[bad]:.3g} rad outside the trapezoidal gain table of the "
                                  f"hardening spring ({lo:.3g} to {hi:.3g})", sigma[bad], lo, hi)
        i = np.minimum(t.astype(int), vals.shape[1] - 2)
        f = t - i
        r = np.arange(len(t))
        return vals[r, i] * (1.0 - f) + vals[r, i + 1] * f

    # --- the vehicle's side of the condition -------------------------------------------------------------------
    def matrices(self, gains):
        """(M, C, K, B0, B1) of the generated model's ``eqlin`` at these gains."""
        if self._affine is not None:
            base, J, shape = self._affine
            big = (base + J @ gains).reshape(shape).T             # CasADi's vec is column-major
        else:
            big = self._eqlin(gains, self.p, self.V).full()
        return self._split(big)

    def _split(self, big):
        n, m = self.n, self.m
        return [big[..., :n], big[..., n:2 * n], big[..., 2 * n:3 * n], big[..., 3 * n:3 * n + m],
                big[..., 3 * n + m:]]

    def matrix_derivatives(self, gains):
        """d(M, C, K, B0, B1)/d gain_j from the affine form (exact, made once per speed); differences otherwise."""
        if self._affine is None:
            return super().matrix_derivatives(gains)
        dm = self.__dict__.get("_dmats")
        if dm is None:
            _, J, (cols, rows) = self._affine
            dense = J.T.reshape(J.shape[1], cols, rows).transpose(0, 2, 1)               # (n_gains, rows, cols)
            dm = self._dmats = self._split(dense)
        return dm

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
        out = {"model": self.model.name, "gains": self.gain_tables, "profile": self.gain_tables, "pdf": self.pdf, "speed_mph": self.speed_mph,
               "track_class": self.track.number, "track": self.track.label, "grid": self.grid, "band_hz": [float(self.f_hz[0]),
                                                                                float(self.f_hz[-1])],
               "scheme": self.scheme, "sigma_low": self.sigma_low}
        if self.pdf == "trapezoidal_gaussian":
            out |= {"blend_speeds_mph": list(self.blend_speeds_mph), "trapezoidal_share": self.blend}
        return out

    def state_maps(self):
        maps = self._shared.get("state_maps")
        if maps is None:
            from ..roles import coordinate_maps
            maps = self._shared["state_maps"] = coordinate_maps(self.model)
        return maps

    def acceleration_outputs(self) -> list:
        """(coordinate index, label) of the trucks' (``truck_<t>``) and the carbody's (``carbody``) lateral
        coordinates, found by their roles."""
        out = []
        for k, r in enumerate(self.coordinate_roles):
            if r.dof == "lateral" and r.body == "truck":
                out.append((k, f"truck_{r.index}"))
            elif r.dof == "lateral" and r.body == "carbody":
                out.append((k, "carbody"))
        return out

    def input_variance_outside_band(self) -> float:
        total = self.track.variance(1e-9, 1e9, self.V)
        band = self.track.variance(self.omega[0], self.omega[-1], self.V)
        return float(1 - band / total)


@lru_cache(maxsize=256)
def _quadrature_table(kind: str, params: tuple, density: Density, sigma_low: float):
    """Gains of a scalar element under a registered density on a log grid of sigma (4.17), made once per element."""
    if kind == "dead":
        k, d = params
        f, kinks, scale = (lambda x: deadband_force(x, k, d)), [d], d
    elif kind == "hard":
        k1, k2, d = params
        f, kinks, scale = (lambda x: hardening_force(x, k1, k2, d)), [d], d
    else:
        (t0,) = params
        f, kinks, scale = (lambda x: t0 * np.sign(x)), [], sigma_low
    grid = np.logspace(np.log10(scale) - 3, np.log10(scale) + 3, 241)
    vals = [describing_gain(f, s_, density, kinks=kinks) for s_ in grid]
    return np.log(grid), np.array(vals)


def _quadrature_gain(kind, params, density, sigma, sigma_low):
    if kind == "coul":
        sigma = max(sigma, sigma_low)                 # lock-up: the gain held below sigma_low (Section 4.4)
    lg, vals = _quadrature_table(kind, params, density, sigma_low)
    ls = np.log(sigma)
    if not lg[0] <= ls <= lg[-1]:
        raise OutOfTableError(f"rms {sigma:.3g} outside the {density.name} gain table of a {kind} element "
                              f"({np.exp(lg[0]):.3g} to {np.exp(lg[-1]):.3g})", sigma, np.exp(lg[0]), np.exp(lg[-1]))
    return float(np.interp(ls, lg, vals))

