"""Independent transcription of the printed locomotive equations of Appendix B of the seed (Arslan, MIT 1980,
the text of the scanned thesis): the statistically linearized half-carbody
equations B.2.1-B.2.19 (12 DOF, seed lines ~2910-3050) and full-carbody equations B.3.1-B.3.37 (23 DOF, seed
lines ~3050-3260).

This file is a *test reference*: it copies the equations as they are printed (OCR garbling of symbols resolved,
nothing else) so that tests can compare railgen's assembled vehicle matrices against the thesis.  It imports
nothing from railgen; every symbol is defined here with sympy (all ``real=True``).

Conventions
-----------
* Each equation is a RESIDUAL ``lhs - rhs`` (the equation is ``residual == 0``).  The track inputs u_iL(t),
  u_ipsi(t), u_t(t) of B.2.2, B.2.4, ... are substituted on the right-hand side.
* ``y[k-1]``, ``yd[k-1]``, ``ydd[k-1]`` are y_k, dy_k/dt, d2y_k/dt2.  ``u[i-1]``, ``ud[i-1]`` are the track
  alignment u_a(t - tau_i) and its rate as seen by axle i (tau_i in ``DELAYS_HALF`` / ``DELAYS_FULL``).
* ``half_carbody_residuals()`` / ``full_carbody_residuals()`` return the printed form; ``corrected=True``
  applies the corrections listed in ``CORRECTIONS``.  Equations missing from the scan and rebuilt from the
  pattern B.3 states are listed in ``RECONSTRUCTED`` (key = 0-based position in the returned list, i.e. the DOF
  number minus one).
* OCR fixes applied silently (pure symbol garbling): ``M_y`` -> Mw (B.2.5); ``k_2 y_8``, ``k_1``, ``k_3``,
  ``k_4``.. inside primary strokes -> l_2, l_1, l_3, l_4 (B.2.5, B.2.15, B.3.17, B.3.21, B.3.25, B.3.31);
  ``r_o^a`` -> r0*a (B.2.2, B.2.10); ``\\hat u_a`` -> du_a/dt (B.2.4); ``k_{phi_A}`` -> k_phi4 (B.3.18);
  ``\\mathcal{L}_y y_13`` / ``k_{y_13}`` -> l*y13 (B.3.29, B.3.31); lower-case v -> V; broken parentheses of
  B.2.4/B.2.8/B.2.12 read as in B.3.24.
* Thesis l (half distance between truck centres, B.4: 276 in) is ``L``.  Thesis I_wx (= I_wz, wheelset yaw
  inertia) is ``Iwx``.  In the half-carbody model Mc and Icx are the half-carbody mass and half roll inertia
  (listing: "ICX (HALF-ROLL MOMENT OF INERTIA OF THE CARBODY)"); the same symbols are used in B.3.
* Cross-check with the Appendix C listing (12-DOF program, seed lines ~4130-4330): M, K, C, B1, B2 there agree
  with B.2 term by term (e.g. K(1,2)=-2F11, K(2,2)=2F12-a LA DELO+K81, C(2,1)=IWY V GPHI/(a r0)-2F12/V(1+r0
  GPHI/a), K(9,1)=-HTP K71-KPPHI A11/A with GPHI=A11=k_phi, C(12,12)=CCP, input delays (L1-L2)/V, (L1+L3)/V),
  and the listing has no K(3,9) term in CPY(2) (supports the B.2.5 correction).  Listing disagreements that
  look like listing/OCR slips, not equation errors: C(7,9) prints +HTS*CSY while C(9,7) and B.2.13 give
  -HTS*CSY; C(1,9), C(5,9) print +HTP*CPY while K(1,9), K(5,9), B.2.1, B.2.9 give -HTP; B2(2,2) prints
  -2(F22 KDELY/A + A F33 LAMDA)/R0 while B2(4,4), B2(6,6) and B.2.4 give +2 a f33 lambda/r0.
"""
from __future__ import annotations

import sympy as sp

# ---- states, rates, accelerations (index 0 is y1) ---------------------------------------------------------------
y = sp.symbols("y1:24", real=True)
yd = sp.symbols("yd1:24", real=True)
ydd = sp.symbols("ydd1:24", real=True)

# ---- track alignment seen by axle i: u_a(t - tau_i), and its rate ---------------------------------------------------
u = sp.symbols("u1:7", real=True)
ud = sp.symbols("ud1:7", real=True)

# ---- parameters ---------------------------------------------------------------------------------------------------
(Mw, Mt, Mc, Ib, Iwx, Iwy, Itx, Itz, Icx, Icz, LA, a, r0, V, l1, l2, l3, l4, l5, l6, htp, hts, hcs, L,
 f11, f12, f22, f33) = sp.symbols(
    "Mw Mt Mc Ib Iwx Iwy Itx Itz Icx Icz LA a r0 V l1 l2 l3 l4 l5 l6 htp hts hcs L f11 f12 f22 f33", real=True)


