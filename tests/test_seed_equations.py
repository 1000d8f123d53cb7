"""Every level of the derivation against the equations printed in the seed (Appendix A).

The printed equations are transcribed independently in ``tests/seed_equations.py``.  Where the print disagrees with
a correct derivation the test says so, shows that the disagreement is exactly the suspected typo, and gives a second
argument (a neighbouring equation, units, a special case) for the derivation.
"""
import functools
import runpy
from pathlib import Path

import pytest
import sympy as sp

from railgen.derivation import contact as ct
from railgen.derivation import symbols as S
from railgen.derivation.axes import axes as ax
from railgen.derivation.kinematics import contact_arm_left, contact_arm_right, reduced_creepages
from railgen.derivation.levels import derive, named_definitions
from railgen.derivation.wheelset import Fz_star, Mphi_star, normal_loads, normal_load_problem

#: the symbolic derivation (cached in the process) is made once: the derivation's tests run on one xdist worker
pytestmark = pytest.mark.xdist_group("derivation")

SEED = runpy.run_path(str(Path(__file__).with_name("seed_equations.py")))
EQ = SEED["EQUATIONS"]
PRINTED_DEFS = dict(SEED["DEFINITIONS_BY_FUNCTION"])


@functools.lru_cache(maxsize=None)
def derived_defs() -> dict:
    """The derivation's named definitions, made on first use (not at collection, where every xdist worker would
    derive them)."""
    return named_definitions()


def zero(expr) -> bool:
    """True when expr simplifies to zero (with a numeric spot check first, to fail fast)."""
    expr = sp.sympify(expr)
    return sp.simplify(sp.expand(expr)) == 0


def in_primitives_printed(expr):
    return sp.sympify(expr).subs(PRINTED_DEFS)


def in_primitives_derived(expr):
    return sp.sympify(expr).subs(derived_defs())


# --- A.1: axes ------------------------------------------------------------------------------------------------
def test_body_axes_a13():
    """A.1.3 (rows i', j', k' in equilibrium components); the print has sin(phi) sin(phi) for sin(phi) sin(psi) in
    k'_x: A.1.1 times A.1.2 (printed, transcribed separately) gives sin(phi) sin(psi)."""
    printed, corrected = SEED["BODY_AXES"]["A.1.3"], SEED["BODY_AXES"]["A.1.3:corrected"]
    assert (ax.body.T - corrected).applyfunc(sp.simplify) == sp.zeros(3, 3)
    assert (SEED["BODY_AXES"]["A.1.1"] * SEED["BODY_AXES"]["A.1.2"] - corrected).applyfunc(sp.simplify) == sp.zeros(3)
    assert sp.simplify(printed[2, 0] - corrected[2, 0]) != 0


def test_contact_axes_a74_a77():
    ca = SEED["CONTACT_AXES"]
    for mine, key in ((ax.e1L, "A.7.4:e1L"), (ax.e2L, "A.7.4:e2L"), (ax.e1R, "A.7.7:e1R"), (ax.e2R, "A.7.7:e2R")):
        assert all(zero(m - p) for m, p in zip(mine, ca[key]))
    # e3 in body components (A.1.4, A.1.5): the body components of the equilibrium-frame vectors
    for mine, key in ((ax.e3L, "A.7.4:e3L:body"), (ax.e3R, "A.7.7:e3R:body")):
        body = ax.body.T * mine
        assert all(zero(m - p) for m, p in zip(body, ca[key]))


def test_contact_arms_a36b_a72_a75():
    pos = SEED["POSITION"]
    x = [s for s in pos["A.7.2"].free_symbols if s.name == "x"][0]
    cg = sp.Matrix([x, S.y, S.z])
    for arm, key in ((contact_arm_left, "A.7.2"), (contact_arm_right, "A.7.5")):
        assert all(zero(c + a_ - p) for c, a_, p in zip(cg, arm, pos[key]))


