"""The numbers of docs/tutorial_peer_vehicle.md: DYTSI's Cooperrider car in railgen, against DYTSI's own eigenvalues,
what each modelling option is worth, and the nonlinear bifurcation diagram by the ramping method.

    python docs/scripts/peer_vehicle.py            # about 5 minutes on 2 cores

Writes docs/figures/peer_vehicle_summary.json, peer_vehicle_options.csv, peer_vehicle_bifurcation.csv and the figures
peer_vehicle_linear.png, peer_vehicle_bifurcation.png.  Every variant of the car is its description with
one entry changed, generated into a temporary folder; nothing is tuned.
"""
from __future__ import annotations

import copy
import csv
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from railgen.derivation.description import parse_description
from railgen.models import builtin_description_raw
from railgen.derivation.generate import generate
from railgen.geometry import WheelRailTable
from railgen.models import load_model
from railgen.solvers.contact.contact_tables import read_rsgeo
from railgen.solvers.stability.linear_stability import linear_stability

ROOT = Path(__file__).resolve().parents[2]
FIG = ROOT / "docs" / "figures"
TABLE = ROOT / "railgen" / "data" / "dytsi" / "RSGEO_1o40.dat"
REFERENCE = ROOT / "tests" / "data" / "dytsi" / "dytsi_linear_eigenvalues.csv"
MPH_PER_MS = 1 / 0.44704
BAND = (2.0, 20.0)


def dytsi_reference():
    rows = [r for r in csv.reader(line for line in REFERENCE.read_text().splitlines() if not line.startswith("#"))]
    head, body = rows[0], rows[1:]
    return {float(r[0]): complex(float(r[1]), float(r[2])) for r in body}


def model_of(raw, folder, name):
    d_name = f"cooperrider_{name}"
    raw = copy.deepcopy(raw)
    raw["vehicle"]["name"] = d_name
    d = parse_description(raw, f"cooperrider variant {name}")
    (path,) = generate(d, ("full",), None, folder)
    return load_model(path)


def critical(model, table, lo=90.0, hi=135.0, step=5.0):
    r = linear_stability(model, table, np.arange(lo, hi + step / 2, step) * MPH_PER_MS, frequency_band_hz=BAND)
    c = r.critical or {}
    return (c.get("speed_mph") or np.nan) / MPH_PER_MS, c.get("frequency_hz"), c.get("mode")


def rightmost(model, table, speeds_ms):
    r = linear_stability(model, table, np.asarray(speeds_ms) * MPH_PER_MS, frequency_band_hz=BAND)
    return [complex(x["real"], x["imag"]) for x in r.rightmost], r


def _png(axes, stem):
    """The figure as PNG only (the bifurcation diagram's SVG holds every cycle: megabytes)."""
    fig = np.ravel(axes)[0].figure
    fig.savefig(FIG / f"{stem}.png", dpi=110, metadata={"Software": None})


