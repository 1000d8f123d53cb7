"""Equivalent gains of a multi-input nonlinear element under jointly Gaussian inputs (Gauss-Hermite quadrature).

Statistical linearization replaces a nonlinear element ``f(z)`` with ``d`` inputs ``z`` (e.g. ``z = (y, psi)`` for
``Delta_3(y) psi``, or two creepages of a saturated creep force) by

    f(z) ~ E[f] + K (z - mu),

and for ``z ~ N(mu, S)`` the gain matrix that minimises the mean square error is the expected Jacobian
``K = E[df/dz]`` (Atalik & Utku 1976; Kazakov for one input).  By Stein's lemma the same matrix is
``K = E[(f - E f)(z - mu)^T] S^-1``, which needs only the values of ``f``.

:func:`gaussian_expectation` computes ``E[f]`` and ``K`` with a tensor-product Gauss-Hermite rule mapped through a
square root of ``S``, compares two orders for an error estimate and, given a tolerance, raises the order until the
estimate is below it.  It returns a :class:`GaussianGain`.

Which form to use:

- ``method="jacobian"`` (the default) for smooth elements: the expected Jacobian converges spectrally, and it is
  well defined for a singular ``S``.
- ``method="stein"`` for elements with kinks (dead band, saturation, piecewise-linear springs): their Jacobian
  jumps, and a Gauss-Hermite rule integrates a jump badly (a dead-band spring at order 287: typically 6 %,
  at worst 15 % relative error over clearances of 0.05 to 1.5 sigma), while Stein's form integrates ``f`` itself,
  which is continuous (typically 1e-3, at worst 6e-3 relative).
  It needs no Jacobian.  For a singular ``S`` it returns the minimum-norm gain (the part of ``K`` acting on the
  range of ``S``, which is all that ``K (z - mu)`` ever sees); for a nearly singular ``S`` it amplifies the
  quadrature error by ``1/sqrt`` of the smallest eigenvalue, so prefer the Jacobian form there.

Neither form places nodes at a kink, so for kinked elements the error decreases slowly and irregularly with the
order; the error estimate then has the size of the error rather than bounding it safely (over the clearances
above it is at least 0.3 times the true error in 96 % of the cases for Stein's form, 86 % for the Jacobian form,
and a tolerance can be met by a lucky pair of orders).  For one input with known
kinks, :func:`railgen.solvers.sl.describing.describing_gain` (adaptive quadrature split at the kinks) is more accurate.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from numpy.polynomial.hermite_e import hermegauss

__all__ = ["GaussianGain", "gauss_hermite_rule", "gaussian_expectation", "polynomial_table_expectation",
           "MAX_RULE_ORDER", "MAX_NODES"]

#: the highest one-dimensional order: numpy's ``hermegauss`` overflows in its weights beyond about 370 points
MAX_RULE_ORDER = 300
#: the most nodes of one tensor-product rule (``order ** dim``)
MAX_NODES = 2 ** 20

_METHODS = ("jacobian", "stein")


@dataclass(frozen=True)
class GaussianGain:
    """Mean value and equivalent gain of a nonlinear element under jointly Gaussian inputs.

    Attributes
    ----------
    mean_value : numpy.ndarray
        ``E[f(z)]``, shape ``(m,)``.
    gain : numpy.ndarray
        The equivalent gain ``K = E[df/dz]``, shape ``(m, d)``: ``f(z) ~ mean_value + gain @ (z - mean)``.
    order : int
        The Gauss-Hermite order (points per input) of the returned values.
    error_estimate : float
        The largest absolute difference, over ``mean_value`` and ``gain``, between the returned values and those of
        the previous order tried.
    n_evaluations : int
        Evaluations of the element (nodes of all the orders tried).
    method : str
        ``"jacobian"`` or ``"stein"``: how the gain was computed.
    orders : tuple of int
        Every order tried, in sequence; the last is ``order``.
    """

    mean_value: np.ndarray
    gain: np.ndarray
    order: int
    error_estimate: float
    n_evaluations: int
    method: str = "jacobian"
    orders: tuple = field(default_factory=tuple)

    def to_dict(self) -> dict:
        """Plain JSON-able values: lists for the arrays."""
        return {"mean_value": self.mean_value.tolist(), "gain": self.gain.tolist(), "order": self.order,
                "error_estimate": float(self.error_estimate), "n_evaluations": self.n_evaluations,
                "method": self.method, "orders": list(self.orders)}


def _check_int(value, name: str, low: int = 1) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < low:
        raise ValueError(f"{name} must be >= {low}, got {value}")
    return int(value)


@functools.lru_cache(maxsize=64)
def _rule(order: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = hermegauss(order)
    w = w / w.sum()
    if dim == 1:
        nodes, weights = x[:, None], w
    else:
        grids = np.meshgrid(*([x] * dim), indexing="ij")
        nodes = np.stack([g.ravel() for g in grids], axis=1)
        weights = functools.reduce(np.multiply.outer, [w] * dim).ravel()
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def _validate_rule(order, dim, name: str = "order") -> tuple[int, int]:
    order = _check_int(order, name)
    dim = _check_int(dim, "dim")
    if order > MAX_RULE_ORDER:
        raise ValueError(f"{name} must be <= {MAX_RULE_ORDER} (numpy's hermegauss overflows beyond), got {order}")
    if order ** dim > MAX_NODES:
        raise ValueError(f"{name} = {order} in {dim} dimensions needs {order ** dim} nodes, more than "
                         f"MAX_NODES = {MAX_NODES}")
    return order, dim


def gauss_hermite_rule(order: int, dim: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Tensor-product Gauss-Hermite rule for the standard normal density ``N(0, I)`` in ``dim`` dimensions.

    The one-dimensional rule is numpy's probabilists' Hermite rule
    (:func:`numpy.polynomial.hermite_e.hermegauss`) with the weights normalised to sum to 1; it integrates
    polynomials up to degree ``2 order - 1`` in each variable exactly.

    Parameters
    ----------
    order : int
        Points per dimension, 1 to :data:`MAX_RULE_ORDER`.
    dim : int, optional
        Number of dimensions (default 1); ``order ** dim`` must not exceed :data:`MAX_NODES`.

    Returns
    -------
    nodes : numpy.ndarray
        Shape ``(order ** dim, dim)``; the last dimension varies fastest.
    weights : numpy.ndarray
        Shape ``(order ** dim,)``, positive, summing to 1.

    Raises
    ------
    ValueError
        If ``order`` or ``dim`` is not an integer >= 1, or the rule is too large.
    """
    order, dim = _validate_rule(order, dim)
    nodes, weights = _rule(order, dim)
    return nodes.copy(), weights.copy()


