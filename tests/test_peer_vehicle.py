"""A peer code's vehicle, number for number: DYTSI's Cooperrider car (railgen/data/cooperrider.toml) on DYTSI's own
contact table, against the eigenvalues of DYTSI's own equations (tests/data/dytsi, computed with DYTSI's
computeFun/computeJac: the reference is another code's, with conventions of its own), and entries of the linearized
model against closed forms written from DYTSI's equations (its sources, not railgen's derivation).

The closed forms, per wheelset at the centred state (SI): the lateral creep force's yaw stiffness
K_y,psi = 2 gamma f22 cos^2(delta0), with f22 = G a b C22 the lateral Kalker coefficient of the centred contact and
gamma = 1 - 2u/3 + u^2/9 the slope of the Shen-Hedrick-Elkins cubic at the static spin creep force's
u = f23 sin(delta0) / (r0 mu N) (f23 = G (ab)^(3/2) C23, N the static normal load L_A / (2 cos delta0)); the roll
stiffnesses of the carbody and of a bogie, their suspension's and the gravitational (pendulum) terms of the
preloaded vertical springs (the carbody's weight acting at v4 below its c.g. on the secondary springs; a bogie
carrying that load at v1 + v2 above its c.g. and hanging from its primary springs at v1 above it).
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from railgen.models import load_model
from railgen.solvers.contact.contact_tables import read_rsgeo
from railgen.solvers.stability.linear_stability import linear_stability
from railgen.studies.specs import geometry_from_spec

#: its module-scoped fixtures are made once: every test of the module runs on one xdist worker
pytestmark = pytest.mark.xdist_group("peer_vehicle")

DATA = Path(__file__).with_name("data") / "dytsi"
MPH_PER_MS = 1 / 0.44704
IN = 0.0254                      # m per in
N_PER_LBF = 4.4482216152605
BAND = (2.0, 20.0)


def _reference():
    lines = [ln for ln in (DATA / "dytsi_linear_eigenvalues.csv").read_text().splitlines() if not ln.startswith("#")]
    rows = list(csv.reader(lines))[1:]
    return {float(r[0]): complex(float(r[1]), float(r[2])) for r in rows}


@pytest.fixture(scope="module")
def car():
    model = load_model("cooperrider_full_general_saturated")
    from railgen.derivation.description import builtin_description
    table, _ = geometry_from_spec(model, builtin_description("cooperrider").geometry)
    return model, table


def test_the_vehicle_reads_its_own_table_as_dytsi_does(car):
    model, table = car
    assert table.interpolation == "cubic" and table.notes["roll"] == "none"
    assert table.notes["rows"] == 3401                   # every row whose mirror the table covers (3402 less one)
    # the right wheel is the left one at -y: its contact angle at +2 mm is the left one's at -2 mm
    y = 2e-3 / IN
    dl, dr = table.values([y, -y], ["delta_L", "delta_R"])
    assert dl[1] == pytest.approx(dr[0], rel=1e-12) and dl[0] == pytest.approx(dr[1], rel=1e-12)
    assert model.geometry_columns[:5] == ["r_L", "r_R", "delta_L", "delta_R", "phi"]
    assert {"aw_L", "aw_R", "a_L", "C23_R"} <= set(model.geometry_columns)


def test_rightmost_lateral_mode_within_one_percent_of_dytsi(car):
    model, table = car
    ref = _reference()
    speeds = sorted(ref)
    res = linear_stability(model, table, np.array(speeds) * MPH_PER_MS, frequency_band_hz=BAND)
    got = {v: complex(r["real"], r["imag"]) for v, r in zip(speeds, res.rightmost)}
    for v in (20.0, 60.0, 100.0):                       # the acceptance: real and imaginary parts within 1 %
        assert got[v].real == pytest.approx(ref[v].real, rel=0.01), v
        assert got[v].imag == pytest.approx(ref[v].imag, rel=0.01), v
    # and the whole curve, 20-160 m/s, to a fraction of a percent of the eigenvalue
    err = max(abs(got[v] - ref[v]) / abs(ref[v]) for v in speeds)
    assert err < 0.005, err


def test_linear_critical_speed_and_hunting_frequency(car):
    model, table = car
    res = linear_stability(model, table, np.arange(95.0, 125.1, 5.0) * MPH_PER_MS, frequency_band_hz=BAND)
    c = res.critical
    assert c["kind"] == "crossing"
    v = c["speed_mph"] / MPH_PER_MS
    assert v == pytest.approx(109.006, rel=0.005)       # DYTSI: 108.9-109.0 m/s
    assert c["frequency_hz"] == pytest.approx(4.694, rel=0.01)
    # the mode that crosses is the trailing bogie's kinematic (hunting) mode, named so
    assert c["mode"].startswith("kinematic_truck")
    k = int(np.searchsorted(res.speeds_mph, c["speed_mph"]))
    assert res.status[k - 1] == "stable" and res.status[k] == "unstable"


def test_heavily_damped_wheelset_modes_are_not_the_kinematic_ones(car):
    model, table = car
    res = linear_stability(model, table, np.arange(20.0, 131.0, 10.0) * MPH_PER_MS)
    for name, m in res.modes.items():
        if name.startswith("kinematic"):
            assert max(m["real"]) > -20.0, (name, max(m["real"]))
    heavy = [name for name, m in res.modes.items() if max(m["real"]) < -200.0]
    assert heavy and not any(name.startswith("kinematic") for name in heavy)


def _jacobian_si(model, table, speed_ms):
    """The Jacobian of the rhs at the centred state in SI (lateral displacements in m)."""
    b = model.on_geometry(table)
    n = len(model.states)
    A = np.asarray(b.rhs_jacobian()(np.zeros(n), np.zeros(len(model.manifest["inputs"])), model.parameters(),
                                    speed_ms / IN)[0])
    scale = np.array([IN if r.dof == "lateral" else 1.0 for r in model.state_roles])
    return scale[:, None] * A / scale[None, :]


def _p(model, name):
    return float(model.parameters()[model.parameter_names.index(name)])


def test_lateral_creep_stiffness_is_the_saturated_law_at_rest(car):
    """K_y,psi of a wheelset: the lateral creep force's slope at the static spin creep force (module docstring)."""
    model, table = car
    J = _jacobian_si(model, table, 60.0)
    row = model.state_index("wheelset", "lateral", 1, rate=True)
    col = model.state_index("wheelset", "yaw", 1)
    mass = _p(model, "Mw") * N_PER_LBF / IN                          # kg
    K = J[row, col] * mass                                            # N/rad
    a, b, C22, C23, delta = table.values([0.0], ["a_L", "b_L", "C22_L", "C23_L", "delta_L"])[0]
    a, b = a * IN, b * IN
    G = _p(model, "G") * N_PER_LBF / IN ** 2
    r0 = _p(model, "r0") * IN
    mu = _p(model, "mu")
    N = _p(model, "LA") * N_PER_LBF / (2 * np.cos(delta))
    f22, f23 = G * a * b * C22, G * (a * b) ** 1.5 * C23
    u = f23 * np.sin(delta) / r0 / (mu * N)
    gamma = 1 - 2 * u / 3 + u ** 2 / 9
    assert 0.1 < u < 0.2                                              # the saturation acts at rest: gamma ~ 0.89
    assert K == pytest.approx(2 * gamma * f22 * np.cos(delta) ** 2, rel=1e-9)


