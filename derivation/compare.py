"""Seeing and comparing levels: the equations of a level as text, LaTeX or Markdown, and the terms two levels differ by.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .levels import WheelsetEquations, derive, level

__all__ = ["FORMATS", "format_equations", "LevelDiff", "diff_levels"]

FORMATS = ("text", "latex", "markdown")
_EQUATION_NAMES = ("lateral", "yaw")


def _text(expr: sp.Basic) -> str:
    return sp.pretty(expr, use_unicode=True, wrap_line=False)


def _latex(expr: sp.Basic) -> str:
    return sp.latex(expr)


def format_equations(eqs: WheelsetEquations, fmt: str = "text") -> str:
    """Render a level's lateral and yaw equations, the named functions they use and the level's assumptions.

    Parameters
    ----------
    eqs : WheelsetEquations
        From :func:`railgen.derivation.levels.derive`.
    fmt : {"text", "latex", "markdown"}

    Returns
    -------
    str
    """
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; known formats: {', '.join(FORMATS)}")
    lv = eqs.level
    equations = eqs.equations()
    lines: list[str] = []
    head = f"{lv.name}: {lv.title} ({lv.equations})"
    if fmt == "text":
        lines += [head, "=" * len(head)]
        for name in _EQUATION_NAMES:
            lines += ["", f"{name}:", _text(equations[name])]
        for key, u in eqs.track_inputs.items():
            lines += ["", f"{key} =", _text(u)]
        if eqs.definitions:
            lines += ["", "where"]
            lines += [_text(sp.Eq(f, d)) for f, d in eqs.definitions.items()]
        lines += ["", "assumptions (from the Newton-Euler equations down):"]
        lines += [f"  - {a.name}: {a.statement} [{a.seed}]" for a in lv.all_assumptions()]
    elif fmt == "latex":
        lines.append(f"% {head}")
        for name in _EQUATION_NAMES:
            lines.append(f"% {name}\n\\begin{{equation}}\n{_latex(equations[name])}\n\\end{{equation}}")
        for key, u in eqs.track_inputs.items():
            lines.append(f"% {key}\n\\begin{{equation}}\n{_latex(sp.Eq(sp.Symbol(key), u))}\n\\end{{equation}}")
        for f, d in eqs.definitions.items():
            lines.append(f"\\begin{{equation}}\n{_latex(sp.Eq(f, d))}\n\\end{{equation}}")
    else:
        lines += [f"## {head}", ""]
        for name in _EQUATION_NAMES:
            lines += [f"**{name}**", "", f"$$ {_latex(equations[name])} $$", ""]
        for key, u in eqs.track_inputs.items():
            lines += [f"$$ {_latex(sp.Eq(sp.Symbol(key), u))} $$", ""]
        if eqs.definitions:
            lines += ["where", ""] + [f"$$ {_latex(sp.Eq(f, d))} $$" for f, d in eqs.definitions.items()] + [""]
        lines += ["Assumptions:", ""] + [f"- `{a.name}`: {a.statement} ({a.seed})" for a in lv.all_assumptions()]
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class LevelDiff:
    """The terms by which two levels' equations differ.

    Attributes
    ----------
    first, second : str
        Level names.
    only_first, only_second : dict
        ``{"lateral": [terms], "yaw": [terms]}``: additive terms of the residual that one level has and the other
        does not (a term whose coefficient changed appears on both sides).
    assumptions : list of str
        Names of the assumptions on the path from ``first`` to ``second`` that are not shared.
    """

    first: str
    second: str
    only_first: dict
    only_second: dict
    assumptions: list

    def to_dict(self) -> dict:
        """JSON-ready form (terms as strings)."""
        as_str = lambda d: {k: [str(t) for t in v] for k, v in d.items()}   # noqa: E731
        return {"first": self.first, "second": self.second, "only_first": as_str(self.only_first),
                "only_second": as_str(self.only_second), "assumptions": list(self.assumptions)}

    def format(self, fmt: str = "text") -> str:
        """Render the difference as text, LaTeX or Markdown."""
        if fmt not in FORMATS:
            raise ValueError(f"unknown format {fmt!r}; known formats: {', '.join(FORMATS)}")
        show = str if fmt == "text" else (lambda e: f"${_latex(e)}$" if fmt == "markdown" else _latex(e))
        bullet = "- " if fmt == "markdown" else "  "
        out = [f"{self.first} vs {self.second}", ""]
        if self.assumptions:
            out.append("assumptions not shared: " + ", ".join(self.assumptions))
            out.append("")
        for name in _EQUATION_NAMES:
            out.append(f"{name} equation:")
            for label, terms in ((self.first, self.only_first[name]), (self.second, self.only_second[name])):
                out.append(f" terms only in {label}:" + ("" if terms else " none"))
                out += [bullet + show(t) for t in terms]
            out.append("")
        return "\n".join(out)

    def __str__(self) -> str:
        return self.format("text")


def diff_levels(first: str, second: str) -> LevelDiff:
    """Compare two levels term by term.

    Parameters
    ----------
    first, second : str
        Level names (see :data:`railgen.derivation.levels.LEVELS`).

    Returns
    -------
    LevelDiff

    Examples
    --------
    >>> d = diff_levels("linear_creep", "thesis")
    >>> any("Delta_3" in str(t) for t in d.only_first["lateral"])
    True
    """
    a_, b_ = derive(first), derive(second)
    only_a, only_b = {}, {}
    for name in _EQUATION_NAMES:
        ta, tb = a_.terms(name), b_.terms(name)
        only_a[name] = [t for t in ta if t not in tb]
        only_b[name] = [t for t in tb if t not in ta]
    chain_a = [x.name for x in level(first).all_assumptions()]
    chain_b = [x.name for x in level(second).all_assumptions()]
    unshared = [n for n in chain_a if n not in chain_b] + [n for n in chain_b if n not in chain_a]
    return LevelDiff(first, second, only_a, only_b, unshared)
