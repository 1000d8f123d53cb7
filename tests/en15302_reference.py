"""The EN 15302 reference cases (Annex E/F data in tests/data/en15302, with their licence and source) shared by the contact-geometry and the
conicity tests; loaded with runpy (the tests folder is not a package)."""
from pathlib import Path

import numpy as np

#: the reference data in the repository: a missing file is a failure naming it, not a skip
REF = Path(__file__).resolve().parent / "data" / "en15302"
assert (REF / "dr_ce_E1.dat").is_file() and (REF / "ben_E1.dat").is_file(), \
    f"the EN 15302 reference data are missing: expected {REF}"

#: lateral grids of the reference Delta r files (README of the data)
GRIDS = {1: (-6.8, 6.8), 2: (-6.8, 6.8), 3: (-6.8, 6.8), 4: (-7.1, 7.1), 5: (-6.8, 6.8), 6: (-6.9, 6.8),
         7: (-6.8, 6.7), 8: (-7.1, 7.0), 9: (-6.8, 6.8)}
#: (left wheel, right wheel, r0 left, r0 right) of the physical cases: E5-E8 right wheel 920 mm, left 918 mm; E9 right
#: wheel A, left wheel B.  The reference files count y and Delta r towards the right wheel, railgen towards the left:
#: railgen's Delta r at -y is minus the reference at y.
CASES = {1: ("A", "A", 460, 460), 2: ("B", "B", 460, 460), 3: ("H", "H", 460, 460), 4: ("I", "I", 460, 460),
         5: ("A", "A", 459, 460), 6: ("B", "B", 459, 460), 7: ("H", "H", 459, 460), 8: ("I", "I", 459, 460),
         9: ("B", "A", 460, 460)}


def delta_r(k):
    """The reference Delta r of case E``k``: (y [mm], Delta r [mm])."""
    a, b = GRIDS[k]
    return np.round(np.arange(a, b + 1e-9, 0.1), 1), np.loadtxt(REF / f"dr_ce_E{k}.dat")


def conicity(k):
    """The reference conicity table of case E``k``: amplitude, tan(gamma_e), band upper, lower, wider upper, lower."""
    return np.loadtxt(REF / f"ben_E{k}.dat")


def needs_ref(test):
    """Marks the tests that read the reference data (kept for readability; the data are required)."""
    return test