def _per(name: str, n: int) -> dict:
    return {i: sp.Symbol(f"{name}_{i}", real=True) for i in range(1, n + 1)}


# per axle i = 1..6: linear primary dampers and roll spring
cpy, cpyaw, cpphi, kpphi = _per("cpy", 6), _per("cpyaw", 6), _per("cpphi", 6), _per("kpphi", 6)
# per truck t = 1, 2: secondary suspension
ksy, csy, ksphi, csphi, kspsi = _per("ksy", 2), _per("csy", 2), _per("ksphi", 2), _per("csphi", 2), _per("kspsi", 2)
# equivalent (describing-function) gains per axle: k_phi, k_g, lambda, k_Delta1, k_Delta2, delta_0, k_p, k_psi
kphi, kg, lam, kD1, kD2, delta0 = (_per("kphi", 6), _per("kg", 6), _per("lam", 6), _per("kD1", 6), _per("kD2", 6),
                                   _per("delta0", 6))
kp, kpsi = _per("kp", 6), _per("kpsi", 6)
# equivalent centre-plate (Coulomb) damping gain per bolster
Ccp = _per("Ccp", 2)

WHEEL_RAIL_GAINS = [*kphi.values(), *kg.values(), *lam.values(), *kD1.values(), *kD2.values(), *delta0.values()]
"""The contact-geometry equivalent gains (set them to zero to isolate the suspension part)."""
SUSPENSION_GAINS = [*kp.values(), *kpsi.values(), *Ccp.values()]
CREEP_COEFFICIENTS = [f11, f12, f22, f33]

# ---- input delays tau_i (axle i behind axle 1), as printed -------------------------------------------------------
DELAYS_HALF = {1: sp.Integer(0), 2: (l1 - l2) / V, 3: (l1 + l3) / V}
"""B.2.2/B.2.6/B.2.10 (and the listing: B3R(3)=COS((L1-L2)*W/V), B3R(5)=COS((L1+L3)*W/V))."""

DELAYS_FULL = {
    1: sp.Integer(0),
    2: (l1 - l2) / V,
    3: (l1 + l3) / V,
    # B.3.18/20/32 print (l + l1 - l4)/V with l = L; but L is the HALF distance between truck centres (B.4), so the
    # trailing truck centre is 2L behind the leading one.  Axle 4 sits l4 ahead of truck-2 centre (B.3.17 has
    # -l4 y21, as axle 1 has -l1 y8), axle 1 sits l1 ahead of truck-1 centre: tau_4 = (2L + l1 - l4)/V.
    4: (L + l1 - l4) / V,
    "4:corrected": (2 * L + l1 - l4) / V,
    # B.3.22/24/32: axle 5 l5 ahead of truck-2 centre (-l5 y21 in B.3.21)
    5: (L + l1 - l5) / V,
    "5:corrected": (2 * L + l1 - l5) / V,
    # B.3.26/28/32: axle 6 l6 behind truck-2 centre (+l6 y21 in B.3.25)
    6: (L + l1 + l6) / V,
    "6:corrected": (2 * L + l1 + l6) / V,
}

HALF_EQUATIONS = ["B.2.1", "B.2.3", "B.2.5", "B.2.7", "B.2.9", "B.2.11", "B.2.13", "B.2.14", "B.2.15",
                  "B.2.17", "B.2.18", "B.2.19"]
FULL_EQUATIONS = ["B.3.1", "B.3.3", "B.3.5", "B.3.7", "B.3.9", "B.3.11", "B.3.13", "B.3.14", "B.3.15",
                  "B.3.35", "B.3.37", "B.3.33", "B.3.36", "B.3.17", "B.3.19", "B.3.21", "B.3.23", "B.3.25",
                  "B.3.27", "B.3.29", "B.3.30", "B.3.31", "B.3.34"]
"""Equation number of each residual, in the order y1..y23."""

RECONSTRUCTED = {
    4: "B.3.9/B.3.10 (wheelset 3 lateral, y5): text missing in the scan (only the heading survives); B.3.1-B.3.8 "
       "say wheelsets 1-2 are 'Equation (B.2.x)', so taken as B.2.9 with input B.2.10.",
    5: "B.3.11/B.3.12 (wheelset 3 yaw, y6): missing in the scan; taken as B.2.11 with input B.2.12 by the same "
       "pattern.",
    7: "B.3.14 (leading truck yaw, y8): missing in the scan; taken as B.2.14 with k_spsi -> kspsi_1.  No carbody "
       "yaw term is added: the secondary yaw spring acts truck-bolster (B.3.33 keeps k_spsi1 (y12 - y8)) and the "
       "secondary lateral springs act at the truck centre, so no moment arm about the truck centre.",
    8: "B.3.15 (leading truck roll, y9) is printed, but its right-hand side u_t(t) (B.3.16) is missing; taken as "
       "B.2.16.",
    19: "B.3.29 (trailing truck lateral, y20): the page break cuts the equation after the C_sy2 term; the '= 0' "
        "(and the number B.3.29) is supplied as in B.2.13.",
}

