"""The generated equivalent-linear models against Appendix B, entry by entry of M, C, K, B0, B1.

The printed equations are transcribed independently in ``tests/seed_vehicle_equations.py`` (as printed, and with
the print errors corrected, each correction argued there in CORRECTIONS).  The generated ``eqlin`` must equal the
corrected transcription at random parameter and gain values to 1e-12, and differ from the printed one exactly in the
entries the corrections name.

Which source is followed where the scan disagrees with itself: the equations of B.2/B.3 over the Appendix C listing
where the listing has C(7,9) = +HTS*CSY, C(1,9) and C(5,9) = +HTP*CPY and B2(2,2) with the lambda sign of B.3.20:
each of those would make the (symmetric, Rayleigh-function) suspension damping matrix unsymmetric, while the
corresponding equations (B.2.13 and C(9,7); B.2.1, B.2.9; B.2.4) keep it symmetric and agree with the virtual-work
assembly.  Where the equations disagree with each other (a lost dot on a damper rate, a duplicated line) the
transcription's CORRECTIONS follow the equation that keeps the element's force law (a damper acts on rates).
"""
import runpy
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from railgen.models import load_model

SEED = runpy.run_path(str(Path(__file__).with_name("seed_vehicle_equations.py")))

# thesis state y_k (1-based) -> generated coordinate name
HALF_STATES = ["y_w1", "psi_w1", "y_w2", "psi_w2", "y_w3", "psi_w3", "y_t1", "psi_t1", "phi_t1", "y_c", "phi_c",
               "psi_b1"]
FULL_STATES = HALF_STATES + ["psi_c", "y_w4", "psi_w4", "y_w5", "psi_w5", "y_w6", "psi_w6", "y_t2", "psi_t2",
                             "phi_t2", "psi_b2"]
_GAIN = {"kphi": "k_phi", "kg": "k_g", "lam": "lambda", "kD1": "k_Delta1", "kD2": "k_Delta2",
         "kp": "k_lateral_stroke", "kpsi": "k_yaw_stroke", "Ccp": "c_bolster_yaw_rate"}


def _seed_value(name: str, params: dict, gains: dict, variant: str):
    """The value of a transcription symbol from the generated model's parameter and gain values."""
    half = 0.5 if variant == "half" else 1.0
    if name in ("Mc", "Icx"):
        return params[name] * half          # the description holds the full carbody; B.2 the half
    if name == "Iwx":
        return params["Iwz"]
    if name in ("l4", "l5", "l6"):
        return params[{"l4": "l1", "l5": "l2", "l6": "l3"}[name]]   # truck 2 is the same design
    base, _, index = name.rpartition("_")
    if base in ("ksy", "csy", "ksphi", "csphi", "kspsi"):
        return params[base]                 # per-truck values, the same for both trucks
    if base in _GAIN:
        return gains[f"{_GAIN[base]}_{index}"]
    if base == "delta0":
        return params[name]
    return params[name]


def _seed_matrices(residuals, n, m, values):
    Y, YD, YDD = SEED["y"][:n], SEED["yd"][:n], SEED["ydd"][:n]
    U, UD = SEED["u"][:m], SEED["ud"][:m]
    R = sp.Matrix([sp.expand(r.xreplace(values)) for r in residuals])
    f = lambda M: np.array(M.tolist(), dtype=float)   # noqa: E731
    return [f(R.jacobian(YDD)), f(R.jacobian(YD)), f(R.jacobian(Y)), -f(R.jacobian(U)), -f(R.jacobian(UD))]


def _random_case(model, seed):
    rng = np.random.default_rng(seed)
    p0 = model.parameters()
    params = dict(zip(model.parameter_names, p0 * rng.uniform(0.5, 1.5, p0.size)))
    gains = dict(zip(model.gain_names, rng.uniform(0.1, 10.0, len(model.gain_names))))
    V = float(rng.uniform(300.0, 2000.0))
    return params, gains, V


def _compare(variant, corrected, seed):
    model = load_model(f"sdp40_{variant}_thesis")
    states = HALF_STATES if variant == "half" else FULL_STATES
    n, m = len(states), (3 if variant == "half" else 6)
    params, gains, V = _random_case(model, seed)
    mats = model.eqlin(np.array(list(gains.values())), np.array(list(params.values())), V)
    order = [model.coordinates.index(s) for s in states]
    mine = [np.array(mats[0])[np.ix_(order, order)], np.array(mats[1])[np.ix_(order, order)],
            np.array(mats[2])[np.ix_(order, order)], np.array(mats[3])[order, :], np.array(mats[4])[order, :]]
    residuals = SEED["half_carbody_residuals" if variant == "half" else "full_carbody_residuals"](corrected=corrected)
    syms = set().union(*(r.free_symbols for r in residuals))
    skip = set(SEED["y"]) | set(SEED["yd"]) | set(SEED["ydd"]) | set(SEED["u"]) | set(SEED["ud"])
    values = {s: _seed_value(s.name, params, gains, variant) for s in syms - skip if s.name != "V"}
    values.update({s: V for s in syms if s.name == "V"})
    theirs = _seed_matrices(residuals, n, m, values)
    return mine, theirs


