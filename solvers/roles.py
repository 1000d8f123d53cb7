"""What the solvers need to know about a model's states, from their roles (never from a vehicle's names).

The state vector of a generated model is not always [q; q_dot]: an element with an internal first-order state (the
damper node of a series spring-damper) adds a state without a rate, and it is a coordinate of the equivalent-linear
form (a row of ``eqlin`` with a zero mass).  These helpers give the maps between states and coordinates, and the
indices of the bodies' degrees of freedom, by :attr:`railgen.models.GeneratedModel.state_roles`.
"""
from __future__ import annotations

import numpy as np

__all__ = ["coordinate_maps", "yaw_rate_pairs", "lateral_indices", "n_states", "flange_clearance",
           "FLANGE_CONTACT_ANGLE"]


def n_states(model) -> int:
    """Length of the model's state vector."""
    return len(model.states)


def lateral_indices(model, body: str = "wheelset", rate: bool = False) -> list[int]:
    """Indices in the states of the lateral displacements (or rates) of every body of a kind, by index."""
    found = [(r.index, k) for k, r in enumerate(model.state_roles)
             if r.body == body and r.dof == "lateral" and r.rate == rate]
    return [k for _, k in sorted(found)]


def coordinate_maps(model) -> tuple[np.ndarray, np.ndarray]:
    """(Pq, Pv): the states as x = Pq y + Pv y' of the equivalent-linear coordinates y (``model.coordinates``).

    A displacement state (or an internal first-order state) is its coordinate; a rate state is the rate of the
    coordinate with the same role.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        Both of shape (number of states, number of coordinates).
    """
    roles = model.state_roles
    coords = model.coordinates
    by_role = {(r.body, r.dof, r.index, r.element): model.states[k] for k, r in enumerate(roles) if not r.rate}
    Pq = np.zeros((len(roles), len(coords)))
    Pv = np.zeros((len(roles), len(coords)))
    for k, r in enumerate(roles):
        name = by_role[(r.body, r.dof, r.index, r.element)] if r.rate else model.states[k]
        (Pv if r.rate else Pq)[k, coords.index(name)] = 1.0
    return Pq, Pv


def yaw_rate_pairs(model, kind: str = "coulomb") -> list[tuple[int, int | None, str]]:
    """For every nonlinear element of ``kind`` on a bolster's yaw rate (the centreplate's Coulomb friction): the
    state index of the bolster's yaw rate, that of the carbody's yaw rate (None when the carbody does not yaw, the
    half carbody) and the element's breakout parameter.

    The bolster of an element is found by its input's map: the bolster yaw rate state the input depends on.
    """
    out = []
    roles = model.state_roles
    zx = None
    for zname, info in model.manifest["nonlinear_elements"].items():
        if info["kind"] != kind:
            continue
        if zx is None:
            zx = model.z_maps()(model.parameters())[0].full()
        row = zx[model.nonlinearity_inputs.index(zname)]
        bolster = [k for k, r in enumerate(roles) if r.body == "bolster" and r.dof == "yaw" and r.rate
                   and row[k] != 0]
        if not bolster:
            raise ValueError(f"model {model.name}: the {kind} element {zname!r} does not act on a bolster's yaw rate")
        carbody = [k for k, r in enumerate(roles) if r.body == "carbody" and r.dof == "yaw" and r.rate]
        out.append((bolster[0], carbody[0] if carbody else None, info["parameters"]["breakout"]))
    return out


#: the contact angle [rad] beyond which a geometry table is read as flange contact (when the model gives no flange
#: clearance)
FLANGE_CONTACT_ANGLE = 0.35


def flange_clearance(model, geometry=None, value: float | None = None) -> float:
    """The excursion [in] beyond which the simulation halves its step (flange contact).

    ``value`` when given; else the model's ``flange_clearance`` parameter (its role in the manifest); else the
    smallest excursion where a contact angle of ``geometry`` exceeds :data:`FLANGE_CONTACT_ANGLE`; else the edge
    of the table.

    Raises
    ------
    ValueError
        For a value that is not positive.
    """
    if value is None and "flange_clearance" in model.manifest.get("parameter_roles", {}):
        value = model.parameter_of("flange_clearance")
    if value is None and geometry is not None:
        if hasattr(geometry, "grid_in"):                      # a WheelRailTable: its own grid and range
            lo, hi = geometry.range_in
            x = geometry.grid_in[(geometry.grid_in >= lo) & (geometry.grid_in <= hi)]
            angles = geometry.values(x, ["delta_L", "delta_R"])
        else:
            x = model.geometry_grid()
            angles = np.asarray(geometry, float)[:, 2:4]
        flange = np.flatnonzero(np.max(angles, axis=1) > FLANGE_CONTACT_ANGLE)
        value = float(np.min(np.abs(x[flange]))) if flange.size else float(np.max(np.abs(x)))
    if value is None:
        value = float(np.max(np.abs(model.geometry_grid())))
    if not value > 0:
        raise ValueError(f"flange_clearance must be positive, got {value}")
    return float(value)
