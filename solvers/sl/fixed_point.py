"""The statistical-linearization condition as a system of equations, and the schemes that solve it.

The rms values sigma of the nonlinearity inputs are self-consistent when the equivalent-linear system built with
the gains at sigma reproduces them through the spectral integral (4.23)-(4.25): sigma = S(sigma).  In log
coordinates x = log sigma this is the system

    F(x) = log S(exp x) - x = 0,

which exists for any equivalent system without poles on the imaginary axis (the integral of |H|^2 does not need a
stable system, which is how the thesis's program evaluates Figure 6.3 past the critical speed).  An intermediate
iterate is never a verdict: stability is judged at the solution only (:class:`SLStatus`).

Schemes
-------
``newton``
    From a far start, Anderson iterations (cheap, no Jacobian) to a residual of 0.02; then damped Newton on F with
    the exact Jacobian (adjoint of the stacked frequency solves, see
    :meth:`railgen.solvers.sl.statlin.EquivalentLinearization.log_jacobian`), an Armijo line search that also backs off
    from rms values beyond a gain table, and a Levenberg-Marquardt step when the Newton step does not descend (the
    gain tables are piecewise linear, so F has kinks).
``anderson``
    Anderson acceleration of the fixed-point map in log sigma, safeguarded (restart from the best iterate), handing
    over to the thesis scheme when it stalls.
``thesis``
    The scheme of the listing in Appendix C (4.26)-(4.27): first step 1.1 sigma, then per input the secant factor
    SP = 1 / (1 - d sigma_c / d sigma) with its sign, bounded in magnitude to [``thesis_bounds``], the step
    sigma_c - sigma limited to sigma, sigma_{n+1} = sigma_n + SP (sigma_c - sigma_n).
"""
from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np

from .wheel_rail_gains import OutOfTableError

__all__ = ["SLStatus", "FixedPoint", "solve_fixed_point", "SCHEMES"]

#: the iteration schemes (see the module docstring)
SCHEMES = ("newton", "anderson", "thesis")


class ValueEnum(str, enum.Enum):
    """An enumeration whose members are their string values (printed and stored in JSON as such)."""

    def __str__(self) -> str:
        return self.value


class SLStatus(ValueEnum):
    """The outcome of a statistical linearization at one speed (a value to branch on, printed as its name).

    ``stable``
        A fixed point exists and the equivalent-linear system there is asymptotically stable: a stationary response.
    ``unstable``
        A fixed point exists, but the equivalent system has an eigenvalue with a positive real part: past the
        critical speed, the SL answer is not a stationary response.
    ``fold``
        No fixed point on the followed branch at this speed: the branch turned back at a fold below it and no other
        branch was found.
    ``not_converged``
        The solver did not find a fixed point (the residual is reported).
    ``out_of_table``
        The rms values the fixed point needs lie beyond the gain tables (the wheelset runs beyond the tabulated
        flange range); nothing is clamped.
    """

    STABLE = "stable"
    UNSTABLE = "unstable"
    FOLD = "fold"
    NOT_CONVERGED = "not_converged"
    OUT_OF_TABLE = "out_of_table"


@dataclass(frozen=True)
class FixedPoint:
    """The result of :func:`solve_fixed_point` (no verdict on stability: that is taken at the solution).

    Attributes
    ----------
    sigma : numpy.ndarray
        The solution (or the best iterate when not converged).
    converged : bool
    iterations : int
        Evaluations of the spectral integral that moved the iterate (Newton: Jacobian evaluations).
    residual : float
        max_i |log sigma_c,i - log sigma_i| at ``sigma``.
    history : list of float
        The residual per iteration.
    scheme : str
    out_of_table : bool
        Whether the iteration was held back by a gain table's range (with ``converged`` False: the fixed point
        lies beyond the tables).
    message : str
    """

    sigma: np.ndarray
    converged: bool
    iterations: int
    residual: float
    history: list = field(default_factory=list)
    scheme: str = "newton"
    out_of_table: bool = False
    message: str = ""