def _mismatches(mine, theirs):
    out = set()
    for k, (a_, b_) in enumerate(zip(mine, theirs)):
        scale = np.maximum(np.abs(a_), np.abs(b_))
        bad = np.abs(a_ - b_) > 1e-12 * np.maximum(scale, 1e-300)
        bad &= np.abs(a_ - b_) > 1e-300
        for i, j in zip(*np.nonzero(bad)):
            out.add(("M", "C", "K", "B0", "B1")[k] + f"[{i + 1},{j + 1}]")
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_half_carbody_eqlin_is_appendix_b2(seed):
    """B.2.1-B.2.19 (corrected): every entry of M, C, K, B0, B1 to 1e-12 relative."""
    mine, theirs = _compare("half", corrected=True, seed=seed)
    assert _mismatches(mine, theirs) == set()


def test_half_carbody_printed_b2_differs_only_where_corrected():
    """The print's B.2.5 damper term h_tp y_9 (no dot) is the only difference: C[3,9] and K[3,9]."""
    mine, theirs = _compare("half", corrected=False, seed=5)
    assert _mismatches(mine, theirs) == {"C[3,9]", "K[3,9]"}


@pytest.mark.parametrize("seed", [0, 1])
def test_full_carbody_eqlin_is_appendix_b3(seed):
    """B.3.1-B.3.37 (corrected; wheelset 3, truck-1 yaw and truck-1 roll input reconstructed by the pattern B.3
    states, see RECONSTRUCTED in the transcription): every entry to 1e-12 relative."""
    mine, theirs = _compare("full", corrected=True, seed=seed)
    assert _mismatches(mine, theirs) == set()


def test_full_carbody_printed_b3_differs_only_where_corrected():
    """The printed B.3 differs in the entries of its listed print errors (dots lost on damper rates in B.2.5/B.3.5,
    B.3.13, B.3.31, B.3.37 and B.3.18/B.3.20's u4 rate and sign) and nowhere else."""
    mine, theirs = _compare("full", corrected=False, seed=6)
    diff = _mismatches(mine, theirs)
    expected = {"C[3,9]", "K[3,9]",                     # B.3.5 = B.2.5: h_tp y9 for h_tp yd9
                "C[7,13]", "K[7,13]",                   # B.3.13: C_sy1 l y13 for l yd13
                "C[22,13]", "K[22,13]",                 # B.3.31: C_sy2 (... L y13) without the dot
                "M[22,18]", "C[22,18]",                 # B.3.31: double dot on y18 in the C_pphi6 damper
                "C[11,10]", "C[11,11]", "C[11,13]", "C[11,20]", "C[11,22]",   # B.3.37: the C_sy2 line twice ...
                "K[11,13]",                             # ... with l y13 for l yd13
                "B0[14,4]", "B1[14,4]", "B0[15,4]", "B1[15,4]"}   # B.3.18, B.3.20: u4 rate and the lambda sign
    assert diff == expected


def test_delays_are_the_axle_spacings():
    """B.2.6, B.2.10: (l1 - l2)/V, (l1 + l3)/V.  Full carbody: the truck centres are 2L apart (L is the HALF
    distance, B.4 and B.3.13's L y13), so axles 4-6 run (2L + l1 - l_i)/V behind axle 1; the print's (L + l1 - l_i)/V
    would put the trailing truck L behind the leading one."""
    for variant, table in (("half", SEED["DELAYS_HALF"]), ("full", SEED["DELAYS_FULL"])):
        model = load_model(f"sdp40_{variant}_thesis")
        params, _, V = _random_case(model, 3)
        tau = np.array(model.delays(np.array(list(params.values())), V)).ravel()
        for i in range(1, len(tau) + 1):
            expr = table.get(f"{i}:corrected", table[i])
            sub = {s: (V if s.name == "V" else _seed_value(s.name, params, {}, variant)) for s in expr.free_symbols}
            assert tau[i - 1] == pytest.approx(float(expr.xreplace(sub)), rel=1e-12, abs=1e-15)
