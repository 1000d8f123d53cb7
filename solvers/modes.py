"""Eigenvalue stability of an equivalent-linear system M y'' + C y' + K y = 0: modes, the least damped one, and
modes followed along a branch by their shapes (modal assurance criterion) and named from them."""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

__all__ = ["modes", "asymptotically_stable", "NEUTRAL_REAL_PART", "least_damped_mode", "mac", "dof_groups",
           "energy_shares", "name_mode", "track_modes",
           "label_tracked_modes", "kinematic_index", "KINEMATIC_INDEX_MAX"]


def modes(M, C, K, names=None) -> dict:
    """Eigenvalues and mode shapes of the first-order system [y; y'] of M y'' + C y' + K y = 0.

    With a regular mass matrix the standard problem of [[0, I], [-M^-1 K, -M^-1 C]] is used (a numeric solve with M,
    not a symbolic inverse).  A singular M (a model with internal first-order states, e.g. the damper node of a
    series spring-damper, whose rows of M are zero) falls back to the generalised problem, whose infinite
    eigenvalues (one per rank defect of M) are dropped: the finite ones are returned, a fixed count for a fixed
    structure, so that modes can be tracked along a branch.

    Parameters
    ----------
    M, C, K : numpy.ndarray
        The (n, n) mass, damping and stiffness matrices.
    names : sequence, optional
        A label per coordinate (default: 0..n-1).

    Returns
    -------
    dict
        ``eigenvalues`` (complex: 2n, less the rank defect of M), ``shapes`` (n x that, the displacement parts),
        ``names``.
    """
    n = M.shape[0]
    defect = n - int(np.linalg.matrix_rank(M)) if n else 0
    lam = vec = None
    if defect == 0:
        try:
            MK, MC = np.linalg.solve(M, K), np.linalg.solve(M, C)
            A = np.block([[np.zeros((n, n)), np.eye(n)], [-MK, -MC]])
            lam, vec = np.linalg.eig(A)
        except np.linalg.LinAlgError:
            defect = max(defect, 1)
    if lam is None:
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
        B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
        (alpha, beta), vec = sla.eig(A, B, homogeneous_eigvals=True)
        # the infinite eigenvalues: the `defect` ones of smallest |beta| / |alpha| (beta = 0 up to round-off)
        ratio = np.abs(beta) / np.maximum(np.abs(alpha), 1e-300)
        keep = np.sort(np.argsort(ratio)[defect:]) if defect else np.arange(len(alpha))
        keep = keep[np.abs(beta[keep]) > 0]
        lam = alpha[keep] / beta[keep]
        vec = vec[:, keep]
        finite = np.isfinite(lam)
        lam, vec = lam[finite], vec[:, finite]
    return {"eigenvalues": lam, "shapes": vec[:n], "names": list(names if names is not None else range(n))}


#: a real part within this share of the spectrum's largest modulus of zero is zero: a neutral mode (the zero
#: eigenvalue of a singular stiffness, e.g. a dead band inside its clearance) is not asymptotically stable, whatever
#: the sign of its round-off
NEUTRAL_REAL_PART = 1e-9


def asymptotically_stable(eigenvalues) -> bool:
    """Whether every eigenvalue lies in the open left half-plane by more than round-off.

    Parameters
    ----------
    eigenvalues : array_like
        The (complex) eigenvalues of a first-order system.

    Returns
    -------
    bool
        ``max Re(lambda) < -NEUTRAL_REAL_PART * max(1, max |lambda|)``: a neutral mode (a zero eigenvalue, whose
        computed real part is round-off of either sign) has no stationary response and does not count as stable.
    """
    lam = np.asarray(eigenvalues)
    if lam.size == 0:
        return True
    return bool(np.max(lam.real) < -NEUTRAL_REAL_PART * max(1.0, float(np.max(np.abs(lam)))))


def mac(a, b) -> float:
    """Modal assurance criterion ``|a^H b|^2 / (|a|^2 |b|^2)`` of two complex mode shapes."""
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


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


