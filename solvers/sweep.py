"""Stability against speed: the least damped mode of the equivalent-linear system and the critical speed.

At each speed the gains are either the SL-converged ones (nonlinear analysis) or fixed (a purely linear analysis).
The least damped mode is followed from speed to speed by its mode shape (modal assurance criterion), so a change of
the mode that is least damped is reported, not hidden.  The critical speed is found by bracketing the sign change of
the mode's real part on the sweep and refining it with Brent's method, not read off the grid.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.optimize import brentq

from .parallel import cached_model, run_cases
from .stability import least_damped_mode, modes
from .statlin import StatisticalLinearization

__all__ = ["StabilitySweep", "stability_sweep", "mac"]


def speed_range(speeds_mph) -> list:
    """The speeds of a sweep as floats; fewer than two, not increasing or not positive is an error."""
    speeds = [float(v) for v in speeds_mph]
    if len(speeds) < 2 or np.any(np.diff(speeds) <= 0) or speeds[0] <= 0:
        raise ValueError(f"the speed range must hold at least two increasing positive speeds, got {speeds}")
    return speeds


def mac(a, b) -> float:
    """Modal assurance criterion |a^H b|^2 / (|a|^2 |b|^2) of two complex mode shapes."""
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


@dataclass(frozen=True)
class StabilitySweep:
    """Least damped mode against speed.

    Attributes
    ----------
    inputs : dict
    speeds_mph : list of float
    least_damped : list of dict
        Per speed: {real, imag, damping_ratio, frequency_hz, converged, mode_change}.
    critical_speed_mph : float or None
        Where the least damped mode's real part crosses zero (None when it does not in the range).
    mode_changes : list of float
        Speeds at which a different mode became the least damped one.
    eigenvalues : list
        Per speed, every eigenvalue of the equivalent-linear system (None without gains): the root locus.
    mode_shapes : list
        Per speed, the least damped mode's shape {dof: {magnitude, phase_deg}} (None without gains).
    """

    inputs: dict
    speeds_mph: list
    least_damped: list
    critical_speed_mph: float | None
    mode_changes: list = field(default_factory=list)
    eigenvalues: list = field(default_factory=list, repr=False)
    mode_shapes: list = field(default_factory=list, repr=False)

    def to_dict(self, eigenvalues: bool = False) -> dict:
        """JSON-ready dict; ``eigenvalues`` adds every speed's eigenvalues as (re, im) pairs (the root locus)."""
        d = {k: v for k, v in asdict(self).items() if k not in ("eigenvalues", "mode_shapes")}
        d["inputs"] = {k: v for k, v in d["inputs"].items() if k != "geometry"}
        if eigenvalues:
            d["eigenvalues"] = [None if e is None else [[float(z.real), float(z.imag)] for z in e]
                                for e in self.eigenvalues]
        return d

    def to_xarray(self):
        """Least damped mode against speed as an ``xarray.Dataset``."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("to_xarray needs xarray: pip install xarray (or railgen[test])") from None
        col = lambda k: ("speed_mph", np.array([np.nan if r[k] is None else r[k] for r in self.least_damped]))  # noqa
        return xr.Dataset({k: col(k) for k in ("real", "imag", "damping_ratio", "frequency_hz")},
                          coords={"speed_mph": np.array(self.speeds_mph)},
                          attrs={"critical_speed_mph": self.critical_speed_mph if self.critical_speed_mph else -1})

    def plot(self, ax=None):
        """Damping ratio of the least damped mode against speed, with the critical speed marked."""
        import matplotlib
        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        z = [np.nan if r["damping_ratio"] is None else r["damping_ratio"] for r in self.least_damped]
        ax.plot(self.speeds_mph, z, "o-")
        ax.axhline(0.0, color="k", lw=0.5)
        if self.critical_speed_mph:
            ax.axvline(self.critical_speed_mph, color="r", ls="--", label=f"critical {self.critical_speed_mph:.1f} mph")
            ax.legend()
        ax.set_xlabel("speed [mph]")
        ax.set_ylabel("damping ratio of the least damped mode")
        return ax


def _analyse(model, speed, gains_mode, options, fixed_gains, sigma0=None):
    sl = StatisticalLinearization(model, speed_mph=speed, **options)
    if gains_mode == "fixed":
        gains, converged, msg = fixed_gains, True, "fixed gains"
    else:
        # the iteration only: the sweep needs the gains and the modes, not the spectra of a full result
        sigma, converged, _, _, msg = sl.fixed_point(sigma0)
        last = sl.__dict__.get("_last_response")
        if converged and last is not None:
            gains = last[0]
        else:
            try:
                gains = sl.gains(sigma)
            except ValueError:
                return None, False, msg
    M, C, K = sl.matrices(gains)[:3]
    out = modes(M, C, K, model.coordinates)
    if gains_mode != "fixed" and converged and np.max(out["eigenvalues"].real) >= 0:
        converged, msg = False, "no stationary solution: the equivalent linear system is unstable (hunting)"
    out["sigma"] = sigma if (gains_mode != "fixed" and converged) else None
    return out, converged, msg


def _sweep_point(case):
    """One speed of a sweep (a task of :func:`railgen.solvers.parallel.run_cases`): (modes, converged, message)."""
    model = cached_model(case["model"]) if isinstance(case["model"], str) else case["model"]
    return _analyse(model, case["speed"], case["gains"], case["options"], case["fixed_gains"])


def stability_sweep(model, speeds_mph, gains="statlin", fixed_gains=None, workers: int | None = 1, scheduler=None,
                    progress=None, **options) -> StabilitySweep:
    """Least damped mode and critical speed over a speed range.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
        Increasing speeds; at least two.
    gains : {"statlin", "fixed"}
        SL-converged gains at each speed, or ``fixed_gains`` (a linear analysis).
    workers, scheduler, progress
        Where the speeds run (:func:`railgen.solvers.parallel.run_cases`): in this process (``workers=1``, the
        default), on local processes, or on a Dask cluster; the results are the same.  The critical speed's
        refinement runs here, from the sweep's stationary solution at the last stable speed.
    **options
        Passed to :class:`railgen.solvers.statlin.StatisticalLinearization` (profile, pdf, track_class, grid, ...).

    Returns
    -------
    StabilitySweep
    """
    speeds = speed_range(speeds_mph)
    if gains == "fixed" and fixed_gains is None:
        raise ValueError("a fixed-gain sweep needs fixed_gains")
    rows, changes, branch, eigs, shapes = [], [], [], [], []
    prev_shape = None
    here = workers == 1 and scheduler is None
    cases = [{"model": model if here else str(model.folder), "speed": v, "gains": gains, "options": options,
              "fixed_gains": fixed_gains} for v in speeds]
    points = run_cases(_sweep_point, cases, workers=workers, scheduler=scheduler, progress=progress,
                       desc=f"{model.name} speeds")
    for v, (m, converged, msg) in zip(speeds, points):
        branch.append(None if m is None else m.get("sigma"))
        eigs.append(None if m is None else np.asarray(m["eigenvalues"]))
        if m is None:
            shapes.append(None)                    # no gains at all: beyond the tables, the wheelset is on its flanges
            rows.append({"real": None, "imag": None, "damping_ratio": None, "frequency_hz": None,
                         "converged": False, "mode_change": False, "message": msg})
            continue
        ld = least_damped_mode(m)
        shapes.append(ld["mode_shape"])
        shape = np.array([complex(d["magnitude"] * np.exp(1j * np.radians(d["phase_deg"])))
                          for d in ld["mode_shape"].values()])
        change = prev_shape is not None and mac(prev_shape, shape) < 0.5
        if change:
            changes.append(v)
        prev_shape = shape
        rows.append({k: ld[k] for k in ("real", "imag", "damping_ratio", "frequency_hz")} |
                    {"converged": bool(converged), "mode_change": bool(change), "message": msg})
    crit = None
    # the critical speed is where the stationary (SL-converged) solution's least damped mode reaches zero damping;
    # a speed without a stationary solution lies beyond it (its eigenvalues, at unconverged gains, mean nothing)
    reals = [r["real"] if (r["converged"] and r["real"] is not None) else np.inf for r in rows]

    for k in range(len(speeds) - 1):
        if reals[k] < 0 <= reals[k + 1]:
            start = branch[k]            # follow the stationary branch from the last stable speed (continuation)

            known = {speeds[k]: reals[k], speeds[k + 1]: 1.0 if not np.isfinite(reals[k + 1]) else reals[k + 1]}

            def real_part(v):
                if v in known:           # the bracket's ends are the sweep's own results
                    return known[v]
                m_, ok, _ = _analyse(model, v, gains, options, fixed_gains, start)
                return least_damped_mode(m_)["real"] if (ok and m_ is not None) else 1.0

            crit = float(brentq(real_part, speeds[k], speeds[k + 1], xtol=0.05))   # the SL fold is not sharper
            break
    inputs = {"model": model.name, "gains": gains} | {k: v for k, v in options.items() if k != "parameters"}
    return StabilitySweep(inputs, speeds, rows, crit, changes, eigs, shapes)
