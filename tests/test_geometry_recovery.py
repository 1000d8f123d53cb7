"""Recovery of the Appendix D wheel/rail geometries from their describing-function tables (an inverse problem)."""
import numpy as np
import pytest

from railgen.models import load_model
from railgen.solvers.sl import geometry_recovery as gr
from railgen.solvers.sl.geometry_gains import describing_table, geometry_function_values
from railgen.solvers.simulation.simulate import linear_geometry_table
from railgen.studies.specs import geometry_from_spec
from railgen.solvers.sl.wheel_rail_gains import GAIN_COLUMNS, geometry_gains

MODEL = load_model("sdp40_half_thesis")
P = dict(zip(MODEL.parameter_names, MODEL.parameters()))
A, R0 = P["a"], P["r0"]
X = MODEL.geometry_grid()
CLEARANCE = 0.18756                     # the axle clearance: the trapezoid's fixed parameter (Section 5.3)
SIGMAS = np.round(np.arange(0.01, 0.4001, 0.01), 2)


def _ramp(v):
    return np.where(v > 0.3, (v - 0.3) ** 2, 0.0)


def _known_geometry():
    """A linear profile (A.8.17) with a flange beyond 0.3 in: radius difference and roll odd, (r_L + r_R)/2 = r0,
    the flange's contact angle on the left wheel only (delta_R(y) = delta_L(-y))."""
    g = linear_geometry_table(MODEL, 0.05, 1.0, 0.04)
    g[:, 0] += 0.8 * (_ramp(X) - _ramp(-X))
    g[:, 1] = 2 * R0 - g[:, 0]
    g[:, 2] += 1.5 * _ramp(X)
    g[:, 3] = g[::-1, 2]
    g[:, 4] = 0.9 * (g[:, 0] - g[:, 1]) / (2 * A)
    return g


def _tables_of(geometry, digits=5):
    """Both densities' gain tables of a geometry, rounded to ``digits`` significant digits as Appendix D prints."""
    out = {}
    for pdf in gr.PDFS:
        t = describing_table(MODEL, geometry, pdf, sigmas=SIGMAS, clearance=CLEARANCE)
        gains = np.array([[float(f"%.{digits - 1}e" % v) for v in row] for row in t.gains])
        out[pdf] = (SIGMAS, gains, np.ones_like(gains, dtype=bool))
    return out


# --- the pieces -------------------------------------------------------------------------------------------------
def test_kernels_are_the_forward_map_of_describing_table():
    g = _known_geometry()
    v = geometry_function_values(MODEL, g)
    pos = X > 0
    F = {"lambda": v["half_radius_difference"], "k_phi": A * v["phi"], "k_g": A * v["Delta_L"],
         "k_delta1": A * v["Delta_1"], "k_delta2": A * v["Delta_2"]}
    for pdf in gr.PDFS:
        K = gr.gain_kernels(MODEL, pdf, SIGMAS, CLEARANCE)
        t = describing_table(MODEL, g, pdf, sigmas=SIGMAS, clearance=CLEARANCE)
        for k, c in enumerate(GAIN_COLUMNS):
            assert np.allclose(K @ F[c][pos], t.gains[:, k], rtol=1e-12, atol=1e-13)


def test_contact_functions_are_the_generated_definitions_and_derivatives():
    g = _known_geometry()
    v = geometry_function_values(MODEL, g)
    f, left, right = gr.contact_functions(*g.T, A, derivatives=True)
    for name, mine in zip(("Delta_L", "Delta_1", "Delta_2"), f):
        assert np.allclose(mine, v[name], rtol=1e-12, atol=1e-14)
    h = 1e-6
    for k in range(3):
        up, dn = gr.contact_functions(g[:, 0], g[:, 1], g[:, 2] + h, g[:, 3], g[:, 4], A), \
            gr.contact_functions(g[:, 0], g[:, 1], g[:, 2] - h, g[:, 3], g[:, 4], A)
        assert np.allclose((up[k] - dn[k]) / (2 * h), left[k], rtol=1e-6, atol=1e-8)
        up, dn = gr.contact_functions(g[:, 0], g[:, 1], g[:, 2], g[:, 3] + h, g[:, 4], A), \
            gr.contact_functions(g[:, 0], g[:, 1], g[:, 2], g[:, 3] - h, g[:, 4], A)
        assert np.allclose((up[k] - dn[k]) / (2 * h), right[k], rtol=1e-6, atol=1e-8)