def _sqrt_cov(mean, cov) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Validated mean (d,), covariance (d, d), a square root L (S = L L^T) and its pseudo-inverse."""
    mu = np.atleast_1d(np.asarray(mean, dtype=float))
    if mu.ndim != 1:
        raise ValueError(f"mean must be a scalar or a 1-D array of the d inputs, got shape {np.shape(mean)}")
    d = mu.shape[0]
    if d == 0:
        raise ValueError("mean must have at least one entry")
    S = np.asarray(cov, dtype=float)
    if S.ndim == 0 and d == 1:
        S = S.reshape(1, 1)
    if S.shape != (d, d):
        raise ValueError(f"cov must have shape ({d}, {d}) to match mean (d = {d}), got shape {np.shape(cov)}")
    if not (np.all(np.isfinite(mu))):
        raise ValueError("mean must be finite")
    if not np.all(np.isfinite(S)):
        raise ValueError("cov must be finite")
    scale = float(np.max(np.abs(S))) if S.size else 0.0
    if np.max(np.abs(S - S.T)) > 1e-10 * scale:
        raise ValueError(f"cov must be symmetric; largest asymmetry {np.max(np.abs(S - S.T)):.3g}")
    S = 0.5 * (S + S.T)
    w, V = np.linalg.eigh(S)
    wmax = float(np.max(np.abs(w))) if w.size else 0.0
    if w.min() < -1e-10 * wmax:
        raise ValueError(f"cov must be positive semidefinite; smallest eigenvalue {w.min():.6g}")
    w = np.clip(w, 0.0, None)
    root = np.sqrt(w)
    L = V * root
    keep = w > 1e-14 * wmax if wmax > 0 else np.zeros_like(w, dtype=bool)
    inv_root = np.where(keep, 1.0 / np.where(keep, root, 1.0), 0.0)
    L_pinv = inv_root[:, None] * V.T
    return mu, S, L, L_pinv


def _is_casadi_function(func) -> bool:
    try:
        import casadi
    except ImportError:  # pragma: no cover - casadi is a dependency
        return False
    return isinstance(func, casadi.Function)


class _CasadiElement:
    """A casadi Function of z (first input), evaluated on all nodes at once with ``map``; the Jacobian by AD."""

    def __init__(self, func, d: int, args: Sequence):
        import casadi

        if func.n_in() < 1 or func.n_out() < 1:
            raise ValueError("func (a casadi Function) must have at least one input and one output")
        if func.numel_in(0) != d:
            raise ValueError(f"func's first input has {func.numel_in(0)} entries, but mean has d = {d}")
        if len(args) != func.n_in() - 1:
            raise ValueError(f"args must give the {func.n_in() - 1} further inputs of func "
                             f"{func.name()!r}, got {len(args)}")
        z = casadi.MX.sym("z", d)
        consts = [casadi.DM(np.asarray(a, dtype=float)) if not isinstance(a, casadi.DM) else a for a in args]
        for i, c in enumerate(consts, start=1):
            if c.numel() != func.numel_in(i):
                raise ValueError(f"args[{i - 1}] has {c.numel()} entries, func's input {i} needs "
                                 f"{func.numel_in(i)}")
        ins = [casadi.reshape(z, func.size1_in(0), func.size2_in(0))]
        ins += [casadi.reshape(c, func.size1_in(i), func.size2_in(i)) for i, c in enumerate(consts, start=1)]
        out = casadi.vec(func.call(ins)[0])
        self.m = int(out.numel())
        self.d = d
        self._f = casadi.Function("element_value", [z], [out])
        self._fj = casadi.Function("element_value_jacobian", [z], [out, casadi.jacobian(out, z)])

    def values(self, Z: np.ndarray) -> np.ndarray:
        n = Z.shape[0]
        return np.array(self._f.map(n)(Z.T)).T

    def values_jacobians(self, Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = Z.shape[0]
        F, J = self._fj.map(n)(Z.T)
        J = np.array(J).reshape(self.m, n, self.d).transpose(1, 0, 2)
        return np.array(F).T, J


def _as_values(F, n: int) -> np.ndarray:
    F = np.asarray(F, dtype=float)
    if F.ndim == 1 and F.shape[0] == n:
        F = F[:, None]
    if F.ndim != 2 or F.shape[0] != n:
        raise ValueError(f"func must return an array of shape (N, m) (or (N,)) for N = {n} nodes, "
                         f"got shape {F.shape}")
    return F


def _as_jacobians(J, n: int, m: int, d: int) -> np.ndarray:
    J = np.asarray(J, dtype=float)
    if J.shape == (n, d) and m == 1:
        J = J[:, None, :]
    if J.shape != (n, m, d):
        raise ValueError(f"jacobian must return an array of shape (N, m, d) = ({n}, {m}, {d})"
                         + (f" (or (N, d) = ({n}, {d}))" if m == 1 else "") + f", got shape {J.shape}")
    return J


def _block_root(S: np.ndarray, blocks: Sequence) -> np.ndarray:
    """A square root L (S = L L^T) block lower-triangular in the order of ``blocks`` (index arrays covering the
    inputs): the inputs of block k depend on the nodes of blocks 1..k only.  Each diagonal block is a symmetric
    root of the covariance of its inputs given the earlier blocks' (the Schur complement), the off-diagonal ones
    follow.  So the inputs of a later block (those in which the element is a polynomial) reach the element through
    nodes of their own, which a low-order rule integrates exactly, and an input read from a table (a block of its
    own, first) is a multiple of its own node alone, so a rule on the table's knots stays on the knots."""
    d = S.shape[0]
    perm = np.concatenate([np.asarray(b, dtype=int) for b in blocks])
    Sp = S[np.ix_(perm, perm)]
    L = np.zeros((d, d))
    start = 0

    def sym_root(A):
        w, V = np.linalg.eigh(0.5 * (A + A.T))
        return V * np.sqrt(np.clip(w, 0.0, None))

    for b in blocks:
        k = len(b)
        if k == 0:
            continue
        sl = slice(start, start + k)
        prev = slice(0, start)
        if start:
            # L_b,prev from S_b,prev = L_b,prev L_prev,prev^T
            L[sl, prev] = Sp[sl, prev] @ np.linalg.pinv(L[prev, prev]).T
        cond = Sp[sl, sl] - L[sl, prev] @ L[sl, prev].T
        L[sl, sl] = sym_root(cond)
        start += k
    out = np.zeros((d, d))
    out[perm] = L                                  # rows back in the inputs' order; columns: the blocks' nodes
    return out, perm


