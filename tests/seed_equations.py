"""Independent transcription of the printed equations of Appendix A of the seed (Arslan, MIT 1980,
the text of the scanned thesis, its Appendix A, about lines 1874-2780 of the text file).

This file is a *test reference*: it copies the equations as they are printed (OCR garbling of symbols resolved,
nothing else), so that tests can compare the symbolic derivation of ``railgen.derivation`` against the thesis.  It
does not import the derivation modules, only the shared symbols.

Conventions
-----------
* Scalar equations are stored as RESIDUALS ``lhs - rhs`` (the equation is ``residual == 0``), with the printed
  LHS and RHS kept on their printed sides.  ``rhs_of(residual, lhs)`` recovers the printed right-hand side when
  the printed LHS is a single symbol.
* Vectors are stored as 1x3 row ``sp.Matrix`` objects of components (equilibrium axes i''', j''', k''' unless the
  key says ``body``, i.e. body axes i', j', k').  Direction-cosine matrices are 3x3 ``sp.Matrix`` whose rows are
  the left-hand basis vectors expressed in the right-hand basis.
* Where the printed equation is (in the transcriber's judgement) a genuine typo, the printed form stays under the
  main key and a second entry with suffix ``:corrected`` follows, with a comment saying what differs and why.
* Symbol mapping: thesis Delta y -> ``S.dy``; Delta_L, Delta_R of A.3.6b (contact point shifts) -> ``S.s_L, S.s_R``;
  primed contact-plane creep forces F'_Lx ... -> ``S.F_Lx`` ...; Omega, Omega_0 -> ``S.Omega0`` (= V/r0).
  Equilibrium-axis components of the creep forces (unprimed F_Lx of A.3, A.5, A.6.1-2) are local symbols
  ``Fe_Lx`` ... defined below, as are R_Lx..R_Rz, the normal-force components, F_z*, M_phi*, F_grav, M_grav, ...
"""
from __future__ import annotations

import importlib.util
import pathlib

import sympy as sp

_p = pathlib.Path(__file__).resolve().parents[1] / "derivation" / "symbols.py"
_spec = importlib.util.spec_from_file_location("_seed_symbols", _p)
S = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(S)

sin, cos, tan = sp.sin, sp.cos, sp.tan

# ---- shorthands for the primitives (all from symbols.py) --------------------------------------------------------
dy = S.dy
y, ydot, yddot = S.y, S.ydot, S.yddot
psi, psidot, psiddot = S.psi, S.psidot, S.psiddot
phidot, phiddot = S.phidot, S.phiddot
zdot, zddot = S.zdot, S.zddot
y_r, y_rdot = S.y_r, S.y_rdot
r_L, r_R, delta_L, delta_R, phi, z = S.r_L, S.r_R, S.delta_L, S.delta_R, S.phi, S.z
s_L, s_R = S.s_L, S.s_R            # thesis Delta_L, Delta_R of A.3.6b (contact point shifts)
M, I_wx, I_wy, a, r0, V, L_A = S.M, S.I_wx, S.I_wy, S.a, S.r0, S.V, S.L_A
Omega0 = S.Omega0                  # thesis Omega / Omega_0 = V / r0
f11, f12, f22, f33 = S.f11, S.f12, S.f22, S.f33
mu, delta0, lam, Delta, a1 = S.mu, S.delta0, S.lam, S.Delta, S.a1
Fp_Lx, Fp_Ly, Mp_Lz = S.F_Lx, S.F_Ly, S.M_Lz   # primed (contact-plane) creep forces / moment
Fp_Rx, Fp_Ry, Mp_Rz = S.F_Rx, S.F_Ry, S.M_Rz
F_susp_x, F_susp_y, F_susp_z = S.F_susp_x, S.F_susp_y, S.F_susp_z
M_susp_x, M_susp_y, M_susp_z = S.M_susp_x, S.M_susp_y, S.M_susp_z
N_L, N_R = S.N_L, S.N_R

# ---- extra symbols used only by this transcription ------------------------------------------------------------
R_Lx, R_Ly, R_Lz, R_Rx, R_Ry, R_Rz = sp.symbols("R_Lx R_Ly R_Lz R_Rx R_Ry R_Rz", real=True)
Fz_star, Mphi_star = sp.symbols("F_z^* M_phi^*", real=True)
F_grav, M_grav = sp.symbols("F_grav M_grav", real=True)
# equilibrium-axis components of the creep forces and moments (unprimed in the thesis)
Fe_Lx, Fe_Ly, Fe_Lz, Fe_Rx, Fe_Ry, Fe_Rz = sp.symbols("F_Lx F_Ly F_Lz F_Rx F_Ry F_Rz", real=True)
Me_Lx, Me_Ly, Me_Lz, Me_Rx, Me_Ry, Me_Rz = sp.symbols("M_Lx M_Ly M_Lz M_Rx M_Ry M_Rz", real=True)
# equilibrium-axis components of the normal forces
N_Ly, N_Lz, N_Ry, N_Rz = sp.symbols("N_Ly N_Lz N_Ry N_Rz", real=True)
x, xddot, betadot, betaddot = sp.symbols("x xddot betadot betaddot", real=True)
# A.5 right wheel M_Rx prints F'_Rz (a symbol that does not exist in the contact-plane creep set)
Fp_Rz_printed = sp.Symbol("F'_Rz", real=True)
# A.8.19 prints psidot / R
R_printed = sp.Symbol("R", real=True)
# creep-law symbols (A.8.1-A.8.3, A.9.1-A.9.3)
xi_x, xi_y, xi_sp = sp.symbols("xi_x xi_y xi_sp", real=True)
F_x, F_y, M_z = sp.symbols("F_x F_y M_z", real=True)
# inputs of A.8.21, A.8.22
u_L, u_psi = sp.symbols("u_L u_psi", real=True)


