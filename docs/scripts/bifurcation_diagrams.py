"""Bifurcation diagrams and nonlinear critical speeds of the SDP40 half carbody on the recovered Heumann and new AAR
geometries (docs/nonlinear_critical_speed.md).

    python docs/scripts/bifurcation_diagrams.py            # about 10 minutes on 2 cores

For each geometry: the ramping method at two rates (the second half the first) with the constant-speed
refinement, and shooting on the limit-cycle branches the ramp passed through (each started where the ramp's
diagram shows a sustained limit cycle, continued down in speed to its fold).  Writes docs/figures/:

* ``bifurcation_<geometry>.csv``: the diagram of the slower ramp, per 0.5-mph bin (speed, cycles, trend,
  verdict, amplitude and frequency of every wheelset);
* ``bifurcation_branches_<geometry>.csv``: the periodic orbits found by shooting (speed, period, stability,
  largest multiplier, amplitudes), one block per branch;
* ``bifurcation_diagrams.png``: the two diagrams with the shooting branches;
* ``bifurcation_summary.json``: every number the document quotes, with the methods.
"""
from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")                       # a script may choose the backend; the library never does
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from railgen.models import load_model  # noqa: E402
from railgen.plots import plot_bifurcation  # noqa: E402
from railgen.solvers.stability.hunting import ramp_bifurcation  # noqa: E402
from railgen.solvers.stability.periodic import OrbitStatus, PeriodMap, continue_orbits, shoot  # noqa: E402
from railgen.studies.specs import geometry_from_spec  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "figures"
CASES = {"heumann": (90.0, 25.0), "new_aar": (100.0, 30.0)}     # ramp from, to [mph]
TRIALS = (45.0, 60.0, 70.0, 80.0, 90.0)    # shooting alone at these speeds: where does Newton converge?
RATE = 0.05                                                      # mph/s; and RATE / 2
BIN = 0.5


def _write_csv(path, rows):
    keys = list(dict.fromkeys(k for r in rows for k in r))
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)


def _plateaus(diagram, name="excursion_1", min_span=0.3):
    """Where the ramp followed a limit cycle: runs of cycles whose local trend stays within the tolerance, at
    least ``min_span`` mph long; for each, a speed a little above its low end (near the branch's fold) and the
    ramp's state there."""
    c = diagram.cycles[name]
    tol = diagram.inputs["tolerance_per_cycle"]
    ok = np.isfinite(c["trend_per_cycle"]) & (np.abs(c["trend_per_cycle"]) <= tol)
    runs, k = [], 0
    while k < len(ok):
        if ok[k]:
            j = k
            while j + 1 < len(ok) and ok[j + 1]:
                j += 1
            runs.append((c["speed_mph"][j], c["speed_mph"][k]))          # (low, high): the ramp runs down
            k = j + 1
        else:
            k += 1
    speeds = np.array([s_ for s_, _ in diagram.states])

    def state_above(v):
        return diagram.states[int(np.argmin(np.where(speeds >= v, speeds, np.inf)))][1]
    out = [(float(lo + min(0.5, (hi - lo) / 3)), state_above(lo + min(0.5, (hi - lo) / 3)))
           for lo, hi in runs if hi - lo >= min_span]
    if diagram.critical_speed_mph is not None:      # the lowest limit cycle: just above the refined speed
        v = diagram.critical_speed_mph + 0.2
        if all(abs(v - u) > 0.3 for u, _ in out):
            out.append((float(v), state_above(v + 0.5)))
    return out


def _branches(model, table, diagram, log):
    pm = PeriodMap.from_model(model, table, dt=diagram.inputs["dt"], threads=2)
    found = []
    for v, x0 in _plateaus(diagram):
        t0 = time.time()
        xs, T = pm.settle(x0, v, 100.0)
        if xs is None:
            log.append({"start_mph": v, "status": "no oscillation after 100 s"})
            continue
        orbit = shoot(pm, xs, T, v)
        entry = {"start_mph": v, "start_amplitude_in": orbit.amplitudes.get("excursion_1"),
                 "status": orbit.status.value, "residual": orbit.residual, "iterations": orbit.iterations}
        if orbit.status is OrbitStatus.converged:
            b = continue_orbits(pm, orbit, 20.0, step=0.5, max_step=1.0, max_points=60)
            entry.update({"end": b.end.value, "fold_speed_mph": b.fold_speed_mph,
                          "lowest_speed_mph": b.lowest_speed_mph, "points": len(b.orbits)})
            found.append(b)
        entry["seconds"] = round(time.time() - t0, 1)
        log.append(entry)
        print("   shooting", entry, flush=True)
    return found


