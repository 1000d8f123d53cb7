"""The coach (``railgen/data/coach.toml``) at the ``conical`` level against an independent linear model.

Issue 11: the linear critical speed of the generated coach model -- the eigenvalues of the AD Jacobian of its
nonlinear rhs at rest -- matches an independent calculation of the same linear model to 0.5 %.  The independent
model is ``tests/coach_reference.py``: the seed's conical wheelset equations A.8.21-A.8.22 and the suspension
elements written by hand from the TOML's parameters (SI, via pint).  Beyond the acceptance line the tests compare
the state matrices term by term and the eigenvalues at one speed, so a difference would be located, not just seen.
"""
import runpy
from pathlib import Path

import numpy as np
import pint
import pytest
from scipy.optimize import linear_sum_assignment

from railgen.derivation.description import builtin_description
from railgen.derivation.generate import generate
from railgen.models import load_model
from railgen.solvers.simulation.simulate import linear_geometry_table

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("coach")

R = runpy.run_path(str(Path(__file__).with_name("coach_reference.py")))
IN_PER_M = 1 / 0.0254
UREG = pint.UnitRegistry()
SPEED_MPS = 40.0


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    out = tmp_path_factory.mktemp("coach_conical")
    generate(builtin_description("coach"), ("half", "full"), "conical", out)
    return {v: load_model(f"coach_{v}_conical", folder=out) for v in ("half", "full")}


def railgen_A(model):
    """V [m/s] -> the Jacobian d xdot/dx of the generated nonlinear rhs at rest (x = 0, u = 0), railgen units."""
    p = model.parameters()
    P = dict(zip(model.parameter_names, p))
    geometry = linear_geometry_table(model, P["lambda"], P["Delta"], P["a1"])   # conical: Delta = 0, a1 = lambda
    jac = model.rhs_jacobian()
    x0, u0 = np.zeros(len(model.states)), np.zeros(len(model.manifest["inputs"]))
    return lambda V: np.array(jac(x0, u0, p, V * IN_PER_M, geometry)[0])


def _unit_scale(states):
    """railgen state = T * SI state: lengths (lateral displacements, damper strokes) in inches, angles in rad."""
    return np.array([1.0 if n.startswith(("psi", "phi")) else IN_PER_M for n in states])


def _matched_relative_error(a, b):
    """max |a_i - b_j| / |b_j| over the best one-to-one matching of two eigenvalue sets."""
    a, b = np.asarray(a), np.asarray(b)
    cost = np.abs(a[:, None] - b[None, :])
    r, c = linear_sum_assignment(cost)
    return float(np.max(cost[r, c] / np.abs(b[c])))


def test_reference_implements_the_toml_elements():
    """The hand model implements exactly the elements the description has (a new or changed element must be added
    to the reference by hand, not silently missed)."""
    raw = R["coach_raw"]()
    assert R["toml_elements"](raw) == R["ELEMENTS"]
    assert raw["truck"]["axles"] == ["l1", "-l1"] and raw["truck"]["centres"] == ["L", "-L"]


def test_parameters_match_the_toml(models):
    """railgen's parameter vector (lb, in, s) is the TOML's values, converted here independently by pint."""
    raw = R["coach_raw"]()["parameters"]
    m = models["half"]
    got = dict(zip(m.parameter_names, m.parameters()))
    for name, text in raw.items():
        if isinstance(text, list):
            for i in (1, 2):
                assert got[f"{name}_{i}"] == pytest.approx(text[i - 1], rel=1e-12), name
            continue
        q = UREG.Quantity(text).to_base_units() if isinstance(text, str) else UREG.Quantity(float(text))
        assert got[name] == pytest.approx(q.to(_railgen_unit(q.dimensionality)).magnitude, rel=1e-9), name


def _railgen_unit(dims):
    """The lb-in-s unit of an SI dimensionality kg^m m^l s^t: (lbf s^2/in)^m in^l s^t (mass in lbf s^2/in)."""
    m, length, t = (dims.get(k, 0) for k in ("[mass]", "[length]", "[time]"))
    return (UREG.lbf * UREG.s ** 2 / UREG.inch) ** m * UREG.inch ** length * UREG.s ** t


@pytest.mark.parametrize("variant", ["half", "full"])
def test_state_matrix_term_by_term(models, variant):
    """A(V) of railgen (units converted) equals the hand-built A(V) entry by entry at 40 m/s; a failing entry is
    reported by its row and column state."""
    m = models[variant]
    ref = R["coach_conical"](variant)
    assert m.states == ref.states
    T = _unit_scale(m.states)
    A_rg = railgen_A(m)(SPEED_MPS)
    A_si = A_rg * T[None, :] / T[:, None]                 # T^-1 A T
    A_ref = ref.A(SPEED_MPS)
    scale = np.max(np.abs(A_ref), axis=1, keepdims=True)   # row scale (accelerations of one coordinate)
    bad = np.argwhere(np.abs(A_si - A_ref) > 1e-9 * np.abs(A_ref) + 1e-12 * scale)
    msgs = [f"d({m.states[i]})/dt / {m.states[j]}: railgen {A_si[i, j]:.12g}, reference {A_ref[i, j]:.12g}"
            for i, j in bad]
    assert not msgs, "\n".join(msgs)