def solve_fixed_point(problem, sigma0, scheme: str = "newton", *, tol: float | None = None,
                      max_iterations: int = 60, thesis_bounds=(0.01, 1.0)) -> FixedPoint:
    """Solve sigma = S(sigma) for one equivalent-linear problem.

    Parameters
    ----------
    problem : railgen.solvers.sl.statlin.EquivalentLinearization
        Provides ``computed_sigma(sigma)`` and ``log_jacobian(x)``.
    sigma0 : array_like
        Starting rms values (positive).
    scheme : {"newton", "anderson", "thesis"}
    tol : float, optional
        Convergence on ``max |log sigma_c - log sigma|`` (about the relative difference); default 1e-9 for Newton,
        1e-4 for the iterations (the thesis's program stops on the difference between guessed and computed rms).
    max_iterations : int
    thesis_bounds : (float, float)
        Bounds on ``|SP|`` of the thesis scheme: the listing's 0.01 and its input deck's 1.00 (the text of 4.27 gives
        0.1 as an example of the lower one).

    Returns
    -------
    FixedPoint
    """
    if scheme not in SCHEMES:
        raise ValueError(f"unknown iteration scheme {scheme!r}; known schemes: {', '.join(SCHEMES)}")
    sigma0 = np.asarray(sigma0, dtype=float)
    if not np.all(np.isfinite(sigma0)) or np.any(sigma0 <= 0):
        raise ValueError(f"the starting rms values must be positive and finite, got {sigma0}")
    if scheme == "newton":
        return _newton(problem, sigma0, 1e-9 if tol is None else tol, max_iterations)
    tol = 1e-4 if tol is None else tol
    if scheme == "thesis":
        return _thesis(problem, sigma0, tol, max_iterations, thesis_bounds)
    first = _anderson(problem, sigma0, tol, max_iterations)
    if first.converged or first.out_of_table:
        return first
    # Anderson stalled: the thesis scheme's per-input bounded steps do not cycle
    second = _thesis(problem, first.sigma, tol, max_iterations, thesis_bounds)
    note = " (Anderson stalled; finished with the thesis scheme (4.26)-(4.27))"
    return FixedPoint(second.sigma, second.converged, first.iterations + second.iterations, second.residual,
                      first.history + second.history, "anderson", second.out_of_table, second.message + note)


def _residual(problem, x, notes=None):
    """F(x) = log S(exp x) - x, or None beyond a table (the flag says so; ``notes`` collects the tables' words)."""
    if not np.all(np.abs(x) < 50.0):
        return None
    try:
        c = problem.computed_sigma(np.exp(x))
    except OutOfTableError as exc:
        if notes is not None:
            notes.append(str(exc))
        return None
    if not np.all(np.isfinite(c)) or np.any(c <= 0):
        return None
    return np.log(c) - x


def _newton(problem, sigma0, tol, max_iterations, warm=0.02) -> FixedPoint:
    history, hit_table, notes = [], False, []
    # a far start: cheap Anderson iterations (no Jacobian) until the residual is below ``warm``, then Newton
    pre = _anderson(problem, sigma0, warm, 15) if warm else None
    done = 0
    if pre is not None and (pre.converged or (pre.history and pre.residual < 0.5 * pre.history[0])):
        # Newton from where Anderson got to, also when it stopped short of ``warm`` having gained (a start far
        # off, whose first Newton steps are capped at a factor e per rms value and each costs a Jacobian)
        sigma0, history, done = pre.sigma, list(pre.history), pre.iterations
    x = np.log(sigma0)
    try:
        F, J = problem.log_jacobian(x)
    except OutOfTableError as exc:
        return FixedPoint(sigma0, False, 0, np.inf, [], "newton", True, f"the starting rms values are outside a "
                          f"gain table: {exc}")
    it = 0
    for it in range(1, max_iterations + 1):
        res = float(np.max(np.abs(F)))
        history.append(res)
        if res < tol:
            return FixedPoint(np.exp(x), True, done + it, res, history, "newton", hit_table, "converged")
        f2 = float(F @ F)
        accepted = None
        for _attempt in range(2):
            try:
                dx = np.linalg.solve(J, -F)
            except np.linalg.LinAlgError:
                dx = np.linalg.lstsq(J, -F, rcond=None)[0]
            big = np.max(np.abs(dx))
            if big > 1.0:                                      # at most a factor e per step in any rms value
                dx = dx / big
            lam = 1.0
            while lam >= 1.0 / 64:
                Fn = _residual(problem, x + lam * dx, notes)
                if Fn is None:
                    hit_table = True
                elif Fn @ Fn <= (1.0 - 1e-4 * lam) * f2:
                    accepted = x + lam * dx
                    break
                lam *= 0.5
            # a problem whose Jacobian was a quasi-Newton update gives a fresh one for a second try
            fresh = None if accepted is not None or not hasattr(problem, "refresh_jacobian") else \
                problem.refresh_jacobian(x)
            if fresh is None:
                break
            F, J = fresh
        if accepted is None:
            # at a kink of the gains (a table row, the Coulomb lock-up) the one-sided Jacobians' Newton steps
            # (a semismooth Newton step) usually descend where the averaged one does not
            for side in (1, -1):
                try:
                    _, Js = problem.log_jacobian(x, side=side)
                    step = np.linalg.solve(Js, -F)
                except (OutOfTableError, np.linalg.LinAlgError, TypeError):
                    continue
                big = np.max(np.abs(step))
                step = step / big if big > 1.0 else step
                Fn = _residual(problem, x + step, notes)
                if Fn is not None and Fn @ Fn <= (1.0 - 1e-4) * f2:
                    accepted = x + step
                    break
        if accepted is None:
            # Levenberg-Marquardt steps of growing damping: a descent direction for |F|^2 even at a kink
            g = J.T @ F
            JTJ = J.T @ J
            mu = 1e-3 * max(np.max(np.diag(JTJ)), 1e-12)
            for _ in range(12):
                step = np.linalg.solve(JTJ + mu * np.eye(len(x)), -g)
                Fn = _residual(problem, x + step, notes)
                if Fn is None:
                    hit_table = True
                elif Fn @ Fn < f2:
                    accepted = x + step
                    break
                mu *= 10.0
        if accepted is None:
            return FixedPoint(np.exp(x), False, done + it, res, history, "newton", hit_table,
                              f"did not converge: no step reduces the residual {res:.3g}"
                              + (f" (held back by a gain table's range: {notes[-1]})" if notes else
                                 " (held back by a gain table's range)" if hit_table else ""))
        x = accepted
        try:
            F, J = problem.log_jacobian(x)
        except OutOfTableError:                      # the line search checked this point; only a race could fail
            return FixedPoint(np.exp(x), False, done + it, res, history, "newton", True, "beyond a gain table")
    res = float(np.max(np.abs(F)))
    return FixedPoint(np.exp(x), res < tol, done + it, res, history, "newton", hit_table,
                      "converged" if res < tol else f"did not converge in {max_iterations} iterations (residual "
                      f"{res:.3g})")