CORRECTIONS = [
    ("B.2.5", "primary lateral damper of wheelset 2 prints C_py2(... - h_tp y_9); the damper acts on rates "
              "(B.2.1, B.2.9, B.2.13, B.2.15 and B.1 D_py2 all have h_tp dy9/dt; listing has C(3,9)=-HTP*CPY(2) "
              "and no CPY(2) in K(3,9)) -> h_tp yd9.  Also applies to B.3.5."),
    ("B.3.13", "prints - C_sy1 l y13; a damper term needs the rate (B.3.15, B.3.35, B.3.36 have C_sy1 l dy13/dt) "
               "-> - csy_1 L yd13."),
    ("B.3.18", "second input term prints u_a (no dot) with the gain 2 f11 r0 k_phi4/(V a) of the rate term of "
               "B.2.2/B.3.22/B.3.26 (units need du_a/dt) -> ud4."),
    ("B.3.20", "prints (-2 a f33/r0 lambda_4 - ...) u_a; B.2.4, B.2.8, B.2.12, B.3.24, B.3.28 print +: the LHS term "
               "+2 a f33/r0 lambda y14 acts on the wheel/rail displacement y14 - u4, so the RHS must be "
               "+2 a f33/r0 lambda_4 u4 -> sign flipped to +."),
    ("B.3.20", "second input term prints u_a (no dot) with the rate gain (Iwy V/(a r0) - 2 f12 r0/(a V)) k_phi4 "
               "-> ud4."),
    ("B.3.31", "prints C_pphi6 (dy22/dt - k_phi6/a \\dot{\\dot y}_18) (double dot, possibly an OCR artefact); "
               "damper term -> yd18 (as wheelsets 4, 5 and B.2.15)."),
    ("B.3.31", "the secondary lateral damper stroke -h_ts C_sy2(... + l y13) prints y13 without dot (the token is "
               "OCR-garbled to k_{y_13}, so the dot may be lost in the scan); damper term needs the rate (B.3.29 "
               "has + l dy13/dt) -> + L yd13."),
    ("B.3.37", "the last line h_cs C_sy2(... - l y13) is printed twice; the second copy is dropped (it would "
               "double h_cs C_sy2 and break the C(11,j)=C(j,11) symmetry with B.3.35/B.3.36)."),
    ("B.3.37", "h_cs C_sy2(... - l y13): damper term needs the rate (B.3.35, B.3.36 have - l dy13/dt) -> "
               "- L yd13."),
    ("B.3.18/B.3.20/B.3.22/B.3.24/B.3.26/B.3.28/B.3.32", "delays print (l + l1 - l_i)/V with l = L the HALF "
               "distance between truck centres; axle 4 is 2L + l1 - l4 behind axle 1 (similarly 5, 6).  Only "
               "DELAYS_FULL carries this (residuals use u_i); see the ':corrected' entries."),
]


# =================================================================================================================
def _Y(k):
    return y[k - 1]


def _D(k):
    return yd[k - 1]


def _A(k):
    return ydd[k - 1]