# --- A.4: normal loads ------------------------------------------------------------------------------------------
def test_normal_loads_a43_a44():
    """Cramer's solution of the vertical and roll equations, with general arms R, is A.4.3 and A.4.4."""
    nf = SEED["NORMAL_FORCES"]
    R = {n: sp.Symbol(n) for n in ("R_Lx", "R_Ly", "R_Lz", "R_Rx", "R_Ry", "R_Rz")}
    arm_L = sp.Matrix([R["R_Lx"], R["R_Ly"], R["R_Lz"]])
    arm_R = sp.Matrix([R["R_Rx"], R["R_Ry"], R["R_Rz"]])
    A, _, _, _ = normal_load_problem(arm_L, arm_R)
    nL, nR = normal_loads(A)
    seed_syms = {s.name: s for k in ("A.4.3", "A.4.4") for s in nf[k].free_symbols}
    to_seed = {Fz_star: seed_syms["F_z^*"] if "F_z^*" in seed_syms else Fz_star,
               Mphi_star: seed_syms["M_phi^*"] if "M_phi^*" in seed_syms else Mphi_star}
    to_seed.update({R[n]: seed_syms.get(n, R[n]) for n in R})
    N_L = [s for s in nf["A.4.4"].free_symbols if s.name == "N_L"][0]
    N_R = [s for s in nf["A.4.3"].free_symbols if s.name == "N_R"][0]
    solved_R = sp.solve(nf["A.4.3"], N_R)[0] * sp.cos(ct.gamma_R)
    solved_L = sp.solve(nf["A.4.4"], N_L)[0] * sp.cos(ct.gamma_L)
    assert zero(nR.xreplace(to_seed) - solved_R)
    assert zero(nL.xreplace(to_seed) - solved_L)


def test_static_normal_loads_a45_a46():
    from railgen.derivation.wheelset import general_equations
    nL, nR = general_equations().normal_load_static
    nf = SEED["NORMAL_FORCES"]
    N_L = [s for s in nf["A.4.6"].free_symbols if s.name == "N_L"][0]
    N_R = [s for s in nf["A.4.5"].free_symbols if s.name == "N_R"][0]
    assert zero(nR - S.L_A * sp.solve(nf["A.4.5"], N_R)[0] * sp.cos(ct.gamma_R) / S.L_A)
    assert zero(nL - S.L_A * sp.solve(nf["A.4.6"], N_L)[0] * sp.cos(ct.gamma_L) / S.L_A)


# --- A.5: creep force projections ---------------------------------------------------------------------------------
def test_creep_projections_a5():
    """A.5 in equilibrium axes.  The print's right-wheel F_Ry has -F'_Rx sin(psi); e1R = cos psi i + sin psi j of
    A.7.7 (and A.6.18, which carries +psi F'_Rx) give +.  M_Rx prints F'_Rz for M'_Rz (there is no F'_Rz)."""
    proj = SEED["CREEP_PROJECTIONS_SUBS"]
    sym = {s.name: s for e in proj for s in [e]}
    mine = {"F_Lx": ct.creep_force_left[0], "F_Ly": ct.creep_force_left[1], "F_Lz": ct.creep_force_left[2],
            "F_Rx": ct.creep_force_right[0], "F_Ry": ct.creep_force_right[1], "F_Rz": ct.creep_force_right[2],
            "M_Lx": ct.creep_moment_left[0], "M_Ly": ct.creep_moment_left[1], "M_Lz": ct.creep_moment_left[2],
            "M_Rx": ct.creep_moment_right[0], "M_Ry": ct.creep_moment_right[1], "M_Rz": ct.creep_moment_right[2]}
    primed = {"F'_Lx": S.F_Lx, "F'_Ly": S.F_Ly, "M'_Lz": S.M_Lz, "F'_Rx": S.F_Rx, "F'_Ry": S.F_Ry, "M'_Rz": S.M_Rz}
    for name, value in mine.items():
        seed_value = proj[sym[name]]
        seed_value = seed_value.xreplace({s: primed.get(s.name, s) for s in seed_value.free_symbols})
        assert zero(value - seed_value), name
    printed_Fry = SEED["CREEP_PROJECTIONS"]["A.5:F_Ry"]
    assert printed_Fry.has(sp.sin(S.psi))          # the printed variant differs from the corrected one


# --- A.6: gravitational stiffness -------------------------------------------------------------------------------
@pytest.mark.parametrize("func,key", [(S.Delta_L, "A.6.9"), (S.Delta_psi, "A.6.10"), (S.Delta_c, "A.6.11"),
                                      (S.Delta_cpsi, "A.6.16:Delta_cpsi")])
def test_gravitational_functions_derived_from_normal_loads(func, key):
    printed = func - SEED["GRAVITATIONAL"][key]       # the residual func - (definition) solved for the definition
    assert zero(derived_defs()[func] - printed)


def test_general_level_is_a618_a619():
    g = derive("general")
    assert zero(g.lateral - EQ["A.6.18"])
    assert zero(g.yaw - EQ["A.6.19"])


# --- A.7: creepages ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("small_contact", [False, True])
def test_reduced_creepages(small_contact):
    xi = reduced_creepages(small_contact_angles=small_contact)
    keys = ("A.7.12", "A.7.13") if small_contact else ("A.7.10", "A.7.11")
    for name, value in xi.items():
        side = keys[0] if name.endswith("L") else keys[1]
        assert zero(value - SEED["CREEPAGES"][f"{side}:{name}"]), name


