"""EN 15302 equivalent conicity (solvers/contact/conicity.py) and ``railgen conicity``.

References: the Annex F reference conicities and tolerance bands ``ben_E1..E9`` and the Annex E Delta r functions
``dr_ce_E1..E9`` (Criogenox's public data, tests/data/en15302); closed form of a cone.
"""
import json
import runpy
from pathlib import Path

import numpy as np
import pytest

from railgen.cli import main
from railgen.solvers.contact.conicity import DEFAULT_AMPLITUDES_MM, conicity_report, equivalent_conicity
from railgen.solvers.contact.profile_contact import ProfileError, profile_from_points

_EN = runpy.run_path(str(Path(__file__).with_name("en15302_reference.py")))
REF, GRIDS, CASES, needs_ref = _EN["REF"], _EN["GRIDS"], _EN["CASES"], _EN["needs_ref"]
#: largest amplitude the reference Delta r functions (+-6.8..7.1 mm) hold
REACH = {1: 6.80, 2: 6.80, 3: 6.80, 4: 7.10, 5: 5.46, 6: 5.61, 7: 5.14, 8: 6.02, 9: 6.72}


_ben, _dr = _EN["conicity"], _EN["delta_r"]


def _inside(g, lo, hi):
    return (g >= lo - 1e-9) & (g <= hi + 1e-9)


# --- the method, on the reference Delta r functions --------------------------------------------------------------

@needs_ref
@pytest.mark.parametrize("k", range(1, 10))
def test_annex_b_method_reproduces_the_reference_conicities(k):
    """From the Annex E functions: the Annex F values to 0.001 (E5 0.007) at every amplitude they reach, inside the
    tolerance band; the offset oscillation of E5-E9 is centred where Delta r changes sign."""
    y, dr = _dr(k)
    ben = _ben(k)
    c = equivalent_conicity(y, dr, ben[:, 0], out_of_range="nan")
    assert c.inputs["largest_amplitude_mm"] == pytest.approx(REACH[k], abs=0.01)
    ok = ben[:, 0] <= REACH[k]
    assert np.all(np.isfinite(c.equivalent_conicity[ok])) and np.all(np.isnan(c.equivalent_conicity[~ok]))
    err = np.abs(c.equivalent_conicity[ok] - ben[ok, 1])
    assert err.max() <= (0.0065 if k == 5 else 0.0008)
    assert _inside(c.equivalent_conicity[ok], ben[ok, 3], ben[ok, 2]).all()
    if k >= 5:
        assert abs(c.centre_mm[0]) > 0.3                                # at 1 mm: not on the track centre line
    with pytest.raises(ValueError, match=r"largest oscillation has an amplitude of"):
        equivalent_conicity(y, dr, [7.5])


@needs_ref
def test_the_offset_e9_needs_the_centred_oscillation():
    """E9 at 2 mm: 0.104; an oscillation forced about y = 0 (from +2 mm, as a plain integration from the centre
    line does) gives ~0.119 instead."""
    y, dr = _dr(9)
    c = equivalent_conicity(y, dr, [2.0])
    assert c.equivalent_conicity[0] == pytest.approx(0.104, abs=0.001)
    assert c.y_min_mm[0] < -1.0 and c.centre_mm[0] == pytest.approx(0.5 * (c.y_min_mm[0] + c.y_max_mm[0]))


def test_cone_closed_form():
    """Delta r = 2 lambda y: conicity lambda at every amplitude and Klingel's wavelength 2 pi sqrt(e r0 / lambda)."""
    lam = 0.0625
    y = np.linspace(-10, 10, 201)
    c = equivalent_conicity(y, 2 * lam * y, [1.0, 3.3, 7.5], r0_mm=460, e_mm=750)
    assert np.allclose(c.equivalent_conicity, lam, rtol=1e-9)
    assert np.allclose(c.wavelength_mm, 2 * np.pi * np.sqrt(750 * 460 / lam), rtol=1e-9)
    assert np.allclose(c.centre_mm, 0.0, atol=1e-9)
    # a flat Delta r (cylinder between walls) has an infinite wavelength inside: zero conicity
    flat = np.where(np.abs(y) < 2, 0.0, np.sign(y) * 3.0)
    assert equivalent_conicity(y, flat, [1.0]).equivalent_conicity[0] < 1e-9


