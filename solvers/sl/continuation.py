"""Branches of statistical-linearization fixed points in speed: pseudo-arclength continuation, folds, jumps.

The fixed points of F(x, V) = log S(exp x; V) - x = 0 (x = log sigma, :mod:`railgen.solvers.sl.fixed_point`) form
curves in (x, V).  A branch is followed from a start speed by pseudo-arclength continuation: with u = (x, V/V_s),

* the tangent t solves [F_x F_mu; t_prev^T] t = [0; 1] (F_x exact, :meth:`~railgen.solvers.sl.statlin.
  EquivalentLinearization.log_jacobian`; F_mu by a difference in speed), normalised, oriented as before;
* the predictor is u + ds t, the corrector Newton's method on [F(u); t^T (u - u_pred)] = 0 (chord steps with the
  Jacobian of the last point, full steps when those stall);
* the step ds grows where the corrector converges at once, shrinks where it does not or where the tangent turns by
  more than ``max_turn`` (which keeps the corrector from jumping to a neighbouring branch).

The speed may turn back: a **fold** (two fixed points merge and vanish) is where the tangent's speed component
changes sign, located by regula falsi on the arclength.  Past a fold the branch comes back (an S-shaped branch, whose
upper part shows the hysteresis) or, if it leaves the speed range without returning, the solution **jumps**: the
condition is solved directly just past the fold's speed from the fold's rms values, and the branch it lands on is
followed on, and back in speed to its own fold (the hysteresis).  The gain tables are piecewise linear, so F has
kinks; folds at a kink are located the same way.

The solution at a requested speed is its **first passage**: the first point of the branch (in arclength from the
start) whose speed reaches it, solved there exactly.  That is the stationary solution a vehicle reaches when it
accelerates slowly, and what :func:`railgen.solvers.sl.statlin.statlin` and :func:`railgen.solvers.stability.sweep.stability_sweep`
both report, so the two agree at every speed.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..modes import asymptotically_stable
from .fixed_point import FixedPoint, SLStatus, ValueEnum, solve_fixed_point
from .wheel_rail_gains import OutOfTableError

__all__ = ["Branch", "BranchPoint", "Fold", "BranchEnd", "follow_branch"]


class BranchEnd(ValueEnum):
    """Why a branch stopped: ``reached`` (past the last requested speed), ``out_of_table`` (its rms values run off
    a gain table), ``turned_back`` (after a fold it left the speed range and no other branch was found),
    ``not_converged`` (the corrector failed at the smallest step), ``max_points``."""

    REACHED = "reached"
    OUT_OF_TABLE = "out_of_table"
    TURNED_BACK = "turned_back"
    NOT_CONVERGED = "not_converged"
    MAX_POINTS = "max_points"


@dataclass(frozen=True)
class BranchPoint:
    """A fixed point on a branch.

    Attributes
    ----------
    speed_mph : float
    sigma : numpy.ndarray
        rms values of the nonlinearity inputs (model order).
    arclength : float
        Position along the branch (in the (log sigma, V/V_s) norm).
    tangent_speed : float
        The unit tangent's speed component: positive while the branch runs up in speed.
    eigenvalues : numpy.ndarray
        The equivalent system's 2n eigenvalues.
    kind : str
        ``start``, ``step``, ``speed`` (a requested speed's first passage), ``fold``, ``jump``, ``crossing``.
    """

    speed_mph: float
    sigma: np.ndarray = field(repr=False)
    arclength: float
    tangent_speed: float
    eigenvalues: np.ndarray = field(repr=False)
    shapes: np.ndarray = field(repr=False)
    kind: str = "step"
    tangent: np.ndarray = field(default=None, repr=False)
    jacobian: np.ndarray = field(default=None, repr=False)
    residual: float = float("nan")

    @property
    def stable(self) -> bool:
        """Whether the equivalent system here is asymptotically stable."""
        return asymptotically_stable(self.eigenvalues)


@dataclass(frozen=True)
class Fold:
    """A fold of a branch: where its speed turns.

    Attributes
    ----------
    speed_mph : float
    turns : str
        ``back`` (the branch reached its largest speed there) or ``forward``.
    stable : bool
        Stability of the equivalent system at the fold.
    sigma : numpy.ndarray
    point : int
        Index of the fold's own point in :attr:`Branch.points`.
    """

    speed_mph: float
    turns: str
    stable: bool
    sigma: np.ndarray = field(repr=False)
    point: int = 0


@dataclass
class Branch:
    """A followed branch of SL fixed points (see the module docstring).

    Attributes
    ----------
    start_mph : float
    points : list of BranchPoint
        In arclength order, with the requested speeds' first passages (``kind == "speed"``) and the folds inserted.
    folds : list of Fold
    jumps : list of dict
        {from_mph, to_mph, status}: where the branch left the range after a fold and the direct solve landed.
    hysteresis : list of BranchPoint
        The jumped-to branch followed back in speed (empty without a jump).
    solutions : dict
        Requested speed -> FixedPoint of its first passage.
    end : BranchEnd
    notes : list of str
        What the continuation met on the way (closed curves of fixed points).
    """

    case: object = field(repr=False)
    start_mph: float
    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)
    jumps: list = field(default_factory=list)
    hysteresis: list = field(default_factory=list)
    solutions: dict = field(default_factory=dict)
    end: BranchEnd = BranchEnd.REACHED
    message: str = ""
    notes: list = field(default_factory=list)
    _follower: object = field(default=None, repr=False)

    def status_at(self, speed_mph: float) -> SLStatus:
        """The status at a requested speed: stable or unstable at its first passage, else why there is none."""
        fp = self.solutions.get(float(speed_mph))
        if fp is not None and fp.converged:
            sl = self.case.with_speed(float(speed_mph))
            lam = sl.equivalent_modes(sl.gains(fp.sigma))["eigenvalues"]
            return SLStatus.STABLE if asymptotically_stable(lam) else SLStatus.UNSTABLE
        return self._missing_status()

    def _missing_status(self) -> SLStatus:
        return {BranchEnd.OUT_OF_TABLE: SLStatus.OUT_OF_TABLE, BranchEnd.TURNED_BACK: SLStatus.FOLD}.get(
            self.end, SLStatus.NOT_CONVERGED)

    def summary(self) -> dict:
        """{start_mph, points, folds_mph, jumps, end}: how the speeds were reached."""
        return {"start_mph": self.start_mph, "points": len(self.points),
                "folds_mph": [round(f.speed_mph, 4) for f in self.folds],
                "jumps": list(self.jumps), "end": str(self.end), "notes": list(self.notes)}

    def result_at(self, speed_mph: float):
        """The :class:`~railgen.solvers.sl.statlin.StatlinResult` at a requested speed's first passage."""
        v = float(speed_mph)
        sl = self.case.with_speed(v)
        fp = self.solutions.get(v)
        if fp is not None and fp.converged:
            return sl.result(fp, branch=self.summary())
        status = self._missing_status()
        last = self.points[-1] if self.points else None
        reason = {SLStatus.FOLD: f"no fixed point on the branch at {v:g} mph: it folds back at "
                                 f"{self.folds[0].speed_mph:.2f} mph and no other branch was found"
                                 if self.folds else "the branch turned back",
                  SLStatus.OUT_OF_TABLE: "the branch runs off the gain tables (rms beyond the tabulated range) at "
                                         f"{last.speed_mph:.2f} mph" if last else self.message,
                  }.get(status, f"the continuation failed: {self.message}")
        sigma = last.sigma if last is not None else sl.initial_sigma()
        return sl.result(FixedPoint(sigma, False, 0, np.inf, [], sl.scheme, status == SLStatus.OUT_OF_TABLE,
                                    reason), status=status, message=reason, branch=self.summary())

    def refine_fold(self, k: int) -> BranchPoint:
        """Locate the fold at point ``k`` (``kind == "fold"``) precisely, replacing the estimate; returns it."""
        p, q = self.points[k - 1], self.points[k + 1]
        fine = _refine_fold(self._follower, p, q, q.arclength - p.arclength)
        fine = replace(fine, arclength=min(max(fine.arclength, p.arclength), q.arclength))
        self.points[k] = fine
        self.folds = [replace(fd, speed_mph=fine.speed_mph, stable=fine.stable, sigma=fine.sigma)
                      if fd.point == k else fd for fd in self.folds]
        return fine

    def point_between(self, k: int, s: float) -> BranchPoint:
        """The branch point at arclength ``s`` beyond point ``k`` (0 < s < the next point's distance)."""
        return self._follower.point_along(self.points[k], s)


class _Follower:
    """The numerical work of a branch: residuals, Jacobians, predictor-corrector steps."""

    def __init__(self, case, speed_scale_mph=100.0, tol=1e-9, step_tol=1e-6):
        self.case, self.scale, self.tol, self.step_tol = case, float(speed_scale_mph), tol, step_tol
        self._cache: dict = {}

    def at(self, speed_mph):
        sl = self._cache.get(speed_mph)
        if sl is None:
            if len(self._cache) > 8:
                self._cache.clear()
            sl = self._cache[speed_mph] = self.case.with_speed(speed_mph)
        return sl

    def F(self, u):
        x, v = u[:-1], u[-1] * self.scale
        if not v > 0 or not np.all(np.abs(x) < 50.0):      # rms values of e^50: far beyond any table
            return None
        try:
            c = self.at(v).computed_sigma(np.exp(x))
        except OutOfTableError:
            return None
        if not np.all(np.isfinite(c)) or np.any(c <= 0):
            return None
        return np.log(c) - x

    def jacobian(self, u):
        """(F, [F_x F_mu]) at u."""
        x, v = u[:-1], u[-1] * self.scale
        F, Fx = self.at(v).log_jacobian(x)
        h = 1e-6
        up = u.copy()
        up[-1] += h
        Fp = self.F(up)
        if Fp is None:
            up[-1] -= 2 * h
            Fp = self.F(up)
            h = -h
        return F, np.column_stack([Fx, (Fp - F) / h])

    @staticmethod
    def tangent(J, t_prev):
        A = np.vstack([J, t_prev])
        rhs = np.zeros(J.shape[1])
        rhs[-1] = 1.0
        try:
            t = np.linalg.solve(A, rhs)
        except np.linalg.LinAlgError:
            t = np.linalg.svd(J)[2][-1]
        t = t / np.linalg.norm(t)
        return t if t @ t_prev >= 0 else -t

    def correct(self, u_pred, t, J, max_iter=10, tol=None):
        """Newton on [F(u); t^T (u - u_pred)] = 0 from u_pred, with the Jacobian of the last point updated by
        Broyden's (good) rank-one formula; a fresh Jacobian when that stalls.  Returns (u, iterations, why_failed)."""
        try:
            B = np.linalg.inv(np.vstack([J, t]))                 # inverse of the augmented Jacobian
        except np.linalg.LinAlgError:
            return None, 0, "singular"
        tol = self.step_tol if tol is None else tol
        w = u_pred.copy()
        F = self.F(w)
        if F is None:
            return None, 1, "table"
        r = np.append(F, 0.0)
        best = float(np.max(np.abs(F)))
        fresh = False
        for it in range(1, max_iter + 1):
            if best < tol:
                return w, it, None
            dw = -B @ r
            w_new = w + dw
            F_new = self.F(w_new)
            if F_new is None:
                return None, it, "table"
            r_new = np.append(F_new, t @ (w_new - u_pred))
            res = float(np.max(np.abs(F_new)))
            if res > 0.9 * best:
                if fresh or res > 4.0 * best:
                    if res > 2.0 * best:
                        return None, it, "diverged"
                if not fresh:
                    fresh = True                               # stalls: Newton with a fresh Jacobian from here
                    try:
                        _, Jw = self.jacobian(w_new)
                        B = np.linalg.inv(np.vstack([Jw, t]))
                    except (OutOfTableError, np.linalg.LinAlgError):
                        return None, it, "table"
                    w, r, best = w_new, r_new, min(best, res)
                    continue
            dr = r_new - r
            Bdr = B @ dr
            denom = dw @ Bdr
            if abs(denom) > 1e-300:
                B = B + np.outer(dw - Bdr, dw @ B) / denom
            w, r, best = w_new, r_new, res
        return (w, max_iter, None) if best < tol else (None, max_iter, "slow")

    def point(self, u, t_prev, kind="step", arclength=0.0):
        """A BranchPoint at a corrected u, with its tangent (oriented along t_prev) and modes."""
        F, J = self.jacobian(u)
        t = self.tangent(J, t_prev)
        v = u[-1] * self.scale
        sl = self.at(v)
        sigma = np.exp(u[:-1])
        m = sl.equivalent_modes(sl.gains(sigma))
        return BranchPoint(float(v), sigma, float(arclength), float(t[-1]), m["eigenvalues"], m["shapes"], kind, t, J,
                           float(np.max(np.abs(F))))

    def u_of(self, p: BranchPoint):
        return np.append(np.log(p.sigma), p.speed_mph / self.scale)

    def point_along(self, p: BranchPoint, s: float, kind="crossing"):
        u, _, why = self.correct(self.u_of(p) + s * p.tangent, p.tangent, p.jacobian)
        if u is None:
            raise RuntimeError(f"the corrector failed between branch points ({why})")
        return self.point(u, p.tangent, kind, p.arclength + s)

    def solve_on_branch(self, speed_mph, x_init, J):
        """The fixed point at a speed next to a branch point: the corrector with the speed held (Broyden from the
        point's Jacobian), Newton if that fails."""
        e = np.zeros(len(x_init) + 1)
        e[-1] = 1.0
        u, its, _ = self.correct(np.append(x_init, speed_mph / self.scale), e, J, max_iter=20, tol=self.tol)
        if u is None:
            return self.solve_at(speed_mph, np.exp(x_init))
        F = self.F(u)
        return FixedPoint(np.exp(u[:-1]), True, its, float(np.max(np.abs(F))), [], "newton", False, "converged")

    def passage_along(self, p: BranchPoint, ds: float, speed_mph: float):
        """The fixed point where the branch from p (along its tangent, up to arclength ds) reaches a speed: Brent's
        method on the arclength for the corrected points' speed, then the solve at the speed from the nearest
        corrected point; None if it fails."""
        from scipy.optimize import brentq
        seen = {}

        def g(s):
            q = self.point_along(p, s) if s > 0 else p
            seen[s] = q
            return q.speed_mph - speed_mph

        try:
            if g(0.0) * g(ds) > 0:
                return None
            s = brentq(g, 0.0, ds, xtol=1e-10 * max(ds, 1e-300), maxiter=60)
        except (RuntimeError, OutOfTableError, ValueError):
            return None
        best = seen.get(s) or min(seen.values(), key=lambda q: abs(q.speed_mph - speed_mph))
        fp = self.solve_on_branch(speed_mph, np.log(best.sigma), best.jacobian)
        return fp if fp.converged else None

    def solve_at(self, speed_mph, sigma0):
        sl = self.at(speed_mph)
        return solve_fixed_point(sl, sigma0, "newton", tol=self.tol, max_iterations=40)


def follow_branch(case, speeds_mph, *, ds: float = 0.05, ds_max: float = 0.25, ds_min: float = 1e-5,
                  max_turn: float = 0.35, max_correction: float = 0.35, max_points: int = 3000, min_speed_mph: float | None = None,
                  speed_scale_mph: float = 100.0, jump_mph: float = 0.25, tol: float = 1e-9,
                  quick_folds: bool = True, natural_mph: float = 10.0) -> Branch:
    """Follow the branch of SL fixed points from ``case``'s speed up through ``speeds_mph``.

    Parameters
    ----------
    case : railgen.solvers.sl.statlin.StatisticalLinearization
        The case at the start speed (a speed with one stable fixed point); ``case.with_speed`` makes the others.
    speeds_mph : sequence of float
        Requested speeds (at or above the start); each gets its first-passage solution.
    ds, ds_max, ds_min : float
        Initial, largest and smallest arclength step in the (log sigma, V / ``speed_scale_mph``) norm.
    max_turn : float
        Largest angle [rad] between successive tangents; a larger turn halves the step.
    max_correction : float
        Largest distance of the corrected point from the predictor, as a share of the step; farther halves the step
        (with ``max_turn``, this keeps the corrector on the branch).
    max_points : int
    min_speed_mph : float, optional
        A branch that turns back below this speed has left the range (default: half the start speed).
    speed_scale_mph : float
        V_s of the arclength norm.
    jump_mph : float
        Past a fold that does not come back, the direct solve is made this far beyond the fold's speed.
    tol : float
        Convergence on ``max |F|`` of the requested speeds' solutions (the branch's own points: 1e-6).
    quick_folds : bool
        Locate the folds by one corrected linear estimate (default; :meth:`Branch.refine_fold` refines one) rather
        than by regula falsi to 1e-6 in arclength.
    natural_mph : float
        Where the branch is smooth, step by up to this much speed at a time with the speed held (a natural step:
        accepted only if it converges at once, next to its predictor, without a fold or a turn); 0 for arclength
        steps only.

    Returns
    -------
    Branch
    """
    fol = _Follower(case, speed_scale_mph, tol)
    v0 = float(case.speed_mph)
    targets = sorted({float(v) for v in speeds_mph})
    if targets and targets[0] < v0 - 1e-12:
        raise ValueError(f"requested speeds below the branch's start ({targets[0]:g} < {v0:g} mph): start lower")
    v_min = 0.5 * v0 if min_speed_mph is None else float(min_speed_mph)
    br = Branch(case, v0, _follower=fol)
    fp0 = solve_fixed_point(case, case.initial_sigma(), "newton", tol=tol, max_iterations=60)
    if not fp0.converged:
        br.end = BranchEnd.OUT_OF_TABLE if fp0.out_of_table else BranchEnd.NOT_CONVERGED
        br.message = f"no fixed point at the start speed {v0:g} mph: {fp0.message}"
        return br
    t = np.zeros(len(fp0.sigma) + 1)
    t[-1] = 1.0
    u = np.append(np.log(fp0.sigma), v0 / fol.scale)
    p = fol.point(u, t, "start")
    br.points.append(p)
    for v in targets:
        if abs(v - v0) < 1e-12:
            br.solutions[v] = fp0
    record = v0
    pending = [v for v in targets if v > record]
    visited, tangents = [u.copy()], [p.tangent]
    wait = 0
    s_total = 0.0
    last_fail = None
    while pending and len(br.points) < max_points:
        p = br.points[-1]
        u = fol.u_of(p)
        wait -= 1
        if natural_mph > 0 and p.kind != "fold" and wait <= 0:
            q, its = _natural_step(fol, p, min(pending[0], p.speed_mph + natural_mph), max_turn)
            if q is None and pending[0] - p.speed_mph > 1.0:
                q, its = _natural_step(fol, p, p.speed_mph + 0.5 * min(pending[0] - p.speed_mph, natural_mph),
                                       max_turn)
            wait = 0 if q is not None else 10          # not smooth here: arclength steps for a while
            if q is not None:
                # a smooth stretch: the speed itself parameterizes the branch (no fold, no turn, on the predictor)
                if q.speed_mph in pending:
                    br.solutions[q.speed_mph] = FixedPoint(q.sigma, True, its, q.residual, [], "newton", False,
                                                           "converged")
                    pending = [v for v in pending if v > q.speed_mph]
                record = max(record, q.speed_mph)
                s_total = q.arclength
                br.points.append(q)
                visited.append(fol.u_of(q))
                tangents.append(q.tangent)
                continue
        step = None
        rough = None
        while ds >= ds_min:
            u_pred = u + ds * p.tangent
            u1, its, why = fol.correct(u_pred, p.tangent, p.jacobian)
            if u1 is not None:
                try:
                    q = fol.point(u1, p.tangent, "step", s_total + ds)
                except OutOfTableError:
                    u1, why = None, "table"
            if u1 is not None:
                turn = float(np.arccos(np.clip(q.tangent @ p.tangent, -1.0, 1.0)))
                far = float(np.linalg.norm(u1 - u_pred)) / ds
                metric = max(turn / max_turn, far / max_correction)
                # a smooth branch turns, and leaves its tangent, in proportion to the step; where halving the step
                # does not reduce that, the step crosses a kink of the piecewise-linear gain tables: take it
                if metric <= 1.0 or (rough is not None and metric > 0.6 * rough) or ds <= 4 * ds_min:
                    step = (q, its, metric)
                    break
                rough, why = metric, "turn"
            last_fail = why
            ds *= 0.5
        if step is None:
            br.end = BranchEnd.OUT_OF_TABLE if last_fail == "table" else BranchEnd.NOT_CONVERGED
            br.message = f"the corrector failed at {p.speed_mph:.3f} mph ({last_fail})"
            break
        q, its, metric = step
        s_total += ds
        # the requested speeds this step reaches for the first time
        if q.speed_mph > record:
            for v in [v for v in pending if v <= q.speed_mph]:
                a = (v - p.speed_mph) / (q.speed_mph - p.speed_mph)
                x_init = (1 - a) * np.log(p.sigma) + a * np.log(q.sigma)
                fp = fol.solve_on_branch(v, x_init, p.jacobian)
                if not fp.converged:                         # along the arclength, where the speed reaches v
                    fp = fol.passage_along(p, ds, v) or fp
                br.solutions[v] = fp
                if fp.converged:
                    uv = np.append(np.log(fp.sigma), v / fol.scale)
                    pv = fol.point(uv, p.tangent, "speed", p.arclength + a * ds)
                    br.points.append(replace(pv, speed_mph=v))          # the requested speed, exactly
            pending = [v for v in pending if v > q.speed_mph]
            record = q.speed_mph
        if np.sign(q.tangent_speed) != np.sign(p.tangent_speed) and p.tangent_speed != 0:
            fold = _refine_fold(fol, p, q, ds, iterations=1 if quick_folds else 12)
            br.folds.append(Fold(fold.speed_mph, "back" if p.tangent_speed > 0 else "forward", fold.stable,
                                 fold.sigma, len(br.points) - 1))
            br.points.append(fold)
        br.points.append(q)
        uq = fol.u_of(q)
        if len(visited) > 8:
            near = np.linalg.norm(np.array(visited[:-8]) - uq, axis=1)
            k_near = int(np.argmin(near))
            if near[k_near] < 0.25 * ds and tangents[k_near] @ q.tangent > 0.9:
                # the branch came back onto itself: a closed curve of fixed points (the continuation passed onto it
                # where it touches the branch, at a kink); the remaining speeds are reached by a jump past the
                # highest speed it reached
                br.notes.append(f"a closed curve of fixed points at {q.speed_mph:.2f} mph")
                if _jump(fol, br, jump_mph, targets) is None:
                    br.end = BranchEnd.NOT_CONVERGED
                    br.message = (f"the branch closes on itself at {q.speed_mph:.3f} mph (a closed curve of fixed "
                                  "points) and no fixed point was found past it")
                    break
                pending = [v for v in pending if v not in br.solutions]
                record = max(record, br.points[-1].speed_mph)
                s_total = br.points[-1].arclength
                ds = 0.05
                visited, tangents = [], []
                continue
        visited.append(uq)
        tangents.append(q.tangent)
        # the turn and the correction grow in proportion to the step: aim the next one at 0.8 of their limits
        grow = min(2.0, max(0.5, 0.8 / max(metric, 0.05))) * (0.7 if its > 5 else 1.0)
        ds = min(ds * grow, ds_max)
        if q.speed_mph < v_min and pending:
            # the branch left the range after a fold: jump past the highest fold
            jumped = _jump(fol, br, jump_mph, targets)
            if jumped is None:
                br.end = BranchEnd.TURNED_BACK
                br.message = f"the branch turned back at {record:.3f} mph and left the range"
                break
            pending = [v for v in pending if v not in br.solutions]
            record = max(record, br.points[-1].speed_mph)
            s_total = br.points[-1].arclength
            ds = 0.05
    else:
        if pending:
            br.end = BranchEnd.MAX_POINTS
            br.message = f"stopped after {max_points} points at {br.points[-1].speed_mph:.3f} mph"
    br.points.sort(key=lambda pt: pt.arclength)
    index = {id(pt.sigma): k for k, pt in enumerate(br.points) if pt.kind == "fold"}
    br.folds = [replace(f, point=index[id(f.sigma)]) for f in br.folds]
    return br


def _natural_step(fol: _Follower, p: BranchPoint, v: float, max_turn: float):
    """A step to speed v with the speed held: the tangent's predictor, Broyden's corrector from p's Jacobian.
    Accepted (returned) only where the branch is smooth there: the corrector converges in a few iterations next to
    the predictor, the speed keeps increasing (no fold), the tangent turns by less than ``max_turn``, and the
    Jacobian's determinant keeps its sign; otherwise None (the arclength steps take over).  Returns (point,
    corrector iterations)."""
    if not p.tangent_speed > 0.05 or not v > p.speed_mph:
        return None, 0
    dmu = (v - p.speed_mph) / fol.scale
    u_pred = fol.u_of(p) + (dmu / p.tangent[-1]) * p.tangent
    u_pred[-1] = v / fol.scale
    e = np.zeros(len(u_pred))
    e[-1] = 1.0
    u, its, _ = fol.correct(u_pred, e, p.jacobian, max_iter=8, tol=fol.tol)
    if u is None:
        return None, 0
    jump = np.linalg.norm(u - u_pred)
    if jump > 0.35 * np.linalg.norm(u_pred - fol.u_of(p)) + 1e-6:
        return None, 0
    try:
        q = fol.point(u, p.tangent, "speed", p.arclength + float(np.linalg.norm(u - fol.u_of(p))))
    except OutOfTableError:
        return None, 0
    turn = float(np.arccos(np.clip(q.tangent @ p.tangent, -1.0, 1.0)))
    if not q.tangent_speed > 0 or turn > max_turn or \
            np.sign(np.linalg.det(q.jacobian[:, :-1])) != np.sign(np.linalg.det(p.jacobian[:, :-1])):
        return None, 0
    return replace(q, speed_mph=float(v)), its


def _refine_fold(fol: _Follower, p: BranchPoint, q: BranchPoint, ds: float, iterations: int = 12) -> BranchPoint:
    """The fold between p and q: regula falsi (Illinois) on the arclength for a zero of the tangent's speed
    component, keeping the extreme speed seen (one iteration: the linear estimate, corrected)."""
    a, b, ga, gb = 0.0, ds, p.tangent_speed, q.tangent_speed
    best = q if (q.speed_mph > p.speed_mph) == (p.tangent_speed > 0) else p
    side = 0
    for _ in range(iterations):
        s = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
        s = min(max(s, a + 0.05 * (b - a)), b - 0.05 * (b - a))
        try:
            m = fol.point_along(p, s, "fold")
        except (RuntimeError, OutOfTableError):
            break
        if (m.speed_mph > best.speed_mph) == (p.tangent_speed > 0):
            best = m
        gm = m.tangent_speed
        if np.sign(gm) == np.sign(ga):
            a, ga = s, gm
            if side == -1:
                gb *= 0.5
            side = -1
        else:
            b, gb = s, gm
            if side == 1:
                ga *= 0.5
            side = 1
        if (b - a) < 1e-6 or abs(gm) < 1e-6:
            break
    return BranchPoint(best.speed_mph, best.sigma, best.arclength, 0.0, best.eigenvalues, best.shapes, "fold",
                       best.tangent, best.jacobian, best.residual)


def _jump(fol: _Follower, br: Branch, jump_mph: float, targets) -> BranchPoint | None:
    """Past the highest speed the branch reached (its highest fold), solve directly from the rms values there; on
    success the landing point starts the branch anew (the hysteresis is its continuation back in speed, stored in
    ``br.hysteresis``)."""
    fold = max((p for p in br.points if p.kind != "jump"), key=lambda p: p.speed_mph, default=None)
    if fold is None:
        return None
    for k in range(5):                  # just past it first; farther if no fixed point is found there
        v = fold.speed_mph + jump_mph * 2**k
        fp = fol.solve_at(v, fold.sigma)
        if fp.converged:
            break
    else:
        return None
    t = np.zeros(len(fp.sigma) + 1)
    t[-1] = 1.0
    u = np.append(np.log(fp.sigma), v / fol.scale)
    land = fol.point(u, t, "jump", br.points[-1].arclength + 1.0)
    br.jumps.append({"from_mph": round(fold.speed_mph, 4), "to_mph": v,
                     "status": str(SLStatus.STABLE if land.stable else SLStatus.UNSTABLE)})
    br.hysteresis = _follow_back(fol, land, fold.speed_mph)
    br.points.append(land)
    for w in targets:
        if fold.speed_mph < w <= v and w not in br.solutions:
            br.solutions[w] = fol.solve_at(w, fp.sigma)
    return land


def _follow_back(fol: _Follower, start: BranchPoint, below_mph: float, max_points=400) -> list:
    """The jumped-to branch followed down in speed until it folds forward (the lower end of the hysteresis)."""
    t = -start.tangent if start.tangent_speed > 0 else start.tangent
    p = BranchPoint(start.speed_mph, start.sigma, 0.0, float(t[-1]), start.eigenvalues, start.shapes, "jump", t,
                    start.jacobian)
    out, ds = [p], 0.05
    while len(out) < max_points and ds > 1e-5:
        u1, its, _ = fol.correct(fol.u_of(p) + ds * p.tangent, p.tangent, p.jacobian)
        if u1 is None:
            ds *= 0.5
            continue
        try:
            q = fol.point(u1, p.tangent, "step", p.arclength + ds)
        except OutOfTableError:
            ds *= 0.5
            continue
        out.append(q)
        if q.tangent_speed > 0 or q.speed_mph < 0.5 * below_mph:
            break
        p, ds = q, min(ds * 1.5, 0.25)
    return out