def _trials(model, table, dt):
    """Shooting alone (no continuation) from the motion settled 60 s after the 0.2-in disturbance: converged or
    not, and the share of the orbit's steps with the centreplate stuck."""
    pm = PeriodMap.from_model(model, table, dt=dt, threads=2)
    x0 = np.zeros(pm.n)
    x0[[model.states.index(f"y_w{i}") for i in (1, 2, 3)]] = 0.2
    ib = model.states.index("psi_b1_dot")
    out = []
    for v in TRIALS:
        xs, T = pm.settle(x0, v, 60.0)
        if xs is None:
            out.append({"speed_mph": v, "status": "no oscillation"})
            continue
        o = shoot(pm, xs, T, v)
        ret = pm.section_return(o.state, v, o.period_s, derivatives=False) if np.isfinite(o.period_s) else None
        stuck = None if ret is None else float(np.mean(ret["X"][ib, :-2] == 0.0))
        out.append({"speed_mph": v, "status": o.status.value, "residual": o.residual, "iterations": o.iterations,
                    "frequency_hz": o.frequency_hz, "amplitude_in": o.amplitudes.get("excursion_1"),
                    "stuck_share": stuck})
        print("   trial", out[-1], flush=True)
    return out


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    model = load_model("sdp40_half_thesis")
    summary = {"model": model.name, "rates_mph_per_s": [RATE, RATE / 2], "geometries": {}}
    fig, axes = plt.subplots(2, 2, figsize=(13, 9.5))
    for ax, zoom, (geo, (start, stop)) in zip(axes[0], axes[1], CASES.items()):
        table, label = geometry_from_spec(model, geo)
        entry = {"geometry": label, "ramps": []}
        diagrams = []
        for rate in (RATE, RATE / 2):
            t0 = time.time()
            d = ramp_bifurcation(model, table, start, stop, rate, bin_mph=BIN)
            diagrams.append(d)
            entry["ramps"].append({"rate_mph_per_s": rate, "outcome": d.outcome.value,
                                   "start_verdict": d.start_verdict, "collapse_speed_mph": d.collapse_speed_mph,
                                   "critical_speed_mph": d.critical_speed_mph, "critical_wheelset":
                                   d.critical_wheelset, "bisection": d.bisection, "method": d.method,
                                   "seconds": round(time.time() - t0, 1)})
            print(geo, entry["ramps"][-1], flush=True)
        slow = diagrams[1]
        _write_csv(OUT / f"bifurcation_{geo}.csv", slow.table)
        # grid-scale cycles left out: amplitudes below 0.02 in (two cells of the 0.01-in geometry grid) at rest
        d_floor = ramp_bifurcation(model, table, start, stop, RATE, bin_mph=BIN, floor_in=0.02)
        entry["floor_0.02in"] = {"rate_mph_per_s": RATE, "outcome": d_floor.outcome.value,
                                 "collapse_speed_mph": d_floor.collapse_speed_mph,
                                 "critical_speed_mph": d_floor.critical_speed_mph}
        print(geo, "floor 0.02 in", entry["floor_0.02in"], flush=True)
        log = []
        branches = _branches(model, table, slow, log)
        entry["shooting"] = log
        entry["shooting_trials"] = _trials(model, table, slow.inputs["dt"])
        rows = []
        for k, b in enumerate(branches):
            rows += [{"branch": k, **r} for r in b.table]
        if rows:
            _write_csv(OUT / f"bifurcation_branches_{geo}.csv", rows)
        folds = [b.fold_speed_mph for b in branches if b.fold_speed_mph is not None]
        entry["lowest_fold_mph"] = min(folds) if folds else None
        summary["geometries"][geo] = entry
        plot_bifurcation(slow, ax=ax, branches=branches)
        ax.set_title(f"SDP40 half carbody, {geo}: ramp {slow.rate_mph_per_s:g} mph/s, shooting (black)", fontsize=9)
        lo = slow.critical_speed_mph or stop
        plot_bifurcation(slow, ax=zoom, branches=branches, log=False)
        zoom.set_xlim(lo - 1.5, lo + 8.0)
        c = slow.cycles["excursion_1"]
        window = (c["speed_mph"] > lo - 1.5) & (c["speed_mph"] < lo + 8.0)
        zoom.set_ylim(0.0, 1.15 * float(np.max(c["amplitude_in"][window])))
        zoom.set_title(f"{geo}: near the nonlinear critical speed (linear scale)", fontsize=9)
    fig.tight_layout()
    fig.savefig(OUT / "bifurcation_diagrams.png", dpi=120, metadata={"Software": None})
    (OUT / "bifurcation_summary.json").write_text(json.dumps(summary, indent=1, default=float) + "\n")
    print(json.dumps({g: {"critical_speed_mph": [r["critical_speed_mph"] for r in e["ramps"]],
                          "lowest_fold_mph": e["lowest_fold_mph"]} for g, e in summary["geometries"].items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
