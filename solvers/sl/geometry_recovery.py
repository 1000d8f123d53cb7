"""Wheel/rail geometry recovered from the describing-function tables of Appendix D (an inverse problem).

The thesis gives its two wheel/rail geometries (Heumann and new AAR wheel on new AAR rail, 56.5 in gauge) only
through the five equivalent gains of (4.42)-(4.46) against the rms excursion sigma, for the Gaussian density
(Tables D.1, D.3; (4.47)-(4.51)) and the trapezoidal density (Tables D.2, D.4; Section 5.3.1.1).  Each gain is a
linear functional of one odd function F of the excursion (4.17),

    K(sigma) = integral x F(x) p_sigma(x) dx / integral x^2 p_sigma(x) dx,

with F = (r_L - r_R)/2 for lambda and F = a phi, a Delta_L, a Delta_1, a Delta_2 for k_phi, k_g, k_Delta1, k_Delta2.
:func:`gain_kernels` writes K as a matrix on the values of F on the positive half of the model's excursion grid,
with the quadrature of :func:`railgen.solvers.sl.geometry_gains.describing_table` (the two agree to rounding).

The recovery (:func:`recover_geometry`) has two stages.

1. **Linear stage**, one odd function at a time (:func:`recover_odd_function`): F is piecewise linear on the grid
   (unknowns: its slopes on the 100 intervals of (0, 1] in; F(0) = 0), both tables of the profile fitted together by
   least squares on the *relative* residuals with a Tikhonov penalty on the second differences of F.  The
   rolling-radius difference and the roll angle are monotone (F' >= 0, by NNLS).  The contact-angle functions are
   left unconstrained: the tables contradict monotonicity (the recovered a Delta_L peaks near 0.4-0.5 in and falls
   beyond, Delta_1 ~ sin(2 delta)/4 falls past 45 degrees, the new AAR Gaussian gains fall from sigma = 0.02 to 0.09
   in).  For Delta_L, Delta_1, Delta_2 this stage is a diagnostic (what each column alone asks for).
2. **Consistent geometry**: phi = F_phi / a; r_L = r0 + F_lambda, r_R = r0 - F_lambda (the tables do not determine
   the even part of the radii, it enters only through Delta_N; it is set to the nominal r0 as the thesis level
   A.8.12 does); the centred contact angle delta_0 from k_Delta2 / k_Delta1 -> Delta_N(0) (A.8.9, A.8.10,
   :func:`centred_contact_angle`); then delta_L(y) on the whole grid (delta_R(y) = delta_L(-y)) fitted to the six
   contact-angle columns (k_g, k_Delta1, k_Delta2 of both tables) through the exact definitions (A.6.9, A.8.8-A.8.10,
   :func:`contact_functions`) by bounded Levenberg-Marquardt with a Tikhonov penalty on the second differences of
   delta_L, continued from the largest weight down.

Every regularization weight is chosen by one rule, **leave-one-density-out cross-validation**: the Gaussian and
trapezoidal tables are two views of one geometry, so the weight is the one (on a fixed logarithmic grid) whose fit to
one table best predicts the other (least rms relative error over both predictions).  The rounding of the tables
(5 significant digits) is no usable noise level: each table alone is fitted to ~1e-5 by an oscillating F, while the two
tables disagree with each other by several percent.

The trapezoidal density's fixed parameter is the axle clearance (primary lateral dead band, 0.18756 in): Section 5.3,
"the fixed value of the trapezoidal density function, a, was chosen to be equal to the axle clearance", (5.3)-(5.4),
as :mod:`railgen.solvers.sl.statlin` uses it.  With it each trapezoidal table alone is reproduced to ~1e-3 by a monotone
radius difference (Heumann) or roll angle (new AAR), and the kinks of Tables D.2/D.4 sit at a/sqrt(6) and a/sqrt(3).

Cells of the tables repaired by hand from the scan (the note column of ``appendix_d_gain_tables.csv``) are left out of
the fit, and so is the sigma = 0 row (a copy of the sigma = 0.01 row; the gain at sigma = 0 is F'(0), which the
forward map cannot evaluate).

``python -m railgen.cli.recovery`` (:func:`recovered_files`) regenerates the shipped ``railgen/data/geometry_<profile>.csv``
deterministically (``--check`` compares instead of writing).
"""
from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np
from scipy import linalg, optimize

from railgen.contract import GEOMETRY_COLUMNS

from .geometry_gains import axle_clearance, describing_table, excursion_density, geometry_function_values
from .wheel_rail_gains import GAIN_COLUMNS, PROFILES, geometry_gains

__all__ = ["RecoveredGeometry", "OddFunctionFit", "gain_kernels", "contact_functions", "centred_contact_angle",
           "recover_odd_function", "recover_geometry", "fit_contact_angle", "select_alpha", "excluded_cells",
           "appendix_d_data", "geometry_csv", "geometry_path", "load_geometry", "DEFAULT_ALPHAS", "CONTACT_ALPHAS",
           "GEOMETRY_COLUMNS", "PDFS", "recovered_files", "data_dir"]

#: columns of a geometry table (the model's ``geometry`` input)
#: the weights the cross-validation tries in stage 1 (dimensionless, see :func:`recover_odd_function`)
DEFAULT_ALPHAS = tuple(float(v) for v in np.logspace(-8, 0, 33))
#: the weights tried for the contact-angle fit (stage 2, on second differences of delta_L in rad)
CONTACT_ALPHAS = tuple(float(v) for v in np.logspace(-4, 2, 25))
PDFS = ("gaussian", "trapezoidal")
_MONOTONE = {"lambda": True, "k_phi": True, "k_g": False, "k_delta1": False, "k_delta2": False}
_CONTACT = ("k_g", "k_delta1", "k_delta2")
_COMMAND = "python -m railgen.cli.recovery"
_NAMES = {"heumann": ("Heumann wheel on new AAR rail", "D.1/D.2"),
          "new_aar": ("new AAR wheel on new AAR rail", "D.3/D.4")}