def _b2(corrected: bool) -> dict:
    """B.2.1-B.2.19 (half-carbody, truck 1 / bolster 1 names) as residuals keyed by equation number."""
    Y, D, A = _Y, _D, _A
    e = {}

    # ---- leading wheelset ----------------------------------------------------------------------------------------
    # B.2.1 = u_1L(t) (B.2.2)
    lhs = (Mw * A(1) + 2 * f11 / V * (D(1) + r0 / a * kphi[1] * D(1) - V * Y(2))
           + 2 * f12 / V * (D(2) - V / (r0 * a) * kD2[1] * Y(1))
           + LA * kg[1] / a * Y(1) + kp[1] * (Y(1) - Y(7) - l1 * Y(8) - htp * Y(9))
           + cpy[1] * (D(1) - D(7) - l1 * D(8) - htp * D(9)))
    rhs = ((LA * kg[1] / a - 2 * f12 / (r0 * a) * kD2[1]) * u[0]
           + (2 * f11 * r0 / (V * a) * kphi[1]) * ud[0])
    e["B.2.1"] = lhs - rhs
    # B.2.3 = u_1psi(t) (B.2.4)
    lhs = (Iwx * A(2) + Iwy * V / (r0 * a) * kphi[1] * D(1) + 2 * a * f33 / r0 * lam[1] * Y(1)
           - 2 * f12 / V * (D(1) + r0 / a * kphi[1] * D(1) - V * Y(2))
           + 2 * a**2 * f33 / V * D(2) - 2 * f22 / (a * r0) * kD1[1] * Y(1) + 2 * f22 / V * D(2)
           - a * LA * delta0[1] * Y(2)
           + kpsi[1] * (Y(2) - Y(8)) + cpyaw[1] * (D(2) - D(8)))
    rhs = ((2 * a * f33 / r0 * lam[1] - 2 * f22 / (a * r0) * kD1[1]) * u[0]
           + (Iwy * V / (a * r0) * kphi[1] - 2 * f12 * r0 / (a * V) * kphi[1]) * ud[0])
    e["B.2.3"] = lhs - rhs

    # ---- middle wheelset -----------------------------------------------------------------------------------------
    # B.2.5 = u_2L(t) (B.2.6); printed damper stroke ends "- h_tp y_9" (no dot)
    y9_in_damper = D(9) if corrected else Y(9)
    lhs = (Mw * A(3) + 2 * f11 / V * (D(3) + r0 / a * kphi[2] * D(3) - V * Y(4))
           + 2 * f12 / V * (D(4) - V / (r0 * a) * kD2[2] * Y(3))
           + LA * kg[2] / a * Y(3) + kp[2] * (Y(3) - Y(7) - l2 * Y(8) - htp * Y(9))
           + cpy[2] * (D(3) - D(7) - l2 * D(8) - htp * y9_in_damper))
    rhs = ((LA * kg[2] / a - 2 * f12 / (r0 * a) * kD2[2]) * u[1]
           + (2 * f11 * r0 / (V * a) * kphi[2]) * ud[1])
    e["B.2.5"] = lhs - rhs
    # B.2.7 = u_2psi(t) (B.2.8)
    lhs = (Iwx * A(4) + Iwy * V / (r0 * a) * kphi[2] * D(3) + 2 * a * f33 / r0 * lam[2] * Y(3)
           - 2 * f12 / V * (D(3) + r0 / a * kphi[2] * D(3) - V * Y(4))
           + 2 * a**2 * f33 / V * D(4) - 2 * f22 / (a * r0) * kD1[2] * Y(3) + 2 * f22 / V * D(4)
           - a * LA * delta0[2] * Y(4)
           + kpsi[2] * (Y(4) - Y(8)) + cpyaw[2] * (D(4) - D(8)))
    rhs = ((2 * a * f33 / r0 * lam[2] - 2 * f22 / (a * r0) * kD1[2]) * u[1]
           + (Iwy * V / (a * r0) * kphi[2] - 2 * f12 * r0 / (a * V) * kphi[2]) * ud[1])
    e["B.2.7"] = lhs - rhs

    # ---- trailing wheelset ---------------------------------------------------------------------------------------
    # B.2.9 = u_3L(t) (B.2.10)
    lhs = (Mw * A(5) + 2 * f11 / V * (D(5) + r0 / a * kphi[3] * D(5) - V * Y(6))
           + 2 * f12 / V * (D(6) - V / (r0 * a) * kD2[3] * Y(5))
           + LA * kg[3] / a * Y(5) + kp[3] * (Y(5) - Y(7) + l3 * Y(8) - htp * Y(9))
           + cpy[3] * (D(5) - D(7) + l3 * D(8) - htp * D(9)))
    rhs = ((LA * kg[3] / a - 2 * f12 / (r0 * a) * kD2[3]) * u[2]
           + (2 * f11 * r0 / (V * a) * kphi[3]) * ud[2])
    e["B.2.9"] = lhs - rhs
    # B.2.11 = u_3psi(t) (B.2.12)
    lhs = (Iwx * A(6) + Iwy * V / (r0 * a) * kphi[3] * D(5) + 2 * a * f33 / r0 * lam[3] * Y(5)
           - 2 * f12 / V * (D(5) + r0 / a * kphi[3] * D(5) - V * Y(6))
           + 2 * a**2 * f33 / V * D(6) - 2 * f22 / (a * r0) * kD1[3] * Y(5) + 2 * f22 / V * D(6)
           - a * LA * delta0[3] * Y(6)
           + kpsi[3] * (Y(6) - Y(8)) + cpyaw[3] * (D(6) - D(8)))
    rhs = ((2 * a * f33 / r0 * lam[3] - 2 * f22 / (a * r0) * kD1[3]) * u[2]
           + (Iwy * V / (a * r0) * kphi[3] - 2 * f12 * r0 / (a * V) * kphi[3]) * ud[2])
    e["B.2.11"] = lhs - rhs

    # ---- truck ---------------------------------------------------------------------------------------------------
    # B.2.13 truck lateral = 0
    e["B.2.13"] = (Mt * A(7)
                   + cpy[1] * (D(7) - D(1) + l1 * D(8) + htp * D(9))
                   + cpy[2] * (D(7) - D(3) + l2 * D(8) + htp * D(9))
                   + cpy[3] * (D(7) - D(5) - l3 * D(8) + htp * D(9))
                   + kp[1] * (Y(7) - Y(1) + l1 * Y(8) + htp * Y(9))
                   + kp[2] * (Y(7) - Y(3) + l2 * Y(8) + htp * Y(9))
                   + kp[3] * (Y(7) - Y(5) - l3 * Y(8) + htp * Y(9))
                   + ksy[1] * (Y(7) - Y(10) - hts * Y(9) - hcs * Y(11))
                   + csy[1] * (D(7) - D(10) - hts * D(9) - hcs * D(11)))
    # B.2.14 truck yaw = 0
    e["B.2.14"] = (Itz * A(8)
                   + cpyaw[1] * (D(8) - D(2)) + cpyaw[2] * (D(8) - D(4)) + cpyaw[3] * (D(8) - D(6))
                   + l1 * (cpy[1] * (D(7) - D(1) + l1 * D(8) + htp * D(9))
                           + kp[1] * (Y(7) - Y(1) + l1 * Y(8) + htp * Y(9)))
                   + l2 * (cpy[2] * (D(7) - D(3) + l2 * D(8) + htp * D(9))
                           + kp[2] * (Y(7) - Y(3) + l2 * Y(8) + htp * Y(9)))
                   - l3 * (cpy[3] * (D(7) - D(5) - l3 * D(8) + htp * D(9))
                           + kp[3] * (Y(7) - Y(5) - l3 * Y(8) + htp * Y(9)))
                   + kpsi[1] * (Y(8) - Y(2)) + kpsi[2] * (Y(8) - Y(4)) + kpsi[3] * (Y(8) - Y(6))
                   + kspsi[1] * (Y(8) - Y(12)))
    # B.2.15 truck roll = u_t(t) (B.2.16)
    lhs = (Itx * A(9)
           + cpphi[1] * (D(9) - kphi[1] / a * D(1)) + cpphi[2] * (D(9) - kphi[2] / a * D(3))
           + cpphi[3] * (D(9) - kphi[3] / a * D(5))
           + kpphi[1] * (Y(9) - kphi[1] / a * Y(1)) + kpphi[2] * (Y(9) - kphi[2] / a * Y(3))
           + kpphi[3] * (Y(9) - kphi[3] / a * Y(5))
           + csphi[1] * (D(9) - D(11)) + ksphi[1] * (Y(9) - Y(11))
           - hts * ksy[1] * (Y(7) - Y(10) - hts * Y(9) - hcs * Y(11))
           - hts * csy[1] * (D(7) - D(10) - hts * D(9) - hcs * D(11))
           + htp * cpy[1] * (D(7) - D(1) + l1 * D(8) + htp * D(9))
           + htp * cpy[2] * (D(7) - D(3) + l2 * D(8) + htp * D(9))
           + htp * cpy[3] * (D(7) - D(5) - l3 * D(8) + htp * D(9))
           + htp * kp[1] * (Y(7) - Y(1) + l1 * Y(8) + htp * Y(9))
           + htp * kp[2] * (Y(7) - Y(3) + l2 * Y(8) + htp * Y(9))
           + htp * kp[3] * (Y(7) - Y(5) - l3 * Y(8) + htp * Y(9)))
    e["B.2.16"] = (-cpphi[1] * kphi[1] / a * ud[0] - kpphi[1] * kphi[1] / a * u[0]
                   - cpphi[2] * kphi[2] / a * ud[1] - kpphi[2] * kphi[2] / a * u[1]
                   - cpphi[3] * kphi[3] / a * ud[2] - kpphi[3] * kphi[3] / a * u[2])   # u_t(t), not a residual
    e["B.2.15"] = lhs - e["B.2.16"]

    # ---- carbody and bolster -------------------------------------------------------------------------------------
    # B.2.17 carbody lateral = 0
    e["B.2.17"] = (Mc * A(10) + csy[1] * (D(10) - D(7) + hts * D(9) + hcs * D(11))
                   + ksy[1] * (Y(10) - Y(7) + hts * Y(9) + hcs * Y(11)))
    # B.2.18 carbody roll = 0
    e["B.2.18"] = (Icx * A(11) + ksphi[1] * (Y(11) - Y(9)) + csphi[1] * (D(11) - D(9))
                   + hcs * ksy[1] * (Y(10) - Y(7) + hts * Y(9) + hcs * Y(11))
                   + hcs * csy[1] * (D(10) - D(7) + hts * D(9) + hcs * D(11)))
    # B.2.19 bolster yaw = 0
    e["B.2.19"] = Ib * A(12) + kspsi[1] * (Y(12) - Y(8)) + Ccp[1] * D(12)
    return e


