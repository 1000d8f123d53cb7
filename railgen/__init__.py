"""railgen: nonlinear rail vehicle lateral dynamics, derived symbolically and solved numerically.

The public API is re-exported here and imported lazily, so that ``import railgen`` stays cheap and the numerical
commands never pay for sympy:

* :func:`derive` -- the wheelset equations of a simplification level (Appendix A.8 of the seed);
* :data:`LEVELS`, :func:`level` -- the levels and their assumptions;
* :func:`diff_levels` -- the terms two levels differ by;
* :func:`format_equations` -- a level's equations as text, LaTeX or Markdown;
* :data:`CREEP_LAWS`, :func:`saturated_forces_numeric` -- the creep laws of A.8 and A.9.
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "derive": "railgen.derivation.levels",
    "LEVELS": "railgen.derivation.levels",
    "level": "railgen.derivation.levels",
    "WheelsetEquations": "railgen.derivation.levels",
    "diff_levels": "railgen.derivation.compare",
    "LevelDiff": "railgen.derivation.compare",
    "format_equations": "railgen.derivation.compare",
    "CREEP_LAWS": "railgen.derivation.creep",
    "saturated_forces_numeric": "railgen.derivation.creep",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'railgen' has no attribute {name!r}")


def __dir__():
    return __all__
