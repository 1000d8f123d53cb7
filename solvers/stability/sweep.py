"""Stability against speed: the branch of SL fixed points, its tracked modes, and the critical speed as a crossing.

The stationary (SL) solutions are followed in speed as one branch (:func:`railgen.solvers.sl.continuation.follow_branch`);
every point of it carries the eigenvalues and mode shapes of its equivalent-linear system.  The modes are tracked
from point to point by their shapes (:func:`railgen.solvers.modes.track_modes`) and named from them
(kinematic/hunting mode of each truck, carbody lateral, ...), so a curve of one mode never jumps to another.

The critical speed is the first loss of stability along the path a slowly accelerating vehicle takes: the branch
where it reaches each speed for the first time.  Either the rightmost eigenvalue's real part crosses zero there
(located by root finding on the branch, not read off the grid, whatever the tracked modes' order does in between;
the crossing mode named from the tracked modes), or the stable branch ends in a fold and the solution jumps to a
branch that is unstable (the critical speed is then the fold's, reported with the jump and the speed down to which
the jumped-to branch persists: the hysteresis).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.optimize import brentq

from .._compat import UNSET, renamed
from .._plotting import face_plot
from ..sl.continuation import follow_branch
from ..sl.fixed_point import SLStatus
from ..modes import asymptotically_stable, label_tracked_modes, least_damped_mode, mac, track_modes

#: in/s per mph
IN_S_PER_MPH = 17.6
from ..sl.statlin import linearization

__all__ = ["StabilitySweep", "stability_sweep", "speed_range", "mac"]


def speed_range(speeds_mph) -> list:
    """The speeds of a sweep as floats; fewer than two, not increasing or not positive is an error."""
    speeds = [float(v) for v in speeds_mph]
    if len(speeds) < 2 or np.any(np.diff(speeds) <= 0) or speeds[0] <= 0:
        raise ValueError(f"the speed range must hold at least two increasing positive speeds, got {speeds}")
    return speeds


@dataclass(frozen=True)
class StabilitySweep:
    """Stability of the stationary SL solution against speed.

    Attributes
    ----------
    inputs : dict
    speeds_mph : list of float
        The requested speeds.
    status : list of str
        Per speed: ``stable``, ``unstable``, ``fold``, ``not_converged`` or ``out_of_table``
        (:class:`railgen.solvers.sl.fixed_point.SLStatus`).
    least_damped : list of dict
        Per speed: {real, imag, damping_ratio, frequency_hz, mode, status} of the least damped mode at the speed's
        fixed point (None values where there is none).
    modes : dict
        Tracked mode name -> {real, frequency_hz, damping_ratio}: lists over the requested speeds.
    rms : dict
        Nonlinearity input -> rms over the requested speeds (None where there is no fixed point).
    critical_speed_mph : float or None
        The first loss of stability (None when the branch stays stable over the range).
    residual : list
        Per speed, ``max |log sigma_c - log sigma|`` of its fixed point (None without one).
    critical : dict or None
        {speed_mph, kind ("crossing" or "fold"), mode, frequency_hz, damping_ratio_before, folds_before_mph,
        jump_to (for a fold: {speed_mph, status, mode, real}), hysteresis_mph ([low, high]: where two stationary
        solutions coexist)}.
    folds : list of dict
        Every fold of the branch: {speed_mph, turns, stable}.
    branch : dict
        The whole branch, point by point (arclength order): speed_mph, kind, stable, tangent_speed, rms of every
        nonlinearity input, and each tracked mode's real part and frequency (the bifurcation diagram of the SL).
    mode_changes : list of float
        Speeds at which a different tracked mode became the least damped one.
    eigenvalues : list
        Per requested speed, every eigenvalue of the equivalent system (None without a fixed point): the root locus.
    mode_shapes : list
        Per requested speed, the least damped mode's shape {dof: {magnitude, phase_deg}} (None without one).
    """

    inputs: dict
    speeds_mph: list
    status: list
    least_damped: list
    modes: dict
    rms: dict
    critical_speed_mph: float | None
    residual: list = field(default_factory=list)
    critical: dict | None = None
    folds: list = field(default_factory=list)
    branch: dict = field(default_factory=dict, repr=False)
    mode_changes: list = field(default_factory=list)
    eigenvalues: list = field(default_factory=list, repr=False)
    mode_shapes: list = field(default_factory=list, repr=False)

    def to_dict(self, eigenvalues: bool = False, branch: bool = True) -> dict:
        """JSON-ready dict; ``eigenvalues`` adds every speed's eigenvalues as (re, im) pairs (the root locus),
        ``branch`` (default) the branch point by point."""
        d = {k: v for k, v in asdict(self).items() if k not in ("eigenvalues", "mode_shapes", "branch")}
        d["inputs"] = {k: v for k, v in d["inputs"].items() if k != "geometry"}
        if branch:
            d["branch"] = self.branch
        if eigenvalues:
            d["eigenvalues"] = [None if e is None else [[float(z.real), float(z.imag)] for z in e]
                                for e in self.eigenvalues]
        return d

    def plot(self, axes=None, modes=None):
        """Real part and frequency of the tracked modes along the branch.

        Drawn by :func:`railgen.plots.plot_tracked_modes` (through :func:`railgen.solvers._plotting.face_plot`).

        Parameters
        ----------
        axes : pair of matplotlib.axes.Axes, optional
            Drawn into (default: a new figure's).
        modes : list of str, optional
            The tracked modes to draw (default: the kinematic modes and the lightly damped body modes).

        Returns
        -------
        numpy.ndarray of matplotlib.axes.Axes
        """
        return face_plot("plot_tracked_modes", self, axes=axes, modes=modes)

    def to_xarray(self):
        """The requested speeds' least damped mode, status, rms and tracked modes as an ``xarray.Dataset``."""
        try:
            import xarray as xr
        except ImportError:
            raise ImportError("to_xarray needs xarray: pip install xarray (or railgen[test])") from None

        def col(values):
            return ("speed_mph", np.array([np.nan if v is None else v for v in values], dtype=float))

        data = {k: col([r[k] for r in self.least_damped]) for k in ("real", "imag", "damping_ratio", "frequency_hz")}
        data["status"] = ("speed_mph", np.array(self.status))
        data.update({f"rms_{k}": col(v) for k, v in self.rms.items()})
        for name, m in self.modes.items():
            data[f"real_{name}"] = col(m["real"])
            data[f"frequency_hz_{name}"] = col(m["frequency_hz"])
        return xr.Dataset(data, coords={"speed_mph": np.array(self.speeds_mph)},
                          attrs={"critical_speed_mph": self.critical_speed_mph if self.critical_speed_mph else -1,
                                 "critical_kind": (self.critical or {}).get("kind", "none")})


def _shape_dict(shape, names):
    big = np.argmax(np.abs(shape))
    shape = shape / shape[big]
    return {str(nm): {"magnitude": float(abs(v)), "phase_deg": float(np.degrees(np.angle(v)))}
            for nm, v in zip(names, shape)}


def stability_sweep(model, speeds_mph, gains="heumann", pdf="gaussian", track_class=6, grid="thesis", *,
                    start_mph: float | None = 30.0, xtol_mph: float = 1e-3, profile=UNSET,
                    **options) -> StabilitySweep:
    """Stability of the stationary SL solution over a speed range, and the critical speed.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    speeds_mph : sequence of float
        Increasing speeds; at least two.
    gains : {"heumann", "new_aar"}
        The Appendix D wheel/rail gain tables (ignored with ``geometry``).
    pdf : str
        Density of the nonlinearity inputs.
    track_class : int
        FRA track class 1-6.
    grid : {"thesis", "dense"} or array_like
        Frequency grid [Hz] (see :class:`railgen.solvers.sl.statlin.StatisticalLinearization`).
    start_mph : float or None
        Where the branch starts: the lower of this and the first speed (default 30 mph), so that sweeps over
        different ranges follow the same branch.  ``None`` starts at the first speed.
    xtol_mph : float
        Accuracy of the crossing's speed.
    profile : str, optional
        Deprecated name of ``gains``.
    **options
        Keyword options of :func:`railgen.solvers.sl.statlin.linearization` (``route``, ``scheme``, ``sigma_low``,
        ``parameters``, ``geometry``, ``blend_speeds_mph``, ...).  With the ``anderson`` or ``thesis`` scheme the
        speeds are solved one after the other from the previous solution (natural continuation, no folds).

    Returns
    -------
    StabilitySweep
    """
    speeds = speed_range(speeds_mph)
    if start_mph is not None and not start_mph > 0:
        raise ValueError(f"start_mph must be a positive speed (where the branch starts), got {start_mph}")
    start = speeds[0] if start_mph is None else min(float(start_mph), speeds[0])
    gains = renamed("profile", "gains", profile, gains, "heumann")
    sl0 = linearization(model, gains, pdf, start, track_class, grid, **options)
    inputs = {"model": model.name, "gains": sl0.gain_tables, "profile": sl0.gain_tables, "pdf": pdf, "track_class": sl0.track.number,
              "track": sl0.track.label,
              "grid": sl0.grid, "scheme": sl0.scheme, "start_mph": start} | \
             {k: v for k, v in options.items() if k not in ("parameters", "geometry", "scheme")} | \
             {"route": sl0.case().get("route", "tables")}
    if options.get("parameters"):
        inputs["parameters"] = dict(options["parameters"])
    if sl0.scheme != "newton":
        return _natural_sweep(sl0, speeds, inputs)
    br = follow_branch(sl0, speeds)
    return _analyse_branch(sl0, br, speeds, inputs, xtol_mph)


def _natural_sweep(sl0, speeds, inputs) -> StabilitySweep:
    """The iteration schemes, speed after speed from the previous solution (stability judged at each solution)."""
    sigma, pts = None, []
    for v in speeds:
        sl = sl0.with_speed(v)
        fp = sl.fixed_point(sigma)
        res = sl.result(fp)
        if fp.converged:
            sigma = fp.sigma
        pts.append((v, res))
    status = [str(r.status) for _, r in pts]
    ld = [({k: r.least_damped[k] for k in ("real", "imag", "damping_ratio", "frequency_hz")} | {"mode": None})
          if r.converged else _empty_ld() for _, r in pts]
    for row, s in zip(ld, status):
        row["status"] = s
    rms = {z: [r.rms.get(z) for _, r in pts] for z in sl0.z_names}
    crit = None
    for (_, r0), (v1, r1) in zip(pts, pts[1:]):
        if r0.status == SLStatus.STABLE and r1.status != SLStatus.STABLE:
            crit = {"speed_mph": v1, "kind": "grid", "mode": None, "frequency_hz": None,
                    "note": "the iteration schemes give the first speed of the grid without a stable solution"}
            break
    eig = [np.asarray(r.eigenvalues) if r.converged else None for _, r in pts]
    shapes = [r.least_damped.get("mode_shape") if r.converged else None for _, r in pts]
    resid = [float(r.residual) if r.converged else None for _, r in pts]
    return StabilitySweep(inputs, speeds, status, ld, {}, rms, None if crit is None else crit["speed_mph"], resid,
                          crit, [], {}, [], eig, shapes)


def _empty_ld():
    return {"real": None, "imag": None, "damping_ratio": None, "frequency_hz": None, "mode": None}


def _analyse_branch(sl0, br, speeds, inputs, xtol_mph) -> StabilitySweep:
    pts = br.points
    names = sl0.coordinate_names
    roles = sl0.coordinate_roles if sl0.coordinate_roles is not None else names
    mass = sl0.equivalent_modes(sl0.gains(sl0.initial_sigma()))["mass"]
    if not pts:
        status = [str(br.status_at(v)) for v in speeds]
        ld = [_empty_ld() | {"status": s} for s in status]
        return StabilitySweep(inputs | {"message": br.message}, speeds, status, ld, {},
                              {z: [None] * len(speeds) for z in sl0.z_names}, None, [None] * len(speeds), None, [],
                              {}, [], [None] * len(speeds), [None] * len(speeds))
    eigs = [p.eigenvalues for p in pts]
    shapes = [p.shapes for p in pts]
    order = track_modes(eigs, shapes)
    labels = label_tracked_modes(eigs, shapes, order, roles, mass,
                                 speeds_in_s=[p.speed_mph * IN_S_PER_MPH for p in pts])
    lam = np.array([eigs[k][order[k]] for k in range(len(pts))])              # (points, tracked modes)
    oscill = [i for i in range(lam.shape[1]) if np.mean(lam[:, i].imag > 0) > 0.5]
    # the requested speeds' first passages among the points
    at = {}
    for k, p in enumerate(pts):
        if p.kind == "speed" and p.speed_mph not in at:
            at[p.speed_mph] = k
    if br.solutions.get(speeds[0]) is not None and speeds[0] == pts[0].speed_mph:
        at.setdefault(speeds[0], 0)
    status, ld, eig_out, shape_out = [], [], [], []
    rms = {z: [] for z in sl0.z_names}
    mode_tab = {labels[i]: {"real": [], "frequency_hz": [], "damping_ratio": []} for i in oscill}
    least_ids = []
    for v in speeds:
        k = at.get(v)
        s = br.status_at(v) if k is not None else br._missing_status()
        status.append(str(s))
        if k is None:
            ld.append(_empty_ld() | {"status": str(s)})
            eig_out.append(None)
            shape_out.append(None)
            least_ids.append(None)
            for z in rms:
                rms[z].append(None)
            for i in oscill:
                for key in mode_tab[labels[i]]:
                    mode_tab[labels[i]][key].append(None)
            continue
        p = pts[k]
        fp = br.solutions[v]
        for z, val in zip(sl0.z_names, fp.sigma):
            rms[z].append(float(val))
        m = {"eigenvalues": p.eigenvalues, "shapes": p.shapes, "names": names}
        d = least_damped_mode(m)
        idx = int(np.argmin(np.abs(p.eigenvalues[order[k]] - complex(d["real"], d["imag"]))))
        least_ids.append(idx)
        ld.append({key: d[key] for key in ("real", "imag", "damping_ratio", "frequency_hz")} |
                  {"mode": labels[idx], "status": str(s)})
        eig_out.append(np.asarray(p.eigenvalues))
        shape_out.append(d["mode_shape"])
        for i in oscill:
            e = lam[k, i]
            mode_tab[labels[i]]["real"].append(float(e.real))
            mode_tab[labels[i]]["frequency_hz"].append(float(abs(e.imag) / (2 * np.pi)))
            mode_tab[labels[i]]["damping_ratio"].append(float(-e.real / abs(e)))
    changes = [v for v, a, b in zip(speeds[1:], least_ids, least_ids[1:]) if a is not None and b is not None
               and a != b]
    crit = _critical(br, pts, lam, order, labels, xtol_mph)
    branch = {"speed_mph": [p.speed_mph for p in pts], "kind": [p.kind for p in pts],
              "stable": [p.stable for p in pts], "tangent_speed": [p.tangent_speed for p in pts],
              "arclength": [p.arclength for p in pts],
              "rms": {z: [float(p.sigma[j]) for p in pts] for j, z in enumerate(sl0.z_names)},
              "modes": {labels[i]: {"real": lam[:, i].real.tolist(),
                                    "frequency_hz": (np.abs(lam[:, i].imag) / (2 * np.pi)).tolist()}
                        for i in oscill},
              "end": str(br.end), "message": br.message, "jumps": br.jumps,
              "hysteresis": {"speed_mph": [p.speed_mph for p in br.hysteresis],
                             "stable": [p.stable for p in br.hysteresis],
                             "rms": {z: [float(p.sigma[j]) for p in br.hysteresis]
                                     for j, z in enumerate(sl0.z_names)}}}
    folds = [{"speed_mph": f.speed_mph, "turns": f.turns, "stable": f.stable} for f in br.folds]
    resid = [float(br.solutions[v].residual) if (at.get(v) is not None and br.solutions.get(v) is not None)
             else None for v in speeds]
    return StabilitySweep(inputs, speeds, status, ld, mode_tab, rms,
                          None if crit is None else crit["speed_mph"], resid, crit, folds, branch, changes, eig_out,
                          shape_out)


def _critical(br, pts, lam, order, labels, xtol_mph):
    """The first loss of stability along the first-passage path (see the module docstring)."""
    record = -np.inf
    folds_before = []
    for k in range(len(pts) - 1):
        a, b = pts[k], pts[k + 1]
        record = max(record, a.speed_mph)
        if a.kind == "jump" or b.kind == "jump":
            continue
        if b.speed_mph > max(a.speed_mph, record) or (a.speed_mph >= record and b.speed_mph > a.speed_mph):
            # on the path from a (or, past the jump of a stable fold, from where the branch comes back up through
            # the fastest speed reached so far): every tracked mode's real part from a to b
            if a.stable and not b.stable:
                c = _crossing(br, k, lam, order, labels, folds_before, xtol_mph)
                if c["speed_mph"] >= record - xtol_mph:
                    return c
        if b.kind == "fold" and a.speed_mph >= record and a.tangent_speed > 0:
            folds_before.append(b.speed_mph)
            if not b.stable:
                continue
            land = _landing(br, pts, k + 1, b.speed_mph, order, labels)
            if land is not None and not land["stable"]:
                b = br.refine_fold(k + 1)                      # the critical fold, located precisely
                land = _landing(br, pts, k + 1, b.speed_mph, order, labels) or land
                low = min(p.speed_mph for p in pts[k + 1:land["index"] + 1])
                return {"speed_mph": float(b.speed_mph), "kind": "fold", "mode": land["mode"],
                        "frequency_hz": land["frequency_hz"], "folds_before_mph": folds_before[:-1],
                        "jump_to": {key: land[key] for key in ("speed_mph", "status", "mode", "real")},
                        "hysteresis_mph": [float(low), float(b.speed_mph)],
                        "damping_ratio_before": float(least_damped_mode({"eigenvalues": b.eigenvalues,
                                                                          "shapes": b.shapes,
                                                                          "names": []})["damping_ratio"])}
    # the jump of a branch that left the range
    for j in br.jumps:
        if j["status"] == str(SLStatus.UNSTABLE):
            return {"speed_mph": float(j["from_mph"]), "kind": "fold", "mode": None, "frequency_hz": None,
                    "folds_before_mph": folds_before, "jump_to": {"speed_mph": j["to_mph"], "status": j["status"]},
                    "hysteresis_mph": [min((p.speed_mph for p in br.hysteresis), default=j["from_mph"]),
                                       float(j["from_mph"])]}
    return None


def _landing(br, pts, kf, v_fold, order, labels):
    """Where the branch, after the fold at point kf, comes back up through the fold's speed: the solution the
    vehicle jumps to, solved at the fold's speed on that part of the branch, with its most unstable mode named as
    the tracked mode nearest in shape."""
    fol = br._follower
    for j in range(kf, len(pts) - 1):
        a, b = pts[j], pts[j + 1]
        if a.speed_mph < v_fold <= b.speed_mph and a.kind != "jump":
            w = (v_fold - a.speed_mph) / (b.speed_mph - a.speed_mph)
            x = (1 - w) * np.log(a.sigma) + w * np.log(b.sigma)
            fp = fol.solve_at(v_fold, np.exp(x))
            if fp.converged:
                sl = fol.at(v_fold)
                m = sl.equivalent_modes(sl.gains(fp.sigma))
                lam, shapes = m["eigenvalues"], m["shapes"]
            else:
                # Newton from the interpolated guess lost the branch: the point at the fold's speed along the branch
                # itself (the corrector of the continuation between the two points, by root finding on its speed)
                ds = b.arclength - a.arclength
                s_star = brentq(lambda t: br.point_between(j, t).speed_mph - v_fold if 0 < t < ds else
                                (a.speed_mph if t <= 0 else b.speed_mph) - v_fold, 0.0, ds, xtol=ds * 1e-6)
                q = br.point_between(j, s_star) if 0 < s_star < ds else b
                lam, shapes = q.eigenvalues, q.shapes
            top = int(np.argmax(lam.real))
            macs = [mac(shapes[:, top], a.shapes[:, i]) - abs(lam[top] - a.eigenvalues[i]) /
                    (abs(lam[top]) + abs(a.eigenvalues[i]) + 1e-12) for i in range(a.shapes.shape[1])]
            tracked = int(np.flatnonzero(order[j] == int(np.argmax(macs)))[0])
            return {"index": j + 1, "speed_mph": float(v_fold), "stable": asymptotically_stable(lam),
                    "status": str(SLStatus.STABLE if asymptotically_stable(lam) else SLStatus.UNSTABLE),
                    "real": float(lam[top].real), "frequency_hz": float(abs(lam[top].imag) / (2 * np.pi)),
                    "mode": labels[tracked]}
    return None


def _crossing(br, k, lam, order, labels, folds_before, xtol_mph):
    """The first loss of stability between branch points k (stable) and k+1: the root of the rightmost
    eigenvalue's real part along the arclength (Brent), whatever the tracked modes' labels do there (a continuous
    function, where a tracked mode's real part can jump if two modes swap order in between); the mode named as
    the tracked mode of point k+1 nearest the crossing eigenvalue in shape and value."""
    a, b = br.points[k], br.points[k + 1]
    ds = b.arclength - a.arclength

    def rightmost(t):
        q = a if t <= 0 else b if t >= ds else br.point_between(k, t)
        return float(np.max(q.eigenvalues.real))

    # the speed runs monotonically from a to b, so an arclength tolerance from the speed's
    xtol = xtol_mph / max(abs(b.speed_mph - a.speed_mph) / ds, 1e-12)
    s_star = brentq(rightmost, 0.0, ds, xtol=min(xtol, ds * 1e-3))
    q = br.point_between(k, s_star) if 0 < s_star < ds else (a if s_star <= 0 else b)
    top = int(np.argmax(q.eigenvalues.real))
    lam_top = complex(q.eigenvalues[top])
    score = [mac(q.shapes[:, top], a.shapes[:, order[k, i]]) - abs(lam[k, i] - lam_top) /
             (abs(lam_top) + 1e-9) for i in range(lam.shape[1])]
    i = int(np.argmax(score))
    return {"speed_mph": float(q.speed_mph), "kind": "crossing", "mode": labels[i],
            "frequency_hz": float(abs(lam_top.imag) / (2 * np.pi)), "folds_before_mph": folds_before,
            "jump_to": None, "hysteresis_mph": None,
            "damping_ratio_before": float(-lam[k, i].real / abs(lam[k, i]))}