def _knot_rule(knots: np.ndarray, mu: float, scale: float, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The trapezoidal rule on a table's knots (every ``stride``-th) for a standard normal node x, the input
    being mu + scale x: nodes (knots - mu)/scale, weights the density times the trapezoid's, normalised.

    Where the knots are wider apart than a quarter of ``scale`` (a narrow Gaussian on a coarse table) nodes at
    that spacing are added between them over mu +- 8 scale, so that the rule still resolves the density; the
    knots stay nodes (the table's kinks), and for a Gaussian wider than four knot spacings nothing is added."""
    k = np.asarray(knots, dtype=float)
    lo, hi = mu - 8.0 * scale, mu + 8.0 * scale
    inside = k[(k > lo) & (k < hi)]
    gaps = np.diff(np.concatenate([[max(lo, k[0])], inside, [min(hi, k[-1])]]))
    if gaps.size and np.max(gaps) > 0.25 * scale:
        fill = np.arange(lo, hi, 0.25 * scale)
        k = np.union1d(k, fill[(fill > k[0]) & (fill < k[-1])])
    k = k[::stride]
    x = (k - mu) / scale
    h = np.diff(x)
    t = np.zeros_like(x)
    t[:-1] += h / 2
    t[1:] += h / 2
    w = np.exp(-0.5 * x * x) * t
    return x, w / w.sum()


@functools.lru_cache(maxsize=64)
def _hermite_1d(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = hermegauss(n)
    return x, w / w.sum()


@functools.lru_cache(maxsize=16)
def _degree3_rule(k: int) -> tuple[np.ndarray, np.ndarray]:
    """Stroud's fully symmetric rule for N(0, I_k): the 2k points +-sqrt(k) e_i, weights 1/(2k); exact for every
    polynomial of total degree <= 3 (with 2k points instead of the 2^k of a tensor of two-point rules)."""
    x = np.vstack([np.sqrt(k) * np.eye(k), -np.sqrt(k) * np.eye(k)])
    return x, np.full(2 * k, 1.0 / (2 * k))


def _mixed_rule(n: int, m: int, k: int, d: int, first=None) -> tuple[np.ndarray, np.ndarray]:
    """Tensor rule: ``n`` points in each of the first ``k`` dimensions, ``m`` in the other ``d - k``; with
    ``first`` (nodes, weights) the first dimension takes that rule instead (a table's knots).  With ``m = 2``
    (exact to degree 3) and two or more such dimensions they take :func:`_degree3_rule` together."""
    axes = [_hermite_1d(n)] * k
    if first is not None:
        axes[0] = first
    grids = np.meshgrid(*[a[0] for a in axes], indexing="ij")
    nodes = np.stack([g.ravel() for g in grids], axis=1)
    weights = functools.reduce(np.multiply.outer, [a[1] for a in axes]).ravel()
    r = d - k
    if r:
        xe, we = _degree3_rule(r) if m == 2 and r >= 2 else _tensor(m, r)
        nodes = np.hstack([np.repeat(nodes, len(we), axis=0), np.tile(xe, (len(weights), 1))])
        weights = np.outer(weights, we).ravel()
    return nodes, weights


def _tensor(m: int, r: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = _hermite_1d(m)
    grids = np.meshgrid(*([x] * r), indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1), functools.reduce(np.multiply.outer, [w] * r).ravel()


def gaussian_expectation(func: Callable, mean, cov, order: int = 8, *, method: str = "jacobian",
                         jacobian: Callable | None = None, tol: float | None = None,
                         max_order: int | None = None, args: Sequence = (), exact_inputs: Sequence = (),
                         exact_degree: int = 1, estimate: bool = True, table_input: int | None = None,
                         table_knots=None) -> GaussianGain:
    """Mean value ``E[f(z)]`` and equivalent gain ``K = E[df/dz]`` of an element for ``z ~ N(mean, cov)``.

    The nodes of :func:`gauss_hermite_rule` are mapped through a symmetric-eigenvalue square root of ``cov``
    (``z = mean + L x``, ``L L^T = cov``; a semidefinite ``cov`` is fine) and the element is evaluated on all of
    them in one call.  The orders ``n_0 = order``, ``n_(j+1) = 2 n_j + 1`` (the last capped at ``max_order``) are
    tried in sequence; the values of the last order tried are returned, and the error estimate is the largest
    absolute difference to those of the order before.  From the second order on the rules are odd, so they
    contain the mean as a node and interlace with the first; this keeps an element that changes between the
    innermost nodes of an even rule (a narrow dead band) from looking converged.  Without ``tol`` two orders are
    used (``order`` and ``min(2 order + 1, max_order)``); with ``tol`` the sequence goes on until the estimate is
    at most ``tol``.

    Parameters
    ----------
    func : callable or casadi.Function
        The element.  A Python callable takes an array of shape ``(N, d)`` (one input vector a row) and returns
        shape ``(N, m)``, or ``(N,)`` for ``m = 1``.  A :class:`casadi.Function` takes ``z`` (``d`` entries, any
        shape) as its first input, the inputs in ``args`` after it, and returns its ``m`` outputs in its first
        output; it is evaluated with ``map`` and differentiated by automatic differentiation.
    mean : float or array_like
        ``mu``, shape ``(d,)`` (a scalar for ``d = 1``).
    cov : float or array_like
        ``S``, symmetric positive semidefinite, shape ``(d, d)`` (the variance, a scalar, for ``d = 1``).
    order : int, optional
        The first Gauss-Hermite order (points per input), >= 1 and below ``max_order`` (default 8).
    method : {"jacobian", "stein"}, optional
        ``"jacobian"`` (default): ``K = E[df/dz]``, for smooth elements.  ``"stein"``:
        ``K = E[(f - E f)(z - mu)^T] S^+`` (``S^+`` the pseudo-inverse), which integrates only ``f``; better for
        elements with kinks, whose Jacobian jumps.  See the module notes.
    jacobian : callable, optional
        The element's Jacobian for ``method="jacobian"``: takes the ``(N, d)`` nodes and returns shape
        ``(N, m, d)`` (or ``(N, d)`` for ``m = 1``).  Required for a Python callable ``func``; for a casadi
        Function the AD Jacobian is used when it is not given.
    tol : float, optional
        Absolute tolerance on the error estimate (over all entries of ``mean_value`` and ``gain``); the order is
        raised (``n -> 2 n + 1``) until the estimate is at most ``tol``.  Without it, two orders are compared and the estimate
        reported.
    max_order : int, optional
        The highest order tried, at most :data:`MAX_RULE_ORDER` and with ``max_order ** d <= MAX_NODES``.
        Default: the largest such order (300 for ``d <= 2``, 101 for ``d = 3``, 32 for ``d = 4``).
    args : sequence, optional
        The further inputs of a casadi Function ``func`` (e.g. its parameter vector), held fixed.  Must be empty
        for a Python callable (use a closure).
    exact_inputs : sequence of int, optional
        Inputs in which the element is a polynomial of total degree at most ``exact_degree`` (e.g. the motion
        variables of ``Delta_3(y) psi``).  The square root of ``cov`` is then taken block-triangular, the other
        inputs first (:func:`_block_root`), so that these inputs reach the element through nodes of their own, and
        those get the fixed order ``(exact_degree + 3) // 2``, which integrates them exactly (for the Jacobian and
        Stein forms alike; for degree <= 2 and two or more such inputs, Stroud's degree-3 rule of 2k points);
        only the other inputs get ``order`` and its raised orders.  This is what makes an element of five inputs
        nonlinear in one of them cost ``order * 8`` nodes instead of ``order**5``.
    exact_degree : int, optional
        The total degree in ``exact_inputs`` (default 1).
    estimate : bool, optional
        Without ``tol``: compare with the next order for an error estimate (default); False evaluates ``order``
        only (``error_estimate`` is then NaN), for the inner loop of an iteration that reports an estimate at
        its solution.
    table_input, table_knots : int and array_like, optional
        An input that the element reads from a table by linear interpolation on these knots (the excursion of a
        wheel/rail element): it takes the trapezoidal rule on the knots instead of Gauss-Hermite.  A
        Gauss-Hermite rule integrates a piecewise-linear table badly and erratically (on the recovered Heumann
        geometry the gain of (r_L - r_R)/2 at sigma = 0.127 in is off by 0.1 to 2.5 % at orders 24 to 299, not
        decreasing), while the trapezoidal rule on the knots is off by 0.05 %.  The gain is then the regression
        form ``K = Cov(f, x) Cov(x)^-1 L^-1`` with the rule's own moments (4.17's ratio, so the table's
        truncation cancels), and the error estimate takes the larger of the difference to every second knot
        (divided by 3, the trapezoid's h^2) and to the next Gauss-Hermite order.  Needs ``method="stein"``.
        With a ``jacobian`` too (it may hold the table fixed: its column of the table's input is not used), the
        gain is Stein's along the table's node and the Jacobian form along the others, ``K = E[dh/dx] L^-1``:
        Stein's form amplifies its quadrature error by the inverse of the conditional deviations, which are
        small for strongly correlated inputs (a wheelset's yaw and lateral velocity), while the Jacobian form
        scales with them.

    Returns
    -------
    GaussianGain
        ``mean_value`` (shape ``(m,)``), ``gain`` (shape ``(m, d)``), the ``order`` reached, the
        ``error_estimate`` and the number of element evaluations.

    Raises
    ------
    ValueError
        On a bad input, naming it: ``mean`` not 1-D, ``cov`` of the wrong shape, not symmetric or not positive
        semidefinite, ``order`` < 1 or not below ``max_order``, an unknown ``method``, a missing ``jacobian``,
        output arrays of the wrong shape or non-finite values; and when ``tol`` is not reached by ``max_order``
        (the message gives the order reached and the estimate).

    Notes
    -----
    A rule of order ``n`` is exact for polynomials of degree ``2 n - 1`` in each input, so a polynomial element
    gives an error estimate at round-off level from a low order.  Smooth (analytic) elements converge
    geometrically; elements with kinks converge slowly and irregularly (see the module notes).

    Examples
    --------
    >>> import numpy as np
    >>> f = lambda z: z[:, 0] ** 2 * z[:, 1]
    >>> jac = lambda z: np.stack([2 * z[:, 0] * z[:, 1], z[:, 0] ** 2], axis=1)
    >>> g = gaussian_expectation(f, [0.1, 0.2], [[1.0, 0.3], [0.3, 2.0]], order=4, jacobian=jac)
    >>> np.round(g.gain, 12)
    array([[0.64, 1.01]])
    """
    if method not in _METHODS:
        raise ValueError(f"method must be one of {_METHODS}, got {method!r}")
    mu, S_, L, L_pinv = _sqrt_cov(mean, cov)
    d = mu.shape[0]
    exact = np.unique(np.asarray(exact_inputs, dtype=int)) if len(exact_inputs) else np.zeros(0, dtype=int)
    if len(exact) and (exact.min() < 0 or exact.max() >= d):
        raise ValueError(f"exact_inputs must index the d = {d} inputs, got {list(exact_inputs)}")
    if len(exact) == d:
        raise ValueError("exact_inputs names every input: an element polynomial in all its inputs needs no "
                         "quadrature order (give at least one input that is not exact)")
    n_free = d - len(exact)
    m_exact = (_check_int(exact_degree, "exact_degree", 0) + 3) // 2
    table = None
    if table_input is not None:
        table = _check_int(table_input, "table_input", 0)
        if table >= d or table in set(exact.tolist()):
            raise ValueError(f"table_input must index one of the d = {d} inputs that is not in exact_inputs, "
                             f"got {table_input}")
        if method != "stein":
            raise ValueError("table_input needs method='stein' (a table's Jacobian jumps at every knot)")
        knots = np.asarray(table_knots, dtype=float)
        if knots.ndim != 1 or len(knots) < 3 or np.any(np.diff(knots) <= 0):
            raise ValueError("table_knots must be an increasing 1-D array of at least 3 knots")
        if not S_[table, table] > 0:
            raise ValueError(f"input {table} (read from a table) has zero variance; the rule on its knots needs "
                             "a positive one")
    if len(exact) or table is not None:
        free = [k for k in range(d) if k not in set(exact.tolist()) and k != table]
        blocks = ([[table]] if table is not None else []) + [free, exact.tolist()]
        L, _perm = _block_root(S_, blocks)
        L_pinv = np.linalg.pinv(L)
        n_gh = len(free)                 # Gauss-Hermite dimensions of raised order (besides the table's)
    if max_order is None:
        budget = MAX_NODES // m_exact ** len(exact)
        max_order = min(MAX_RULE_ORDER, int(math.floor(budget ** (1.0 / n_free) + 1e-9)))
        while max_order ** n_free > budget:  # floating-point safety of the root
            max_order -= 1
    else:
        max_order, _ = _validate_rule(max_order, n_free, "max_order")
    order = _check_int(order, "order")
    if order >= max_order:
        raise ValueError(f"order must be below max_order = {max_order} (the error estimate compares order with a "
                         f"higher one), got {order}")
    if tol is not None:
        tol = float(tol)
        if not tol > 0 or not math.isfinite(tol):
            raise ValueError(f"tol must be a positive finite number, got {tol!r}")

    if _is_casadi_function(func):
        element = _CasadiElement(func, d, args)
    else:
        if not callable(func):
            raise ValueError(f"func must be a callable or a casadi.Function, got {type(func).__name__}")
        if len(args):
            raise ValueError("args is only for a casadi Function func; wrap a Python callable in a closure")
        element = None
    if method == "jacobian" and jacobian is None and element is None:
        raise ValueError("jacobian is required for method='jacobian' with a Python callable func "
                         "(or use method='stein', or pass a casadi Function for AD)")
    if jacobian is not None and not callable(jacobian):
        raise ValueError(f"jacobian must be callable, got {type(jacobian).__name__}")

    def evaluate(n: int, stride: int = 1) -> tuple[np.ndarray, np.ndarray, int]:
        if table is not None:
            first = _knot_rule(knots, mu[table], L[table, 0], stride)
            x, w = _mixed_rule(n, m_exact, 1 + n_gh, d, first=first)
        elif len(exact):
            x, w = _mixed_rule(n, m_exact, n_free, d)
        else:
            x, w = _rule(n, d)
        Z = mu + x @ L.T
        N = Z.shape[0]
        if method == "jacobian" and jacobian is None:
            F, J = element.values_jacobians(Z)
        else:
            F = element.values(Z) if element is not None else func(Z)
            F = _as_values(F, N)
            J = _as_jacobians(jacobian(Z), N, F.shape[1], d) if method == "jacobian" or (
                table is not None and jacobian is not None) else None
        if not np.all(np.isfinite(F)) or (J is not None and not np.all(np.isfinite(J))):
            bad = int(np.sum(~np.isfinite(F).all(axis=1))) if J is None else \
                int(np.sum(~(np.isfinite(F).all(axis=1) & np.isfinite(J).all(axis=(1, 2)))))
            raise ValueError(f"func (or jacobian) returned non-finite values at {bad} of the {N} nodes of order "
                             f"{n} (the nodes reach {np.abs(x).max():.3g} standard deviations)")
        Ef = w @ F
        if method == "jacobian":
            K = np.einsum("n,nij->ij", w, J)
        elif table is not None and J is not None:
            # Stein along the table's node, the Jacobian form along the others (K = E[dh/dx] L^-1, and dh/dx_k =
            # dh/dz L[:, k] never differentiates the table for k > 0: the table's input has no part in them)
            x0 = x[:, 0] - w @ x[:, 0]
            Kx = np.empty((F.shape[1], d))
            Kx[:, 0] = ((F - Ef).T * w) @ x0 / (w @ (x0 * x0))
            Kx[:, 1:] = np.einsum("n,nij->ij", w, J) @ L[:, 1:]
            K = Kx @ L_pinv
        elif table is not None:
            xc = x - w @ x
            K = ((F - Ef).T * w) @ xc @ np.linalg.pinv((xc.T * w) @ xc) @ L_pinv
        else:
            K = ((F - Ef).T * w) @ x @ L_pinv
        return Ef, K, N

    orders = [order]
    Ef, K, n_eval = evaluate(order)
    if not estimate and tol is None:
        return GaussianGain(mean_value=Ef, gain=K, order=order, error_estimate=float("nan"), n_evaluations=n_eval,
                            method=method, orders=(order,))
    if table is not None:
        # the knots' estimate (every second knot: the trapezoid's error is h^2), and the Gauss-Hermite one of
        # the other non-polynomial inputs, if any
        Ef2, K2, N = evaluate(order, stride=2)
        n_eval += N
        est = float(max(np.max(np.abs(Ef2 - Ef)), np.max(np.abs(K2 - K)))) / 3.0
        if n_gh:
            nxt = min(2 * order + 1, max_order)
            Ef3, K3, N = evaluate(nxt)
            n_eval += N
            orders.append(nxt)
            est = max(est, float(max(np.max(np.abs(Ef3 - Ef)), np.max(np.abs(K3 - K)))))
        if tol is not None and est > tol:
            raise ValueError(f"tol = {tol:.3g} not reached: the error estimate on the table's knots is {est:.3g} "
                             "(refine the table's grid)")
        return GaussianGain(mean_value=Ef, gain=K, order=order, error_estimate=est, n_evaluations=n_eval,
                            method=method, orders=tuple(orders))
    while True:
        nxt = min(2 * orders[-1] + 1, max_order)
        Ef2, K2, N = evaluate(nxt)
        n_eval += N
        orders.append(nxt)
        est = float(max(np.max(np.abs(Ef2 - Ef)), np.max(np.abs(K2 - K))))
        Ef, K = Ef2, K2
        if tol is None or est <= tol:
            break
        if nxt >= max_order:
            raise ValueError(f"tol = {tol:.3g} not reached: at order {nxt} (max_order = {max_order}) the error "
                             f"estimate is {est:.3g}; raise max_order or tol, or try method='stein' for an "
                             f"element with kinks")
    return GaussianGain(mean_value=Ef, gain=K, order=orders[-1], error_estimate=est, n_evaluations=n_eval,
                        method=method, orders=tuple(orders))


def polynomial_table_expectation(taylor: Callable, mean, cov, table_knots, *, exact_degree: int = 1,
                                 order: int = 0, directions=None):
    """:func:`gaussian_expectation` in closed form for an element read from a table in its first input and a
    polynomial of total degree at most 2 in all the others (a wheel/rail element of the thesis level, or of the
    general level with linear creep: ``Delta_3(y) psi``, the creepages' geometric coefficients times the motion),
    and, given ``directions``, its exact derivatives (forward-mode differentiation of the same formulas).

    It gives what ``gaussian_expectation(f, mean, cov, method="stein", table_input=0, table_knots=...,
    exact_inputs=[1, ..., d-1], exact_degree=exact_degree, estimate=False)`` gives (to rounding), without evaluating
    the element on the nodes.  With the table's input first in the block root of ``cov`` (``z_0 = mu_0 + L_00 x_0``,
    ``L_00^2 = S_00``) the other inputs are ``v = m(x_0) + L_vv x_v``, ``m(x_0) = mu_v + L_v0 x_0`` with
    ``L_v0 = S_v0 / L_00`` and ``L_vv L_vv^T = S_c = S_vv - L_v0 L_v0^T`` (the covariance given the table's input).
    On a knot y_k the element is ``h = a_k + B_k v + v^T Q_k v / 2`` (its value, gradient and Hessian in ``v`` at
    ``v = 0``), and the rule in ``x_v`` (exact to degree 3, second moments I) integrates it exactly:

        E[h | x_0k] = c_k = a_k + B_k m_k + m_k^T Q_k m_k / 2 + tr(Q_k S_c) / 2,
        E[h x_v^T | x_0k] = (B_k + m_k^T Q_k) L_vv,

    so that, with the trapezoidal rule's weights w_k on the knots, ``E[h] = sum_k w_k c_k`` and the regression form
    of the gain is ``K_v = sbar = sum_k w_k (B_k + m_k^T Q_k)``, ``K_0 = (beta - sbar L_v0) / L_00``,
    ``beta = Cov_w(c, x_0) / Var_w(x_0)``.  Neither depends on the choice of ``L_vv``.

    Parameters
    ----------
    taylor : callable
        ``taylor(y)`` for the table input's values ``y`` (the rule's nodes, shape ``(K,)``) returns
        ``(a, B, Q)`` of shapes ``(K, m)``, ``(K, m, r)`` and ``(K, m, r, r)`` (``Q`` may be None for degree 1),
        r = d - 1, or None when it cannot (nodes off the table's knots); then this function returns None and the
        caller integrates the element itself.
    mean, cov
        As for :func:`gaussian_expectation` (``d >= 2``).
    table_knots : array_like
        The knots of the table input.
    exact_degree : {1, 2}
    order : int
        Reported as the result's ``order`` (the rule's order in a non-polynomial input, none here).
    directions : (array_like, array_like), optional
        ``(dcov, dmean)`` of shapes ``(D, d, d)`` and ``(D, d)`` (``dmean`` may be None: zero): the function then
        also returns the derivatives of ``mean_value`` and ``gain`` along each direction.

    Returns
    -------
    GaussianGain or None, or (GaussianGain, d_mean_value (D, m), d_gain (D, m, d)) with ``directions``
        ``error_estimate`` NaN (as with ``estimate=False``); ``n_evaluations`` the nodes the rule would evaluate.
    """
    if exact_degree not in (1, 2):
        raise ValueError(f"exact_degree must be 1 or 2 for the closed form, got {exact_degree!r}")
    mu, S, _, _ = _sqrt_cov(mean, cov)
    d = mu.shape[0]
    if d < 2:
        raise ValueError("the closed form needs at least one polynomial input besides the table's")
    if not S[0, 0] > 0:
        raise ValueError("input 0 (read from a table) has zero variance; the rule on its knots needs a positive one")
    L00 = math.sqrt(S[0, 0])
    Lv0 = S[1:, 0] / L00
    Sc = S[1:, 1:] - np.outer(Lv0, Lv0)
    x0, w = _knot_rule(np.asarray(table_knots, dtype=float), mu[0], L00)
    got = taylor(mu[0] + L00 * x0)
    if got is None:
        return None
    a, B, Q = got
    r = d - 1
    K_n, m = a.shape
    m_k = mu[1:][None, :] + x0[:, None] * Lv0[None, :]              # (K, r): the polynomial inputs' means
    if Q is None:
        slope = B
        c = a + (B @ m_k[:, :, None])[..., 0]
    else:
        Qm = (Q.reshape(K_n, m * r, r) @ m_k[:, :, None]).reshape(K_n, m, r)
        slope = B + Qm                                                  # (K, m, r): B_k + m_k^T Q_k
        c = a + ((B + 0.5 * Qm) @ m_k[:, :, None])[..., 0] + 0.5 * (Q.reshape(K_n, m, r * r) @ Sc.ravel())
    Ef = w @ c
    xb = w @ x0
    xc = x0 - xb
    V = w @ (xc * xc)
    beta = ((c - Ef).T * w) @ xc / V
    sbar = (w @ slope.reshape(K_n, -1)).reshape(m, r)
    K = np.empty((m, d))
    K[:, 0] = (beta - sbar @ Lv0) / L00
    K[:, 1:] = sbar
    n_nodes = len(x0) * (2 * r if r >= 2 else 2)
    out = GaussianGain(mean_value=Ef, gain=K, order=order, error_estimate=float("nan"), n_evaluations=n_nodes,
                       method="stein", orders=(order,))
    if directions is None:
        return out
    dS, dmu = directions
    dS = np.asarray(dS, dtype=float)
    D = dS.shape[0]
    dmu = np.zeros((D, d)) if dmu is None else np.asarray(dmu, dtype=float)
    dL00 = dS[:, 0, 0] / (2.0 * L00)                                                   # (D,)
    dLv0 = (dS[:, 1:, 0] - dL00[:, None] * Lv0[None, :]) / L00                          # (D, r)
    dSc = dS[:, 1:, 1:] - dLv0[:, :, None] * Lv0[None, None, :] - Lv0[None, :, None] * dLv0[:, None, :]
    dx0 = -(dmu[:, :1] + dL00[:, None] * x0[None, :]) / L00                              # (D, K): the knots fixed
    dlw = -x0[None, :] * dx0                  # d log of the unnormalised weights (the trapezoid's 1/L00 cancels)
    dw = w[None, :] * (dlw - (dlw @ w)[:, None])
    dm = dmu[:, None, 1:] + dLv0[:, None, :] * x0[None, :, None] + Lv0[None, None, :] * dx0[:, :, None]
    dc = (slope[None] @ dm[..., None])[..., 0]                                          # (D, K, m)
    if Q is not None:
        dc = dc + 0.5 * (Q.reshape(K_n * m, r * r) @ dSc.reshape(D, r * r).T).T.reshape(D, K_n, m)
        dslope = (Q.reshape(K_n, m * r, r)[None] @ dm[..., None]).reshape(D, K_n, m, r)
    dEf = dw @ c + np.swapaxes(dc, 1, 2) @ w
    dxb = dw @ x0 + dx0 @ w
    dxc = dx0 - dxb[:, None]
    dN = (dw * xc[None, :] + dxc * w[None, :]) @ (c - Ef) + np.swapaxes(dc - dEf[:, None, :], 1, 2) @ (w * xc)
    dV = dw @ (xc * xc) + 2.0 * dxc @ (w * xc)
    dbeta = (dN - beta[None, :] * dV[:, None]) / V
    dsbar = (dw @ slope.reshape(K_n, -1)).reshape(D, m, r)
    if Q is not None:
        dsbar = dsbar + np.tensordot(w, dslope, axes=([0], [1]))
    dK = np.empty((D,) + K.shape)
    dK[:, :, 0] = (dbeta - dsbar @ Lv0 - dLv0 @ sbar.T) / L00 - K[None, :, 0] * (dL00 / L00)[:, None]
    dK[:, :, 1:] = dsbar
    return out, dEf, dK
