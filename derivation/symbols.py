"""The symbols of Appendix A, in the thesis's notation.

Everything the derivation uses is made here once, so that every module (and every test that transcribes a printed
equation of the seed) speaks of the same objects.

Conventions
-----------
* The wheelset's own coordinates are the absolute lateral displacement ``y`` and yaw ``psi`` of its centre of mass,
  in the equilibrium axes (i''' forward, j''' to the left, k''' up).  Their rates are plain symbols (``ydot``,
  ``psidot``, ...) and :func:`ddt` differentiates along them, so no ``Derivative`` objects appear in the equations.
* The rail's lateral position is ``y_r`` (alignment irregularity); the wheel/rail geometry depends on the
  *excursion* ``dy = y - y_r`` (the thesis's Delta y).  The geometry enters as undefined functions of ``dy``:
  rolling radii ``r_L, r_R``, contact angles ``delta_L, delta_R`` (measured from the wheelset's body axes), roll
  ``phi`` and vertical displacement ``z`` (the no-lift constraints of A.2), and the lateral shifts of the contact
  points from the wheel's nominal tread circle (the thesis's Delta_L, Delta_R of A.3.6b, here ``s_L, s_R`` because the
  thesis uses Delta_L again for the gravitational stiffness function of A.6.9).
* The roll angle is a geometric function, but its rates appear in the wheelset equations the way the thesis writes
  them (A.2.2): ``phidot`` and ``phiddot`` are symbols, tied to the excursion by :data:`ROLL_CONSTRAINT_RATES`.
* Units inside: lb, in, s, rad.
"""
from __future__ import annotations

import sympy as sp

__all__ = [
    "t", "dy", "dydot", "dyddot",
    "y", "ydot", "yddot", "psi", "psidot", "psiddot", "phidot", "phiddot", "zdot", "zddot",
    "y_r", "y_rdot", "y_rddot",
    "r_L", "r_R", "delta_L", "delta_R", "phi", "z", "s_L", "s_R",
    "M", "I_wx", "I_wy", "a", "r0", "V", "Omega0", "L_A",
    "f11", "f12", "f22", "f33", "WHEEL_CREEP", "mu", "k_A", "k_S", "A_mu", "B_mu", "delta0", "lam", "Delta", "a1",
    "F_Lx", "F_Ly", "M_Lz", "F_Rx", "F_Ry", "M_Rz", "CREEP_FORCES",
    "F_susp_x", "F_susp_y", "F_susp_z", "M_susp_x", "M_susp_y", "M_susp_z",
    "N_L", "N_R",
    "Delta_L", "Delta_psi", "Delta_c", "Delta_cpsi", "Delta_1", "Delta_2", "Delta_3", "Delta_4", "Delta_N",
    "r_m", "delta_m",
    "NAMED_GEOMETRY", "GEOMETRY_FUNCTIONS", "KINEMATIC", "ddt", "ROLL_CONSTRAINT_RATES",
    "kappa", "kappadot", "phi_se", "phidot_se", "g", "CURVE",
]

# --- time and the excursion --------------------------------------------------------------------------------------
t = sp.Symbol("t", real=True)
dy = sp.Symbol("Delta_y", real=True)            # wheelset excursion relative to the rail
dydot = sp.Symbol("Delta_ydot", real=True)
dyddot = sp.Symbol("Delta_yddot", real=True)

# --- wheelset coordinates (A.2) and their rates ---------------------------------------------------------------------
y, ydot, yddot = sp.symbols("y ydot yddot", real=True)
psi, psidot, psiddot = sp.symbols("psi psidot psiddot", real=True)
phidot, phiddot = sp.symbols("phidot phiddot", real=True)
zdot, zddot = sp.symbols("zdot zddot", real=True)
y_r, y_rdot, y_rddot = sp.symbols("y_r ydot_r yddot_r", real=True)