def _evaluate(problem, sigma):
    """One evaluation of the iterations: (sigma_c, residual, None), or (None, None, (out_of_table, message))."""
    try:
        c = problem.computed_sigma(sigma)
    except OutOfTableError:
        return None, None, (True, "did not converge: the iteration left a gain table")
    if not np.all(np.isfinite(c)):
        return None, None, (False, "did not converge: the variance integral is not finite")
    return c, float(np.max(np.abs(np.log(np.maximum(c, 1e-300)) - np.log(sigma)))), None


def _thesis(problem, sigma0, tol, max_iterations, bounds) -> FixedPoint:
    """The listing's scheme (Appendix C, 'ITERATION SCHEME FOR CONVERGENCE'), with its names in the comments."""
    lo, hi = bounds
    rsig = np.array(sigma0, dtype=float)            # RSIG: the guess
    sig = gc = None                                  # SIG, GC: the previous guess and computed values
    sp = np.ones_like(rsig)                          # SP: kept where its denominator vanishes
    best, best_res, history = rsig.copy(), np.inf, []
    for it in range(1, max_iterations + 1):
        rms, res, failed = _evaluate(problem, rsig)                # RMS: the computed values
        if failed:
            return FixedPoint(best, False, it, best_res, history, "thesis", *failed)
        history.append(res)
        if res < best_res:
            best, best_res = rsig.copy(), res
        if res < tol:
            return FixedPoint(rms, True, it, res, history, "thesis", False, "converged")
        if sig is None:                              # first iteration: GC = RMS, SIG = RSIG, RSIG = 1.1 RSIG
            gc, sig, rsig = rms, rsig, 1.1 * rsig
            continue
        den = (rsig - sig) - (rms - gc)
        ok = den != 0.0
        sp = np.where(ok, (rsig - sig) / np.where(ok, den, 1.0), sp)          # (4.27), the secant derivative
        sp = np.where(np.abs(sp) > hi, hi * np.sign(sp), sp)                  # |SP| <= EPS, sign kept
        sp = np.where(np.abs(sp) < lo, lo * np.where(sp < 0, -1.0, 1.0), sp)  # |SP| >= 0.01, sign kept
        gc, sig = rms, rsig
        diff = rms - rsig
        diff = np.where(np.abs(diff) > rsig, np.sign(diff) * rsig, diff)      # the step limited to sigma
        rsig = rsig + sp * diff                                                # (4.26)
        rsig = np.where(rsig == 0.0, 0.5 * (sig + rms), rsig)
    return FixedPoint(best, False, max_iterations, best_res, history, "thesis", False,
                      f"did not converge in {max_iterations} iterations (residual {best_res:.3g})")


def _anderson(problem, sigma0, tol, max_iterations, memory=3, beta=0.5, stall=20) -> FixedPoint:
    """Anderson acceleration (type II, mixing beta) of x -> log sigma_c(exp x), restarted when it stalls; an
    extrapolation that doubles the residual is dropped and the iteration restarts from the best iterate."""
    sigma = np.array(sigma0, dtype=float)
    best, best_res, best_it, best_c = sigma.copy(), np.inf, 0, sigma
    xs, fs, history = [], [], []
    for it in range(1, max_iterations + 1):
        c, res, failed = _evaluate(problem, sigma)
        if failed:
            return FixedPoint(best, False, it, best_res, history, "anderson", *failed)
        history.append(res)
        if res < best_res:
            best, best_res, best_it, best_c = sigma.copy(), res, it, c
        if res < tol:
            return FixedPoint(c, True, it, res, history, "anderson", False, "converged")
        if res > 2.0 * best_res:
            xs.clear()
            fs.clear()
            if it - best_it > stall:
                return FixedPoint(best, False, it, best_res, history, "anderson", False,
                                  f"did not converge: no progress in {stall} iterations (residual {best_res:.3g})")
            sigma = best * (best_c / best) ** 0.5
            continue
        x, f = np.log(sigma), np.log(c) - np.log(sigma)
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
        sigma = np.exp(x + np.clip(x_new - x, -0.7, 0.7))
    return FixedPoint(best, False, max_iterations, best_res, history, "anderson", False,
                      f"did not converge in {max_iterations} iterations (residual {best_res:.3g})")