# --- the linear forward map -------------------------------------------------------------------------------------
def gain_kernels(model, pdf: str, sigmas, clearance: float | None = None) -> np.ndarray:
    """The describing gains as a matrix on the values of an odd function on the positive half of the model grid.

    For an odd F sampled on the model's excursion grid, ``gain_kernels(...) @ F[x > 0]`` is what
    :func:`railgen.solvers.sl.geometry_gains.describing_table` computes for it, (4.17), (4.47)-(4.51): the
    trapezoidal rule on the grid for numerator and denominator, the denominator over the table's range.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    pdf : {"gaussian", "trapezoidal"}
    sigmas : array_like
        Positive rms excursions [in].
    clearance : float, optional
        Fixed parameter of the trapezoidal density (Section 5.3: the axle clearance); required for it.

    Returns
    -------
    numpy.ndarray
        Shape (len(sigmas), number of grid points with x > 0).
    """
    x = model.geometry_grid()
    dens = excursion_density(pdf, clearance)
    c = np.empty_like(x)
    c[1:-1] = (x[2:] - x[:-2]) / 2
    c[0], c[-1] = (x[1] - x[0]) / 2, (x[-1] - x[-2]) / 2
    pos = np.flatnonzero(x > 0)
    neg = len(x) - 1 - pos
    if not np.allclose(x[neg], -x[pos], atol=1e-12):
        raise ValueError("the model's excursion grid is not symmetric about 0")
    rows = []
    for s in np.asarray(sigmas, dtype=float):
        if not s > 0:
            raise ValueError(f"sigma must be positive, got {s}")
        w = dens.pdf(x, s)
        row = c * x * w / np.sum(c * x * x * w)
        rows.append(row[pos] - row[neg])          # F(-x) = -F(x)
    return np.array(rows)


def contact_functions(r_L, r_R, delta_L, delta_R, phi, a: float, derivatives: bool = False):
    """Delta_L, Delta_1, Delta_2 of a geometry (A.6.9, A.8.8, A.8.9), optionally with their derivatives.

    Delta_L = Delta_N (tan gamma_L - tan gamma_R)/2 ((4.39) without L_A), Delta_1 = (sin delta_L cos gamma_L -
    sin delta_R cos gamma_R)/2 (A.8.8, (4.40)), Delta_2 = Delta_N Delta_1 (A.8.9, (4.41)), with gamma_L = delta_L + phi,
    gamma_R = delta_R - phi and Delta_N = 2 / (2 - (r_L tan gamma_L + r_R tan gamma_R)/a); the functions the
    generated ``geometry_functions`` evaluate (a test compares them).

    Parameters
    ----------
    r_L, r_R, delta_L, delta_R, phi : array_like
        Rolling radii [in], contact angles and roll [rad] (elementwise).
    a : float
        Half the contact-point distance [in].
    derivatives : bool

    Returns
    -------
    tuple
        (Delta_L, Delta_1, Delta_2); with ``derivatives`` ((Delta_L, Delta_1, Delta_2), d/d delta_L of the three,
        d/d delta_R of the three).
    """
    gl, gr = delta_L + phi, delta_R - phi
    tl, tr = np.tan(gl), np.tan(gr)
    dn = 2.0 / (2.0 - (r_L * tl + r_R * tr) / a)
    DL = dn * (tl - tr) / 2
    D1 = (np.sin(delta_L) * np.cos(gl) - np.sin(delta_R) * np.cos(gr)) / 2
    D2 = dn * D1
    if not derivatives:
        return DL, D1, D2
    sl, sr = 1.0 / np.cos(gl) ** 2, 1.0 / np.cos(gr) ** 2
    dn_l, dn_r = dn * dn / 2 * r_L * sl / a, dn * dn / 2 * r_R * sr / a
    d1_l, d1_r = np.cos(2 * delta_L + phi) / 2, -np.cos(2 * delta_R - phi) / 2
    left = (dn_l * (tl - tr) / 2 + dn * sl / 2, d1_l, dn_l * D1 + dn * d1_l)
    right = (dn_r * (tl - tr) / 2 - dn * sr / 2, d1_r, dn_r * D1 + dn * d1_r)
    return (DL, D1, D2), left, right


def _odd_functions(model, table) -> dict:
    """The five F of a geometry table on the positive half grid, by the generated ``geometry_functions``."""
    x = model.geometry_grid()
    a = model.parameter_of("half_gauge")
    v = geometry_function_values(model, table)
    pos = x > 0
    return {"lambda": v["half_radius_difference"][pos], "k_phi": a * v["phi"][pos], "k_g": a * v["Delta_L"][pos],
            "k_delta1": a * v["Delta_1"][pos], "k_delta2": a * v["Delta_2"][pos]}


# --- the data -----------------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def _notes() -> dict:
    text = resources.files("railgen").joinpath("data/appendix_d_gain_tables.csv").read_text()
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    return {(r["profile"], r["pdf"], round(float(r["sigma_in"]), 6)): r["note"] for r in rows}