# --- the track's curve: the equilibrium axes follow the track centreline --------------------------------------------
#: curvature 1/R of the centreline (positive in a curve to the left, its centre towards +j) and its time rate
kappa, kappadot = sp.symbols("kappa kappadot", real=True)
#: cant angle of the track plane (positive where it raises the right rail, the outer rail of a curve to the left,
#: so that gravity's component in the track plane points to the curve's centre) and its time rate
phi_se, phidot_se = sp.symbols("phi_se phidot_se", real=True)
#: the gravitational acceleration (in a canted track the wheelset's own weight has the component M g phi_se in
#: the track plane)
g = sp.Symbol("g", positive=True)
#: the curve's inputs of the equations, in the order of the generated models' curve input
CURVE = (kappa, kappadot, phi_se, phidot_se)

# --- wheel/rail geometry: functions of the excursion ------------------------------------------------------------
r_L = sp.Function("r_L", real=True)(dy)
r_R = sp.Function("r_R", real=True)(dy)
delta_L = sp.Function("delta_L", real=True)(dy)
delta_R = sp.Function("delta_R", real=True)(dy)
phi = sp.Function("phi", real=True)(dy)
z = sp.Function("z", real=True)(dy)
s_L = sp.Function("s_L", real=True)(dy)
s_R = sp.Function("s_R", real=True)(dy)
GEOMETRY_FUNCTIONS = (r_L, r_R, delta_L, delta_R, phi, z, s_L, s_R)

# --- parameters --------------------------------------------------------------------------------------------------
M = sp.Symbol("M", positive=True)                 # wheelset mass
I_wx = sp.Symbol("I_wx", positive=True)           # roll (= yaw) inertia
I_wy = sp.Symbol("I_wy", positive=True)           # spin inertia
a = sp.Symbol("a", positive=True)                 # half distance between contact points
r0 = sp.Symbol("r_0", positive=True)              # nominal rolling radius
V = sp.Symbol("V", positive=True)                 # forward speed
Omega0 = V / r0                                   # nominal spin (A.7.9)
L_A = sp.Symbol("L_A", positive=True)             # axle load
f11, f12, f22, f33 = sp.symbols("f_11 f_12 f_22 f_33", real=True)   # Kalker coefficients per wheel
#: the same coefficients of each wheel apart, where they follow the contact (``creep_coefficients = "table"``):
#: {"L": (f11, f12, f22, f33) of the left wheel, "R": of the right}
WHEEL_CREEP = {side: sp.symbols(f"f_11{side} f_12{side} f_22{side} f_33{side}", real=True) for side in "LR"}
mu = sp.Symbol("mu", positive=True)             # friction coefficient (A.9); Polach's mu_0
k_A = sp.Symbol("k_A", positive=True)           # Polach: reduction factor of the adhesion area
k_S = sp.Symbol("k_S", positive=True)           # Polach: reduction factor of the slip area
A_mu = sp.Symbol("A_mu", nonnegative=True)      # Polach: friction at infinite slip velocity over mu_0
B_mu = sp.Symbol("B_mu", nonnegative=True)      # Polach: rate of the exponential friction decrease [s/in]
delta0 = sp.Symbol("delta_0", positive=True)    # nominal contact angle (A.8.13)
lam = sp.Symbol("lambda", real=True)            # effective conicity (A.8.17)
Delta = sp.Symbol("Delta", real=True)           # contact-angle slope of a linear profile (A.8.17)
a1 = sp.Symbol("a_1", real=True)                  # roll slope of a linear profile (A.8.17)

# --- creep forces and moments in the contact planes (A.5) --------------------------------------------------------
F_Lx, F_Ly, M_Lz = sp.symbols("F'_Lx F'_Ly M'_Lz", real=True)
F_Rx, F_Ry, M_Rz = sp.symbols("F'_Rx F'_Ry M'_Rz", real=True)
CREEP_FORCES = (F_Lx, F_Ly, M_Lz, F_Rx, F_Ry, M_Rz)

# --- suspension forces and moments on the wheelset, equilibrium axes -------------------------------------------------
F_susp_x, F_susp_y, F_susp_z = sp.symbols("F_susp_x F_susp_y F_susp_z", real=True)
M_susp_x, M_susp_y, M_susp_z = sp.symbols("M_susp_x M_susp_y M_susp_z", real=True)