@pytest.mark.parametrize("variant", ["half", "full"])
def test_eigenvalues_at_40_mps(models, variant):
    m = models[variant]
    ref = R["coach_conical"](variant)
    e_rg = np.linalg.eigvals(railgen_A(m)(SPEED_MPS))
    e_ref = np.linalg.eigvals(ref.A(SPEED_MPS))
    assert np.all(np.isfinite(e_rg)) and len(e_rg) == len(e_ref)
    assert _matched_relative_error(e_rg, e_ref) < 1e-6


@pytest.mark.parametrize("override", [{"Iwy": 0.0}, {"delta0": (0.0, 0.0)}, {"kpz": 0.0}, {"cpz": 0.0},
                                      {"f22": 0.0}, {"kyd": 1.1e7}, {"htd": 0.0}])
def test_eigenvalue_check_sees_small_terms(models, override):
    """The 1e-6 eigenvalue check is sharp enough to see the smallest terms: dropping the gyroscopic term, the
    L_A a delta0 psi term, the primary vertical coupling (geometric wheelset roll), the spin creep, or changing the
    yaw damper's series stiffness by 10 % or the damper height moves some eigenvalue by more than 1e-6."""
    p = R["coach_parameters_si"]()
    p.update(override)
    e_rg = np.linalg.eigvals(railgen_A(models["half"])(SPEED_MPS))
    e_ref = np.linalg.eigvals(R["coach_conical"]("half", p).A(SPEED_MPS))
    assert _matched_relative_error(e_rg, e_ref) > 1e-6


@pytest.mark.parametrize("variant", ["half", "full"])
def test_linear_critical_speed(models, variant):
    """Issue 11: the linear critical speed of the generated model matches the independent one to 0.5 %."""
    ref = R["coach_conical"](variant)
    v_ref = R["critical_speed"](ref.A)
    v_rg = R["critical_speed"](railgen_A(models[variant]))
    assert v_ref is not None and v_rg is not None
    # each is where its own A(V)'s rightmost eigenvalue crosses zero (not merely a speed inside the 1..150 m/s
    # scan): negative on the whole scan below it, negative just below it, positive just above (0.02 %: twice the
    # tolerance 1e-4 of critical_speed's Brent step)
    for v_cr, A_of_V in ((v_ref, ref.A), (v_rg, railgen_A(models[variant]))):
        below = np.arange(1.0, v_cr, 0.5)
        worst = max((R["rightmost"](A_of_V(v)) for v in below), default=-np.inf)
        assert worst < 0, f"{v_cr} m/s: unstable below it (rightmost real part {worst:.3g} on the scan)"
        just_below, just_above = (R["rightmost"](A_of_V(v_cr * (1 + d))) for d in (-2e-4, 2e-4))
        assert just_below < 0 < just_above, \
            f"{v_cr} m/s: rightmost real part {just_below:.3g} just below, {just_above:.3g} just above"
    assert abs(v_rg - v_ref) / v_ref < 0.005, (v_rg, v_ref)


def test_reference_wheelset_rows_are_a821_a822():
    """The reference's wheelset rows (suspension rates set to zero) are the coefficients of the seed's printed
    A.8.21, A.8.22 (``tests/seed_equations.py``), evaluated with the coach's parameters: the hand-typed wheelset
    terms of the reference are checked against the transcription of the print."""
    import sympy as sp
    seed = runpy.run_path(str(Path(__file__).with_name("seed_equations.py")))
    S, EQ = seed["S"], seed["EQUATIONS"]
    p = R["coach_parameters_si"]()
    p.update({k: 0.0 for k in ("kpx", "kpy", "kpz", "cpy", "cpz", "ksx", "ksy", "ksz", "csy", "csz", "kyd")})
    V = SPEED_MPS
    num = {S.M: p["Mw"], S.I_wx: p["Iwz"], S.I_wy: p["Iwy"], S.L_A: p["LA"], S.a: p["a"], S.r0: p["r0"],
           S.f11: p["f11"], S.f12: p["f12"], S.f22: p["f22"], S.f33: p["f33"], S.lam: p["lambda"], S.a1: p["a1"],
           S.delta0: p["delta0"][0], S.V: V}
    ref = R["coach_conical"]("half", p)
    K, C, M = ref.K(V), ref.C(V), ref.M
    ix = {c: k for k, c in enumerate(ref.coordinates)}
    for key, row in (("A.8.21", "y_w1"), ("A.8.22", "psi_w1")):
        res = EQ[key]
        for sym, mat, col in ((S.y, K, "y_w1"), (S.psi, K, "psi_w1"), (S.ydot, C, "y_w1"), (S.psidot, C, "psi_w1"),
                              (S.yddot, M, "y_w1"), (S.psiddot, M, "psi_w1")):
            coef = float(sp.diff(res, sym).subs(num))
            assert mat[ix[row], ix[col]] == pytest.approx(coef, rel=1e-12, abs=1e-12), (key, sym)
