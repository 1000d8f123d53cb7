"""The table of docs/levels.md: SL at every level and creep law against the simulation (issue 12).

    python benchmarks/sl_levels_table.py [--combos general,thesis,...] [--out levels.json]

For the SDP40 half carbody on the Heumann geometry recovered from Appendix D, FRA class 6, at 40 and 60 mph: the
statistical linearization by the element route (reached along its branch from 30 mph) and a 60 s simulation
(seed 0, 5 s transient) with its 90 % confidence interval of the rms, per level and creep law.  The linear-profile
levels take the geometry's Gaussian describing gains at 0.1 in as their constants
(:func:`railgen.studies.levels.profile_constants`).  Writes a JSON file of the numbers and prints the Markdown
table.
"""
import argparse
import json
import time

import numpy as np

from railgen.contract import models_cache_dir
from railgen.derivation.description import default_description, parse_description
from railgen.derivation.generate import generate
from railgen.models import ModelError, load_model
from railgen.solvers.sl.statlin import statlin
from railgen.studies.cases import _simulate_task
from railgen.studies.levels import profile_constants
from railgen.studies.specs import geometry_from_spec

COMBOS = [("general", "linear_kalker"), ("general", "heuristic_saturation"), ("linear_creep", "linear_kalker"),
          ("thesis", "linear_kalker"), ("small_angle", "linear_kalker"), ("linear_profile", "linear_kalker"),
          ("conical", "linear_kalker")]
QUANTITIES = ("excursion_1", "excursion_2", "excursion_3", "lateral_stroke_1")


def model_of(desc, level, law):
    name = f"{desc.name}_half_{level}" + ("_saturated" if law == "heuristic_saturation" else "")
    try:
        m = load_model(name)                       # the user cache, then the package's shipped models
        if m.manifest["description_hash"] == desc.text_hash:
            return m
    except ModelError:
        pass
    generate(desc, ("half",), level, models_cache_dir(), creep_law=law)
    return load_model(name, folder=models_cache_dir())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--combos", help="level[:creep_law],... (default: all seven)")
    ap.add_argument("--speeds", default="40,60")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--out", default="levels.json")
    ap.add_argument("--table", help="print the table of these JSON files (comma-separated) and stop")
    a = ap.parse_args()
    if a.table:
        rows = {}
        for f in a.table.split(","):
            d = json.load(open(f))
            for r in d["rows"]:
                rows[(r["level"], r["creep_law"], r["speed_mph"])] = r
        order = {c: k for k, c in enumerate(COMBOS)}
        keys = sorted(rows, key=lambda k: (order.get(k[:2], 99), k[2]))
        print(table({"rows": [rows[k] for k in keys]}))
        return
    combos = COMBOS if not a.combos else [tuple((c + ":linear_kalker").split(":")[:2]) for c in a.combos.split(",")]
    desc = default_description()
    thesis = model_of(desc, "thesis", "linear_kalker")
    geometry, label = geometry_from_spec(thesis, "heumann")
    constants = profile_constants(thesis, geometry, 0.1)
    raw = dict(desc.raw)
    raw["parameters"] = {**raw["parameters"], **{k: round(v, 6) for k, v in constants.items()}}
    profiled = parse_description(raw, "sdp40 (linear-profile constants of the Heumann geometry at 0.1 in)")
    out = {"geometry": label, "profile_constants": constants, "rows": []}
    for level, law in combos:
        m = model_of(profiled if level in ("linear_profile", "conical") else desc, level, law)
        for v in (float(s) for s in a.speeds.split(",")):
            t = time.perf_counter()
            r = statlin(m, speed_mph=v, geometry=geometry, route="elements")
            t_sl = time.perf_counter() - t
            sim, failure = None, None
            for dt in (0.002, 0.001, 0.0005):     # a stiffer model (saturated creep in flange contact) needs less
                try:
                    sim = _simulate_task({"model": str(m.folder), "geometry": geometry, "speed_mph": v,
                                          "track_class": 6, "duration_s": a.duration, "seed": 0, "dt": dt,
                                          "transient_s": 5.0})
                    break
                except ValueError as exc:
                    failure = str(exc)
                    print(f"# {level} {law} {v} mph: {exc}; halving the step", flush=True)
            row = {"level": level, "creep_law": law, "speed_mph": v, "sl_status": str(r.status), "dt": dt,
                   "sl_seconds": t_sl, "sl_iterations": r.iterations,
                   "quadrature_error": max((q["error_estimate"] / q["largest_gain"]
                                            for q in r.gain_quadrature.values()), default=0.0)}
            row["simulation_failure"] = None if sim is not None else failure
            for k in QUANTITIES:
                st = sim["stats"][k] if sim is not None else {"rms": None, "rms_ci": [None, None]}
                row[k] = {"sl": r.rms.get(k), "sim": st["rms"], "ci": st["rms_ci"]}
            out["rows"].append(row)
            print(json.dumps(row), flush=True)
            with open(a.out, "w") as fh:
                json.dump(out, fh, indent=1)
    print(table(out))


def table(out) -> str:
    lines = ["| level | creep law | mph | SL status | " + " | ".join(
        f"{k}: SL / sim [90 % CI]" for k in QUANTITIES) + " |", "|" + "---|" * (4 + len(QUANTITIES))]
    for r in out["rows"]:
        cells = []
        for k in QUANTITIES:
            c = r[k]
            sl = "-" if c["sl"] is None else f"{c['sl']:.4f}"
            if c["sim"] is None:
                cells.append(f"{sl} / diverged")
                continue
            inside = c["sl"] is not None and c["ci"][0] <= c["sl"] <= c["ci"][1]
            cells.append(f"{sl} / {c['sim']:.4f} [{c['ci'][0]:.4f}, {c['ci'][1]:.4f}]" + (" ✓" if inside else ""))
        lines.append(f"| {r['level']} | {r['creep_law']} | {r['speed_mph']:g} | {r['sl_status']} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