def rhs_of(residual: sp.Expr, lhs: sp.Expr) -> sp.Expr:
    """The printed right-hand side of ``residual = lhs - rhs``."""
    return sp.expand(lhs - residual)


def _row(*c):
    return sp.Matrix([list(c)])


# short names for the recurring angles (pure notation, no physics)
_cL, _sL, _tL = cos(delta_L + phi), sin(delta_L + phi), tan(delta_L + phi)
_cR, _sR, _tR = cos(delta_R - phi), sin(delta_R - phi), tan(delta_R - phi)
_D = 2 - (r_L * _tL + r_R * _tR) / a       # the common denominator 2 - (1/a)[r_L tan(dL+phi) + r_R tan(dR-phi)]

# =================================================================================================================
BODY_AXES = {
    # A.1.1: [i' j' k'] = Rx(phi) [i'' j'' k'']
    "A.1.1": sp.Matrix([[1, 0, 0], [0, cos(phi), sin(phi)], [0, -sin(phi), cos(phi)]]),
    # A.1.2: [i'' j'' k''] = Rz(psi) [i''' j''' k''']  (OCR prints i'' on both sides; the right side is i''')
    "A.1.2": sp.Matrix([[cos(psi), sin(psi), 0], [-sin(psi), cos(psi), 0], [0, 0, 1]]),
    # A.1.3 as printed: body axes i', j', k' (rows) in equilibrium components
    "A.1.3": sp.Matrix([
        [cos(psi), sin(psi), 0],
        [-cos(phi) * sin(psi), cos(phi) * cos(psi), sin(phi)],
        [sin(phi) * sin(phi), -sin(phi) * cos(psi), cos(phi)],
    ]),
    # A.1.3:corrected -- printed k'_x = sin(phi) sin(phi); the product A.1.1 * A.1.2 gives sin(phi) sin(psi)
    # (also needed for orthonormality and for the R_x components after A.3.12, which contain r sin(phi) sin(psi)).
    "A.1.3:corrected": sp.Matrix([
        [cos(psi), sin(psi), 0],
        [-cos(phi) * sin(psi), cos(phi) * cos(psi), sin(phi)],
        [sin(phi) * sin(psi), -sin(phi) * cos(psi), cos(phi)],
    ]),
}
"""BODY_AXES: A.1.1, A.1.2, A.1.3 -- direction-cosine matrices (rows = left-hand basis in right-hand basis)."""

# =================================================================================================================
CONTACT_AXES = {
    # A.1.4: [e1R e2R e3R] in body axes i', j', k'
    "A.1.4": sp.Matrix([[1, 0, 0], [0, cos(delta_R), -sin(delta_R)], [0, sin(delta_R), cos(delta_R)]]),
    # A.1.5: [e1L e2L e3L] in body axes
    "A.1.5": sp.Matrix([[1, 0, 0], [0, cos(delta_L), sin(delta_L)], [0, -sin(delta_L), cos(delta_L)]]),
    # A.7.4 (left wheel)
    "A.7.4:e1L": _row(cos(psi), sin(psi), 0),
    "A.7.4:e2L": _row(-cos(delta_L + phi) * sin(psi), cos(delta_L + phi) * cos(psi), sin(delta_L + phi)),
    "A.7.4:e3L:body": _row(0, -sin(delta_L), cos(delta_L)),
    "A.7.4:omega:body": _row(phidot, Omega0 + betadot + psidot * sin(phi), psidot * cos(phi)),
    # A.7.7 (right wheel)
    "A.7.7:e1R": _row(cos(psi), sin(psi), 0),
    "A.7.7:e2R": _row(-cos(delta_R - phi) * sin(psi), cos(delta_R - phi) * cos(psi), -sin(delta_R - phi)),
    "A.7.7:e3R:body": _row(0, sin(delta_R), cos(delta_R)),
    "A.7.7:omega:body": _row(phidot, Omega0 + betadot + psidot * sin(phi), psidot * cos(phi)),
}
"""CONTACT_AXES: A.1.4, A.1.5 (contact axes in body axes), A.7.4, A.7.7 (e1, e2 in equilibrium components, e3 and
omega in body components, as printed).  Omega is written Omega0; beta-dot is the local symbol ``betadot``."""

