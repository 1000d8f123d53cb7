"""`railgen verify`: the SL solver on oscillators with known answers."""
import json

import numpy as np
import pytest
from scipy import integrate, special

from railgen.cli import main

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("verify_cases")

NAMES = ["duffing_gaussian_lambda_0.1", "duffing_gaussian_lambda_1", "duffing_gaussian_lambda_10",
         "duffing_exact_pdf_lambda_0.1", "duffing_exact_pdf_lambda_1", "duffing_exact_pdf_lambda_10",
         "clearance_gaussian_k10_d1", "clearance_exact_pdf_k10_d1"]


def _exact_ratio(G):
    """sigma^2 / sigma0^2 of x'' + c x' + G'(x) = w under Caughey's density exp(-G/sigma0^2) (sigma0 = 1)."""
    w = lambda x: np.exp(-G(x))   # noqa: E731
    m0 = integrate.quad(w, 0, 40, points=[1.0], limit=500, epsrel=1e-13)[0]
    m2 = integrate.quad(lambda x: x * x * w(x), 0, 40, points=[1.0], limit=500, epsrel=1e-13)[0]
    return m2 / m0


@pytest.fixture(scope="module")
def rows():
    import io
    import contextlib
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["verify", "--json"])
    assert code == 0
    return {r["name"]: r for r in json.loads(buf.getvalue())}


def test_verify_has_the_cases_and_they_pass(rows):
    assert list(rows) == NAMES
    assert all(r["passed"] and r["computed"] is not None for r in rows.values())
    assert all(set(r) >= {"name", "computed", "reference", "tolerance", "passed"} for r in rows.values())


@pytest.mark.parametrize("lam", [0.1, 1, 10])
def test_duffing_exact_pdf_reproduces_the_exact_variance(rows, lam):
    exact = _exact_ratio(lambda x: x**2 / 2 + lam * x**4 / 4)
    assert rows[f"duffing_exact_pdf_lambda_{lam:g}"]["computed"] == pytest.approx(exact, rel=1e-5)


@pytest.mark.parametrize("lam", [0.1, 1, 10])
def test_duffing_gaussian_is_the_gaussian_closed_form(rows, lam):
    # r (1 + 3 lambda r) = 1: the Gaussian gain of eps x^3 is 3 eps sigma^2
    assert rows[f"duffing_gaussian_lambda_{lam:g}"]["computed"] == pytest.approx(
        (-1 + np.sqrt(1 + 12 * lam)) / (6 * lam), rel=1e-5)


def test_clearance_spring(rows):
    exact = _exact_ratio(lambda x: x**2 / 2 + np.where(np.abs(x) > 1, 10 * (np.abs(x) - 1) ** 2 / 2, 0.0))
    assert rows["clearance_exact_pdf_k10_d1"]["computed"] == pytest.approx(exact, rel=1e-5)
    r = rows["clearance_gaussian_k10_d1"]["computed"]
    assert r * (1 + 10 * (1 - special.erf(1 / np.sqrt(2 * r)))) == pytest.approx(1.0, rel=1e-5)


def test_bench_reports_every_key_with_its_baseline(capsys):
    assert main(["bench", "--json", "--quick"]) == 0
    out = json.loads(capsys.readouterr().out)
    from railgen.bench import BENCH_KEYS
    assert "critical_speed_continuation_s" in BENCH_KEYS
    for key in BENCH_KEYS:
        assert out[key] > 0 and out[f"baseline_{key}"] > 0
    # the simulation's baseline is the same work: the same step, called from Python, the same traces
    assert out["simulate_same_result"] is True and out["simulated_s"] == 10.0