def excluded_cells(profile: str) -> dict:
    """The cells of a profile's Appendix D tables repaired by hand from the scan (read from the note column).

    Parameters
    ----------
    profile : {"heumann", "new_aar"}

    Returns
    -------
    dict
        ``{(pdf, sigma): (column, ...)}`` for every row whose note names columns (``"k_phi: ..."``).
    """
    pattern = re.compile(r"\b(" + "|".join(GAIN_COLUMNS) + r")\s*:")
    out = {}
    for (pr, pdf, s), note in _notes().items():
        if pr == profile and note:
            named = set(pattern.findall(note))
            cols = tuple(c for c in GAIN_COLUMNS if c in named)
            if cols:
                out[(pdf, s)] = cols
    return out


def appendix_d_data(profile: str) -> dict:
    """A profile's tables as the recovery uses them.

    The sigma = 0 row is dropped and the repaired cells (:func:`excluded_cells`) are marked ``use = False``.

    Parameters
    ----------
    profile : {"heumann", "new_aar"}

    Returns
    -------
    dict
        ``{pdf: (sigmas, gains (n, 5) in the order of GAIN_COLUMNS, use (n, 5) bool)}``.
    """
    ex = excluded_cells(profile)
    out = {}
    for pdf in PDFS:
        t = geometry_gains(profile, pdf)
        keep = t.sigma > 0
        sig, gains = t.sigma[keep], t.gains[keep]
        use = np.ones_like(gains, dtype=bool)
        for i, s in enumerate(sig):
            for c in ex.get((pdf, round(float(s), 6)), ()):
                use[i, GAIN_COLUMNS.index(c)] = False
        out[pdf] = (sig, gains, use)
    return out


# --- the choice of weight -----------------------------------------------------------------------------------------
def select_alpha(held_errors) -> tuple[int, float]:
    """The candidate weight with the least cross-validation error.

    Parameters
    ----------
    held_errors : sequence of numpy.ndarray
        ``held_errors[i]``: the held-out relative errors (all densities' predictions) of the i-th candidate; the one
        with the least mean squared error wins (the first on ties).

    Returns
    -------
    (int, float)
        The chosen index and its rms held-out error.
    """
    mse = np.array([np.mean(np.square(e)) for e in held_errors])
    best = int(np.argmin(mse))
    return best, float(np.sqrt(mse[best]))


# --- stage 1: one odd function ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class OddFunctionFit:
    """One odd function recovered from its gains (stage 1).

    Attributes
    ----------
    column : str
        The gain column (``lambda``, ``k_phi``, ...).
    y : numpy.ndarray
        The positive half of the excursion grid [in].
    values : numpy.ndarray
        F at ``y`` (F = (r_L - r_R)/2 for lambda; a phi, a Delta_L, a Delta_1, a Delta_2 for the others).
    alpha : float
        The regularization weight the cross-validation chose.
    cv_error : float
        Its leave-one-density-out prediction error (rms relative, both held-out tables).
    monotone : bool
        Whether F' >= 0 was imposed.
    errors : dict
        ``{pdf: [max, rms]}``: relative errors of the fit at ``alpha`` against the rows used.
    """

    column: str
    y: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)
    alpha: float
    cv_error: float
    monotone: bool
    errors: dict = field(default_factory=dict)


def _solve_slopes(A, d, alpha, scale, monotone):
    """min mean((A g - d)/d)^2 + alpha^2 |D g / scale|^2, with g >= 0 if ``monotone``."""
    m, n = A.shape
    w = 1.0 / (np.abs(d) * np.sqrt(m))
    D = np.diff(np.eye(n), axis=0)
    M = np.vstack([A * w[:, None], alpha / scale * D])
    rhs = np.concatenate([d * w, np.zeros(n - 1)])
    if monotone:
        return optimize.nnls(M, rhs, maxiter=50 * n)[0]
    return linalg.lstsq(M, rhs, lapack_driver="gelsy", check_finite=False)[0]


def recover_odd_function(kernels: dict, data: dict, dx: float, monotone: bool = False, alphas=DEFAULT_ALPHAS,
                         column: str = "custom", y=None) -> OddFunctionFit:
    """Recover one odd function from its gains under two (or more) densities (stage 1).

    F is piecewise linear on a uniform half grid of spacing ``dx`` (F(0) = 0; the unknowns are its slopes g on the
    intervals) and minimizes, over all densities' rows together,

        mean_i ((K F)_i / d_i - 1)^2 + alpha^2 |D g / s|^2,

    D the first differences of g (the second differences of F over dx), s the median |d| (alpha dimensionless);
    with ``monotone`` under g >= 0 (NNLS).  alpha is chosen on ``alphas`` by leave-one-density-out cross-validation:
    fit on all densities but one, predict the one left out; the least rms relative prediction error over all
    held-out rows wins (:func:`select_alpha`).

    Parameters
    ----------
    kernels : dict
        Density name -> kernel matrix on the half grid (:func:`gain_kernels`) for the rows of ``data``.
    data : dict
        Density name -> gains (the same rows).
    dx : float
        Grid spacing [in].
    monotone : bool
    alphas : sequence of float
    column, y :
        Label and half grid, kept in the result.

    Returns
    -------
    OddFunctionFit
    """
    names = list(kernels)
    if len(names) < 2:
        raise ValueError("leave-one-density-out cross-validation needs the gains under two densities at least")
    n = next(iter(kernels.values())).shape[1]
    T = np.tril(np.ones((n, n))) * dx
    scale = float(np.median(np.abs(np.concatenate([data[k] for k in names]))))
    held_errors = []
    for alpha in alphas:
        errs = []
        for held in names:
            fit = [k for k in names if k != held]
            g = _solve_slopes(np.vstack([kernels[k] @ T for k in fit]), np.concatenate([data[k] for k in fit]),
                              alpha, scale, monotone)
            errs.append((kernels[held] @ T @ g) / data[held] - 1)
        held_errors.append(np.concatenate(errs))
    best, cv = select_alpha(held_errors)
    g = _solve_slopes(np.vstack([kernels[k] @ T for k in names]), np.concatenate([data[k] for k in names]),
                      alphas[best], scale, monotone)
    F = T @ g
    errors = {}
    for k in names:
        e = kernels[k] @ F / data[k] - 1
        errors[k] = [float(np.abs(e).max()), float(np.sqrt(np.mean(e ** 2)))]
    y = np.arange(1, n + 1) * dx if y is None else np.asarray(y, float)
    return OddFunctionFit(column, y, F, float(alphas[best]), cv, monotone, errors)


