"""A.1 Definition of axes.

Four kinds of axes, all expressed here by their unit vectors' components in the *equilibrium* axes
(i''', j''', k''': forward, left, up), each vector a 3x1 column:

* equilibrium axes i''', j''', k''';
* intermediate axes i'', j'', k'': the equilibrium axes yawed by psi about k''' (A.1.2);
* body axes i', j', k': the intermediate axes rolled by phi about i'' (A.1.1); they do not spin (A.1.3);
* contact-plane axes e1, e2, e3 of each wheel: the body axes rolled by the contact angle about i' (A.1.4, A.1.5),
  e3 the outward normal of the wheel surface, e2 in the contact plane across the rail.

Rolls about the same axis add, so the left contact plane is the *intermediate* frame rolled by delta_L + phi and the
right one by -(delta_R - phi); building them that way keeps the thesis's angle sums delta_L + phi, delta_R - phi intact
in the expressions.
"""
from __future__ import annotations

import sympy as sp

from .symbols import delta_L, delta_R, phi, psi

__all__ = ["Axes", "yaw", "roll", "axes"]


def yaw(angle: sp.Expr) -> sp.Matrix:
    """Columns: the yawed axes' unit vectors in the axes they are yawed from (A.1.2, transposed)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def roll(angle: sp.Expr) -> sp.Matrix:
    """Columns: the rolled axes' unit vectors in the axes they are rolled from (A.1.1, transposed)."""
    c, s = sp.cos(angle), sp.sin(angle)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


class Axes:
    """The axes of A.1 for one wheelset pose (yaw ``psi``, roll ``phi``, contact angles ``delta_L``, ``delta_R``).

    Attributes hold unit vectors in equilibrium components: ``i3, j3, k3`` (i''', j''', k'''), ``i2, j2, k2``
    (i'', j'', k''), ``i1, j1, k1`` (body i', j', k'), and ``e1L, e2L, e3L``, ``e1R, e2R, e3R`` (contact planes).
    ``body`` is the 3x3 matrix whose columns are i', j', k' (the transpose of A.1.3).
    """

    def __init__(self, psi_: sp.Expr = psi, phi_: sp.Expr = phi,
                 delta_L_: sp.Expr = delta_L, delta_R_: sp.Expr = delta_R):
        eye = sp.eye(3)
        self.i3, self.j3, self.k3 = eye[:, 0], eye[:, 1], eye[:, 2]
        self.intermediate = yaw(psi_)                                     # A.1.2
        self.i2, self.j2, self.k2 = (self.intermediate[:, k] for k in range(3))
        self.body = self.intermediate * roll(phi_)                         # A.1.1 with A.1.2 -> A.1.3
        self.i1, self.j1, self.k1 = (self.body[:, k] for k in range(3))
        left = self.intermediate * roll(delta_L_ + phi_)                   # A.1.5: body rolled by +delta_L
        right = self.intermediate * roll(-(delta_R_ - phi_))               # A.1.4: body rolled by -delta_R
        self.e1L, self.e2L, self.e3L = (left[:, k] for k in range(3))
        self.e1R, self.e2R, self.e3R = (right[:, k] for k in range(3))


#: the axes at the wheelset's general pose
axes = Axes()