# =================================================================================================================
POSITION = {
    # A.3.6b, body components
    "A.3.6b:R_R:body": _row(0, -(a + s_R), -r_R),
    "A.3.6b:R_L:body": _row(0, a - s_L, -r_L),
    # list after A.3.12 (repeated for R_Lx, R_Rx after A.6.15), residuals
    "A.3.12:R_Lx": R_Lx - (-(a - s_L) * cos(phi) * sin(psi) - r_L * sin(phi) * sin(psi)),
    "A.3.12:R_Ly": R_Ly - ((a - s_L) * cos(phi) * cos(psi) + r_L * sin(phi) * cos(psi)),
    "A.3.12:R_Lz": R_Lz - ((a - s_L) * sin(phi) - r_L * cos(phi)),
    "A.3.12:R_Rx": R_Rx - ((a + s_R) * cos(phi) * sin(psi) - r_R * sin(phi) * sin(psi)),
    "A.3.12:R_Ry": R_Ry - (-(a + s_R) * cos(phi) * cos(psi) + r_R * sin(phi) * cos(psi)),
    "A.3.12:R_Rz": R_Rz - (-(a + s_R) * sin(phi) - r_R * cos(psi)),
    # corrected: printed "- r_R cos(psi)"; R_R = -(a+s_R) j' - r_R k' with k'_z = cos(phi) gives - r_R cos(phi)
    # (mirror of R_Lz's "- r_L cos(phi)" and of A.7.5's k''' component "- r_R cos(phi)").
    "A.3.12:R_Rz:corrected": R_Rz - (-(a + s_R) * sin(phi) - r_R * cos(phi)),
    # A.7.2: R'_L = x i''' + y j''' + z k''' + (a - Delta_L) j' - r_L k', expanded as printed
    "A.7.2": _row(x - (a - s_L) * cos(phi) * sin(psi) - r_L * sin(phi) * sin(psi),
                  y + (a - s_L) * cos(phi) * cos(psi) + r_L * sin(phi) * cos(psi),
                  z + (a - s_L) * sin(phi) - r_L * cos(phi)),
    # A.7.5: R'_R = x i''' + y j''' + z k''' - (a + Delta_R) j' - r_R k', expanded as printed
    "A.7.5": _row(x + (a + s_R) * cos(phi) * sin(psi) - r_R * sin(phi) * sin(psi),
                  y - (a + s_R) * cos(phi) * cos(psi) + r_R * sin(phi) * cos(psi),
                  z - (a + s_R) * sin(phi) - r_R * cos(phi)),
}
"""POSITION: A.3.6b (body components), the R_Lx..R_Rz list after A.3.12 (residuals in the symbols R_Lx...),
A.7.2, A.7.5 (contact-point positions from the equilibrium origin, equilibrium components; x is a local symbol,
z is S.z)."""

#: substitution map R_Lx.. -> printed expressions (R_Rz from the corrected entry)
POSITION_SUBS = {sym: rhs_of(POSITION[f"A.3.12:{sym.name}" + (":corrected" if sym is R_Rz else "")], sym)
                 for sym in (R_Lx, R_Ly, R_Lz, R_Rx, R_Ry, R_Rz)}

# =================================================================================================================
_den_A43 = R_Ly - R_Ry + (R_Lz * tan(delta_L + phi) + R_Rz * tan(delta_R - phi))
NORMAL_FORCES = {
    # A.4.1, A.4.2: normal force vectors, equilibrium components
    "A.4.1": _row(0, -N_L * sin(delta_L + phi), N_L * cos(delta_L + phi)),
    "A.4.2": _row(0, N_R * sin(delta_R - phi), N_R * cos(delta_R - phi)),
    "A.4.3": N_R * cos(delta_R - phi)
             - ((R_Ly + R_Lz * tan(delta_L + phi)) * Fz_star - Mphi_star) / _den_A43,
    "A.4.4": N_L * cos(delta_L + phi)
             - ((-R_Ry + R_Rz * tan(delta_R - phi)) * Fz_star + Mphi_star) / _den_A43,
    # F_z* after A.4.4 (printed "F_susp" without subscript: the vertical suspension force F_susp_z, OCR)
    "A.4:Fz_star": Fz_star - (M * zddot + L_A - (Fe_Rz + Fe_Lz + F_susp_z)),
    # M_phi* after A.4.4 as printed: "- I_wy Omega psi-ddot" ("M_susp_v" is M_susp_x, OCR)
    "A.4:Mphi_star": Mphi_star - (I_wx * phiddot - I_wy * Omega0 * psiddot + R_Rz * Fe_Ry - R_Ry * Fe_Rz
                                  + R_Lz * Fe_Ly - R_Ly * Fe_Lz - (Me_Lx + Me_Rx + M_susp_x)),
    # corrected: psi-ddot -> psi-dot.  The gyroscopic roll term of A.3.10 (from A.3.5) is I_wy (V/r0) psi-dot, and
    # A.6.7 reprints M_phi* with I_wy Omega_0 psi-dot; I_wy Omega psi-ddot has wrong units (moment * 1/s).
    "A.4:Mphi_star:corrected": Mphi_star - (I_wx * phiddot - I_wy * Omega0 * psidot + R_Rz * Fe_Ry - R_Ry * Fe_Rz
                                            + R_Lz * Fe_Ly - R_Ly * Fe_Lz - (Me_Lx + Me_Rx + M_susp_x)),
    # A.4.5, A.4.6 static parts (A.4.6 OCR: r_1, delta_1, r_p, delta_P are r_L, delta_L, r_R, delta_R)
    "A.4.5": N_R / L_A * cos(delta_R - phi)
             - (a - r_L * tan(delta_L + phi)) / (2 * a - (r_L * tan(delta_L + phi) + r_R * tan(delta_R - phi))),
    "A.4.6": N_L / L_A * cos(delta_L + phi)
             - (a - r_R * tan(delta_R - phi)) / (2 * a - (r_L * tan(delta_L + phi) + r_R * tan(delta_R - phi))),
    # A.4.7 (N_R = 0 case; OCR delta_1 = delta_L)
    "A.4.7": N_L - L_A / cos(delta_L + phi),
}
"""NORMAL_FORCES: A.4.1, A.4.2 (vectors), A.4.3, A.4.4 (in symbols R_Ly.., F_z*, M_phi*; substitute POSITION_SUBS
for the geometry), the F_z*, M_phi* definitions after A.4.4 (in equilibrium-component creep symbols Fe_*, Me_*),
A.4.5, A.4.6 (static parts), A.4.7."""