def test_roll_stiffness_of_carbody_and_bogie_with_the_gravitational_terms(car):
    model, table = car
    J = _jacobian_si(model, table, 60.0)
    P = {k: _p(model, k) for k in ("k1", "k3", "k4", "k5", "h1", "h2", "s1", "s2", "s3", "v1", "v2", "v4", "Mc", "Mt",
                                   "Icx", "Itx", "g")}
    k = {n: P[n] * N_PER_LBF / IN for n in ("k1", "k3", "k4", "k5")}                    # N/m
    L = {n: P[n] * IN for n in ("h1", "h2", "s1", "s2", "s3", "v1", "v2", "v4")}       # m
    mc, mt = P["Mc"] * N_PER_LBF / IN, P["Mt"] * N_PER_LBF / IN                        # kg
    Icx, Itx = P["Icx"] * N_PER_LBF * IN, P["Itx"] * N_PER_LBF * IN                    # kg m^2
    g = P["g"] * IN
    # the carbody: two bogies' lateral springs (2 k4 each, at h2 - s2 below its c.g.) and roll springs (2 k5 s3^2
    # each), and its weight on springs v4 below its c.g.
    Kc = -2 * (2 * k["k4"] * (L["h2"] - L["s2"]) ** 2 + 2 * k["k5"] * L["s3"] ** 2) + mc * g * L["v4"]
    rc = model.state_index("carbody", "roll", 0, rate=True)
    assert J[rc, model.state_index("carbody", "roll", 0)] * Icx == pytest.approx(Kc, rel=1e-9)
    # a bogie: the secondary lateral springs at s2 above its c.g., its two wheelsets' lateral springs (2 k1 each) at
    # h1 below it, the roll springs to the carbody and to each wheelset (2 k3 s1^2), and the loads: half the
    # carbody's weight at v1 + v2 above its c.g., the primary springs carrying that and its own at v1 above it
    Kt = (-2 * k["k4"] * L["s2"] ** 2 - 2 * 2 * k["k1"] * L["h1"] ** 2 - 2 * k["k5"] * L["s3"] ** 2
          - 2 * 2 * k["k3"] * L["s1"] ** 2 + mc * g / 2 * (L["v1"] + L["v2"]) - (mc / 2 + mt) * g * L["v1"])
    rt = model.state_index("truck", "roll", 1, rate=True)
    assert J[rt, model.state_index("truck", "roll", 1)] * Itx == pytest.approx(Kt, rel=1e-9)
    # the two gravitational terms as DYTSI's preloads give them: 134 814 N m/rad (carbody), 46 739 (bogie)
    assert mc * g * L["v4"] == pytest.approx(134814, rel=1e-4)
    assert mc * g / 2 * (L["v1"] + L["v2"]) - (mc / 2 + mt) * g * L["v1"] == pytest.approx(46739, rel=1e-4)


