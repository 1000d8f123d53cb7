"""Eigenvalue stability of an equivalent-linear system M y'' + C y' + K y = 0: modes and the least damped one."""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

__all__ = ["modes", "least_damped_mode"]


def modes(M, C, K, names=None) -> dict:
    """Eigenvalues and mode shapes of the first-order system [y; y'] of M y'' + C y' + K y = 0.

    The mass matrix of the generated models is diagonal and positive, so the standard problem of
    [[0, I], [-M^-1 K, -M^-1 C]] is used (a numeric solve with M, not a symbolic inverse); a singular M falls back to
    the generalised problem.

    Returns
    -------
    dict
        ``eigenvalues`` (complex, 2n), ``shapes`` (n x 2n, the displacement parts), ``names``.
    """
    n = M.shape[0]
    try:
        MK, MC = np.linalg.solve(M, K), np.linalg.solve(M, C)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-MK, -MC]])
        lam, vec = np.linalg.eig(A)
    except np.linalg.LinAlgError:
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
        B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
        lam, vec = sla.eig(A, B)
    return {"eigenvalues": lam, "shapes": vec[:n], "names": list(names or range(n))}


def least_damped_mode(m: dict) -> dict:
    """The oscillatory mode with the smallest damping ratio (or the rightmost real root if none oscillates).

    Parameters
    ----------
    m : dict
        The output of :func:`modes`.

    Returns
    -------
    dict
        ``{real, imag, damping_ratio, frequency_hz, mode_shape}``; the mode shape gives each degree of freedom's
        share (magnitude normalised to the largest, and phase in degrees).
    """
    lam = m["eigenvalues"]
    finite = np.isfinite(lam)
    osc = finite & (lam.imag > 1e-9)
    idx = np.flatnonzero(osc) if np.any(osc) else np.flatnonzero(finite)
    zeta = -lam[idx].real / np.abs(lam[idx])
    k = idx[np.argmin(zeta)]
    s = lam[k]
    shape = m["shapes"][:, k]
    big = np.argmax(np.abs(shape))
    shape = shape / shape[big]
    return {"real": float(s.real), "imag": float(s.imag), "damping_ratio": float(-s.real / abs(s)),
            "frequency_hz": float(abs(s.imag) / (2 * np.pi)),
            "mode_shape": {str(nm): {"magnitude": float(abs(v)), "phase_deg": float(np.degrees(np.angle(v)))}
                           for nm, v in zip(m["names"], shape)}}