# =================================================================================================================
CREEP_PROJECTIONS = {
    # left wheel
    "A.5:F_Lx": Fe_Lx - (Fp_Lx * cos(psi) - Fp_Ly * cos(delta_L + phi) * sin(psi)),
    "A.5:F_Ly": Fe_Ly - (Fp_Lx * sin(psi) + Fp_Ly * cos(delta_L + phi) * cos(psi)),
    "A.5:F_Lz": Fe_Lz - (Fp_Ly * sin(delta_L + phi)),
    "A.5:M_Lx": Me_Lx - (Mp_Lz * sin(delta_L + phi) * sin(psi)),
    "A.5:M_Ly": Me_Ly - (-Mp_Lz * sin(delta_L + phi) * cos(psi)),
    "A.5:M_Lz": Me_Lz - (Mp_Lz * cos(delta_L + phi)),          # printed twice
    # right wheel ("\dagger" in the OCR is the prime)
    "A.5:F_Rx": Fe_Rx - (Fp_Rx * cos(psi) - Fp_Ry * cos(delta_R - phi) * sin(psi)),
    "A.5:F_Ry": Fe_Ry - (-Fp_Rx * sin(psi) + Fp_Ry * cos(delta_R - phi) * cos(psi)),
    # corrected: printed "-F'_Rx sin(psi)".  F'_Rx acts along e1R = cos(psi) i''' + sin(psi) j''' (A.7.7, and
    # A.1.4: e1R = i'), so its j''' component is +F'_Rx sin(psi), the same as the left wheel; F_Rx above is
    # consistent with e1R.  A.6.7 (-psi r_R F'_Rx) and A.6.18 (+psi F'_Rx (...)) also need the + sign.
    "A.5:F_Ry:corrected": Fe_Ry - (Fp_Rx * sin(psi) + Fp_Ry * cos(delta_R - phi) * cos(psi)),
    "A.5:F_Rz": Fe_Rz - (-Fp_Ry * sin(delta_R - phi)),
    "A.5:M_Rx": Me_Rx - (-Fp_Rz_printed * sin(delta_R - phi) * sin(psi)),
    # corrected: printed F'_Rz; the only contact-plane moment is M'_Rz, and M_R = M'_Rz e3R has i''' component
    # -M'_Rz sin(delta_R - phi) sin(psi) (mirror of M_Lx).
    "A.5:M_Rx:corrected": Me_Rx - (-Mp_Rz * sin(delta_R - phi) * sin(psi)),
    "A.5:M_Ry": Me_Ry - (Mp_Rz * sin(delta_R - phi) * cos(psi)),
    # printed with LHS label "M_Ry" (twice): by position and by analogy with M_Lz this is M_Rz (label garbling)
    "A.5:M_Rz": Me_Rz - (Mp_Rz * cos(delta_R - phi)),
}
"""CREEP_PROJECTIONS: A.5 -- equilibrium-axis components (local symbols Fe_*, Me_*) of the creep forces and
moments in terms of the primed contact-plane ones (S.F_Lx = F'_Lx, ...)."""

CREEP_PROJECTIONS_SUBS = {
    sym: rhs_of(CREEP_PROJECTIONS[key], sym)
    for key, sym in [("A.5:F_Lx", Fe_Lx), ("A.5:F_Ly", Fe_Ly), ("A.5:F_Lz", Fe_Lz), ("A.5:M_Lx", Me_Lx),
                     ("A.5:M_Ly", Me_Ly), ("A.5:M_Lz", Me_Lz), ("A.5:F_Rx", Fe_Rx),
                     ("A.5:F_Ry:corrected", Fe_Ry), ("A.5:F_Rz", Fe_Rz), ("A.5:M_Rx:corrected", Me_Rx),
                     ("A.5:M_Ry", Me_Ry), ("A.5:M_Rz", Me_Rz)]
}
"""Fe_*/Me_* -> expressions in the primed forces (corrected forms of F_Ry, M_Rx)."""

# =================================================================================================================
RIGID_BODY = {
    # A.3.5 dH_cg/dt, equilibrium components (Omega -> Omega0)
    "A.3.5": _row(I_wx * phiddot - I_wy * Omega0 * psidot, I_wy * betaddot, I_wy * Omega0 * phidot + I_wx * psiddot),
    "A.3.7": M * xddot - (Fe_Lx + Fe_Rx + F_susp_x),
    # A.3.8 as printed: only N_Ly appears
    "A.3.8": M * yddot - (Fe_Ly + Fe_Ry + N_Ly + F_susp_y),
    # corrected: the lateral component N_Ry of the right normal force is missing (A.6.1 has both
    # N_R sin(delta_R - phi) and -N_L sin(delta_L + phi)).
    "A.3.8:corrected": M * yddot - (Fe_Ly + Fe_Ry + N_Ly + N_Ry + F_susp_y),
    "A.3.9": M * zddot - (Fe_Lz + Fe_Rz + N_Rz + N_Lz + F_susp_z - L_A),
    "A.3.10": I_wx * phiddot - (I_wy * V / r0 * psidot + R_Ry * (Fe_Rz + N_Rz) - R_Rz * (Fe_Ry + N_Ry)
                                + R_Ly * (Fe_Lz + N_Lz) - R_Lz * (Fe_Ly + N_Ly) + Me_Lx + Me_Rx + M_susp_x),
    "A.3.11": I_wy * betaddot - (R_Rz * Fe_Rx - R_Rx * (Fe_Rz + N_Rz) + R_Lz * Fe_Lx
                                 - R_Lx * (Fe_Lz + N_Lz) + Me_Ly + Me_Ry + M_susp_y),
    "A.3.12": I_wx * psiddot - (-I_wy * V / r0 * phidot + R_Rx * (Fe_Ry + N_Ry) - R_Ry * Fe_Rx
                                + R_Lx * (Fe_Ly + N_Ly) - R_Ly * Fe_Lx + Me_Lz + Me_Rz + M_susp_z),
}
"""RIGID_BODY: A.3.5 (vector), A.3.7-A.3.12 -- Newton-Euler equations in equilibrium components (Fe_*, Me_*,
N_Ly.. are the equilibrium components; x-ddot, beta-ddot local symbols)."""

