"""The critical speeds of docs/stability.md: the SL branch of every case, its critical speed, kind, mode and folds.

    python docs/scripts/stability_table.py            # the table (about 30 s)
"""
import time

from railgen.models import load_model
from railgen.solvers.stability.sweep import stability_sweep

SPEEDS = [30.0 + 5.0 * k for k in range(21)]


def main():
    print("| model | wheel | density | critical speed [mph] | kind | mode | frequency [Hz] | hysteresis [mph] | "
          "folds | branch points | time [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, pdfs in (("sdp40_half_thesis", ("gaussian", "trapezoidal", "trapezoidal_gaussian")),
                       ("sdp40_full_thesis", ("trapezoidal",))):
        model = load_model(name)
        for profile in ("heumann", "new_aar"):
            for pdf in pdfs:
                t = time.perf_counter()
                sw = stability_sweep(model, SPEEDS, profile, pdf, 6, "thesis")
                dt = time.perf_counter() - t
                c = sw.critical or {}
                hyst = c.get("hysteresis_mph")
                print(f"| {name} | {profile} | {pdf} | {c.get('speed_mph', float('nan')):.2f} | {c.get('kind')} | "
                      f"{c.get('mode')} | {c.get('frequency_hz') or float('nan'):.2f} | "
                      f"{'-' if not hyst else f'{hyst[0]:.2f}-{hyst[1]:.2f}'} | {len(sw.folds)} | "
                      f"{len(sw.branch['speed_mph'])} | {dt:.1f} |")


if __name__ == "__main__":
    main()
