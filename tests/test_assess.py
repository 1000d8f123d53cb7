"""``railgen assess`` / :func:`railgen.assess_standards`: the standards' verdicts on one case (issue 14)."""
import json

import pytest

from railgen.cli import main


def test_assess_json_carries_both_routes_and_their_units(capsys):
    """The SDP40 half carbody at 40 km/h on ERRI low: the SL route's simplified criterion and comfort indices, one
    short simulation's normal and simplified criteria; every record names its unit; all pass, well inside."""
    assert main(["assess", "--speed", "40km/h", "--track", "erri:low", "--seeds", "3", "--duration", "20",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["inputs"]["speed_mph"] == pytest.approx(40 / 1.609344, abs=1e-8)
    assert out["en14363_stable"] == {"sl": True, "simulation": True}
    sl = out["sl"]["running_stability"]
    assert set(sl) == {"wheelset 1", "wheelset 2", "wheelset 3", "truck 1"}
    assert sl["truck 1"]["status"] == "stable" and sl["truck 1"]["rms"] < 0.2 * sl["truck 1"]["limit"]
    assert sl["truck 1"]["unit"] == "m/s^2" and sl["wheelset 2"]["unit"] == "N"
    assert sl["wheelset 2"]["status"] == "stable" and sl["wheelset 2"]["rms"] < 0.2 * sl["wheelset 2"]["limit"]
    run = out["simulation"]["running_stability"][0]
    assert set(run) == {"wheelset 1", "wheelset 2", "wheelset 3", "truck 1"}
    assert run["wheelset 2"]["unit"] == "N" and run["truck 1"]["unit"] == "m/s^2"
    assert "normal method" in run["wheelset 2"]["criterion"]
    c = out["sl"]["comfort"]["points"]["carbody"]
    assert 0 < c["n_mv"] < 1 and 0 < c["wz"] < 3


def test_an_unstable_sl_is_reported_not_assessed(capsys):
    """Above the SL critical speed (80 mph on FRA class 6) the SL has no stationary response: the command says so,
    and without seeds nothing else is judged."""
    assert main(["assess", "--speed-mph", "80"]) == 0
    text = capsys.readouterr().out
    assert "SL: unstable: no stationary response to assess" in text