# =================================================================================================================
GRAVITATIONAL = {
    "A.6.3": F_grav - (-N_R * sin(delta_R - phi) + N_L * sin(delta_L + phi)),
    # A.6.4 (OCR "F_gray")
    "A.6.4": F_grav - (Fz_star * S.Delta_L + Mphi_star / a * S.Delta_psi + Fz_star / a * S.Delta_c),
    "A.6.5": Fz_star - (L_A - (Fp_Ly * sin(delta_L + phi) - Fp_Ry * sin(delta_R - phi)) + M * zddot - F_susp_z),
    "A.6.6": F_susp_z,            # = 0 at equilibrium
    # A.6.7 as printed (second line prints F_Ly unprimed: OCR, it is F'_Ly).  Note (not marked corrected, it is
    # a derivation-level question, not a typo): -(M_Lx + M_Rx) of the A.4 M_phi* with A.5 gives
    # -psi[M'_Lz sin(dL+phi) - M'_Rz sin(dR-phi)], opposite to the printed +psi[...]; and the -R_Ly F_Lz - R_Ry F_Rz
    # terms (about -a[F'_Ly sin(dL+phi) + F'_Ry sin(dR-phi)]) do not appear.
    "A.6.7": Mphi_star - (I_wx * phiddot - I_wy * Omega0 * psidot - psi * (r_R * Fp_Rx + r_L * Fp_Lx)
                          - (r_R * Fp_Ry * cos(delta_R - phi) + r_L * Fp_Ly * cos(delta_L + phi))
                          + psi * (Mp_Lz * sin(delta_L + phi) - Mp_Rz * sin(delta_R - phi)) - M_susp_x),
    "A.6.8": M_susp_x,            # = 0 at equilibrium (printed "M_susp")
    "A.6.9": S.Delta_L - (tan(delta_L + phi) - tan(delta_R - phi)) / _D,
    "A.6.10": S.Delta_psi - (tan(delta_L + phi) + tan(delta_R - phi)) / _D,
    "A.6.11": S.Delta_c - (r_L - r_R) * tan(delta_L + phi) * tan(delta_R - phi) / _D,
    "A.6.12": F_grav - (Fz_star * S.Delta_L + Mphi_star / a * S.Delta_psi),
    "A.6.13": Fz_star - L_A,
    "A.6.14": Mphi_star - (-r_R * Fp_Ry * cos(delta_R - phi) - r_L * Fp_Ly * cos(delta_L + phi)),
    "A.6.15": M_grav - (-R_Rx * N_R * sin(delta_R - phi) + R_Lx * N_L * sin(delta_L + phi)),
    "A.6.16": M_grav - (-a * psi * (Fz_star * S.Delta_psi + Mphi_star / a * S.Delta_L)
                        + a * psi * Fz_star * S.Delta_cpsi),
    "A.6.16:Delta_cpsi": S.Delta_cpsi - (r_L + r_R) / a * tan(delta_L + phi) * tan(delta_R - phi) / _D,
    # A.6.17: printed with the label garbled ("(A.6.18)" before, "(A.6.19)" after) and M_z* for M_phi* (OCR);
    # the text after cites it as A.6.17.
    "A.6.17": M_grav - (-a * psi * (Fz_star * S.Delta_psi + Mphi_star / a * S.Delta_L)),
}
"""GRAVITATIONAL: A.6.3-A.6.17 (A.6.6, A.6.8 are the expressions that vanish at equilibrium), with the Delta
functions as the objects S.Delta_L, S.Delta_psi, S.Delta_c, S.Delta_cpsi and their printed definitions A.6.9,
A.6.10, A.6.11 and the unnumbered Delta_cpsi after A.6.16 (key 'A.6.16:Delta_cpsi')."""

