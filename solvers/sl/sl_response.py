"""The response of a statistical linearization's equivalent linear system, formed again from the generated model at
the result's gains (for quantities the SL result does not store: carbody points, wheel/rail forces)."""
from __future__ import annotations

import numpy as np

from railgen.units import G_IN_S2

from ..simulation.track import MPH
from ..simulation.track import track_input as _track_input

__all__ = ["coordinate_response"]

#: the carbody's label in an SL result's accelerations
CENTRE = "carbody"


def coordinate_response(model, result, *, parameters=None, track=None):
    """The equivalent linear system of a statistical linearization at its gains: the coordinates' transfer
    functions from the track input, formed again from the generated ``eqlin`` (or ``eqlin_elements``) and checked
    against the result (its matrices and its acceleration PSDs).

    H(w) = (K - w^2 M + j w C)^-1 (B0 + j w B1) e(w), e_i(w) = exp(-j w tau_i) the axles' delays, so that
    q(w) = H(w) u_1(w) with u_1 the alignment at the first axle (4.13).

    Parameters
    ----------
    model : railgen.models.GeneratedModel
    result : railgen.solvers.sl.statlin.StatlinResult
        A stationary SL result of ``model``.
    parameters : dict, optional
        The parameter overrides the SL was solved with.
    track : optional
        The track input the SL was solved with (default: the result's own).

    Returns
    -------
    tuple
        ``(H, omega, S_u, matrices)``: H of shape (n_freq, n_coordinates), omega [rad/s], the alignment's temporal
        PSD per rad/s [in^2 s/rad], and ``matrices`` {M, C, K, B0, B1, gains, gain_names, p, V, e, function}
        as used.
    """
    inputs = result.inputs
    elements = inputs.get("route") == "elements"
    name = "eqlin_elements" if elements else "eqlin"
    if name not in model.manifest["functions"]:
        raise ValueError(f"model {model.name} has no {name!r}, which result.inputs['route'] needs")
    gain_names = list(model.manifest["element_gains"]) if elements else model.gain_names
    missing = [g for g in gain_names if g not in result.gains]
    if missing:
        raise ValueError(f"result.gains lacks {', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''} of "
                         f"model {model.name}")
    g = np.array([result.gains[k] for k in gain_names])
    p = model.parameters(**(parameters or {}))
    V = float(inputs["speed_mph"]) * MPH
    n, m = len(model.coordinates), len(model.manifest["inputs"]) // 2
    big = np.asarray(model.eqlin_stacked(name)(g, p, V))
    M, C, K, B0, B1 = (big[:, :n], big[:, n:2 * n], big[:, 2 * n:3 * n], big[:, 3 * n:3 * n + m],
                       big[:, 3 * n + m:])
    hint = "pass the parameters= (and track=) the SL was solved with"
    for key, mat in (("M", M), ("C", C), ("K", K)):
        ref = result.matrices.get(key)
        if ref is not None and not np.allclose(mat, ref, rtol=1e-9, atol=1e-12 * max(np.abs(ref).max(), 1.0)):
            raise ValueError(f"the model's {key} at result.gains differs from result.matrices[{key!r}]: {hint}")
    w = 2 * np.pi * np.asarray(result.frequencies_hz, float)
    tau = np.asarray(model.delays(p, V)).ravel()
    e = np.exp(-1j * w[:, None] * tau[None, :])
    jw = 1j * w[:, None]
    A = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * C[None]
    Y = np.linalg.solve(A, (e @ B0.T + jw * (e @ B1.T))[..., None])[..., 0]
    spec = track if track is not None else (inputs.get("track") or inputs.get("track_class"))
    S = _track_input(spec).temporal_psd(w, V)                       # per rad/s
    G = G_IN_S2
    roles = model.coordinate_roles
    for k, r in enumerate(roles):
        label = CENTRE if (r.body, r.dof) == ("carbody", "lateral") else \
            f"truck_{r.index}" if (r.body, r.dof) == ("truck", "lateral") else None
        if label is None or label not in result.acceleration_psd_g:
            continue
        mine = 2 * np.pi * np.abs(w**2 * Y[:, k]) ** 2 * S / G**2
        ref = np.asarray(result.acceleration_psd_g[label])
        if not np.allclose(mine, ref, rtol=1e-6, atol=1e-9 * ref.max()):
            raise ValueError(f"the {label} acceleration PSD formed again from result.gains differs from the "
                             f"result's: {hint}")
    return Y, w, S, {"M": M, "C": C, "K": K, "B0": B0, "B1": B1, "gains": g, "gain_names": gain_names, "p": p, "V": V,
                     "e": e, "function": name}