#: the repaired cells, as the note column of appendix_d_gain_tables.csv names them
REPAIRED = {
    "heumann": {("gaussian", 0.14): ("k_delta2",), ("gaussian", 0.40): ("k_phi",),
                ("trapezoidal", 0.14): ("k_phi",), ("trapezoidal", 0.23): ("k_delta2",),
                ("trapezoidal", 0.26): ("k_delta2",), ("trapezoidal", 0.27): ("k_g",),
                ("trapezoidal", 0.33): ("k_phi",)},
    "new_aar": {("gaussian", 0.05): ("k_delta1",), ("gaussian", 0.08): ("k_delta1",),
                ("gaussian", 0.09): ("k_g", "k_delta1"), ("gaussian", 0.13): ("k_phi", "k_delta1"),
                ("gaussian", 0.16): ("k_delta1",), ("gaussian", 0.17): ("lambda",),
                ("gaussian", 0.27): ("k_delta1",), ("trapezoidal", 0.17): ("lambda",),
                ("trapezoidal", 0.20): ("lambda",)},
}


@pytest.mark.parametrize("profile", ["heumann", "new_aar"])
def test_repaired_cells_are_read_from_the_note_column(profile):
    assert gr.excluded_cells(profile) == REPAIRED[profile]


def test_centred_contact_angle_agrees_between_the_densities():
    """k_Delta2 / k_Delta1 -> Delta_N(0) (A.8.9): both tables give the same centred contact angle."""
    for profile, expected in (("heumann", 0.0306), ("new_aar", 0.0549)):
        data = gr.appendix_d_data(profile)
        one = [gr.centred_contact_angle({p: data[p]}, A, R0) for p in gr.PDFS]
        assert one[0] == pytest.approx(one[1], abs=2e-4)
        assert gr.centred_contact_angle(data, A, R0) == pytest.approx(expected, abs=2e-4)