# --- stage 2: the contact angle -------------------------------------------------------------------------------------
def _projected_lm(fun, normal, x0, lo, hi, max_iter=100, tol=1e-10):
    """Levenberg-Marquardt within bounds by an active set (deterministic).

    ``fun(x)`` gives the residuals r, ``normal(x, r)`` the gradient J^T r and the Gauss-Newton matrix J^T J.
    Variables at a bound whose gradient points outward, and fixed ones (lo == hi), are held; the step of the others is
    clipped to the bounds.  Stops when an iteration lowers the cost by less than ``tol`` (relative)."""
    x = np.clip(np.asarray(x0, dtype=float), lo, hi)
    r = fun(x)
    cost = float(r @ r)
    mu = 1e-3
    for _ in range(max_iter):
        g, H = normal(x, r)
        held = (lo == hi) | ((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0))
        free = np.flatnonzero(~held)
        Hf = H[np.ix_(free, free)]
        scale = np.diag(np.maximum(np.diag(Hf), 1e-12))
        while True:
            step = np.zeros_like(x)
            step[free] = np.linalg.solve(Hf + mu * scale, -g[free])
            x_new = np.clip(x + step, lo, hi)
            r_new = fun(x_new)
            c_new = float(r_new @ r_new)
            if c_new < cost:
                mu = max(mu / 3, 1e-12)
                break
            mu *= 4
            if mu > 1e12:
                return x
        done = cost - c_new <= tol * cost
        x, r, cost = x_new, r_new, c_new
        if done:
            break
    return x


class _ContactFit:
    """Regularized least squares for delta_L on the whole grid against the contact-angle columns (stage 2).

    Residuals: per used table cell (K a Delta)_i / d_i - 1 over sqrt(number of cells), then alpha D2 delta_L.  The
    Jacobian has the structure K diag(dDelta/d delta_L(y)) + K diag(dDelta/d delta_R(y)), so J^T J is assembled from
    the constant K^T K of each column (:meth:`normal`), not from J."""

    def __init__(self, x, a, r_L, phi, kernels, data, use, delta0):
        self.x, self.a, self.delta0 = x, a, delta0
        self.pos = np.flatnonzero(x > 0)
        self.mir = len(x) - 1 - self.pos                  # the index of -y
        self.r_L, self.phi = r_L, phi
        self.kernels, self.data, self.use = kernels, data, use
        self.D2 = np.diff(np.eye(len(x)), 2, axis=0)
        self.DtD = self.D2.T @ self.D2
        self._blocks_cache = {}

    def bounds(self):
        """delta_L in [-0.3, 1.2] rad where the left wheel runs toward its flange (y >= 0; 69 degrees keeps
        r_L tan gamma_L below the pole of Delta_N at ~2a), in [-0.3, 0.5] rad on its field side (y < 0);
        delta_L(0) held at the centred contact angle."""
        lo = np.full(len(self.x), -0.3)
        hi = np.where(self.x >= 0, 1.2, 0.5)
        c = int(np.argmin(np.abs(self.x)))
        lo[c] = hi[c] = self.delta0
        return lo, hi

    def _functions(self, dL):
        p, m = self.pos, self.mir
        return contact_functions(self.r_L[p], self.r_L[m], dL[p], dL[m], self.phi[p], self.a, derivatives=True)

    def _blocks(self, pdfs):
        """Per (density, column): the weighted kernel W = a K_used / (d sqrt(m)), 1/sqrt(m) and W^T W."""
        key = tuple(pdfs)
        if key not in self._blocks_cache:
            m = sum(int(self.use[p].sum()) for p in pdfs)
            out = []
            for pdf in pdfs:
                for k in range(len(_CONTACT)):
                    u = self.use[pdf][:, k]
                    W = self.kernels[pdf][u] * self.a / (self.data[pdf][u, k][:, None] * np.sqrt(m))
                    out.append((k, W, 1.0 / np.sqrt(m), W.T @ W))
            self._blocks_cache[key] = out
        return self._blocks_cache[key]

    def residuals(self, dL, pdfs, alpha):
        f, _, _ = self._functions(dL)
        out = [W @ f[k] - s for k, W, s, _ in self._blocks(pdfs)]
        out.append(alpha * (self.D2 @ dL))
        return np.concatenate(out)

    def jacobian(self, dL, pdfs, alpha):
        """The full Jacobian of :meth:`residuals` (for checks; the fit uses :meth:`normal`)."""
        _, left, right = self._functions(dL)
        rows = []
        for k, W, _, _ in self._blocks(pdfs):
            J = np.zeros((W.shape[0], len(dL)))
            J[:, self.pos] += W * left[k]
            J[:, self.mir] += W * right[k]
            rows.append(J)
        rows.append(alpha * self.D2)
        return np.vstack(rows)

    def normal(self, dL, r, pdfs, alpha):
        """J^T r and J^T J of :meth:`residuals` at ``dL`` (r its residuals there)."""
        _, left, right = self._functions(dL)
        p, m = self.pos, self.mir
        H = alpha * alpha * self.DtD
        g = alpha * (self.D2.T @ r[len(r) - self.D2.shape[0]:])
        pp, pm, mp, mm = np.ix_(p, p), np.ix_(p, m), np.ix_(m, p), np.ix_(m, m)
        i = 0
        for k, W, _, G in self._blocks(pdfs):
            rb = r[i:i + W.shape[0]]
            i += W.shape[0]
            c = W.T @ rb
            lk, rk = left[k], right[k]
            g[p] += lk * c
            g[m] += rk * c
            H[pp] += lk[:, None] * G * lk[None, :]
            H[pm] += lk[:, None] * G * rk[None, :]
            H[mp] += rk[:, None] * G * lk[None, :]
            H[mm] += rk[:, None] * G * rk[None, :]
        return g, H

    def solve(self, start, pdfs, alpha):
        lo, hi = self.bounds()
        return _projected_lm(lambda v: self.residuals(v, pdfs, alpha), lambda v, r: self.normal(v, r, pdfs, alpha),
                             start, lo, hi)

    def predict(self, dL, pdf):
        f, _, _ = self._functions(dL)
        return np.column_stack([self.kernels[pdf] @ (self.a * f[k]) for k in range(len(_CONTACT))])