def main():
    FIG.mkdir(parents=True, exist_ok=True)
    raw0 = builtin_description_raw("cooperrider")
    dytsi_settings = read_rsgeo(TABLE, roll="none")
    summary = {}
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        base = load_model("cooperrider_full_general_saturated")
        # --- railgen against DYTSI -----------------------------------------------------------------------------
        ref = dytsi_reference()
        speeds = sorted(ref)
        t0 = time.perf_counter()
        eig, res = rightmost(base, dytsi_settings, speeds)
        t_lin = time.perf_counter() - t0
        rows = []
        for v, e in zip(speeds, eig):
            r = ref[v]
            rows.append({"speed_m_s": v, "railgen_real": e.real, "railgen_imag": e.imag, "dytsi_real": r.real,
                         "dytsi_imag": r.imag, "real_difference_pct": 100 * (e.real - r.real) / abs(r.real),
                         "imag_difference_pct": 100 * (e.imag - r.imag) / abs(r.imag)})
        vc, fc, mode = critical(base, dytsi_settings)
        summary["comparison"] = {"rows": rows, "critical_speed_m_s": vc, "frequency_hz": fc, "mode": mode,
                                 "dytsi_critical_speed_m_s": 109.006, "dytsi_frequency_hz": 4.694,
                                 "speeds": len(speeds), "seconds": t_lin}
        print(f"railgen {vc:.3f} m/s {fc:.4f} Hz ({mode}); DYTSI 109.006 m/s 4.694 Hz; {len(speeds)} speeds in "
              f"{t_lin:.2f} s")
        # --- what each modelling option is worth -----------------------------------------------------------------
        variants = []

        def add(label, what, model=None, table=None):
            v, f, m = critical(model or base, table or dytsi_settings)
            variants.append({"option": label, "change": what, "critical_speed_m_s": v, "frequency_hz": f,
                             "mode": m, "change_pct": 100 * (v / vc - 1)})
            print(f"  {label:34s} {v:8.3f} m/s {100 * (v / vc - 1):+7.2f} %  {f:.3f} Hz  ({what})")

        add("DYTSI's settings", "as railgen/data/cooperrider.toml")
        # the old fixed grid: 0.01 in (0.254 mm) knots, linear interpolation, over the table's range
        lo, hi = dytsi_settings.range_in
        grid = np.arange(np.ceil(lo / 0.01), np.floor(hi / 0.01) + 1) * 0.01
        names = [n for n in dytsi_settings.names]
        vals = dytsi_settings.values(grid, names)
        coarse = WheelRailTable(grid, {n: vals[:, k] for k, n in enumerate(names)}, interpolation="linear",
                                source="RSGEO on a 0.01 in grid, linear")
        add("grid", "the table resampled to railgen's old fixed 0.01 in grid, read linearly", table=coarse)
        add("interpolation", "linear between the table's own rows (DYTSI: a cubic spline)",
            table=read_rsgeo(TABLE, roll="none", interpolation="linear"))
        add("kinematic roll", "the wheelset's geometric roll from the table's r and Krz, seen by the suspension",
            table=read_rsgeo(TABLE, roll="kinematic"))
        # creep that does not follow the contact: the coefficients of the centred contact, constant
        t0c = dytsi_settings.values([0.0], ["a_L", "b_L", "C11_L", "C22_L", "C23_L"])[0]
        a_, b_, c11, c22, c23 = t0c
        G = base.parameters()[base.parameter_names.index("G")]
        raw = copy.deepcopy(raw0)
        raw["contact"]["creep_coefficients"] = "constant"
        raw["contact"].pop("shear_modulus")
        raw["parameters"].update(f11=f"{float(G * a_ * b_ * c22)!r} lbf",
                                 f12=f"{float(G * (a_ * b_) ** 1.5 * c23)!r} lbf*in",
                                 f22="0 lbf*in^2", f33=f"{float(G * a_ * b_ * c11)!r} lbf")
        raw["wheelset"].update(f11="f11", f12="f12", f22="f22", f33="f33")
        add("creep that follows the contact", "off: the centred contact's coefficients at every excursion",
            model_of(raw, tmp, "constant_creep"))
        raw = copy.deepcopy(raw0)
        raw["vehicle"]["creep_law"] = "linear_kalker"
        add("SHE saturation at rest", "off: linear Kalker creep", model_of(raw, tmp, "linear_kalker"))
        raw = copy.deepcopy(raw0)
        raw["vehicle"]["gravity_roll"] = False
        add("gravity roll stiffness", "off: no roll moment of the vertical springs' preloads",
            model_of(raw, tmp, "no_gravity_roll"))
        raw = copy.deepcopy(raw0)
        raw["contact"]["roll_lever"] = "exact"
        add("normal-load levers", "exact: the lateral contact forces' lever r in the wheelset's roll balance",
            model_of(raw, tmp, "exact_roll_lever"))
        raw = copy.deepcopy(raw0)
        raw["contact"]["contact_position"] = "nominal"
        raw["contact"].pop("roll_lever")
        add("contact points", "at +-a = 0.75 m instead of the table's aw (0.7563 m at the centre)",
            model_of(raw, tmp, "nominal_contact"))
        raw = copy.deepcopy(raw0)
        raw["parameters"]["G"] = "2.1e11 Pa / (2 * (1 + 0.27))"
        add("shear modulus", "the physical G = E/(2(1+nu)) = 8.27e10 Pa", model_of(raw, tmp, "physical_G"))
        # the spin moment needs Kalker's C33, which the table lacks: FLAGGED ASSUMPTION, C33 from the SDP40 deck's
        # ratio f22 f11 / f12^2 = C33 C22 / C23^2 = 1.0325 (Appendix C), at every row
        ratio = 5.886e4 * 3.59e6 / 4.524e5 ** 2
        raw = copy.deepcopy(raw0)
        raw["contact"]["spin_moment"] = True
        spin_model = model_of(raw, tmp, "spin_moment")
        g = dytsi_settings.grid_in
        cv = dytsi_settings.values(g, ["C22_L", "C23_L", "C22_R", "C23_R"])
        spin_table = dytsi_settings.with_columns(C33_L=ratio * cv[:, 1] ** 2 / cv[:, 0],
                                                 C33_R=ratio * cv[:, 3] ** 2 / cv[:, 2])
        add("spin moment", f"on, with C33 = {ratio:.4f} C23^2/C22 (ASSUMED: the table has no C33)",
            spin_model, spin_table)
        # a peer's C11 (Kalker: longitudinal) copied into railgen's f11 (the thesis: lateral): the two swapped
        sw = dytsi_settings.values(g, ["C11_L", "C22_L", "C11_R", "C22_R"])
        swapped = dytsi_settings.with_columns(C11_L=sw[:, 1], C22_L=sw[:, 0], C11_R=sw[:, 3], C22_R=sw[:, 2])
        add("naming of the coefficients", "Kalker's C11 (longitudinal) and C22 (lateral) swapped",
            table=swapped)
        summary["options"] = variants
        with open(FIG / "peer_vehicle_options.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(variants[0]))
            w.writeheader()
            w.writerows(variants)
        # --- the linear picture ----------------------------------------------------------------------------------
        import matplotlib
        matplotlib.use("Agg")
        from railgen.plots import plot_linear_stability
        r = linear_stability(base, dytsi_settings, np.arange(20.0, 130.1, 2.0) * MPH_PER_MS, frequency_band_hz=BAND)
        axes = plot_linear_stability(r, speed_unit="m/s")
        d = np.array([[v, ref[v].real, ref[v].imag / (2 * np.pi)] for v in speeds])
        axes[0].plot(d[:, 0], d[:, 1], "k.", ms=3, label="DYTSI (its own Jacobian)")
        axes[1].plot(d[:, 0], d[:, 2], "k.", ms=3)
        axes[0].legend(fontsize=7)
        _png(axes, "peer_vehicle_linear")
        # --- the nonlinear critical speed: the ramping method -----------------------------------------------------
        from railgen.solvers.stability.hunting import ramp_bifurcation
        t0 = time.perf_counter()
        diagram = ramp_bifurcation(base, dytsi_settings, 115.0 * MPH_PER_MS, 40.0 * MPH_PER_MS, rate_mph_per_s=0.1,
                                   initial_excursion=5.0 / 25.4, settle_s=20.0, dt=0.001, refine=True,
                                   refine_s=60.0, xtol_mph=0.2, margin_mph=2.0)
        t_ramp = time.perf_counter() - t0
        summary["ramp"] = {"critical_speed_m_s": (diagram.critical_speed_mph or np.nan) / MPH_PER_MS,
                           "outcome": diagram.outcome.value, "critical_wheelset": diagram.critical_wheelset,
                           "collapse_speed_m_s": (diagram.collapse_speed_mph or np.nan) / MPH_PER_MS,
                           "start_verdict": diagram.start_verdict, "cycle_shape": diagram.cycle_shape,
                           "wall_time_s": t_ramp, "rate_mph_per_s": diagram.rate_mph_per_s,
                           "method": diagram.method}
        with open(FIG / "peer_vehicle_bifurcation.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(diagram.table[0]))
            w.writeheader()
            w.writerows(diagram.table)
        from railgen.plots import plot_bifurcation
        ax = plot_bifurcation(diagram)
        _png(ax, "peer_vehicle_bifurcation")
        print(f"ramp: {summary['ramp']['critical_speed_m_s']:.2f} m/s ({diagram.outcome.value}) in {t_ramp:.0f} s")
    summary["seconds"] = time.perf_counter() - t_all
    (FIG / "peer_vehicle_summary.json").write_text(json.dumps(summary, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
