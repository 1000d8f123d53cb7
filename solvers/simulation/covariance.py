"""Exact stationary covariance of an equivalent-linear vehicle on random alignment, by a Lyapunov equation.

The alignment spectrum of (2.9) is rational: it is the output of the shaping filter (2.13)-(2.15)
G(s) = sqrt(A_a v) omega_c / ((s + omega_A)(s + omega_c)) driven by white noise (v in ft/s).  Each axle's delay
e^{-s tau} is replaced by cascaded Pade approximants, the filter, the delays and the vehicle are stacked into one state
space, and A P + P A^T + pi B B^T = 0 gives the covariance (the factor pi turns the one-sided spectrum per rad/s of
:func:`railgen.solvers.simulation.track.alignment_psd` into white-noise intensity).  This is the independent check of the
frequency integrals of :mod:`railgen.solvers.sl.statlin`.
"""
from __future__ import annotations

import numpy as np
from scipy import linalg

__all__ = ["stationary_covariance", "pade_delay"]


def _pade_section(tau: float, order: int):
    """[order/order] Pade approximant of e^{-s tau} as (A, B, C, D): closed-form coefficients, companion form."""
    from math import factorial
    from scipy.signal import tf2ss
    coef = [factorial(2 * order - k) * factorial(order) / (factorial(2 * order) * factorial(k)
                                                               * factorial(order - k)) for k in range(order + 1)]
    num = np.array([c * (-tau) ** k for k, c in enumerate(coef)])[::-1]     # highest power first
    den = np.array([c * tau ** k for k, c in enumerate(coef)])[::-1]
    return tf2ss(num / den[0], den / den[0])


def pade_delay(tau: float, sections: int = 8, order: int = 3):
    """State space (A, B, C, D) of e^{-s tau} as ``sections`` cascaded [order/order] Pade approximants of tau/sections
    (well conditioned, unlike one high-order approximant)."""
    if tau == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
    A, B, C, D = _pade_section(tau / sections, order)
    for _ in range(sections - 1):
        a2, b2, c2, d2 = _pade_section(tau / sections, order)
        # series: first (A, B, C, D) then (a2, b2, c2, d2)
        n1, n2 = A.shape[0], a2.shape[0]
        A = np.block([[A, np.zeros((n1, n2))], [b2 @ C, a2]])
        B = np.vstack([B, b2 @ D])
        C = np.hstack([d2 @ C, c2])
        D = d2 @ D
    return A, B, C, D


def stationary_covariance(M, C, K, B0, B1, tau, Zx, Zu, speed_in_s: float, track, pade_sections: int = 8,
                          return_system: bool = False):
    """Stationary variances of z = Zx [y; y'] + Zu [u; u'] for M y'' + C y' + K y = B0 u + B1 u'.

    Parameters
    ----------
    M, C, K, B0, B1 : numpy.ndarray
        The equivalent-linear matrices (n x n, n x m).
    tau : array_like
        Axle delays [s] (m).
    Zx, Zu : numpy.ndarray
        The nonlinearity inputs' maps from the state and the input.
    speed_in_s : float
    track : railgen.solvers.simulation.track.TrackClass
    pade_sections : int
        Cascaded [3/3] Pade sections per delay.

    Returns
    -------
    numpy.ndarray
        Variances of z.
    """
    n, m = B0.shape
    v = speed_in_s / 12.0
    wa, wc = track.Omega_A * v, track.Omega_c * v
    # shaping filter: u1 = g wc x1, x1' = -wa x1 + x2 ... as the product of two first-order lags
    Af = np.array([[-wa, 1.0], [0.0, -wc]])
    Bf = np.array([[0.0], [np.sqrt(track.A_a * v) * wc]])
    Cf = np.array([[1.0, 0.0]])
    # each axle's alignment: u_i = pade_i(u_1); stack the Pade states, driven by u_1 = Cf xf
    ustates = []
    for t in tau:
        Ap, Bp, Cp, Dp = pade_delay(float(t), pade_sections)
        ustates.append((Ap, Bp, Cp, Dp))
    nf = 2
    npd = sum(a.shape[0] for a, *_ in ustates)
    ns = nf + npd + 2 * n
    A = np.zeros((ns, ns))
    Bw = np.zeros((ns, 1))
    A[:nf, :nf] = Af
    Bw[:nf] = Bf
    # u and u' as linear maps of the full state: U = Su x, Ud = Sud x (u1' = Cf Af xf, no noise: relative degree 2)
    Su, Sud = np.zeros((m, ns)), np.zeros((m, ns))
    k = nf
    for i, (Ap, Bp, Cp, Dp) in enumerate(ustates):
        q = Ap.shape[0]
        A[k:k + q, k:k + q] = Ap
        A[k:k + q, :nf] = Bp @ Cf
        Su[i, k:k + q] = Cp
        Su[i, :nf] += (Dp @ Cf).ravel()
        # u_i' = Cp (Ap xp + Bp u1) + Dp u1'
        Sud[i, k:k + q] = (Cp @ Ap).ravel()
        Sud[i, :nf] += (Cp @ Bp @ Cf + Dp @ Cf @ Af).ravel()
        k += q
    iy = slice(k, k + n)
    iv = slice(k + n, k + 2 * n)
    Minv = np.linalg.inv(M)
    A[iy, iv] = np.eye(n)
    A[iv, iy] = -Minv @ K
    A[iv, iv] = -Minv @ C
    A[iv, :] += Minv @ (B0 @ Su + B1 @ Sud)
    X = np.zeros((2 * n, ns))
    X[:, k:k + 2 * n] = np.eye(2 * n)
    Zmap = Zx @ X + Zu @ np.vstack([Su, Sud])
    if return_system:
        return A, Bw, Zmap
    # balance first: the vehicle's entries span many decades and Bartels-Stewart loses the covariance otherwise
    Ab, (scale, _) = linalg.matrix_balance(A, permute=False, separate=True)
    Bb, Zb = Bw / scale[:, None], Zmap * scale[None, :]
    P = linalg.solve_continuous_lyapunov(Ab, -np.pi * Bb @ Bb.T)
    return np.einsum("ij,jk,ik->i", Zb, P, Zb)