def centred_contact_angle(data: dict, a: float, r0: float) -> float:
    """The contact angle of the centred wheelset from the smallest-sigma rows of the tables [rad].

    Delta_2 = Delta_N Delta_1 (A.8.9) with Delta_N even, so k_Delta2 / k_Delta1 -> Delta_N(0) as sigma -> 0, and for
    the centred wheelset Delta_N(0) = 2 / (2 - 2 r0 tan(delta_0) / a) (A.8.10); hence
    tan(delta_0) = (1 - k_Delta1 / k_Delta2) a / r0, averaged over the densities.

    Parameters
    ----------
    data : dict
        ``{pdf: (sigmas, gains (n, 5), ...)}`` (:func:`appendix_d_data`); the first row is used.
    a, r0 : float
        Half the contact-point distance and the nominal rolling radius [in].

    Returns
    -------
    float
    """
    k1, k2 = GAIN_COLUMNS.index("k_delta1"), GAIN_COLUMNS.index("k_delta2")
    ratios = [data[p][1][0, k1] / data[p][1][0, k2] for p in data]
    return float(np.arctan((1 - np.mean(ratios)) * a / r0))


def fit_contact_angle(model, r_L, phi, data: dict, pdfs=PDFS, alpha: float = 0.1, clearance: float | None = None,
                      delta0: float | None = None, start=None) -> np.ndarray:
    """Stage 2 alone: delta_L on the model grid fitted to the contact-angle columns of some densities.

    The radii and the roll are given (``r_L``, ``phi`` on the model grid, r_R(y) = r_L(-y)); delta_L minimizes the
    mean squared relative error of k_g, k_Delta1, k_Delta2 of ``pdfs`` plus alpha^2 |D2 delta_L|^2, continued from the
    largest of :data:`CONTACT_ALPHAS` down to ``alpha`` (or, given ``start``, from that delta_L directly at
    ``alpha``), with delta_L(0) = ``delta0`` (default :func:`centred_contact_angle`).  :func:`recover_geometry`
    does this for both densities with a cross-validated alpha; with one density it shows what that table alone asks
    for.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    r_L, phi : array_like
        On the model's excursion grid.
    data : dict
        ``{pdf: (sigmas, gains (n, 5), use (n, 5))}`` (:func:`appendix_d_data`).
    pdfs : sequence of str
        The densities whose tables are fitted.
    alpha : float
    clearance, delta0 : float, optional
    start : array_like, optional
        A delta_L on the model grid to start from (no continuation).

    Returns
    -------
    numpy.ndarray
        delta_L on the model grid [rad].
    """
    a, r0 = model.parameter_of("half_gauge"), model.parameter_of("rolling_radius")
    clearance = _axle_clearance(model) if clearance is None else float(clearance)
    delta0 = centred_contact_angle(data, a, r0) if delta0 is None else float(delta0)
    x = model.geometry_grid()
    cols = [GAIN_COLUMNS.index(c) for c in _CONTACT]
    kern = {p: gain_kernels(model, p, data[p][0], clearance) for p in data}
    cf = _ContactFit(x, a, np.asarray(r_L, float), np.asarray(phi, float), kern,
                     {p: data[p][1][:, cols] for p in data}, {p: data[p][2][:, cols] for p in data}, delta0)
    if start is not None:
        return cf.solve(np.asarray(start, dtype=float), list(pdfs), float(alpha))
    dL = np.full_like(x, delta0)
    for al in sorted({float(v) for v in CONTACT_ALPHAS if v > alpha} | {float(alpha)}, reverse=True):
        dL = cf.solve(dL, list(pdfs), al)
    return dL