# --- (1) the recovery on a known geometry ---------------------------------------------------------------------------
def test_recovery_of_a_known_geometry_from_its_rounded_tables():
    """Tables of a known flanged geometry, rounded to 5 digits like Appendix D, give the geometry back."""
    g = _known_geometry()
    rec = gr.recover_geometry(MODEL, "synthetic", data=_tables_of(g))
    assert rec.table.shape == g.shape
    near = np.abs(X) <= 0.8 + 1e-9                 # beyond, only the widest densities' tails see the geometry
    err = np.abs(rec.table - g)[near]
    assert err[:, 0].max() < 5e-4 and err[:, 1].max() < 5e-4        # radii [in]
    assert err[:, 2].max() < 2e-3 and err[:, 3].max() < 2e-3        # contact angles [rad]
    assert err[:, 4].max() < 2e-5                                    # roll [rad]
    assert rec.delta0 == pytest.approx(g[len(X) // 2, 2], abs=1e-4)
    assert rec.max_error() < 1e-3
    # symmetric by construction
    assert np.allclose(rec.table[:, 1], rec.table[::-1, 0], atol=2e-8)
    assert np.array_equal(rec.table[:, 3], rec.table[::-1, 2])
    assert np.array_equal(rec.table[:, 4], -rec.table[::-1, 4])


# --- (2) the shipped files against Tables D.1-D.4 ---------------------------------------------------------------------
#: the columns whose recovered gains are not within 3 % of every entry, with why (see the files' headers)
_INCONSISTENT = ("the Gaussian and trapezoidal tables of this profile are not the gains of one geometry: "
                 "each alone is reproduced by a consistent geometry (test below), a geometry fitted to one "
                 "predicts the other to several percent; the joint fit splits the difference")
_NEW_AAR_CONTACT = ("D.3 and D.4 disagree grossly in the contact-angle columns (k_g at sigma = 0.03 in: 1.5858 "
                    "vs 1.1781, both densities within 0.1 in of the centre); no single geometry gives both")
BEYOND_3_PERCENT = {
    ("heumann", "gaussian", "k_g"): _INCONSISTENT, ("heumann", "gaussian", "k_delta1"): _INCONSISTENT,
    ("heumann", "gaussian", "k_delta2"): _INCONSISTENT, ("heumann", "trapezoidal", "k_g"): _INCONSISTENT,
    ("heumann", "trapezoidal", "k_delta2"): _INCONSISTENT,
    ("new_aar", "gaussian", "lambda"): _INCONSISTENT, ("new_aar", "gaussian", "k_phi"): _INCONSISTENT,
    ("new_aar", "trapezoidal", "lambda"): _INCONSISTENT,
    **{("new_aar", pdf, c): _NEW_AAR_CONTACT for pdf in gr.PDFS for c in ("k_g", "k_delta1", "k_delta2")},
}
#: what the shipped files do reach in those columns (max relative error): a guard against regressions
SHIPPED_MAX = {"heumann": 0.05, "new_aar": 0.85}


def _shipped_errors(profile, pdf):
    geometry = gr.load_geometry(profile, MODEL)
    t = geometry_gains(profile, pdf)
    keep = t.sigma > 0                          # the sigma = 0 row copies sigma = 0.01; the forward map needs sigma > 0
    rec = describing_table(MODEL, geometry, pdf, sigmas=t.sigma[keep], clearance=CLEARANCE).gains
    rel = rec / t.gains[keep] - 1
    use = np.ones_like(rel, dtype=bool)
    for (p, s), cols in gr.excluded_cells(profile).items():
        if p == pdf:
            i = int(np.argmin(np.abs(t.sigma[keep] - s)))
            for c in cols:
                use[i, GAIN_COLUMNS.index(c)] = False
    return t.sigma[keep], rel, use


#: the columns that do reach 3 % at every entry; the others are in BEYOND_3_PERCENT, with the reason, and are
#: held to what the shipped files reach by the header test below (no expected-failure markers)
_CASES = [(prof, pdf, c) for prof in ("heumann", "new_aar") for pdf in gr.PDFS for c in GAIN_COLUMNS
          if (prof, pdf, c) not in BEYOND_3_PERCENT]


@pytest.mark.parametrize("profile,pdf,column", _CASES)
def test_shipped_geometry_reproduces_appendix_d_within_3_percent(profile, pdf, column):
    sig, rel, use = _shipped_errors(profile, pdf)
    k = GAIN_COLUMNS.index(column)
    bad = [(float(s), float(e)) for s, e, u in zip(sig, rel[:, k], use[:, k]) if u and abs(e) > 0.03]
    assert not bad, f"{profile} {pdf} {column}: entries beyond 3 %: {bad}"


def test_the_columns_beyond_3_percent_are_the_listed_ones():
    """The list of columns that miss 3 % is the truth about the shipped files (it shrinks if a fit improves)."""
    for prof in ("heumann", "new_aar"):
        for pdf in gr.PDFS:
            sig, rel, use = _shipped_errors(prof, pdf)
            for k, c in enumerate(GAIN_COLUMNS):
                beyond = bool(np.any(np.abs(rel[use[:, k], k]) > 0.03))
                assert beyond == ((prof, pdf, c) in BEYOND_3_PERCENT), (prof, pdf, c)


@pytest.mark.parametrize("profile", ["heumann", "new_aar"])
def test_shipped_geometry_fit_is_what_its_header_says(profile):
    worst = 0.0
    text = gr.geometry_path(profile).read_text()
    for pdf in gr.PDFS:
        _, rel, use = _shipped_errors(profile, pdf)
        line = next(ln for ln in text.splitlines() if ln.startswith(f"#   {pdf:11s}:"))
        for k, c in enumerate(GAIN_COLUMNS):
            e = np.abs(rel[use[:, k], k])
            assert f"{c} {e.max() * 100:.2f}/{np.sqrt(np.mean(e ** 2)) * 100:.2f}" in line
            worst = max(worst, e.max())
    assert worst < SHIPPED_MAX[profile]


def test_each_heumann_table_alone_is_one_consistent_geometry():
    """Why some columns miss 3 %: through the same definitions each density's table alone is reproduced by one
    contact-angle function to well within 1 %, but that geometry misses the other density's table by more than 3 %."""
    geometry = gr.load_geometry("heumann", MODEL)
    data = gr.appendix_d_data("heumann")
    contact = [GAIN_COLUMNS.index(c) for c in ("k_g", "k_delta1", "k_delta2")]
    for fitted, other in (("gaussian", "trapezoidal"), ("trapezoidal", "gaussian")):
        dL = gr.fit_contact_angle(MODEL, geometry[:, 0], geometry[:, 4], data, pdfs=[fitted], alpha=0.01,
                                  start=geometry[:, 2])
        g = np.column_stack([geometry[:, 0], geometry[:, 1], dL, dL[::-1], geometry[:, 4]])
        errs = {}
        for pdf in (fitted, other):
            sig, gains, use = data[pdf]
            rec = describing_table(MODEL, g, pdf, sigmas=sig, clearance=CLEARANCE).gains
            errs[pdf] = max(np.abs(rec[use[:, k], k] / gains[use[:, k], k] - 1).max() for k in contact)
        assert errs[fitted] < 0.01 and errs[other] > 0.03


# --- (3) reproducibility and loading ---------------------------------------------------------------------------------
@pytest.mark.parametrize("profile", ["heumann", "new_aar"])
def test_recovery_reproduces_the_shipped_file_byte_for_byte(profile):
    rec = gr.recover_geometry(MODEL, profile)
    assert gr.geometry_csv(rec) == gr.geometry_path(profile).read_text()
    assert rec.to_dict()["profile"] == profile


def test_load_geometry_on_the_model_grid_and_the_csv_route():
    for profile in ("heumann", "new_aar"):
        g = gr.load_geometry(profile, MODEL)
        assert g.shape == (len(X), 5) and np.all(np.isfinite(g))
        assert np.allclose(g[:, 1], g[::-1, 0], atol=1e-12) and np.allclose(g[:, 3], g[::-1, 2], atol=1e-12)
        assert np.allclose(g[:, 4], -g[::-1, 4], atol=1e-12)
        assert np.allclose((g[:, 0] + g[:, 1]) / 2, R0, atol=1e-8)
        path = str(gr.geometry_path(profile))
        via_csv, _ = geometry_from_spec(MODEL, path)            # the file's own rows (the model's grid here)
        assert np.allclose(via_csv.as_array(MODEL.geometry_grid()), g, atol=1e-12)
    half = gr.load_geometry("heumann", grid=[-0.5, 0.0, 0.5])
    assert half.shape == (3, 5) and half[1, 0] == pytest.approx(R0)


def test_load_geometry_errors():
    with pytest.raises(ValueError, match="known: heumann, new_aar"):
        gr.load_geometry("conical")
    with pytest.raises(ValueError, match="covers"):
        gr.load_geometry("heumann", grid=[0.0, 1.5])
    with pytest.raises(ValueError, match="unknown profile"):
        gr.recover_geometry(MODEL, "worn")