def test_cone_profiles_give_their_conicity():
    """Two cones (1:20) on circular rails through the whole chain profile -> Delta r -> conicity: lambda exactly."""
    yw = np.linspace(-60, 60, 241)
    wheel = profile_from_points(yw, 0.05 * yw, "cone")
    u = np.linspace(-25, 25, 501)
    rail = profile_from_points(u, -30 + np.sqrt(900 - u ** 2), "circle")
    rep = conicity_report(wheel, rail, gauge_depth_mm=5.0, amplitudes_mm=[1.0, 4.0, 7.5])
    assert np.allclose(rep.delta_r, 0.1 * rep.y_mm, atol=2e-6)
    assert np.allclose(rep.equivalent_conicity, 0.05, atol=1e-6)


def test_bad_inputs():
    y = np.linspace(-5, 5, 11)
    with pytest.raises(ValueError, match="does not change sign"):
        equivalent_conicity(y, np.ones_like(y), [1.0])
    with pytest.raises(ValueError, match="strictly increasing"):
        equivalent_conicity(y[::-1], y, [1.0])
    with pytest.raises(ValueError, match="equally long"):
        equivalent_conicity(y, y[:-1], [1.0])


# --- from the profiles -----------------------------------------------------------------------------------------------

#: amplitudes outside the narrow Annex F band when Delta r comes from this code's contact search: E3 only, from the
#: 0.004 mm early flange-root jump of wheel H (2.5-2.7 mm) and its flange jump 0.1 mm early (6.7 mm, by 0.0003);
#: all of them are inside the wider band (columns 5-6).  Placing the flange 5 um later (e.g. taping lines 1499.99 mm)
#: brings E3 inside everywhere but puts E2 outside at 3.0 mm (wheel B's jump then passes 3.0 mm): see
#: test_profile_contact.test_flange_root_jumps
OUTSIDE_NARROW = {3: [2.5, 2.6, 2.7, 6.7]}


@needs_ref
@pytest.mark.parametrize("k", range(1, 10))
def test_conicity_from_profiles_against_annex_f(k):
    wl, wr, r0l, r0r = CASES[k]
    ben = _ben(k)
    rep = conicity_report(f"RUIC519{wl}", "SUIC519A", 1435.0, (r0l, r0r), wheel_right=f"RUIC519{wr}")
    assert np.allclose(rep.amplitude_mm, ben[:, 0])
    g = rep.equivalent_conicity
    assert np.all(np.isfinite(g))
    narrow = _inside(g, ben[:, 3], ben[:, 2])
    assert sorted(np.round(ben[~narrow, 0], 1).tolist()) == OUTSIDE_NARROW.get(k, [])
    assert _inside(g, ben[:, 5], ben[:, 4]).all()
    assert np.max(np.abs(g - ben[:, 1])) < (0.071 if k == 3 else 0.04)
    d = rep.to_dict()
    assert {"amplitude_mm", "equivalent_conicity", "delta_r", "y_mm"} <= set(d)
    json.dumps(d)


# --- the command line ------------------------------------------------------------------------------------------------

def test_cli_conicity_json(capsys):
    rc = main(["conicity", "--wheel", "RUIC519A", "--wheel-right", "RUIC519B", "--rail", "SUIC519A",
               "--gauge-mm", "1435", "--rolling-radius-mm", "460", "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert {"amplitude_mm", "equivalent_conicity", "delta_r", "y_mm"} <= set(d)
    assert len(d["amplitude_mm"]) == len(DEFAULT_AMPLITUDES_MM) and len(d["y_mm"]) == len(d["delta_r"])
    # E9 mirrored (A left, B right): the conicity does not depend on the side
    assert d["equivalent_conicity"][10] == pytest.approx(0.102, abs=0.005)


def test_cli_conicity_text_and_errors(capsys, tmp_path):
    assert main(["conicity", "--wheel", "RUIC519B", "--rail", "SUIC519A", "--amplitudes-mm", "3:3:1"]) == 0
    out = capsys.readouterr().out
    assert "Delta r" in out and "equivalent conicity" in out and "3.00" in out
    bad = tmp_path / "one.dat"
    bad.write_text("\n".join(str(i) for i in range(20)))
    for argv, cause in ([["--wheel", str(bad), "--rail", "SUIC519A"], "one column"],
                        [["--wheel", str(tmp_path / "none.dat"), "--rail", "SUIC519A"], "does not exist"],
                        [["--wheel", "RUIC519A", "--rail", "SUIC519A", "--gauge-mm", "1300"], "never touch"],
                        [["--wheel", "RUIC519A", "--rail", "SUIC519A", "--amplitudes-mm", "x"], "START:STOP:STEP"]):
        assert main(["conicity", *argv]) == 2
        err = capsys.readouterr().err
        assert cause in err and "Traceback" not in err and err.count("\n") == 1


def test_profile_errors_are_value_errors():
    assert issubclass(ProfileError, ValueError)