# --- normal force magnitudes (A.4) -------------------------------------------------------------------------------
N_L, N_R = sp.symbols("N_L N_R", real=True)

# --- named geometric combinations (A.6.9-A.6.11, A.6.17, A.8.6-A.8.11) ----------------------------------------------
Delta_L = sp.Function("Delta_L", real=True)(dy)
Delta_psi = sp.Function("Delta_psi", real=True)(dy)
Delta_c = sp.Function("Delta_c", real=True)(dy)
Delta_cpsi = sp.Function("Delta_cpsi", real=True)(dy)
Delta_1 = sp.Function("Delta_1", real=True)(dy)
Delta_2 = sp.Function("Delta_2", real=True)(dy)
Delta_3 = sp.Function("Delta_3", real=True)(dy)
Delta_4 = sp.Function("Delta_4", real=True)(dy)
#: the normal-load factor 2/(2 - (r_L tan(delta_L+phi) + r_R tan(delta_R-phi))/a); not named in the thesis, it is
#: Delta_3/Delta_4 = Delta_2/Delta_1 and the factor (1 + r Delta_psi/a) of A.6.18 at a common radius
Delta_N = sp.Function("Delta_N", real=True)(dy)
#: mean rolling radius and mean contact angle (r_L + r_R)/2, (delta_L + delta_R)/2 of a linear profile (A.8.17)
r_m = sp.Function("r_m", real=True)(dy)
delta_m = sp.Function("delta_m", real=True)(dy)
NAMED_GEOMETRY = (Delta_L, Delta_psi, Delta_c, Delta_cpsi, Delta_1, Delta_2, Delta_3, Delta_4, Delta_N)

#: the motion variables; the equations of every level below ``general`` are linear in them (A.7.10); the curve's
#: inputs count among them (a product of the curvature with the motion is of second order)
KINEMATIC = (y, ydot, yddot, psi, psidot, psiddot, phidot, phiddot, zdot, zddot, y_r, y_rdot, y_rddot,
             dydot, dyddot) + CURVE

_RATE = {y: ydot, ydot: yddot, psi: psidot, psidot: psiddot, y_r: y_rdot, y_rdot: y_rddot,
         dy: dydot, dydot: dyddot, phidot: phiddot, zdot: zddot,
         # along a clothoid the curvature and the cant are linear in the arclength: at a constant speed their
         # rates are constant (the second rates vanish)
         kappa: kappadot, phi_se: phidot_se}
_phi_s, _z_s = sp.symbols("_phi _z", real=True)


def ddt(expr: sp.Expr) -> sp.Expr:
    """Time derivative along the motion: d/dt f = sum_s (df/ds) s_dot over the coordinates and their rates.

    Roll and vertical displacement keep their own rates, d/dt phi = phidot and d/dt z = zdot, as the thesis writes
    them; every other geometry function depends on time through the excursion, d/dt g(dy) = g'(dy) dy_dot.
    The constraint rates themselves are in :data:`ROLL_CONSTRAINT_RATES` (A.2.1, A.2.2).
    """
    e = sp.sympify(expr).subs({phi: _phi_s, z: _z_s})
    rates = dict(_RATE)
    rates.update({_phi_s: phidot, _z_s: zdot})
    out = sp.Add(*[sp.diff(e, s) * sdot for s, sdot in rates.items() if e.has(s)])
    return out.subs({_phi_s: phi, _z_s: z})


def _along_excursion(g: sp.Expr, order: int) -> sp.Expr:
    """d^n/dt^n of a geometry function of the excursion alone (the chain rule of A.2.1, A.2.2)."""
    if order == 1:
        return sp.diff(g, dy) * dydot
    return sp.diff(g, dy, 2) * dydot**2 + sp.diff(g, dy) * dyddot


#: the no-lift constraints' rates (A.2.1, A.2.2): roll and vertical motion follow the excursion
ROLL_CONSTRAINT_RATES = {
    phidot: _along_excursion(phi, 1),
    phiddot: _along_excursion(phi, 2),
    zdot: _along_excursion(z, 1),
    zddot: _along_excursion(z, 2),
}
