"""A.4 and A.5: the normal and creep forces at the two contacts, as vectors in the equilibrium axes.

* Normal forces (A.4.1, A.4.2) act along the rail's surface normal.  The rail is a prism along i''', so its normal lies
  in the track cross-section: it is the contact-plane normal e3 of the *un-yawed* wheelset, tilted by delta_L + phi
  (left) and delta_R - phi (right).  Written with the vertical components n_L = N_L cos(delta_L + phi),
  n_R = N_R cos(delta_R - phi) as unknowns, the force is n (k''' -/+ tan(angle) j''').
* Creep forces and moments (A.5) act in the wheel's contact plane: F = F'_x e1 + F'_y e2, M = M'_z e3.

How the contact is modelled beyond the thesis's choices is a :class:`railgen.derivation.contact_model.ContactModel`.
"""
from __future__ import annotations

import sympy as sp

from .axes import Axes
from .axes import axes as ax
from .symbols import F_Lx, F_Ly, F_Rx, F_Ry, M_Lz, M_Rz, delta_L, delta_R, phi

__all__ = [
    "n_L", "n_R", "gamma_L", "gamma_R", "tan_L", "tan_R",
    "normal_force_left", "normal_force_right", "normal_force_direction_left", "normal_force_direction_right",
    "creep_force_left", "creep_force_right", "creep_moment_left", "creep_moment_right",
]

#: vertical components of the normal forces, the unknowns of the normal-load problem (A.4.3, A.4.4)
n_L, n_R = sp.symbols("n_L n_R", real=True)

#: contact-plane inclinations in the track cross-section
gamma_L = delta_L + phi
gamma_R = delta_R - phi
tan_L, tan_R = sp.tan(gamma_L), sp.tan(gamma_R)

_rail = Axes(psi_=sp.Integer(0))
#: unit normals of A.4.1, A.4.2 (the un-yawed contact-plane normals)
normal_force_direction_left = _rail.e3L
normal_force_direction_right = _rail.e3R

#: A.4.1 and A.4.2 with N cos(angle) = n:  N_L = n_L (-tan(delta_L + phi) j''' + k''')
normal_force_left = n_L * sp.Matrix([0, -tan_L, 1])
normal_force_right = n_R * sp.Matrix([0, tan_R, 1])

#: A.5: creep forces and spin moments in the contact planes, in equilibrium components
creep_force_left = F_Lx * ax.e1L + F_Ly * ax.e2L
creep_force_right = F_Rx * ax.e1R + F_Ry * ax.e2R
creep_moment_left = M_Lz * ax.e3L
creep_moment_right = M_Rz * ax.e3R

