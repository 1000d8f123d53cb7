"""Design sensitivities of a statistical linearization, through its fixed point (issue 13).

At a converged SL solution the rms values satisfy, in the solvers' log coordinates x = log sigma,

    F(x, p) = 1/2 log var(x, p) - x = 0,    var_i = int S(w) |Hz_i(w)|^2 dw    (4.23)-(4.25),

so by the implicit function theorem dx/dp = -(dF/dx)^-1 dF/dp, with dF/dx the SL's own exact Jacobian
(:meth:`~railgen.solvers.sl.statlin.EquivalentLinearization.log_jacobian`) and dF/dp = (d var/dp) / (2 var).  The
parameter derivative of the variance is the frequency-domain integral's: with A(w) = K - w^2 M + jw C, the states'
response Y = A^-1 b, b = (B0 + jw B1) e, e_k = exp(-jw tau_k), and Hz = (Zq + jw Zv) Y + (Zu0 + jw Zu1) e,

    dY = A^-1 (db - dA Y),   d var_i = 2 Re int S conj(Hz_i) dHz_i dw,

evaluated for every parameter at once by one adjoint solve per frequency (A^T lambda_i = (conj(Hz_i) Z_i)^T, as the
Jacobian in the gains is), with dM, dC, dK, dB0, dB1, dZ and dtau from CasADi's automatic differentiation of the
generated ``eqlin``, ``z`` and ``delays`` with respect to ``p``.  A parameter also moves the gains directly (a
clearance, a breakout torque, a spring rate in a describing function (4.53), (4.55), (4.58), (5.6)); those partials
follow from the describing functions' homogeneity (linear in the force scale, functions of sigma over the
element's length) and the gains' derivative in sigma, and enter through the variance's exact derivative in the
gains.

The same chain gives the derivative of a mode of the equivalent system: for the quadratic eigenproblem
(lambda^2 M + lambda C + K) v = 0 with left vector w,

    d lambda = -w^H (lambda^2 dM + lambda dC + dK) v / (w^H (2 lambda M + C) v),

the matrices' total derivatives including the gains' motion with the rms.  And the critical speed: along the SL
branch the crossing mode's real part vanishes at V_cr, so dV_cr/dp = -(d Re lambda / dp) / (d Re lambda / dV), both
total derivatives along the fixed point (the speed's by central differences at fixed rms: it moves the spectrum, the
delays and the creep terms together).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..sl.statlin import G as G_IN_S2
from ..sl.statlin import StatisticalLinearization

__all__ = ["SLSensitivity", "sl_sensitivity", "critical_speed_sensitivity", "mode_derivative",
           "parameter_derivative_functions"]


@dataclass(frozen=True)
class SLSensitivity:
    """Derivatives of the outputs of an SL solution with respect to parameters.

    Attributes
    ----------
    inputs : dict
        The case (as :attr:`railgen.solvers.sl.statlin.StatlinResult.inputs`).
    parameters : list of str
        The parameters differentiated, in column order: the model's (by name), and the case's own:
        ``track:A_a`` (the FRA class's alignment amplitude [in^2 rad/ft], eq. (2.9)); ``track:scale``, a factor on
        the spectrum, for the other tracks) and, for the ``trapezoidal_gaussian`` density, ``density:blend_low_mph`` and ``density:blend_high_mph``.
    parameter_values : numpy.ndarray
    outputs : list of str
        The outputs, in row order: ``rms:<input>`` for every nonlinearity input, ``acceleration_rms_g:<body>``
        (the trucks' and the carbody's lateral accelerations in the SL band [g]), then ``mode_real`` and
        ``mode_frequency_hz`` of the least damped mode (or of the mode asked for), and ``critical_speed_mph`` when
        the case is a crossing.
    values : numpy.ndarray
        The outputs' values.
    derivatives : numpy.ndarray
        d output / d parameter, shape (outputs, parameters), in the outputs' and the parameters' units.
    """

    inputs: dict
    parameters: list
    parameter_values: np.ndarray
    outputs: list
    values: np.ndarray
    derivatives: np.ndarray
    notes: list = field(default_factory=list)

    def normalized(self) -> np.ndarray:
        """p / y dy/dp (the relative change of an output per relative change of a parameter); NaN where the
        output is zero.  ``mode_real`` is divided by the mode's modulus ``abs(lambda)`` instead of its real part
        (which vanishes at a crossing): ``p / abs(lambda) d Re lambda / dp``, the change of the damping ratio per
        relative change of the parameter, to first order."""
        y = np.array(self.values, dtype=float)
        if "mode_real" in self.outputs:
            k = self.outputs.index("mode_real")
            y[k] = np.hypot(self.values[k], 2 * np.pi * self.values[self.outputs.index("mode_frequency_hz")])
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.derivatives * self.parameter_values[None, :] / y[:, None]

    def derivative(self, output: str, parameter: str) -> float:
        """One derivative by names."""
        return float(self.derivatives[self.outputs.index(output), self.parameters.index(parameter)])

    def to_dict(self) -> dict:
        """JSON-ready: per output, its value, and per parameter its derivative and normalized sensitivity."""
        norm = self.normalized()
        return {"inputs": self.inputs, "parameters": dict(zip(self.parameters, map(float, self.parameter_values))),
                "outputs": {o: {"value": float(v),
                                "derivatives": dict(zip(self.parameters, map(float, self.derivatives[i]))),
                                "normalized": {p: (None if not np.isfinite(x) else float(x))
                                               for p, x in zip(self.parameters, norm[i])}}
                            for i, (o, v) in enumerate(zip(self.outputs, self.values))},
                "notes": list(self.notes)}


def parameter_derivative_functions(model) -> dict:
    """CasADi Functions of a model's parameter derivatives, made once per model (by AD of the generated functions):

    ``eqlin_p(gains, p, V)`` -> d vec([M C K B0 B1]) / dp (column-major vec), ``z_p(p)`` -> (d vec(Zx)/dp,
    d vec(Zu)/dp), ``delays_p(p, V)`` -> d tau / dp.
    """
    import casadi as ca
    cache = model.__dict__.setdefault("_sensitivity_functions", {})
    if cache:
        return cache
    f = model.eqlin_stacked()
    g, p, V = (ca.SX.sym(f.name_in(k), f.sparsity_in(k)) for k in range(3))
    cache["eqlin_p"] = ca.Function("eqlin_p", [g, p, V], [ca.jacobian(ca.vec(f(g, p, V)), p)])
    fz = model.function("z")
    x, u, pz = (ca.SX.sym(fz.name_in(k), fz.sparsity_in(k)) for k in range(3))
    z = fz(x, u, pz)
    Zx, Zu = ca.jacobian(z, x), ca.jacobian(z, u)
    cache["z_p"] = ca.Function("z_p", [pz], [ca.jacobian(ca.vec(Zx), pz), ca.jacobian(ca.vec(Zu), pz)])
    fd = model.delays
    pd, Vd = (ca.SX.sym(fd.name_in(k), fd.sparsity_in(k)) for k in range(2))
    cache["delays_p"] = ca.Function("delays_p", [pd, Vd], [ca.jacobian(fd(pd, Vd), pd)])
    return cache


def _dense(f, *args) -> list:
    """The outputs of a CasADi Function with sparse outputs as dense numpy arrays, scattered from their nonzeros
    (a dense DM's conversion to numpy goes element by element through Python)."""
    out = f.call(list(args))
    arrays = []
    for k, dm in enumerate(out):
        sp = f.sparsity_out(k)
        a = np.zeros(sp.shape)
        if sp.nnz():
            key = ("_rows_cols", k)
            rc = f.__dict__.get(key) if hasattr(f, "__dict__") else None
            if rc is None:
                rows = np.array(sp.row(), dtype=int)
                cols = np.repeat(np.arange(sp.shape[1]), np.diff(np.array(sp.colind(), dtype=int)))
                rc = (rows, cols)
                try:
                    f.__dict__[key] = rc
                except (AttributeError, TypeError):
                    pass
            a[rc] = np.array(dm.nonzeros())
        arrays.append(a)
    return arrays


def _check_problem(problem):
    if not isinstance(problem, StatisticalLinearization) or type(problem).__name__ != "StatisticalLinearization":
        raise TypeError("sensitivities are implemented for the thesis level's tables route "
                        "(railgen.solvers.sl.statlin.StatisticalLinearization); the element route is not yet supported")
    if problem.density is not None:
        raise ValueError(f"density {problem.pdf!r}: its gains are quadratures, not the closed forms this "
                         "sensitivity differentiates; use pdf 'gaussian', 'trapezoidal' or 'trapezoidal_gaussian'")
    if problem.profile == "custom geometry" and problem.pdf != "gaussian":
        raise ValueError("a geometry's own trapezoidal wheel/rail gains depend on the axle clearance through the "
                         "trapezoid's fixed parameter, which this sensitivity does not differentiate; use the "
                         "Appendix D tables (no geometry) or pdf 'gaussian'")


def _gain_parameter_partials(problem, sigma, dg_ds):
    """d gains / d p at fixed rms, shape (n_gains, n_p), exact from the describing functions' homogeneity.

    Every suspension gain is linear in its force scale and a function of sigma / d for its length d (the
    densities' fixed parameter is the element's own clearance or linear range): for the dead band k G(sigma/d),
    d/dk = g/k and d/dd = -(sigma/d) dg/dsigma; for the hardening spring k1 + (k2 - k1) G(sigma/d), d/dk1 = 1 - G,
    d/dk2 = G and d/dd as before; for Coulomb friction T0 G(sigma), d/dT0 = g/T0.  ``dg_ds`` is the gains'
    derivative in their own input's rms (:meth:`~railgen.solvers.sl.statlin.EquivalentLinearization.gain_derivative`).
    """
    names = list(problem.model.parameter_names)
    P = problem._pmap
    out = np.zeros((len(problem.gain_names), len(names)))
    gains = problem.gains(sigma)
    gi = {g: k for k, g in enumerate(problem.gain_names)}
    zi = {z: k for k, z in enumerate(problem.z_names)}
    for zname, info in problem.model.manifest["nonlinear_elements"].items():
        kind, pr = info["kind"], info.get("parameters", {})
        if kind == "wheel_rail_geometry":
            continue
        j, s = gi[info["gain"]], sigma[zi[zname]]
        g = gains[j]
        if kind == "deadband_spring":
            k, d = P[pr["stiffness"]], P[pr["clearance"]]
            out[j, names.index(pr["stiffness"])] += g / k
            if d > 0:
                out[j, names.index(pr["clearance"])] += -(s / d) * dg_ds[j]
        elif kind == "hardening_spring":
            k1, k2, d = P[pr["stiffness"]], P[pr["stiffness_outside"]], P[pr["linear_range"]]
            G = (g - k1) / (k2 - k1)
            out[j, names.index(pr["stiffness"])] += 1.0 - G
            out[j, names.index(pr["stiffness_outside"])] += G
            out[j, names.index(pr["linear_range"])] += -(s / d) * dg_ds[j]
        elif kind == "coulomb":
            out[j, names.index(pr["breakout"])] += g / P[pr["breakout"]]
        else:
            raise ValueError(f"no parameter derivative for a {kind} element")
    return out


def _variance_derivatives(problem, sigma, D):
    """At rms ``sigma``: var (nz), d var / dp at fixed gains (nz, n_p), d var / d gains (nz, n_gains), the gains and
    the response (the resolvent, Y, Hz, mats); ``D`` is d[M C K B0 B1]/dp at the gains, (n, 3n + 2m, n_p)."""
    fns = parameter_derivative_functions(problem.model)
    gains = problem.gains(sigma)
    resolvent, Y, Hz, mats = problem._system(gains)
    var = problem._integrate(np.abs(Hz) ** 2)
    n, m, w = problem.n, problem.m, problem.omega
    _, _, e, jw, zin = problem._grid_constants()
    Zq, Zv = problem._z_split()
    Zw = Zq[None] + jw[:, :, None] * Zv[None]                                           # (nw, nz, n)
    lam = resolvent.solve_transposed(np.swapaxes(np.conj(Hz)[:, :, None] * Zw, 1, 2))                   # (nw, n, nz)
    n_p = len(problem.p)
    dM, dC, dK, dB0, dB1 = (D[:, :n], D[:, n:2 * n], D[:, 2 * n:3 * n], D[:, 3 * n:3 * n + m], D[:, 3 * n + m:])
    # delays: d e / dp = -jw e dtau/dp
    dtau = _dense(fns["delays_p"], problem.p, problem.V)[0]                                   # (m, n_p)
    de = -jw[:, :, None] * e[:, :, None] * dtau[None]                                           # (nw, m, n_p)
    M, C, K, B0, B1 = mats
    # r_p = db - dA Y
    r = (_einsum("akp,wk->wap", dB0, e) + jw[:, :, None] * _einsum("akp,wk->wap", dB1, e)
         + _einsum("ak,wkp->wap", B0, de) + jw[:, :, None] * _einsum("ak,wkp->wap", B1, de)
         - _einsum("abp,wb->wap", dK, Y) + (w ** 2)[:, None, None] * _einsum("abp,wb->wap", dM, Y)
         - jw[:, :, None] * _einsum("abp,wb->wap", dC, Y))                                   # (nw, n, n_p)
    G = 2.0 * np.real(_einsum("wai,wap->wip", lam, r))                                         # (nw, nz, n_p)
    # the inputs' maps and the delays in zin: the direct part of dHz
    got = problem.__dict__.get("_z_p")
    if got is None or not np.array_equal(got[0], problem.p):
        got = problem._z_p = (problem.p.copy(), _dense(fns["z_p"], problem.p))
    dZx, dZu = got[1]
    nz = Zq.shape[0]
    dZx = dZx.reshape(problem.Zx.shape[1], nz, n_p).transpose(1, 0, 2)                           # (nz, nx, n_p)
    dZu = dZu.reshape(problem.Zu.shape[1], nz, n_p).transpose(1, 0, 2)                           # (nz, 2m, n_p)
    maps = problem.state_maps()
    if maps is None:
        dZq, dZv = dZx[:, :n], dZx[:, n:]
    else:
        dZq, dZv = _einsum("zxp,xa->zap", dZx, maps[0]), _einsum("zxp,xa->zap", dZx, maps[1])
    Zu0, Zu1 = problem.Zu[:, :m], problem.Zu[:, m:]
    dH = (_einsum("zap,wa->wzp", dZq, Y) + jw[:, :, None] * _einsum("zap,wa->wzp", dZv, Y)
          + _einsum("zkp,wk->wzp", dZu[:, :m], e) + jw[:, :, None] * _einsum("zkp,wk->wzp", dZu[:, m:], e)
          + _einsum("zk,wkp->wzp", Zu0, de) + jw[:, :, None] * _einsum("zk,wkp->wzp", Zu1, de))
    G += 2.0 * np.real(np.conj(Hz)[:, :, None] * dH)
    dvar_dp = problem._integrate(G.reshape(len(w), -1)).reshape(nz, n_p)
    # the gains: d var / d g for every gain (the SL Jacobian's own adjoint form)
    used = np.arange(len(gains))
    dq, dee = problem._stacked_derivatives(gains, used)
    Yw = np.concatenate([Y, jw * Y] + ([] if problem.mass_is_constant else [-(w**2)[:, None] * Y]), axis=1)
    ew = np.concatenate([e, jw * e], axis=1)
    rg = (dee @ ew.T - dq @ Yw.T).T.reshape(len(w), len(used), n).transpose(0, 2, 1)          # (nw, n, n_g)
    Gg = 2.0 * np.real(np.swapaxes(lam, 1, 2) @ rg)
    dvar_dg = problem._integrate(Gg.reshape(len(w), -1)).reshape(nz, len(used))
    return var, dvar_dp, dvar_dg, gains, (resolvent, Y, Hz, mats), (r, rg)


def _einsum(spec, *operands):
    """numpy's einsum with its contraction order optimized (BLAS products instead of one nested loop)."""
    return np.einsum(spec, *operands, optimize=True)


def mode_derivative(M, C, K, lam, dM, dC, dK) -> np.ndarray:
    """d lambda of the quadratic eigenproblem (lambda^2 M + lambda C + K) v = 0 for derivatives dM, dC, dK of shape
    (..., n, n) stacked over parameters (first axis): -w^H (lambda^2 dM + lambda dC + dK) v / (w^H (2 lambda M + C) v),
    with v and w the right and left null vectors of the regular matrix pencil at lambda (by SVD)."""
    Q = lam ** 2 * M + lam * C + K
    U, s, Vh = np.linalg.svd(Q)
    v, wl = np.conj(Vh[-1]), U[:, -1]
    den = np.conj(wl) @ (2 * lam * M + C) @ v
    num = _einsum("a,pab,b->p", np.conj(wl), lam ** 2 * dM + lam * dC + dK, v)
    return -num / den


def _mode_index(mds, which):
    """The index of the ``least_damped`` mode (:func:`railgen.solvers.modes.least_damped_mode`) or of the
    ``rightmost`` one (the largest real part, upper half plane) among the eigenvalues of ``mds``."""
    from ..modes import least_damped_mode
    lam = mds["eigenvalues"]
    finite = np.isfinite(lam)
    if which == "rightmost":
        idx = np.flatnonzero(finite & (lam.imag >= 0))
        return idx[np.argmax(lam[idx].real)]
    if which != "least_damped":
        raise ValueError(f"unknown mode {which!r}; known: least_damped, rightmost")
    ld = least_damped_mode(mds)
    return int(np.argmin(np.abs(np.where(finite, lam, np.inf) - complex(ld["real"], ld["imag"]))))


def _speed_partials(problem, sigma, h=1e-6):
    """d var / dV and d(M, C, K)/dV at fixed rms, by central differences of the case at V (1 +- h)."""
    out = []
    for s in (1 + h, 1 - h):
        q = problem.with_speed(problem.speed_mph * s)
        g = q.gains(sigma)
        _, _, Hz, mats = q._system(g)
        out.append((q._integrate(np.abs(Hz) ** 2), mats[:3]))
    dV = 2 * h * problem.V
    dvar = (out[0][0] - out[1][0]) / dV
    dmats = [(a - b) / dV for a, b in zip(out[0][1], out[1][1])]
    return dvar, dmats


def sl_sensitivity(problem, sigma=None, *, parameters=None, mode="least_damped", critical=False) -> SLSensitivity:
    """Derivatives of an SL solution's rms values and of a mode of its equivalent system with respect to the
    model's parameters (and, at a crossing, of the critical speed), by the implicit function theorem.

    Parameters
    ----------
    problem : railgen.solvers.sl.statlin.StatisticalLinearization
        The case (the thesis level's tables route; pdf ``gaussian``, ``trapezoidal`` or ``trapezoidal_gaussian``).
    sigma : array_like, optional
        The converged rms values (default: solved here directly).
    parameters : sequence of str, optional
        Parameter names to report (default: every parameter of the model).
    mode : {"least_damped", "rightmost"}
        The mode whose real part and frequency are differentiated.
    critical : bool
        The case's speed is a critical speed (the mode's real part zero): add ``critical_speed_mph``, whose
        derivative is -(d Re lambda/dp)/(d Re lambda/dV) (speeds in mph).

    Returns
    -------
    SLSensitivity
    """
    _check_problem(problem)
    if sigma is None:
        fp = problem.fixed_point()
        if not fp.converged:
            raise ValueError(f"the SL at {problem.speed_mph:g} mph did not converge ({fp.message}); a sensitivity "
                             "needs a fixed point")
        sigma = fp.sigma
    sigma = np.asarray(sigma, dtype=float)
    x = np.log(sigma)
    _, J = problem.log_jacobian(x)
    n, m, n_p = problem.n, problem.m, len(problem.p)
    gains = problem.gains(sigma)
    # d[M C K B0 B1]/dp at fixed gains, (n, 3n + 2m, n_p)
    D = _dense(parameter_derivative_functions(problem.model)["eqlin_p"], gains, problem.p, problem.V)[0] \
        .reshape(3 * n + 2 * m, n, n_p).transpose(1, 0, 2)
    var, dvar_dp, dvar_dg, gains, (resolvent, Y, Hz, mats), (r, rg) = _variance_derivatives(problem, sigma, D)
    dg_ds = problem.gain_derivative(sigma)                     # d g_j / d sigma_owner(j)
    dg_dp = _gain_parameter_partials(problem, sigma, dg_ds)
    # the case's own parameters beside the model's: the track amplitude (var ~ A_a at fixed gains) and, for the
    # blended density, its two speeds (through the gains only)
    extra, extra_values, dg_dx, dvar_dx = _case_parameters(problem, sigma, var)
    n_x = len(extra)
    owner = np.asarray(problem.gain_owner)
    dg_all = np.hstack([dg_dp, dg_dx])
    dF = (np.hstack([dvar_dp, dvar_dx]) + dvar_dg @ dg_all) / (2.0 * var[:, None])
    dsigma = sigma[:, None] * -np.linalg.solve(J, dF)
    # the gains' total motion: their own parameters and their rms moving
    dg_total = dg_all + dg_ds[:, None] * dsigma[owner]
    M, C, K = mats[:3]
    from ..modes import modes
    mds = modes(M, C, K, problem.coordinate_names)
    lam = mds["eigenvalues"][_mode_index(mds, mode)]
    Dp = np.concatenate([D.transpose(2, 0, 1), np.zeros((n_x,) + D.shape[:2])])   # (n_p + n_x, n, 3n + 2m)
    dMg, dCg, dKg = problem.matrix_derivatives(gains)[:3]                    # (n_g, n, n)
    dM = Dp[:, :, :n] + _einsum("gab,gp->pab", dMg, dg_total)
    dC = Dp[:, :, n:2 * n] + _einsum("gab,gp->pab", dCg, dg_total)
    dK = Dp[:, :, 2 * n:3 * n] + _einsum("gab,gp->pab", dKg, dg_total)
    dlam = mode_derivative(M, C, K, lam, dM, dC, dK)
    # accelerations: dY = A^-1 (r_p + r_g dg), var_a = int S w^4 |Y_k|^2
    R = np.concatenate([r, np.zeros(r.shape[:2] + (n_x,))], axis=2) + _einsum("wag,gp->wap", rg, dg_total)
    dY = resolvent.solve(R)
    acc_rows, acc_values, acc_names = [], [], []
    w4 = problem.omega[:, None] ** 4
    for k, label in problem.acceleration_outputs():
        var_a = problem._integrate((w4 * np.abs(Y[:, k:k + 1]) ** 2))[0]
        dvar_a = problem._integrate(2.0 * w4 * np.real(np.conj(Y[:, k:k + 1]) * dY[:, k, :]))
        dvar_a[n_p:] += var_a * np.asarray([1.0 / v if nm.startswith("track:") else 0.0
                                           for nm, v in zip(extra, extra_values)])
        acc_names.append(f"acceleration_rms_g:{label}")
        acc_values.append(np.sqrt(var_a) / G_IN_S2)
        acc_rows.append(dvar_a / (2.0 * np.sqrt(var_a)) / G_IN_S2)
    outputs = [f"rms:{z}" for z in problem.z_names] + acc_names + ["mode_real", "mode_frequency_hz"]
    values = list(sigma) + acc_values + [lam.real, abs(lam.imag) / (2 * np.pi)]
    rows = list(dsigma) + acc_rows + [dlam.real, np.sign(lam.imag) * dlam.imag / (2 * np.pi)]
    notes = []
    if critical:
        from ..simulation.track import MPH
        slope = _real_part_speed_slope(problem, sigma, mode, J=J, var=var, gains=gains, mats=mats, lam=lam,
                                       dg_ds=dg_ds, dmats_dg=(dMg, dCg, dKg))
        dVcr = -dlam.real / slope / MPH                                      # mph per parameter unit
        outputs.append("critical_speed_mph")
        values.append(problem.speed_mph)
        rows.append(dVcr)
        if abs(lam.real) > 1e-6 * abs(lam):
            notes.append(f"the mode's real part at {problem.speed_mph:g} mph is {lam.real:.3g} 1/s, not zero: the "
                         "critical-speed derivative is that of the speed where it would be")
    deriv = np.array(rows)
    names = list(problem.model.parameter_names) + extra
    pvals = np.concatenate([problem.p, extra_values])
    unknown = [p for p in (parameters or ()) if p not in names]
    if unknown:
        raise ValueError(f"unknown parameters {', '.join(unknown)}; the model's parameters and the case's "
                         f"{', '.join(extra)}")
    cols = list(range(len(names))) if parameters is None else [names.index(p) for p in parameters]
    inputs = {**problem.case(), "mode": mode}
    return SLSensitivity(inputs, [names[c] for c in cols], pvals[cols].copy(), outputs, np.array(values),
                         deriv[:, cols], notes)


#: the names of the blended density's speeds (pdf ``trapezoidal_gaussian``, Section 5.3.2) [mph]
BLEND_SPEEDS = ("density:blend_low_mph", "density:blend_high_mph")


def _case_parameters(problem, sigma, var):
    """The case's parameters besides the model's: names, values, d gains / d them at fixed rms (n_g, n_x) and
    d var / d them at fixed gains (nz, n_x).  The track amplitude scales the input PSD, so var/A_a; the blend
    speeds move the gains of the ``trapezoidal_gaussian`` density (central differences of the blend weight's
    closed form, at fixed rms)."""
    import copy
    from ..sl.describing import speed_blend_weight
    names, values = [f"track:{problem.track.amplitude_name}"], [problem.track.amplitude]
    dg = [np.zeros(len(problem.gain_names))]
    dv = [var / problem.track.amplitude]
    if problem.pdf == "trapezoidal_gaussian":
        lo, hi = problem.blend_speeds_mph
        for k, name in enumerate(BLEND_SPEEDS):
            h = 1e-6 * (lo, hi)[k]
            g = []
            for sign in (1.0, -1.0):
                q = copy.copy(problem)
                pair = [lo, hi]
                pair[k] += sign * h
                q.blend_speeds_mph = tuple(pair)
                q.blend = float(speed_blend_weight(problem.speed_mph, *pair))
                g.append(q.gains(sigma))
            names.append(name)
            values.append((lo, hi)[k])
            dg.append((g[0] - g[1]) / (2 * h))
            dv.append(np.zeros_like(var))
    return names, np.array(values, dtype=float), np.column_stack(dg), np.column_stack(dv)


def critical_speed_sensitivity(model, speeds_mph, gains="heumann", pdf="gaussian", track_class=6, grid="thesis", *,
                               parameters=None, sweep=None, newton_steps: int = 6, **options) -> SLSensitivity:
    """The critical speed of the SL branch and its derivatives with respect to the parameters.

    The crossing is located by :func:`railgen.solvers.stability.sweep.stability_sweep` (or taken from ``sweep``), polished by
    Newton's method on Re lambda(V) = 0 along the fixed point (the total derivative d Re lambda / dV of
    :func:`sl_sensitivity`), and differentiated there: dV_cr/dp = -(d Re lambda/dp) / (d Re lambda/dV).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        The thesis level (the tables route).
    speeds_mph : sequence of float
        The speeds of the sweep that brackets the crossing.
    gains, pdf, track_class, grid
        As for :func:`railgen.solvers.stability.sweep.stability_sweep`.
    parameters : sequence of str, optional
        Parameter names to report (default: all).
    sweep : railgen.solvers.stability.sweep.StabilitySweep, optional
        A sweep of this case already run (its crossing is used).
    newton_steps : int
        Most Newton steps of the polish.
    **options
        ``start_mph`` of the sweep, and keyword options of
        :class:`railgen.solvers.sl.statlin.StatisticalLinearization` (``parameters`` there is ``model_parameters``
        here: overrides of the model's values).

    Returns
    -------
    SLSensitivity
        With the output ``critical_speed_mph`` (and the rms values and the crossing mode there).

    Raises
    ------
    ValueError
        When the branch stays stable over the range, or its critical speed is a fold (not differentiated).
    """
    from ..sl.statlin import linearization
    from ..stability.sweep import stability_sweep
    from ..simulation.track import MPH
    overrides = options.pop("model_parameters", None)
    if overrides:
        options["parameters"] = overrides
    start_mph = options.pop("start_mph", 30.0)
    if options.pop("route", "tables") != "tables":
        raise ValueError("sensitivities are implemented for the thesis level's tables route (route='tables')")
    if sweep is None:
        sweep = stability_sweep(model, speeds_mph, gains, pdf, track_class, grid, start_mph=start_mph, **options)
    crit = sweep.critical
    if crit is None:
        raise ValueError("the branch stays stable over this speed range: give speeds that bracket the critical "
                         "speed")
    if crit["kind"] != "crossing":
        raise ValueError(f"the critical speed here is a {crit['kind']} of the branch at {crit['speed_mph']:.4g} mph "
                         "(the stable solution ends and jumps), not a crossing; its derivatives are not implemented "
                         "(only a crossing mode's are)")
    V = float(crit["speed_mph"])
    br = sweep.branch
    v = np.asarray(br["speed_mph"])
    # the start: between the two branch points (in arclength order) where the crossing mode's real part changes
    # sign around V; an S-shaped branch is not monotone in speed, so a search by speed alone may pair points of
    # different sheets (and a fold also changes the stability, by a real eigenvalue, not by this mode)
    real = np.asarray(br.get("modes", {}).get(crit.get("mode"), {}).get("real", []), dtype=float)
    turns = [j for j in range(1, min(len(v), len(real))) if np.sign(real[j - 1]) != np.sign(real[j]) and
             min(v[j - 1], v[j]) - 1e-9 <= V <= max(v[j - 1], v[j]) + 1e-9]

    def zero_at(j):                                    # the segment's own estimate of the crossing speed
        return v[j - 1] + (v[j] - v[j - 1]) * real[j - 1] / (real[j - 1] - real[j])

    def starts():
        """Starts for the fixed point at V: each bracketing segment (nearest estimate first) interpolated, then
        its end points; without a bracket, the points around V by speed."""
        segments = (sorted(turns, key=lambda j: abs(zero_at(j) - V)) if turns
                    else [int(np.clip(np.searchsorted(v, V), 1, len(v) - 1))])
        for k in segments:
            w = float(np.clip((V - v[k - 1]) / (v[k] - v[k - 1]), 0.0, 1.0)) if v[k] != v[k - 1] else 0.0
            for a_, b_ in ((1 - w, w), (1.0, 0.0), (0.0, 1.0)):
                yield np.exp([a_ * np.log(br["rms"][z][k - 1]) + b_ * np.log(br["rms"][z][k]) for z in br["rms"]])

    problem = linearization(model, gains, pdf, V, track_class, grid, route="tables", **options)
    # the fixed point at V whose rightmost mode is nearest to the imaginary axis: the crossing's own sheet (near
    # a fold, other starts converge to another sheet, or not at all)
    found, message = None, ""
    for start in starts():
        fp = problem.fixed_point(start)
        if not fp.converged:
            message = fp.message
            continue
        sens = sl_sensitivity(problem, fp.sigma, parameters=parameters, mode="rightmost", critical=True)
        re = abs(sens.values[sens.outputs.index("mode_real")])
        if found is None or re < found[0]:
            found = (re, fp.sigma, sens)
        if re < 1e-3:
            break
    if found is None:
        raise ValueError(f"the SL at the crossing ({problem.speed_mph:.6g} mph) did not converge: {message}")
    _, sigma, sens = found
    for _ in range(newton_steps):
        real = sens.values[sens.outputs.index("mode_real")]
        step = -real / _real_part_speed_slope(problem, sigma) / MPH         # Newton on Re lambda(V) = 0 [mph]
        if abs(step) < 1e-9 * problem.speed_mph:
            return sens
        problem = problem.with_speed(problem.speed_mph + step)
        fp = problem.fixed_point(sigma)
        if not fp.converged:
            raise ValueError(f"the SL at the crossing ({problem.speed_mph:.6g} mph) did not converge: {fp.message}")
        sigma = fp.sigma
        sens = sl_sensitivity(problem, sigma, parameters=parameters, mode="rightmost", critical=True)
    raise ValueError(f"the crossing did not settle in {newton_steps} Newton steps (last step {step:.3g} mph)")


def _real_part_speed_slope(problem, sigma, mode="rightmost", *, J=None, var=None, gains=None, mats=None, lam=None,
                           dg_ds=None, dmats_dg=None) -> float:
    """d Re lambda / dV (total, along the fixed point: the rms values move with the speed) of a mode, per in/s;
    the keyword arguments are the pieces :func:`sl_sensitivity` has already computed at ``sigma``."""
    from ..modes import modes
    if J is None:
        _, J = problem.log_jacobian(np.log(sigma))
        gains = problem.gains(sigma)
        _, _, Hz, mats = problem._system(gains)
        var = problem._integrate(np.abs(Hz) ** 2)
        mds = modes(*mats[:3], problem.coordinate_names)
        lam = mds["eigenvalues"][_mode_index(mds, mode)]
        dg_ds = problem.gain_derivative(sigma)
        dmats_dg = problem.matrix_derivatives(gains)[:3]
    M, C, K = mats[:3]
    dvar_dV, dmats_V = _speed_partials(problem, sigma)
    dsigma_dV = sigma * -np.linalg.solve(J, dvar_dV / (2.0 * var))
    dgV = dg_ds * dsigma_dV[np.asarray(problem.gain_owner)]
    dMg, dCg, dKg = dmats_dg
    d = [dm + _einsum("gab,g->ab", dg, dgV) for dm, dg in zip(dmats_V, (dMg, dCg, dKg))]
    return float(mode_derivative(M, C, K, lam, d[0][None], d[1][None], d[2][None])[0].real)