# --- the result -----------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RecoveredGeometry:
    """A wheel/rail geometry recovered from a profile's describing-function tables.

    Attributes
    ----------
    profile : str
    grid : numpy.ndarray
        The model's excursion grid [in].
    table : numpy.ndarray
        Shape (len(grid), 5): r_L, r_R [in], delta_L, delta_R, phi [rad], symmetric (r_R(y) = r_L(-y),
        delta_R(y) = delta_L(-y), phi odd), rounded as written to the CSV.
    clearance : float
        The trapezoidal density's fixed parameter [in] (the axle clearance, Section 5.3).
    r0 : float
        Nominal rolling radius [in] (the model's), the mean of r_L and r_R everywhere.
    delta0 : float
        Centred contact angle delta_L(0) [rad] (:func:`centred_contact_angle`).
    functions : dict
        Stage 1: column -> :class:`OddFunctionFit`.
    alpha_contact, cv_contact : float
        Weight of the contact-angle fit (stage 2) and its cross-validation error.
    fit : dict
        ``{pdf: {column: {"max", "rms", "worst": [[sigma, table, recovered, rel_error], ...]}}}``: relative errors of
        the gains of ``table`` (by ``describing_table``) against the tables, over the fitted cells (sigma > 0, repaired
        cells left out).
    repaired : list
        The repaired cells, [pdf, sigma, column, table, recovered, rel_error] each.
    sigma0 : dict
        ``{pdf: {column: [table, recovered]}}``: the sigma = 0 row (a copy of sigma = 0.01 in the thesis) against the
        slope of the recovered function on the first grid interval, F(dx)/dx: the gain of this table for sigma << dx,
        what a wheelset moving less than 0.01 in sees.  Not fitted; the tables do not determine it (they start at
        sigma = 0.01 in, where the densities span several grid intervals).
    """

    profile: str
    grid: np.ndarray = field(repr=False)
    table: np.ndarray = field(repr=False)
    clearance: float
    r0: float
    delta0: float
    functions: dict = field(repr=False)
    alpha_contact: float
    cv_contact: float
    fit: dict = field(repr=False)
    repaired: list = field(repr=False, default_factory=list)
    sigma0: dict = field(repr=False, default_factory=dict)

    def max_error(self) -> float:
        """Largest relative error over the fitted cells of all tables."""
        return max(v["max"] for t in self.fit.values() for v in t.values())

    def to_dict(self) -> dict:
        """JSON-ready summary (everything but the arrays)."""
        return {"profile": self.profile, "clearance": self.clearance, "r0": self.r0, "delta0": self.delta0,
                "stage1": {c: {"alpha": f.alpha, "cv_error": f.cv_error, "monotone": f.monotone,
                               "errors": f.errors} for c, f in self.functions.items()},
                "alpha_contact": self.alpha_contact, "cv_contact": self.cv_contact, "fit": self.fit,
                "max_error": self.max_error(), "repaired": self.repaired, "sigma0": self.sigma0}

    def to_csv(self) -> str:
        """The geometry as the CSV that :func:`railgen.studies.specs.geometry_from_spec` reads."""
        return geometry_csv(self)


_DIGITS = 8                   # decimals written for r [in] and the angles [rad]


def _round(table: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(table, dtype=float), _DIGITS) + 0.0          # + 0.0: no negative zeros


def _fit_report(model, table, data, clearance, profile):
    fit, repaired, sigma0 = {}, [], {}
    x = model.geometry_grid()
    F = _odd_functions(model, table)
    dx = float(x[1] - x[0])
    ex = excluded_cells(profile) if profile in PROFILES else {}
    for pdf in PDFS:
        sig, gains, use = data[pdf]
        rec = describing_table(model, table, pdf, sigmas=sig, clearance=clearance, profile=profile).gains
        rel = rec / gains - 1
        fit[pdf] = {}
        for k, c in enumerate(GAIN_COLUMNS):
            u = use[:, k]
            e = rel[u, k]
            order = np.argsort(-np.abs(e), kind="stable")[:3]
            fit[pdf][c] = {"max": float(np.abs(e).max()), "rms": float(np.sqrt(np.mean(e ** 2))),
                           "worst": [[float(sig[u][i]), float(gains[u, k][i]), float(rec[u, k][i]), float(e[i])]
                                     for i in order]}
        for (p, s), cols in sorted(ex.items()):
            if p == pdf:
                i = int(np.argmin(np.abs(sig - s)))
                for c in cols:
                    k = GAIN_COLUMNS.index(c)
                    repaired.append([pdf, float(s), c, float(gains[i, k]), float(rec[i, k]), float(rel[i, k])])
        if profile in PROFILES:
            t0 = geometry_gains(profile, pdf)
            sigma0[pdf] = {c: [float(t0.gains[0, k]), float(F[c][0] / dx)] for k, c in enumerate(GAIN_COLUMNS)}
    return fit, repaired, sigma0