# --- modes along a branch: tracking by shape, names from the shape ----------------------------------------------
def dof_groups(roles) -> list[tuple[str, str, int]]:
    """(body kind, motion, truck) of every coordinate, from its role.

    Parameters
    ----------
    roles : sequence
        The coordinates' roles (:class:`railgen.contract.StateRole`, e.g. ``model.coordinate_roles``); an entry
        without a role (a plain label, as the validation oscillators have) is ``("other", str(label), 0)``.

    Returns
    -------
    list of tuple
        Body kind ``wheelset``, ``truck``, ``bolster``, ``carbody`` (or ``other``), motion ``lateral``/``yaw``/
        ``roll`` (``internal`` for an element's first-order state), and the truck the body belongs to (0 for the
        carbody).  The wheelsets are shared among the trucks in order (axles 1-3 on truck 1 of a six-axle
        locomotive).
    """
    roles = list(roles)
    has = [r for r in roles if hasattr(r, "body")]
    n_trucks = max(1, sum(1 for r in has if r.body == "truck" and r.dof == "lateral"))
    n_axles = sum(1 for r in has if r.body == "wheelset" and r.dof == "lateral")
    per_truck = max(1, n_axles // n_trucks)
    out = []
    for r in roles:
        if not hasattr(r, "body"):
            out.append(("other", str(r), 0))
        elif r.body == "wheelset":
            out.append(("wheelset", r.dof, (int(r.index) - 1) // per_truck + 1))
        elif r.body in ("truck", "bolster"):
            out.append((r.body, r.dof, int(r.index)))
        elif r.body == "carbody":
            out.append(("carbody", r.dof, 0))
        else:
            out.append(("other", f"{r.body}_{r.dof}", 0))
    return out


def energy_shares(shape, mass) -> np.ndarray:
    """Share of every coordinate in a mode's kinetic energy, ``m_k |phi_k|^2 / sum`` (the mass matrix's diagonal)."""
    e = np.asarray(mass, dtype=float) * np.abs(np.asarray(shape)) ** 2
    return e / max(e.sum(), 1e-300)


def name_mode(shape, eigenvalue, roles, mass) -> str:
    """A name for a mode from its shape, in the words of the field.

    The body group (the wheelsets of one truck, a truck frame, a bolster, the carbody) with the largest share of
    the modal kinetic energy names the mode, with its dominant motion: ``carbody_lateral``, ``carbody_roll``,
    ``carbody_yaw``, ``truck_1_lateral``, ``truck_1_yaw``, ``truck_1_roll``, ``bolster_1_yaw``.  A mode whose
    energy sits mostly in the wheelsets of truck t is a wheelset mode of that truck, ``wheelsets_truck_t``; the
    least damped of these along a branch is the kinematic (hunting) mode (:func:`label_tracked_modes`).  A real
    eigenvalue gets the prefix ``overdamped_``.

    Parameters
    ----------
    shape : array_like
        The mode's displacement shape (one complex value per coordinate).
    eigenvalue : complex
    roles : sequence
        The roles of the model's coordinates (``model.coordinate_roles``; see :func:`dof_groups`).
    mass : array_like
        The mass matrix's diagonal.

    Returns
    -------
    str
    """
    groups = dof_groups(roles)
    e = energy_shares(shape, mass)
    share: dict = {}
    for (kind, motion, truck), ek in zip(groups, e):
        key = (kind, truck)
        share[key] = share.get(key, 0.0) + ek
    kind, truck = max(share, key=share.get)
    if kind == "wheelset":
        base = f"wheelsets_truck_{truck}"
    else:
        motion = {}
        for (k2, m2, t2), ek in zip(groups, e):
            if (k2, t2) == (kind, truck):
                motion[m2] = motion.get(m2, 0.0) + ek
        dom = max(motion, key=motion.get)
        base = f"carbody_{dom}" if kind == "carbody" else (f"{kind}_{truck}_{dom}" if kind != "other" else dom)
    lam = complex(eigenvalue)
    return base if abs(lam.imag) > 1e-6 * max(abs(lam), 1e-300) else f"overdamped_{base}"


def track_modes(eigenvalues, shapes) -> np.ndarray:
    """Follow the modes from point to point along a branch by their shapes.

    Parameters
    ----------
    eigenvalues : sequence of numpy.ndarray
        Per point, the 2n eigenvalues.
    shapes : sequence of numpy.ndarray
        Per point, the (n, 2n) mode shapes (displacement parts).

    Returns
    -------
    numpy.ndarray
        (points, 2n): ``order[k, i]`` is the index, at point k, of tracked mode i (numbered as at point 0).  The
        modes of neighbouring points are paired by an assignment that minimises 1 - MAC (modal assurance criterion)
        plus the eigenvalues' relative distance (which separates a mode from its complex conjugate).
    """
    from scipy.optimize import linear_sum_assignment

    n_pts = len(eigenvalues)
    order = np.zeros((n_pts, len(eigenvalues[0])), dtype=int)
    order[0] = np.arange(len(eigenvalues[0]))
    for k in range(1, n_pts):
        la, sa = eigenvalues[k - 1][order[k - 1]], shapes[k - 1][:, order[k - 1]]
        lb, sb = eigenvalues[k], shapes[k]
        num = np.abs(sa.conj().T @ sb) ** 2
        den = np.outer(np.sum(np.abs(sa) ** 2, axis=0), np.sum(np.abs(sb) ** 2, axis=0))
        mac_ab = num / np.maximum(den, 1e-300)
        dist = np.abs(la[:, None] - lb[None, :]) / (np.abs(la)[:, None] + np.abs(lb)[None, :] + 1e-12)
        rows, cols = linear_sum_assignment((1.0 - mac_ab) + dist)
        order[k, rows] = cols
    return order


#: a mode is kinematic when its wheelsets roll with little lateral creep: its kinematic index
#: (:func:`kinematic_index`) below this somewhere along the points (the smallest of the hunting modes of the SDP40,
#: the Cooperrider car and the coach: 0.00-0.04, 0.00-0.03 and 0.19; of the heavily damped creep modes of their
#: wheelsets: 0.35 and more, about 1 in most)
KINEMATIC_INDEX_MAX = 0.25


def kinematic_index(shape, eigenvalue, roles, speed_in_s: float) -> float | None:
    """How far a mode's wheelsets are from rolling without lateral creep: 0 for the kinematic (Klingel) motion.

    A wheelset that rolls along its own heading has no lateral creepage, y' = V psi; in a mode of eigenvalue s,
    with each wheelset's lateral and yaw amplitudes y_i, psi_i, that is s y_i = V psi_i: the yaw follows the
    lateral motion a quarter period behind, with the amplitude ratio ``|psi/y| = omega/V``.  The index is ::

        sum_i |s y_i - V psi_i|^2 / sum_i (|s y_i|^2 + |V psi_i|^2)

    0 for pure rolling and about 1 for a mode whose wheelsets slide (the heavily damped creep modes), whatever the
    share of the mode's energy in the wheelsets (a bogie's hunting mode has most of it in the bogie frame).

    Parameters
    ----------
    shape : array_like
        The mode's displacement shape on the coordinates.
    eigenvalue : complex
    roles : sequence of railgen.contract.StateRole
        The coordinates' roles.
    speed_in_s : float
        The speed [in/s] (the lengths of the shape in inches).

    Returns
    -------
    float or None
        None for a model without wheelset coordinates.
    """
    shape = np.asarray(shape)
    lat = {int(r.index): k for k, r in enumerate(roles) if getattr(r, "body", None) == "wheelset"
           and r.dof == "lateral"}
    yaw = {int(r.index): k for k, r in enumerate(roles) if getattr(r, "body", None) == "wheelset" and r.dof == "yaw"}
    axles = sorted(set(lat) & set(yaw))
    if not axles:
        return None
    s = complex(eigenvalue)
    y = np.array([shape[lat[i]] for i in axles])
    psi = np.array([shape[yaw[i]] for i in axles])
    num = np.sum(np.abs(s * y - speed_in_s * psi) ** 2)
    den = np.sum(np.abs(s * y) ** 2 + np.abs(speed_in_s * psi) ** 2)
    return float(num / den) if den > 0 else None


def _wheelset_truck(shape, roles) -> int | None:
    """The truck whose wheelsets move most in a mode (lateral amplitudes), by the wheelsets' trucks."""
    groups = dof_groups(roles)
    amp: dict = {}
    for (kind, motion, truck), v in zip(groups, np.asarray(shape)):
        if kind == "wheelset" and motion == "lateral":
            amp[truck] = amp.get(truck, 0.0) + abs(v) ** 2
    return max(amp, key=amp.get) if amp else None


def label_tracked_modes(eigenvalues, shapes, order, roles, mass, speeds_in_s=None) -> list[str]:
    """Names of the tracked modes (:func:`track_modes`): each named (:func:`name_mode`) at the point where its
    damping ratio is smallest; names that repeat get a suffix ``_2``, ``_3`` by frequency.

    The kinematic (hunting) mode of each truck, ``kinematic_truck_t``, is named by what makes it kinematic.  With
    the speeds of the points (``speeds_in_s``) it is, among the oscillatory modes that are not the carbody's, whose
    wheelsets roll with little lateral creep somewhere along the points (:func:`kinematic_index` below
    :data:`KINEMATIC_INDEX_MAX`) and in which the wheelsets of truck t move most, the first to lose its stability
    along the points (else the least damped) -- whatever its energy shares say: a bogie's hunting mode may have most
    of its energy in the bogie frame, and the heavily damped creep modes of the wheelsets most of theirs in the
    wheelsets.  Without the speeds, the least damped mode with most of its energy in the wheelsets of truck t is
    taken (the rule of the thesis's vehicle, whose kinematic modes are its wheelset modes)."""
    n_modes = order.shape[1]
    lam = np.array([eigenvalues[k][order[k]] for k in range(len(order))])          # (points, modes)
    zeta = -lam.real / np.maximum(np.abs(lam), 1e-300)
    names, best_zeta, freq, best_k = [], [], [], []
    for i in range(n_modes):
        k = int(np.argmin(zeta[:, i]))
        names.append(name_mode(shapes[k][:, order[k, i]], lam[k, i], roles, mass))
        best_zeta.append(zeta[k, i])
        freq.append(abs(lam[k, i].imag))
        best_k.append(k)
    names = list(names)
    oscillatory = [i for i in range(n_modes) if np.mean(lam[:, i].imag > 0) > 0.5]
    if speeds_in_s is not None:
        speeds = np.broadcast_to(np.asarray(speeds_in_s, dtype=float), (len(order),))
        candidates: dict = {}
        for i in oscillatory:
            if names[i].startswith("carbody"):
                continue                                   # the carbody's modes, whatever its wheelsets do
            k = best_k[i]
            truck = _wheelset_truck(shapes[k][:, order[k, i]], roles)
            kappas = [kinematic_index(shapes[j][:, order[j, i]], lam[j, i], roles, speeds[j])
                      for j in range(len(order)) if lam[j, i].imag > 0]
            kappas = [x for x in kappas if x is not None]
            if kappas and truck is not None and min(kappas) < KINEMATIC_INDEX_MAX:
                candidates.setdefault(truck, []).append(i)
        def first_unstable(i):
            k = np.flatnonzero(lam[:, i].real > 0)
            return int(k[0]) if k.size else len(order)

        for truck, cands in candidates.items():
            # the hunting mode: the first to lose its stability along the points, else the least damped
            least = min(cands, key=lambda i: (first_unstable(i), best_zeta[i]))
            names[least] = f"kinematic_truck_{truck}"
    else:
        for base in {nm for nm in names if nm.startswith("wheelsets_truck_")}:
            members = [i for i, nm in enumerate(names) if nm == base and i in oscillatory]
            if members:
                names[min(members, key=lambda i: best_zeta[i])] = base.replace("wheelsets_", "kinematic_")
    for nm in set(names):
        members = sorted((i for i, x in enumerate(names) if x == nm), key=lambda i: freq[i])
        for j, i in enumerate(members[1:], start=2):
            names[i] = f"{nm}_{j}"
    return names