def test_half_carbody_variant_runs(car):
    model = load_model("cooperrider_half_general_saturated")
    _, table = car
    res = linear_stability(model, table, np.array([60.0, 100.0]) * MPH_PER_MS, frequency_band_hz=BAND)
    assert res.status == ["stable", "stable"] and model.n_trucks == 1 and model.n_axles == 2


def test_rsgeo_reader_errors_and_kinematic_roll(tmp_path):
    from railgen.geometry import GeometryTableError
    src = Path(__file__).resolve().parents[1] / "railgen" / "data" / "dytsi" / "RSGEO_1o40.dat"
    lines = src.read_text().splitlines()
    t = read_rsgeo(src, roll="kinematic")
    # the rigid wheelset's roll from the table's radius and rail contact height (module docstring of the reader)
    y = 3e-3
    d = np.array([[float(v) for v in ln.split()] for ln in lines[2:] if ln.strip()])
    from scipy.interpolate import CubicSpline
    s = {c: CubicSpline(d[:, 0], d[:, c], bc_type="natural") for c in (5, 6, 10)}
    phi = (s[6](y) - s[6](-y) + s[10](y) - s[10](-y)) / (s[5](y) + s[5](-y))
    assert t.values([y / IN], ["phi"])[0, 0] == pytest.approx(phi, rel=1e-6)
    assert phi > 0                                      # the wheelset to the left: its left wheel up
    bad = tmp_path / "swapped.dat"
    rows = lines[2:]
    bad.write_text("\n".join(lines[:2] + [rows[1], rows[0]] + rows[2:]) + "\n")
    with pytest.raises(GeometryTableError, match="not strictly increasing"):
        read_rsgeo(bad)
    short = tmp_path / "short.dat"
    short.write_text("\n".join(lines[:2] + [" ".join(rows[0].split()[:12])]) + "\n")
    with pytest.raises(GeometryTableError, match="12 columns, expected 13"):
        read_rsgeo(short)
    with pytest.raises(GeometryTableError, match="no such RSGEO file"):
        read_rsgeo(tmp_path / "none.dat")
    with pytest.raises(GeometryTableError, match="roll"):
        read_rsgeo(src, roll="tilted")