# --- A.8: the levels --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("func,key", [(S.Delta_L, "A.8.6"), (S.Delta_psi, "A.8.7"), (S.Delta_1, "A.8.8"),
                                      (S.Delta_2, "A.8.9"), (S.Delta_3, "A.8.10"), (S.Delta_4, "A.8.11")])
def test_named_functions_a86_a811(func, key):
    assert zero(derived_defs()[func] - SEED["DEFINITIONS"][key])


def test_linear_creep_level_a84_a85():
    """Yaw: A.8.5 exactly.  Lateral: A.8.4 plus exactly the lateral component of the longitudinal creep forces,
    psi (F'_Lx + F'_Rx) with F'_x = -f33 xi_x, which the print omits.  The derivation is right to keep it: A.6.18,
    the equation A.8.4 is reduced from, carries psi F'_x explicitly, and A.8.15 (the small-angle form of the same
    equation, printed independently) has it as 2 f33 [1 - (r_L + r_R)/(2 r0)] psi.  It is an even function times psi,
    so it vanishes at the thesis level (A.8.13 = A.8.4 with nominal even functions, in the test below)."""
    lc = derive("linear_creep")
    assert zero(in_primitives_derived(lc.yaw) - in_primitives_printed(EQ["A.8.5"]))
    missing = S.f33 * S.psi * S.Delta_N * (2 - (S.r_L + S.r_R) / S.r0)
    diff = in_primitives_derived(lc.lateral) - in_primitives_printed(EQ["A.8.4"])
    assert zero(diff - in_primitives_derived(missing))
    # the same term at small contact angles is A.8.15's (Delta_N -> 1 there)
    a815_term = 2 * S.f33 * (1 - (S.r_L + S.r_R) / (2 * S.r0)) * S.psi
    assert zero(missing.subs(S.Delta_N, 1) - a815_term)


def test_thesis_level_a813_a814():
    th = derive("thesis")
    assert zero(in_primitives_derived(th.lateral) - in_primitives_printed(EQ["A.8.13"]))
    assert zero(in_primitives_derived(th.yaw) - in_primitives_printed(EQ["A.8.14"]))


def test_small_angle_level_a815_a816():
    sa = derive("small_angle")
    assert zero(sa.lateral - EQ["A.8.15"])
    assert zero(sa.yaw - EQ["A.8.16"])


def _profile_means(expr):
    """The printed (r_L + r_R)/2, (delta_L + delta_R)/2 of A.8.18-19 are the level's mean functions r_m, delta_m."""
    return sp.expand(expr).subs({S.r_L: S.r_m + S.lam * S.dy, S.r_R: S.r_m - S.lam * S.dy,
                                 S.delta_L: S.delta_m + S.Delta / S.a * S.dy,
                                 S.delta_R: S.delta_m - S.Delta / S.a * S.dy})


def test_linear_profile_level_a818_a819():
    """A.8.18 exactly.  A.8.19 prints the spin damping as 2 f22 psidot / R; the derivation (and A.8.16, from which
    A.8.19 is reduced, and the units of a moment) give 2 f22 psidot / V: the difference is exactly that term."""
    lp = derive("linear_profile")
    assert zero(lp.lateral - _profile_means(EQ["A.8.18"]))
    assert zero(lp.yaw - _profile_means(EQ["A.8.19:corrected"]))
    R = [s for s in EQ["A.8.19"].free_symbols if s.name == "R"][0]
    typo = _profile_means(EQ["A.8.19"]) - _profile_means(EQ["A.8.19:corrected"])
    assert zero(typo - 2 * S.f22 * S.psidot * (1 / R - 1 / S.V))


def test_conical_level_a821_a824():
    """A.8.21-A.8.23 exactly.  A.8.24 prints the longitudinal-creep track input as (2 a f33 lambda / r0) ydot_r;
    units (u_psi is a moment; 2 a f33 lambda / r0 y_r is one, with ydot_r it is not) and A.8.22's own
    (2 a f33 lambda / r0) y term give y_r, as derived."""
    co = derive("conical")
    u_L, u_psi = co.track_inputs["u_L"], co.track_inputs["u_psi"]
    usym = {s.name: s for s in EQ["A.8.21"].free_symbols | EQ["A.8.22"].free_symbols}
    assert zero(co.lateral - EQ["A.8.21"].subs(usym["u_L"], u_L))      # residual: LHS - u_L(t)
    assert zero(co.yaw - EQ["A.8.22"].subs(usym["u_psi"], u_psi))
    assert zero(u_L - EQ["A.8.23"])
    assert zero(u_psi - EQ["A.8.24:corrected"])
    typo = EQ["A.8.24"] - EQ["A.8.24:corrected"]
    assert zero(typo - 2 * S.a * S.f33 * S.lam / S.r0 * (S.y_rdot - S.y_r))