# =================================================================================================================
CREEPAGES = {
    # A.7.8 left wheel (Delta_L of the thesis = S.s_L)
    "A.7.8:xi_xL": 1 / V * (V * (1 - r_L / r0) - ((a - s_L) * cos(phi) * cos(psi)) * psidot) * cos(psi),
    "A.7.8:xi_yL": 1 / V * (ydot * cos(psi) + r_L * cos(phi) * cos(psi) ** 2 * phidot - V * sin(psi))
                   * cos(delta_L + phi)
                   + 1 / V * (zdot + (a - s_L) * cos(phi) * phidot) * sin(delta_L + phi),
    "A.7.8:xi_spL": 1 / V * (psidot * cos(delta_L + phi) - Omega0 * sin(delta_L)),
    # A.7.9 right wheel
    "A.7.9:xi_xR": 1 / V * (V * (1 - r_R / r0) + ((a + s_R) * cos(phi) * cos(psi)) * psidot) * cos(psi),
    "A.7.9:xi_yR": 1 / V * (ydot * cos(psi) + r_R * cos(phi) * cos(psi) ** 2 * phidot - V * sin(psi))
                   * cos(delta_R - phi)
                   - 1 / V * (zdot - (a + s_R) * cos(phi) * phidot) * sin(delta_R - phi),
    "A.7.9:xi_spR": 1 / V * (psidot * cos(delta_R - phi) + Omega0 * sin(delta_R)),
    # A.7.10, A.7.11: small roll and yaw
    "A.7.10:xi_xL": 1 / V * (V * (1 - r_L / r0) - a * psidot),
    "A.7.10:xi_yL": 1 / V * (ydot + r_L * phidot - V * psi) * cos(delta_L + phi),
    "A.7.10:xi_spL": 1 / V * (psidot * cos(delta_L + phi) - Omega0 * sin(delta_L)),
    "A.7.11:xi_xR": 1 / V * (V * (1 - r_R / r0) + a * psidot),
    "A.7.11:xi_yR": 1 / V * (ydot + r_R * phidot - V * psi) * cos(delta_R - phi),
    "A.7.11:xi_spR": 1 / V * (psidot * cos(delta_R - phi) + Omega0 * sin(delta_R)),
    # A.7.12 (number lost in the OCR; the left-wheel set before A.7.13), A.7.13: also small contact angles
    "A.7.12:xi_xL": 1 / V * (V * (1 - r_L / r0) - a * psidot),
    "A.7.12:xi_yL": 1 / V * (ydot + r_L * phidot - V * psi),
    "A.7.12:xi_spL": 1 / V * (psidot - Omega0 * delta_L),
    "A.7.13:xi_xR": 1 / V * (V * (1 - r_R / r0) + a * psidot),
    "A.7.13:xi_yR": 1 / V * (ydot + r_R * phidot - V * psi),
    "A.7.13:xi_spR": 1 / V * (psidot + Omega0 * delta_R),
}
"""CREEPAGES: A.7.8-A.7.13 -- each creepage as an EXPRESSION (not a residual), keys 'A.7.n:xi_..'."""


def creepage_definitions(Rdot, omega_body, e1, e2, e3_body, r_wheel):
    """A.7.3 / A.7.6: (xi_x, xi_y, xi_sp) = ((Rdot.e1 - V r/r0 cos psi)/V, (Rdot.e2)/V, (omega.e3)/V).

    ``Rdot``, ``e1``, ``e2`` in equilibrium components; ``omega_body``, ``e3_body`` in body components (1x3 rows).
    A.7.6 prints xi_yR = (R'_L-dot . e2R)/V; R'_L there is a typo for R'_R (the right wheel's contact point) --
    pass the right wheel's Rdot for the right wheel.
    """
    dot = lambda u, v: (u * v.T)[0, 0]
    return ((dot(Rdot, e1) - V * r_wheel / r0 * cos(psi)) / V, dot(Rdot, e2) / V, dot(omega_body, e3_body) / V)


# =================================================================================================================
CREEP_LAWS = {
    "A.8.1": F_y - (-f11 * xi_y - f12 * xi_sp),
    "A.8.2": F_x - (-f33 * xi_x),
    "A.8.3": M_z - (f12 * xi_y - f22 * xi_sp),
    "A.9.1": F_y - (-f11 * xi_y - f12 * xi_sp),
    "A.9.2": F_x - (-f33 * xi_x),
    "A.9.3": M_z - (f12 * xi_y - f22 * xi_sp),
}
"""CREEP_LAWS: A.8.1-A.8.3 (= A.9.1-A.9.3) linear Kalker law in the local symbols F_x, F_y, M_z, xi_x, xi_y,
xi_sp; A.9.4-A.9.6 as :func:`heuristic_saturation`."""


def saturation_curve(FbarR_unlimited):
    """A.9.5: limited normalised resultant from the unlimited one.

    The OCR lost the exponents of A.9.5 (it prints F - F/3 + F/27).  The Vermeulen-Johnson form is
    Fbar - Fbar**2/3 + Fbar**3/27 for Fbar <= 3, else 1 (continuous with zero slope at Fbar = 3).
    """
    F = FbarR_unlimited
    return sp.Piecewise((F - F ** 2 / 3 + F ** 3 / 27, F <= 3), (1, True))


def heuristic_saturation(Fx, Fy, mu_, N):
    """A.9.4-A.9.6, heuristic nonlinear creep model: unlimited (linear) Fx, Fy -> (F_xN, F_yN).

    A.9.4: Fbar_x = Fx/(mu N), Fbar_y = Fy/(mu N), Fbar'_R = (Fbar_x**2 + Fbar_y**2)**(1/2) (the printed vector
    arrow/prime marks the unlimited resultant); A.9.5 see :func:`saturation_curve`; A.9.6: F_yN = Fbar_R/Fbar'_R Fy,
    F_xN = Fbar_R/Fbar'_R Fx.  The ratio is written as printed (0/0 at Fx = Fy = 0; its limit is 1).
    """
    Fbx = Fx / (mu_ * N)
    Fby = Fy / (mu_ * N)
    FbRp = sp.sqrt(Fbx ** 2 + Fby ** 2)
    FbR = saturation_curve(FbRp)
    return FbR / FbRp * Fx, FbR / FbRp * Fy