def half_carbody_residuals(corrected: bool = False) -> list:
    """12 residuals (lhs - rhs) of B.2.1, B.2.3, B.2.5, B.2.7, B.2.9, B.2.11, B.2.13, B.2.14, B.2.15, B.2.17,
    B.2.18, B.2.19 -- the equations of y1..y12 -- with the inputs B.2.2 ... B.2.16 substituted."""
    e = _b2(corrected)
    return [e[k] for k in HALF_EQUATIONS]


def full_carbody_residuals(corrected: bool = False) -> list:
    """23 residuals (lhs - rhs) in the order y1..y23 (equation numbers in ``FULL_EQUATIONS``)."""
    Y, D, A = _Y, _D, _A
    b2 = _b2(corrected)
    e = {}

    # ---- wheelsets 1-3: B.3.1-B.3.8 print "Equation (B.2.x)"; B.3.9-B.3.12 missing -> B.2.9-B.2.12 --------------
    e["B.3.1"], e["B.3.3"] = b2["B.2.1"], b2["B.2.3"]
    e["B.3.5"], e["B.3.7"] = b2["B.2.5"], b2["B.2.7"]
    e["B.3.9"], e["B.3.11"] = b2["B.2.9"], b2["B.2.11"]          # RECONSTRUCTED

    # ---- leading truck -------------------------------------------------------------------------------------------
    # B.3.13: [Equation (B.2.13)] - k_sy1 l y13 - C_sy1 l y13 = 0   (printed without dot on the damper term)
    y13_in_damper = D(13) if corrected else Y(13)
    e["B.3.13"] = b2["B.2.13"] - ksy[1] * L * Y(13) - csy[1] * L * y13_in_damper
    # B.3.14: missing -> Equation (B.2.14)                                                              RECONSTRUCTED
    e["B.3.14"] = b2["B.2.14"]
    # B.3.15: [Equation (B.2.15)] + h_ts l (k_sy1 y13 + C_sy1 dy13) = u_t(t); u_t (B.3.16) missing -> B.2.16
    e["B.3.15"] = b2["B.2.15"] + hts * L * (ksy[1] * Y(13) + csy[1] * D(13))

    # ---- wheelset 4 ----------------------------------------------------------------------------------------------
    # B.3.17 = u_4L(t) (B.3.18; second input term printed without dot)
    lhs = (Mw * A(14) + 2 * f11 / V * (D(14) + r0 / a * kphi[4] * D(14) - V * Y(15))
           + 2 * f12 / V * (D(15) - V / (r0 * a) * kD2[4] * Y(14))
           + LA * kg[4] / a * Y(14) + kp[4] * (Y(14) - Y(20) - l4 * Y(21) - htp * Y(22))
           + cpy[4] * (D(14) - D(20) - l4 * D(21) - htp * D(22)))
    rhs = ((LA * kg[4] / a - 2 * f12 / (r0 * a) * kD2[4]) * u[3]
           + (2 * f11 * r0 / (V * a) * kphi[4]) * (ud[3] if corrected else u[3]))
    e["B.3.17"] = lhs - rhs
    # B.3.19 = u_4psi(t) (B.3.20: printed -2 a f33/r0 lambda_4, and no dot on the second input term)
    lam_sign = 1 if corrected else -1
    lhs = (Iwx * A(15) + Iwy * V / (r0 * a) * kphi[4] * D(14) + 2 * a * f33 / r0 * lam[4] * Y(14)
           - 2 * f12 / V * (D(14) + r0 / a * kphi[4] * D(14) - V * Y(15))
           + 2 * a**2 * f33 / V * D(15) - 2 * f22 / (a * r0) * kD1[4] * Y(14) + 2 * f22 / V * D(15)
           - a * LA * delta0[4] * Y(15)
           + kpsi[4] * (Y(15) - Y(21)) + cpyaw[4] * (D(15) - D(21)))
    rhs = ((lam_sign * 2 * a * f33 / r0 * lam[4] - 2 * f22 / (a * r0) * kD1[4]) * u[3]
           + (Iwy * V / (a * r0) * kphi[4] - 2 * f12 * r0 / (a * V) * kphi[4]) * (ud[3] if corrected else u[3]))
    e["B.3.19"] = lhs - rhs

    # ---- wheelset 5 ----------------------------------------------------------------------------------------------
    # B.3.21 = u_5L(t) (B.3.22)
    lhs = (Mw * A(16) + 2 * f11 / V * (D(16) + r0 / a * kphi[5] * D(16) - V * Y(17))
           + 2 * f12 / V * (D(17) - V / (r0 * a) * kD2[5] * Y(16))
           + LA * kg[5] / a * Y(16) + kp[5] * (Y(16) - Y(20) - l5 * Y(21) - htp * Y(22))
           + cpy[5] * (D(16) - D(20) - l5 * D(21) - htp * D(22)))
    rhs = ((LA * kg[5] / a - 2 * f12 / (r0 * a) * kD2[5]) * u[4]
           + (2 * f11 * r0 / (V * a) * kphi[5]) * ud[4])
    e["B.3.21"] = lhs - rhs
    # B.3.23 = u_5psi(t) (B.3.24)
    lhs = (Iwx * A(17) + Iwy * V / (r0 * a) * kphi[5] * D(16) + 2 * a * f33 / r0 * lam[5] * Y(16)
           - 2 * f12 / V * (D(16) + r0 / a * kphi[5] * D(16) - V * Y(17))
           + 2 * a**2 * f33 / V * D(17) - 2 * f22 / (a * r0) * kD1[5] * Y(16) + 2 * f22 / V * D(17)
           - a * LA * delta0[5] * Y(17)
           + kpsi[5] * (Y(17) - Y(21)) + cpyaw[5] * (D(17) - D(21)))
    rhs = ((2 * a * f33 / r0 * lam[5] - 2 * f22 / (a * r0) * kD1[5]) * u[4]
           + (Iwy * V / (a * r0) * kphi[5] - 2 * f12 * r0 / (a * V) * kphi[5]) * ud[4])
    e["B.3.23"] = lhs - rhs

    # ---- wheelset 6 ----------------------------------------------------------------------------------------------
    # B.3.25 = u_6L(t) (B.3.26)
    lhs = (Mw * A(18) + 2 * f11 / V * (D(18) + r0 / a * kphi[6] * D(18) - V * Y(19))
           + 2 * f12 / V * (D(19) - V / (r0 * a) * kD2[6] * Y(18))
           + LA * kg[6] / a * Y(18) + kp[6] * (Y(18) - Y(20) + l6 * Y(21) - htp * Y(22))
           + cpy[6] * (D(18) - D(20) + l6 * D(21) - htp * D(22)))
    rhs = ((LA * kg[6] / a - 2 * f12 / (r0 * a) * kD2[6]) * u[5]
           + (2 * f11 * r0 / (V * a) * kphi[6]) * ud[5])
    e["B.3.25"] = lhs - rhs
    # B.3.27 = u_6psi(t) (B.3.28)
    lhs = (Iwx * A(19) + Iwy * V / (r0 * a) * kphi[6] * D(18) + 2 * a * f33 / r0 * lam[6] * Y(18)
           - 2 * f12 / V * (D(18) + r0 / a * kphi[6] * D(18) - V * Y(19))
           + 2 * a**2 * f33 / V * D(19) - 2 * f22 / (a * r0) * kD1[6] * Y(18) + 2 * f22 / V * D(19)
           - a * LA * delta0[6] * Y(19)
           + kpsi[6] * (Y(19) - Y(21)) + cpyaw[6] * (D(19) - D(21)))
    rhs = ((2 * a * f33 / r0 * lam[6] - 2 * f22 / (a * r0) * kD1[6]) * u[5]
           + (Iwy * V / (a * r0) * kphi[6] - 2 * f12 * r0 / (a * V) * kphi[6]) * ud[5])
    e["B.3.27"] = lhs - rhs

    # ---- trailing truck ------------------------------------------------------------------------------------------
    # B.3.29 truck-2 lateral ("= 0" cut by the page break)
    e["B.3.29"] = (Mt * A(20)
                   + cpy[4] * (D(20) - D(14) + l4 * D(21) + htp * D(22))
                   + cpy[5] * (D(20) - D(16) + l5 * D(21) + htp * D(22))
                   + cpy[6] * (D(20) - D(18) - l6 * D(21) + htp * D(22))
                   + kp[4] * (Y(20) - Y(14) + l4 * Y(21) + htp * Y(22))
                   + kp[5] * (Y(20) - Y(16) + l5 * Y(21) + htp * Y(22))
                   + kp[6] * (Y(20) - Y(18) - l6 * Y(21) + htp * Y(22))
                   + ksy[2] * (Y(20) - Y(10) - hts * Y(22) - hcs * Y(11) + L * Y(13))
                   + csy[2] * (D(20) - D(10) - hts * D(22) - hcs * D(11) + L * D(13)))
    # B.3.30 truck-2 yaw = 0
    e["B.3.30"] = (Itz * A(21)
                   + cpyaw[4] * (D(21) - D(15)) + cpyaw[5] * (D(21) - D(17)) + cpyaw[6] * (D(21) - D(19))
                   + l4 * (cpy[4] * (D(20) - D(14) + l4 * D(21) + htp * D(22))
                           + kp[4] * (Y(20) - Y(14) + l4 * Y(21) + htp * Y(22)))
                   + l5 * (cpy[5] * (D(20) - D(16) + l5 * D(21) + htp * D(22))
                           + kp[5] * (Y(20) - Y(16) + l5 * Y(21) + htp * Y(22)))
                   - l6 * (cpy[6] * (D(20) - D(18) - l6 * D(21) + htp * D(22))
                           + kp[6] * (Y(20) - Y(18) - l6 * Y(21) + htp * Y(22)))
                   + kpsi[4] * (Y(21) - Y(15)) + kpsi[5] * (Y(21) - Y(17)) + kpsi[6] * (Y(21) - Y(19))
                   + kspsi[2] * (Y(21) - Y(23)))
    # B.3.31 truck-2 roll = u_t2(t) (B.3.32); printed \dot{\dot y}_18 in the C_pphi6 damper, and the C_sy2 damper
    # stroke ends "+ k_{y_13}" (OCR of l y13, no dot)
    y18_in_damper = D(18) if corrected else A(18)
    lhs = (Itx * A(22)
           + cpphi[4] * (D(22) - kphi[4] / a * D(14)) + cpphi[5] * (D(22) - kphi[5] / a * D(16))
           + cpphi[6] * (D(22) - kphi[6] / a * y18_in_damper)
           + kpphi[4] * (Y(22) - kphi[4] / a * Y(14)) + kpphi[5] * (Y(22) - kphi[5] / a * Y(16))
           + kpphi[6] * (Y(22) - kphi[6] / a * Y(18))
           + csphi[2] * (D(22) - D(11)) + ksphi[2] * (Y(22) - Y(11))
           - hts * ksy[2] * (Y(20) - Y(10) - hts * Y(22) - hcs * Y(11) + L * Y(13))
           - hts * csy[2] * (D(20) - D(10) - hts * D(22) - hcs * D(11) + L * y13_in_damper)
           + htp * cpy[4] * (D(20) - D(14) + l4 * D(21) + htp * D(22))
           + htp * cpy[5] * (D(20) - D(16) + l5 * D(21) + htp * D(22))
           + htp * cpy[6] * (D(20) - D(18) - l6 * D(21) + htp * D(22))
           + htp * kp[4] * (Y(20) - Y(14) + l4 * Y(21) + htp * Y(22))
           + htp * kp[5] * (Y(20) - Y(16) + l5 * Y(21) + htp * Y(22))
           + htp * kp[6] * (Y(20) - Y(18) - l6 * Y(21) + htp * Y(22)))
    u_t2 = (-cpphi[4] * kphi[4] / a * ud[3] - kpphi[4] * kphi[4] / a * u[3]
            - cpphi[5] * kphi[5] / a * ud[4] - kpphi[5] * kphi[5] / a * u[4]
            - cpphi[6] * kphi[6] / a * ud[5] - kpphi[6] * kphi[6] / a * u[5])
    e["B.3.31"] = lhs - u_t2

    # ---- bolsters ------------------------------------------------------------------------------------------------
    e["B.3.33"] = Ib * A(12) + kspsi[1] * (Y(12) - Y(8)) + Ccp[1] * (D(12) - D(13))
    e["B.3.34"] = Ib * A(23) + kspsi[2] * (Y(23) - Y(21)) + Ccp[2] * (D(23) - D(13))

    # ---- carbody -------------------------------------------------------------------------------------------------
    # B.3.35 lateral = 0
    e["B.3.35"] = (Mc * A(10)
                   + csy[1] * (D(10) - D(7) + hts * D(9) + hcs * D(11) + L * D(13))
                   + ksy[1] * (Y(10) - Y(7) + hts * Y(9) + hcs * Y(11) + L * Y(13))
                   + csy[2] * (D(10) - D(20) + hts * D(22) + hcs * D(11) - L * D(13))
                   + ksy[2] * (Y(10) - Y(20) + hts * Y(22) + hcs * Y(11) - L * Y(13)))
    # B.3.36 yaw = 0 (I_cz)
    e["B.3.36"] = (Icz * A(13) + Ccp[1] * (D(13) - D(12)) + Ccp[2] * (D(13) - D(23))
                   + L * ksy[1] * (Y(10) - Y(7) + hts * Y(9) + hcs * Y(11) + L * Y(13))
                   + L * csy[1] * (D(10) - D(7) + hts * D(9) + hcs * D(11) + L * D(13))
                   - L * ksy[2] * (Y(10) - Y(20) + hts * Y(22) + hcs * Y(11) - L * Y(13))
                   - L * csy[2] * (D(10) - D(20) + hts * D(22) + hcs * D(11) - L * D(13)))
    # B.3.37 roll = 0; the last line (h_cs C_sy2 ... - l y13, no dot) is printed twice
    r = (Icx * A(11) + ksphi[1] * (Y(11) - Y(9)) + csphi[1] * (D(11) - D(9))
         + ksphi[2] * (Y(11) - Y(22)) + csphi[2] * (D(11) - D(22))
         + hcs * ksy[1] * (Y(10) - Y(7) + hts * Y(9) + hcs * Y(11) + L * Y(13))
         + hcs * csy[1] * (D(10) - D(7) + hts * D(9) + hcs * D(11) + L * D(13))
         + hcs * ksy[2] * (Y(10) - Y(20) + hts * Y(22) + hcs * Y(11) - L * Y(13)))
    if corrected:
        r += hcs * csy[2] * (D(10) - D(20) + hts * D(22) + hcs * D(11) - L * D(13))
    else:
        r += hcs * csy[2] * (D(10) - D(20) + hts * D(22) + hcs * D(11) - L * Y(13))
        r += hcs * csy[2] * (D(10) - D(20) + hts * D(22) + hcs * D(11) - L * Y(13))
    e["B.3.37"] = r

    return [e[k] for k in FULL_EQUATIONS]