def recover_geometry(model, profile: str, *, clearance: float | None = None, alphas=DEFAULT_ALPHAS,
                     contact_alphas=CONTACT_ALPHAS, data: dict | None = None) -> RecoveredGeometry:
    """Recover a profile's wheel/rail geometry from its describing-function tables (both densities).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Gives the excursion grid, a (half the contact-point distance), r0 and the axle clearance.
    profile : {"heumann", "new_aar"} or str
        An Appendix D profile, or a label when ``data`` is given.
    clearance : float, optional
        Fixed parameter of the trapezoidal density [in]; default the model's primary lateral dead band (the axle
        clearance, Section 5.3), 0.18756 in for the SDP40.
    alphas : sequence of float
        Candidate weights of stage 1 (:func:`recover_odd_function`).
    contact_alphas : sequence of float
        Candidate weights of the contact-angle fit (stage 2).
    data : dict, optional
        ``{pdf: (sigmas, gains (n, 5), use (n, 5) bool)}`` for "gaussian" and "trapezoidal" instead of the
        Appendix D tables (:func:`appendix_d_data` gives those); the fit report then compares with these.

    Returns
    -------
    RecoveredGeometry

    Notes
    -----
    The tables of one density alone are reproduced by a consistent geometry to a fraction of a percent (Heumann) or
    a few percent (new AAR); the Gaussian and trapezoidal tables of a profile, though, are not two views of one
    geometry: a geometry fitted to one predicts the other to ~4-5 % rms (Heumann) and ~40 % rms (new AAR contact-angle
    columns: at sigma = 0.03 in, where both densities lie within 0.1 in of the centre, k_g is 1.5858 in D.3 and
    1.1781 in D.4).  The joint fit splits the difference; see the shipped files' headers for what that costs.
    At sigma = 0.01 in the two tables differ by 6 % (Heumann lambda) to 12 % (Heumann contact-angle columns), more than
    a geometry smooth on the 0.01 in grid allows (both densities then see little more than the first two intervals):
    the fit meets both with structure on the scale of the grid near the centre, so the slope of the recovered
    functions on the first interval (``sigma0``) is not the sigma = 0 row.  delta_L stays within the bounds of the
    fit (:meth:`_ContactFit.bounds`); for Heumann the field-side bound -0.3 rad is reached beyond y = -0.94 in.
    """
    custom = data is not None
    if not custom and profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}; known profiles: {', '.join(PROFILES)}")
    data = appendix_d_data(profile) if data is None else data
    if set(data) != set(PDFS):
        raise ValueError(f"the recovery needs the gains under both densities ({', '.join(PDFS)})")
    a, r0 = model.parameter_of("half_gauge"), model.parameter_of("rolling_radius")
    clearance = _axle_clearance(model) if clearance is None else float(clearance)
    x = model.geometry_grid()
    dx = float(x[1] - x[0])
    if not np.allclose(np.diff(x), dx):
        raise ValueError("geometry recovery needs a uniform excursion grid")
    pos = np.flatnonzero(x > 0)
    mir = len(x) - 1 - pos
    kern = {pdf: gain_kernels(model, pdf, data[pdf][0], clearance) for pdf in PDFS}
    # stage 1: the five odd functions, one at a time
    functions = {}
    for k, c in enumerate(GAIN_COLUMNS):
        ks = {pdf: kern[pdf][data[pdf][2][:, k]] for pdf in PDFS}
        ds = {pdf: data[pdf][1][data[pdf][2][:, k], k] for pdf in PDFS}
        functions[c] = recover_odd_function(ks, ds, dx, monotone=_MONOTONE[c], alphas=alphas, column=c, y=x[pos])

    def odd(values):
        out = np.zeros_like(x)
        out[pos], out[mir] = values, -values
        return out

    # stage 2: radii and roll from lambda and k_phi; the contact angle from the three contact-angle columns
    r_L = r0 + odd(functions["lambda"].values)
    phi = odd(functions["k_phi"].values) / a
    delta0 = centred_contact_angle(data, a, r0)
    cols = [GAIN_COLUMNS.index(c) for c in _CONTACT]
    cf = _ContactFit(x, a, r_L, phi, kern, {p: data[p][1][:, cols] for p in PDFS},
                     {p: data[p][2][:, cols] for p in PDFS}, delta0)
    start = np.full_like(x, delta0)
    # leave-one-density-out cross-validation along the path from the largest weight down (each fit started from the
    # previous one); the path stops when the held-out error has risen three times in a row past its least value
    tried, held_errors, current = [], [], {held: start for held in PDFS}
    for alpha in sorted(contact_alphas, reverse=True):
        errs = []
        for held in PDFS:
            current[held] = cf.solve(current[held], [p for p in PDFS if p != held], alpha)
            u = cf.use[held]
            errs.append(cf.predict(current[held], held)[u] / cf.data[held][u] - 1)
        tried.append(alpha)
        held_errors.append(np.concatenate(errs))
        mse = [float(np.mean(e ** 2)) for e in held_errors]
        if len(mse) - 1 - int(np.argmin(mse)) >= 3 and all(b > a_ for a_, b in zip(mse[-4:-1], mse[-3:])):
            break
    best, cv_contact = select_alpha(held_errors[::-1])
    alpha_contact = tried[::-1][best]
    dL = start
    for alpha in tried:
        dL = cf.solve(dL, list(PDFS), alpha)
        if alpha == alpha_contact:
            break
    table = _round(np.column_stack([r_L, 2 * r0 - r_L, dL, dL[::-1], phi]))
    fit, repaired, sigma0 = _fit_report(model, table, data, clearance, "custom" if custom else profile)
    return RecoveredGeometry(profile, x, table, clearance, r0, float(table[len(x) // 2, 2]), functions,
                             float(alpha_contact), cv_contact, fit, repaired, sigma0)


def _axle_clearance(model) -> float:
    clearance = axle_clearance(model)
    if clearance is None:
        raise ValueError(f"model {model.name} has no primary lateral dead band: give the trapezoidal density's fixed "
                         "parameter (clearance=) explicitly")
    return clearance


# --- files ----------------------------------------------------------------------------------------------------------
def geometry_csv(rec: RecoveredGeometry) -> str:
    """The shipped CSV text of a recovered geometry.

    A '#' header (provenance, the command that makes it, method, assumptions, fit errors per column) and the rows
    dy [in], r_L, r_R [in], delta_L, delta_R, phi [rad] in a fixed format (byte-reproducible), the format
    :func:`railgen.studies.specs.geometry_from_spec` reads.

    Parameters
    ----------
    rec : RecoveredGeometry

    Returns
    -------
    str
    """
    name, tables = _NAMES.get(rec.profile, (rec.profile, "custom"))
    f = rec.functions
    lines = [
        f"# {name}, 56.5 in gauge: wheel/rail geometry recovered from the describing-function tables of",
        f"# Arslan (1980) Appendix D, Tables {tables} (railgen/data/appendix_d_gain_tables.csv).",
        f"# Made by railgen.solvers.sl.geometry_recovery; regenerate with: {_COMMAND}",
        "#   (deterministic; add --check to compare without writing).",
        "# Method: stage 1, (r_L-r_R)/2 from lambda and a*phi from k_phi, each from both tables by least squares on",
        "#   relative errors, F' >= 0, Tikhonov on second differences; stage 2, delta_L(y) on the whole grid fitted to",
        "#   k_g, k_delta1, k_delta2 of both tables through Delta_L, Delta_1, Delta_2 (A.6.9, A.8.8-A.8.10), Tikhonov",
        "#   on second differences, delta_L(0) from k_delta2/k_delta1 -> Delta_N(0).  Every weight by leave-one-",
        "#   density-out cross-validation: lambda %.2g, k_phi %.2g, delta_L %.2g." % (
            f["lambda"].alpha, f["k_phi"].alpha, rec.alpha_contact),
        f"# Assumed: (r_L + r_R)/2 = r0 = {rec.r0:g} in (the tables do not determine it); r_R(y) = r_L(-y),",
        f"#   delta_R(y) = delta_L(-y), phi odd; a = 29.562 in; delta_L(0) = {rec.delta0:.5f} rad.",
        f"# Trapezoidal density: fixed parameter = axle clearance {rec.clearance:g} in (Section 5.3, (5.3)-(5.4)).",
        "# Consistency of the two tables: a fit to one predicts the other to (rms) lambda %.1f%%, k_phi %.1f%%," % (
            100 * f["lambda"].cv_error, 100 * f["k_phi"].cv_error),
        "#   k_g/k_delta1/k_delta2 %.1f%% (leave-one-density-out cross-validation at the chosen weights)." % (
            100 * rec.cv_contact),
        "# Fit: relative error of this table's gains (describing_table) against the tables, sigma = 0.01..0.40 in,",
        "#   repaired (OCR) cells left out; max/rms [%] per column:",
    ]
    for pdf in PDFS:
        parts = [f"{c} {v['max'] * 100:.2f}/{v['rms'] * 100:.2f}" for c, v in rec.fit[pdf].items()]
        lines.append(f"#   {pdf:11s}: " + ", ".join(parts))
    lines.append("# units: in")
    lines.append("# dy [in], r_L [in], r_R [in], delta_L [rad], delta_R [rad], phi [rad]")
    fmt = f"%.{_DIGITS}f"
    for y, row in zip(rec.grid, rec.table):
        lines.append(",".join(["%.2f" % (round(float(y), 2) + 0.0)] + [fmt % v for v in row]))
    return "\n".join(lines) + "\n"


def geometry_path(name: str):
    """The shipped CSV of a recovered profile in the package data.

    Parameters
    ----------
    name : {"heumann", "new_aar"}

    Returns
    -------
    importlib.resources.abc.Traversable
    """
    if name not in PROFILES:
        raise ValueError(f"no recovered geometry {name!r}; known: {', '.join(PROFILES)}")
    return resources.files("railgen").joinpath(f"data/geometry_{name}.csv")


def load_geometry(name: str, model=None, grid=None) -> np.ndarray:
    """A recovered Appendix D geometry (``heumann`` or ``new_aar``) from the package data.

    Parameters
    ----------
    name : {"heumann", "new_aar"}
    model : railgen.models.GeneratedModel, optional
        Return the table on this model's excursion grid (linear interpolation; the file must cover it).
    grid : array_like, optional
        Or on this grid [in].  Without either, on the file's own grid (-1..1 in by 0.01, the thesis models').

    Returns
    -------
    numpy.ndarray
        Shape (len(grid), 5): r_L, r_R [in], delta_L, delta_R, phi [rad].
    """
    text = geometry_path(name).read_text()
    data = np.loadtxt(text.splitlines(), delimiter=",", comments="#", ndmin=2)
    dy = data[:, 0]
    if model is None and grid is None:
        return data[:, 1:].copy()
    g = model.geometry_grid() if grid is None else np.asarray(grid, dtype=float)
    if g.min() < dy[0] - 1e-12 or g.max() > dy[-1] + 1e-12:
        raise ValueError(f"geometry {name}: the file covers {dy[0]:g} to {dy[-1]:g} in; asked for {g.min():g} to "
                         f"{g.max():g} in")
    return np.column_stack([np.interp(g, dy, data[:, k]) for k in range(1, 6)])


def data_dir() -> Path:
    """The package's data folder, where the shipped ``geometry_<profile>.csv`` files live."""
    return Path(str(resources.files("railgen"))) / "data"


def recovered_files(model, profiles=PROFILES) -> dict:
    """Recover the Appendix D geometries and their shipped CSV text (numerics only: nothing is written).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        Gives the excursion grid and the parameters (the half gauge, the rolling radius by their roles).
    profiles : sequence of {"heumann", "new_aar"}
        Which Appendix D tables to recover (default: all).

    Returns
    -------
    dict
        Profile -> {"file": the file name, "text": its content (:func:`geometry_csv`), "recovered": the
        :class:`RecoveredGeometry`}.

    Raises
    ------
    ValueError
        For an unknown profile.
    """
    out = {}
    for prof in profiles:
        if prof not in PROFILES:
            raise ValueError(f"unknown profile {prof!r}; known: {', '.join(PROFILES)}")
        rec = recover_geometry(model, prof)
        out[prof] = {"file": f"geometry_{prof}.csv", "text": geometry_csv(rec), "recovered": rec}
    return out