# =================================================================================================================
_Dpsi = S.Delta_psi
EQUATIONS = {
    # A.6.1, A.6.2 (equilibrium-component creep symbols Fe_*, Me_*)
    "A.6.1": M * yddot - (Fe_Ly + Fe_Ry + F_susp_y + N_R * sin(delta_R - phi) - N_L * sin(delta_L + phi)),
    "A.6.2": I_wx * psiddot - (-I_wy * V / r0 * phidot + (R_Rx * Fe_Ry - R_Ry * Fe_Rx) + (R_Lx * Fe_Ly - R_Ly * Fe_Lx)
                               + R_Rx * N_R * sin(delta_R - phi) - R_Lx * N_L * sin(delta_L + phi)
                               + Me_Lz + Me_Rz + M_susp_z),
    # A.6.18 lateral, A.6.19 yaw (Delta_psi printed without argument; it is Delta_psi(Delta y))
    "A.6.18": M * yddot - (psi * Fp_Lx * (1 + r_L / a * _Dpsi) + psi * Fp_Rx * (1 + r_R / a * _Dpsi)
                           + Fp_Ly * cos(delta_L + phi) * (1 + r_L / a * _Dpsi)
                           + Fp_Ry * cos(delta_R - phi) * (1 + r_R / a * _Dpsi)
                           - L_A * S.Delta_L + F_susp_y),
    "A.6.19": I_wx * psiddot + I_wy * Omega0 * phidot
              - (a * (Fp_Rx - Fp_Lx) + Mp_Lz * cos(delta_L + phi) + Mp_Rz * cos(delta_R - phi)
                 + a * psi * L_A * _Dpsi + M_susp_z),
    # A.8.4, A.8.5
    "A.8.4": M * yddot + (2 * f11 / V * (ydot + r0 * phidot - V * psi) + 2 * f12 / V * psidot) * S.Delta_3
             - 2 * f12 / r0 * S.Delta_2 + L_A * S.Delta_L - F_susp_y,
    "A.8.5": I_wx * psiddot + I_wy * V / r0 * phidot + 2 * a ** 2 * f33 / V * psidot
             + 2 * a * f33 / r0 * ((r_L - r_R) / 2)
             + (2 * f22 / V * psidot - 2 * f12 / V * (ydot + r0 * phidot - V * psi)) * S.Delta_4
             - 2 * f22 / r0 * S.Delta_1 - a * psi * L_A * _Dpsi - M_susp_z,
    # A.8.13, A.8.14 (nominal even functions)
    "A.8.13": M * yddot + 2 * f11 / V * (ydot + r0 * phidot - V * psi) + 2 * f12 / V * psidot
              - 2 * f12 / r0 * S.Delta_2 + L_A * S.Delta_L - F_susp_y,
    "A.8.14": I_wx * psiddot + I_wy * V / r0 * phidot + 2 * a ** 2 * f33 / V * psidot
              + 2 * a * f33 / r0 * ((r_L - r_R) / 2)
              + 2 * f22 / V * psidot - 2 * f12 / V * (ydot + r0 * phidot - V * psi)
              - 2 * f22 / r0 * S.Delta_1 - a * psi * L_A * delta0 - M_susp_z,
    # A.8.15, A.8.16: linear creep, small contact angles
    "A.8.15": M * yddot + 2 * f33 * (1 - (r_L + r_R) / (2 * r0)) * psi
              + 2 * f11 / V * (ydot + (r_L + r_R) / 2 * phidot - V * psi)
              + 2 * f12 * (psidot / V - (delta_L - delta_R) / (2 * r0))
              + L_A * ((delta_L - delta_R) / 2 + phi) - F_susp_y,
    "A.8.16": I_wx * psiddot + I_wy * V / r0 * phidot + 2 * a ** 2 * f33 / r0 * (r_L - r_R) / (2 * a)
              - 2 * f12 / V * (ydot + (r_L + r_R) / 2 * phidot - V * psi) + 2 * a ** 2 * f33 / V * psidot
              - 2 * f22 * ((delta_L - delta_R) / (2 * r0)) - a * L_A * ((delta_L + delta_R) / 2) * psi
              + 2 * f22 / V * psidot - M_susp_z,
    # A.8.18 (printed "My": the double dot of y-ddot is lost in the OCR)
    "A.8.18": M * yddot + 2 * f33 * (1 - (r_L + r_R) / (2 * r0)) * psi
              + 2 * f11 / V * (ydot + (r_L + r_R) / (2 * a) * a1 * (ydot - y_rdot) - V * psi)
              + 2 * f12 * (psidot / V - Delta / (a * r0) * (y - y_r))
              + L_A * ((Delta + a1) / a) * (y - y_r) - F_susp_y,
    # A.8.19 as printed: "- psi-dot / R" inside the f22 bracket
    "A.8.19": I_wx * psiddot + I_wy * V / r0 * a1 / a * (ydot - y_rdot) + 2 * a * f33 * lam / r0 * (y - y_r)
              - 2 * f12 / V * (ydot + (r_L + r_R) / (2 * a) * a1 * (ydot - y_rdot) - V * psi)
              + 2 * a ** 2 * f33 / V * psidot
              - 2 * f22 * (Delta / (a * r0) * (y - y_r) - psidot / R_printed)
              - a * L_A * ((delta_L + delta_R) / 2) * psi - M_susp_z,
    # corrected: R -> V.  A.8.16 (which A.8.19 reduces) has +2 f22/V psi-dot and -2 f22 (dL - dR)/(2 r0);
    # -2 f22 (Delta/(a r0) dy - psi-dot/V) reproduces both.  R is undefined there, and f22 psi-dot/V has the
    # units of the other terms (f22 in lb in^2, psi-dot/V in 1/in).
    "A.8.19:corrected": I_wx * psiddot + I_wy * V / r0 * a1 / a * (ydot - y_rdot) + 2 * a * f33 * lam / r0 * (y - y_r)
                        - 2 * f12 / V * (ydot + (r_L + r_R) / (2 * a) * a1 * (ydot - y_rdot) - V * psi)
                        + 2 * a ** 2 * f33 / V * psidot
                        - 2 * f22 * (Delta / (a * r0) * (y - y_r) - psidot / V)
                        - a * L_A * ((delta_L + delta_R) / 2) * psi - M_susp_z,
    # A.8.21, A.8.22: conical wheel (printed as "... = u_L(t)", "... = u_psi(t)")
    "A.8.21": M * yddot + 2 * f11 / V * (ydot + a1 * r0 / a * ydot - V * psi) + 2 * f12 / V * psidot
              + L_A / a * a1 * y - F_susp_y - u_L,
    "A.8.22": I_wx * psiddot + I_wy * a1 * V / (a * r0) * ydot + 2 * a * f33 * lam / r0 * y
              - 2 * f12 / V * (ydot + a1 * r0 / a * ydot - V * psi)
              + 2 * a ** 2 * f33 / V * psidot + 2 * f22 / V * psidot - L_A * a * delta0 * psi - M_susp_z - u_psi,
    # A.8.23, A.8.24: the inputs as EXPRESSIONS (substitute {u_L: ..., u_psi: ...} into A.8.21, A.8.22)
    "A.8.23": 2 * f11 * a1 * r0 / (V * a) * y_rdot + L_A * a1 / a * y_r,
    "A.8.24": (I_wy * a1 * V / (a * r0) - 2 * f12 * a1 * r0 / (a * V)) * y_rdot + 2 * a * f33 * lam / r0 * y_rdot,
    # corrected: last term y_r-dot -> y_r.  It comes from the 2 a f33 lambda/r0 (y - y_r) stiffness term of A.8.19
    # (A.8.22 keeps 2 a f33 lambda/r0 y on the left), exactly as L_A a1/a y_r in A.8.23; with y_r-dot the units
    # would be force*in/s instead of a moment.
    "A.8.24:corrected": (I_wy * a1 * V / (a * r0) - 2 * f12 * a1 * r0 / (a * V)) * y_rdot
                        + 2 * a * f33 * lam / r0 * y_r,
}
"""EQUATIONS: wheelset lateral and yaw equations as residuals -- A.6.1, A.6.2, A.6.18, A.6.19, A.8.4, A.8.5,
A.8.13-A.8.16, A.8.18, A.8.19, A.8.21, A.8.22 (in the symbols u_L, u_psi) -- and A.8.23, A.8.24 as the
EXPRESSIONS for u_L, u_psi.  The Delta functions are the objects S.Delta_*; see DEFINITIONS."""

# =================================================================================================================
DEFINITIONS = {
    "A.8.6": (tan(delta_L + phi) - tan(delta_R - phi)) / _D,                                   # Delta_L
    "A.8.7": (tan(delta_L + phi) + tan(delta_R - phi)) / _D,                                   # Delta_psi
    "A.8.8": (sin(delta_L) * cos(delta_L + phi) - sin(delta_R) * cos(delta_R - phi)) / 2,      # Delta_1
    "A.8.9": (sin(delta_L) * cos(delta_L + phi) - sin(delta_R) * cos(delta_R - phi)) / _D,     # Delta_2
    "A.8.10": (cos(delta_L + phi) ** 2 + cos(delta_R - phi) ** 2) / _D,                        # Delta_3
    "A.8.11": (cos(delta_L + phi) ** 2 + cos(delta_R - phi) ** 2) / 2,                         # Delta_4
}
"""DEFINITIONS: A.8.6-A.8.11 as EXPRESSIONS of the primitives (Delta_L, Delta_psi, Delta_1..Delta_4)."""

#: the same, keyed by the function objects (use as a subs map); Delta_c, Delta_cpsi from A.6.11 and after A.6.16
DEFINITIONS_BY_FUNCTION = {
    S.Delta_L: DEFINITIONS["A.8.6"],
    S.Delta_psi: DEFINITIONS["A.8.7"],
    S.Delta_1: DEFINITIONS["A.8.8"],
    S.Delta_2: DEFINITIONS["A.8.9"],
    S.Delta_3: DEFINITIONS["A.8.10"],
    S.Delta_4: DEFINITIONS["A.8.11"],
    S.Delta_c: rhs_of(GRAVITATIONAL["A.6.11"], S.Delta_c),
    S.Delta_cpsi: rhs_of(GRAVITATIONAL["A.6.16:Delta_cpsi"], S.Delta_cpsi),
}

# =================================================================================================================
PROFILE_APPROXIMATIONS = {
    # A.8.17 linear profiled wheel (dy = y - y_r)
    "A.8.17:delta": (delta_L - delta_R) / 2 - Delta / a * dy,
    "A.8.17:r": (r_L - r_R) / (2 * a) - lam / a * dy,
    "A.8.17:phi": phi - a1 / a * dy,
    # A.8.20 conical wheel
    "A.8.20:r": (r_L - r_R) / (2 * a) - lam / a * dy,
    "A.8.20:delta": (delta_L - delta_R) / 2,
    "A.8.20:phi": phi - a1 / a * dy,
    "A.8.20:a1": a1 - lam,
    "A.8.20:rsum": (r_L + r_R) / 2 - r0,
    "A.8.20:deltasum": (delta_L + delta_R) / 2 - delta0,
    # the excursion (text after A.8.17)
    "A.8.17:dy": dy - (y - y_r),
}
"""PROFILE_APPROXIMATIONS: A.8.17, A.8.20 as residuals (approximate equalities)."""

__all__ = ["S", "BODY_AXES", "CONTACT_AXES", "POSITION", "POSITION_SUBS", "NORMAL_FORCES", "CREEP_PROJECTIONS",
           "CREEP_PROJECTIONS_SUBS", "RIGID_BODY", "GRAVITATIONAL", "CREEPAGES", "creepage_definitions",
           "CREEP_LAWS", "saturation_curve", "heuristic_saturation", "EQUATIONS", "DEFINITIONS",
           "DEFINITIONS_BY_FUNCTION", "PROFILE_APPROXIMATIONS", "rhs_of"]
