"""Units at the face: the unit of every number railgen reports, and its records in the US or the SI system.

Inside, railgen works in the thesis's lb, in, s, rad (:data:`railgen.contract.UNITS`), with speeds in mph and
accelerations in the thesis's g of 386.4 in/s^2 (the Appendix C listing's ``G``).  At the face a result's record
(its ``to_dict()``) is given in one of two systems:

``us``
    the internal units; speeds in mph, accelerations in g (the keys as they are: ``speed_mph``,
    ``acceleration_rms_g``).
``si``
    m, N, kg, s, rad; vehicle speeds in km/h (EN 14363's unit and European practice, a unit accepted for use with
    the SI) and accelerations in m/s^2.  A key that names its unit is renamed with it (``speed_mph`` ->
    ``speed_km_h``, ``acceleration_rms_g`` -> ``acceleration_rms_m_s2``).

Either way the record carries ``units``: the unit of every physical number, by its path (keys joined by ``.``,
``[]`` for the items of a list of records), as an expression :func:`unit_registry` parses.  A number without an
entry is dimensionless (a count, a ratio, a residual, a status).  pint does the conversions; :func:`in_units`
converts a record and :func:`record_units` says what its numbers are.
"""
from __future__ import annotations

import functools
import re

__all__ = ["UNIT_SYSTEMS", "G_IN_S2", "M_PER_IN", "N_PER_LBF", "KG_PER_LBF_S2_PER_IN", "M_S_PER_MPH", "IN_S_PER_MPH",
           "unit_registry", "si_unit", "rename_path", "speed_in", "model_units", "record_units", "in_units", "parameter_units", "sensitivity_units", "description_unit_system"]

#: the systems a record can be given in
UNIT_SYSTEMS = ("us", "si")

#: the thesis's acceleration of gravity [in/s^2] (Appendix C listing), the unit of railgen's accelerations in g
G_IN_S2 = 386.4
#: metres per inch (exact)
M_PER_IN = 0.0254
#: newtons per pound-force (exact: 0.45359237 kg x 9.80665 m/s^2)
N_PER_LBF = 4.4482216152605
#: kilograms per lbf s^2/in, the internal unit of mass
KG_PER_LBF_S2_PER_IN = N_PER_LBF / M_PER_IN
#: metres per second per mph (exact)
M_S_PER_MPH = 0.44704
#: inches per second per mph (exact: 5280 x 12 / 3600)
IN_S_PER_MPH = 17.6

# the tokens of a unit expression and their SI counterparts (speeds: km/h; the thesis's g: m/s^2)
_SI_TOKENS = {"in": "m", "lbf": "N", "mph": "km/h", "g_thesis": "(m/s**2)"}
# the unit a key's name ends with, and its SI spelling (``_g``: of the accelerations' keys only)
_SUFFIXES = {"_mph_per_s": ("mph/s", "_km_h_per_s"), "_mph": ("mph", "_km_h"), "_lbin": ("lbf*in", "_N_m"),
             "_per_in": ("1/in", "_per_m"), "_lbf_s2_in": ("lbf*s**2/in", "_kg"), "_in": ("in", "_m"),
             "_in_s2": ("in/s**2", "_m_s2"), "_lbf": ("lbf", "_N"), "_g": ("g_thesis", "_m_s2")}
# the units a table's row label may name (``"carbody acceleration [g]"``) and their SI spelling
_LABELS = {"[in]": ("in", "[m]"), "[g]": ("g_thesis", "[m/s^2]")}


def _named_unit(key: str) -> str | None:
    """The unit a key names: ``..._mph`` (a speed), ``..._mph_per_s``, ``..._in``, ``..._lbin`` (lbf in),
    ``..._lbf``, ``..._per_in`` (a curvature), ``..._in_s2``, ``..._lbf_s2_in`` (a mass), ``acceleration..._g`` or
    ``acceleration_rms_g_<point>`` (an acceleration in the thesis's g)."""
    for suffix, (unit, _) in _SUFFIXES.items():
        if suffix != "_g" and key.endswith(suffix):
            return unit
    if key.startswith("acceleration") and (key.endswith("_g") or "_g_" in key):
        return "g_thesis"
    return None


@functools.lru_cache(maxsize=1)
def unit_registry():
    """pint's registry with railgen's one unit of its own: ``g_thesis`` = 386.4 in/s^2 (the thesis's g)."""
    import pint
    ureg = pint.UnitRegistry()
    ureg.define(f"g_thesis = {G_IN_S2} * inch / second ** 2")
    return ureg


def si_unit(unit: str) -> str:
    """The SI counterpart of a US (internal) unit expression: in -> m, lbf -> N, mph -> km/h, g_thesis -> m/s**2;
    s, rad, Hz and deg stay."""
    if unit in _SI_TOKENS:
        return _SI_TOKENS[unit].strip("()")
    return re.sub(r"[A-Za-z_]+", lambda m: _SI_TOKENS.get(m.group(0), m.group(0)), unit)


def _factor(unit: str, target: str) -> float:
    ureg = unit_registry()
    return float(ureg.Quantity(1.0, unit).to(target).magnitude)


def description_unit_system(raw: dict) -> str:
    """A description's own system: ``si`` when its quantities are written in metric units (m, mm, N, kg), else
    ``us`` (the SDP40's lbf and in, or bare numbers in the internal units)."""
    ureg = unit_registry()
    metric = imperial = 0
    for value in raw.get("parameters", {}).values():
        if not isinstance(value, str):
            continue
        try:
            q = ureg.Quantity(value)
        except Exception:                       # a parameter that names another one, or an expression
            continue
        if not hasattr(q, "units"):
            continue
        names = str(q.units)
        metric += any(u in names for u in ("meter", "newton", "gram"))
        imperial += any(u in names for u in ("inch", "foot", "pound", "mile"))
    return "si" if metric > imperial else "us"


def _state_unit(name: str, role, spaced: set) -> str:
    base = "in" if role.dof == "lateral" or (role.dof == "internal" and role.element in spaced) else "rad"
    return f"{base}/s" if role.rate else base


def model_units(model) -> dict:
    """The US (internal) unit of every state, nonlinearity input and equivalent gain of a generated model.

    States: lateral displacements in, yaw and roll angles rad, an internal (series spring-damper) state in its
    element's stroke unit; rates per second; the track inputs in and in/s.  A nonlinearity input has its
    element's stroke unit (in for a lateral element or one at a lateral spacing, else rad; the excursion in), per
    second for a Coulomb element (2.8), which acts on the slip rate.  A gain is its element's force (lbf, or lbf in
    for an angular input) per unit input; the wheel/rail geometry gains of (4.42)-(4.46) are dimensionless.

    Parameters
    ----------
    model : railgen.models.GeneratedModel
        With its description (:meth:`railgen.models.GeneratedModel.description_raw`), for the elements'
        directions.

    Returns
    -------
    dict
        ``{"states": {...}, "nonlinearity_inputs": {...}, "gains": {...}}``, name -> unit expression.
    """
    raw = model.description_raw() if hasattr(model, "description_raw") else {}
    elements = {e.get("name"): e for e in raw.get("elements", []) if isinstance(e, dict)}
    spaced = {n for n, e in elements.items() if "lateral_spacing" in e}
    states = {n: _state_unit(n, r, spaced) for n, r in zip(model.states, model.state_roles)}
    for u in model.manifest.get("inputs", []):                 # the track: u_i [in], u_i_dot [in/s]
        states[u] = "in/s" if u.endswith("_dot") else "in"
    z_units = {}
    for zname in model.nonlinearity_inputs:
        info = model.manifest.get("nonlinear_elements", {}).get(zname, {})
        if info.get("kind") == "wheel_rail_geometry":
            z_units[zname] = "in"                              # the excursion y - u
            continue
        el = elements.get(info.get("element"), {})
        base = "in" if el.get("direction") == "lateral" or "lateral_spacing" in el else "rad"
        z_units[zname] = f"{base}/s" if info.get("kind") == "coulomb" else base   # (2.8): on the slip rate
    gains = {}
    for zname, info in model.manifest.get("nonlinear_elements", {}).items():
        if info.get("kind") == "wheel_rail_geometry":
            continue
        u = z_units[zname]
        force = "lbf" if u.split("/")[0] == "in" else "lbf*in"
        gains[info["gain"]] = _per(force, u)
    coords = dict(zip(model.states, model.state_roles))
    for el in model.manifest.get("elements", []):
        rows_ = [r.removesuffix("_equation") for r in el.get("row_names", [])]
        forces = ["lbf" if coords.get(r) is not None and coords[r].dof == "lateral" else "lbf*in" for r in rows_]
        ins = [z_units.get(n) or states.get(n, "") for n in el["inputs"]]
        names = iter(el.get("gains", []))
        for f in forces:
            for u in ins:
                g = next(names, None)
                if g is not None:
                    gains[g] = _per(f, u)
        for c, f in zip(el.get("constants", []), forces):
            gains[c] = f
    return {"states": states, "nonlinearity_inputs": z_units, "gains": gains}


def _per(force: str, unit: str) -> str:
    """``force`` per ``unit`` as a unit expression (dimensionless when they are the same)."""
    if not unit:
        return force
    if force == "lbf*in" and unit == "in":
        return "lbf"
    return f"{force}/({unit})" if "/" in unit else f"{force}/{unit}"


def _internal_unit(mass: float, length: float, time: float) -> str:
    """The internal (lbf, in, s) unit of a quantity of dimension M^a L^b T^c: lbf^a in^(b-a) s^(c+2a)."""
    parts = [(u, e) for u, e in (("lbf", mass), ("in", length - mass), ("s", time + 2 * mass)) if e]
    return "*".join(u if e == 1 else f"{u}**{e:g}" for u, e in parts)


def parameter_units(model) -> dict:
    """The internal unit of every parameter of a model, from the quantities its description writes (a per-axle
    parameter ``kpy_2`` from its stem's entry); parameters given as bare numbers are dimensionless (angles in rad,
    ratios) and have no entry.

    Parameters
    ----------
    model : railgen.models.GeneratedModel

    Returns
    -------
    dict
        Parameter name -> unit expression (``lbf/in``, ``lbf*in*s``, ...).
    """
    raw = model.description_raw().get("parameters", {})
    ureg = unit_registry()
    out = {}
    for name in model.parameter_names:
        value = raw.get(name, raw.get(name.rsplit("_", 1)[0]) if "_" in name else None)
        if isinstance(value, list):
            value = value[0] if value else None
        if not isinstance(value, str):
            continue
        try:
            q = ureg.Quantity(value)
        except Exception:                       # an expression of other parameters
            continue
        dim = getattr(q, "dimensionality", {})
        unit = _internal_unit(dim.get("[mass]", 0), dim.get("[length]", 0), dim.get("[time]", 0))
        if unit:
            out[name] = unit
    return out


def sensitivity_units(record: dict, model) -> dict:
    """The US (internal) unit of every number of a sensitivity record (:meth:`SLSensitivity.to_dict`): each
    output's value, each parameter's value, and each derivative (the output's unit per the parameter's); the
    normalized sensitivities p/y dy/dp are dimensionless.

    Parameters
    ----------
    record : dict
    model : railgen.models.GeneratedModel

    Returns
    -------
    dict
        Path -> unit expression, as :func:`record_units`.
    """
    z = model_units(model)["nonlinearity_inputs"]
    pu = parameter_units(model)
    pu["track:A_a"] = "in**2/ft"               # the FRA amplitude of (2.9): in^2 rad/ft
    for p in record.get("parameters", {}):
        if _named_unit(p):
            pu[p] = _named_unit(p)

    def output_unit(o: str):
        if o.startswith("rms:"):
            return z.get(o[4:]) or None
        if o.startswith("acceleration_rms_g:"):
            return "g_thesis"
        return {"mode_real": "1/s", "mode_frequency_hz": "Hz"}.get(o) or _named_unit(o)

    out = {}
    for p, v in record.get("parameters", {}).items():
        if pu.get(p):
            out[f"parameters.{p}"] = pu[p]
    for o, d in record.get("outputs", {}).items():
        uo = output_unit(o)
        if uo:
            out[f"outputs.{o}.value"] = uo
        for p in d.get("derivatives", {}):
            up = pu.get(p)
            if uo or up:
                out[f"outputs.{o}.derivatives.{p}"] = f"({uo or 1})/({up})" if up else uo
    for k, v in record.get("inputs", {}).items():
        u = _leaf_unit(["inputs"], k, {"nonlinearity_inputs": {}, "states": {}, "gains": {}})
        if u and isinstance(v, (int, float, list)):
            out[f"inputs.{k}"] = u
    return out


def _leaf_unit(path: list, key: str, units: dict) -> str | None:
    parent = path[-1] if path else ""
    if _named_unit(key):
        return _named_unit(key)
    if parent == "acceleration_psd_g":
        return "g_thesis**2/Hz"
    if _named_unit(parent):
        return _named_unit(parent)
    if key.endswith("_hz"):
        return "Hz"
    if key.endswith("_deg"):
        return "deg"
    z, s, g = units["nonlinearity_inputs"], units["states"], units["gains"]
    if parent in ("rms", "means", "mean", "rms_ci90", "mean_ci90", "peak") and key in z:
        return z[key] or None
    if parent in ("rms_states", "mean_states", "body_states") and key in s:
        return s[key]
    if parent == "psd" and key in z:
        return f"({z[key]})**2/Hz"
    if parent == "gains" and key in g:
        return g[key] or None
    for prefix in ("rms_", "sl_rms_"):                        # a table's columns: rms_excursion_1, ...
        if key.startswith(prefix) and key[len(prefix):] in z:
            return z[key[len(prefix):]] or None
    if key.startswith("real_"):
        return "1/s"
    if key == "A_a":
        return "in**2/ft"                                     # the FRA amplitude of (2.9): in^2 rad/ft
    if key == "real":
        return "1/s"
    if key == "imag":
        return "rad/s"
    if key == "sigma_low":
        return "rad/s"
    if parent == "inputs" and (key.endswith("_s") or key == "dt"):
        return "s"                                             # durations, steps
    if parent == "inputs" and key == "flange_clearance":
        return "in"
    return None


def record_units(record: dict, model) -> dict:
    """The US (internal) unit of every physical number of a result's record, by path.

    Parameters
    ----------
    record : dict
        A result's ``to_dict()`` (statlin, stability sweep, simulation summary), in the internal units.
    model : railgen.models.GeneratedModel
        The model it is of (for the units of its states, inputs and gains).

    Returns
    -------
    dict
        Path (``rms.excursion_1``, ``least_damped[].real``, ``modes.kinematic_truck_1.real``) -> unit expression.
        A list of numbers has one entry, for all its items.
    """
    units = model_units(model)
    out: dict = {}

    def walk(obj, path: list, keys: list):
        if isinstance(obj, dict):
            if path and path[-1] == "mode_shape":
                _mode_shape(obj, keys, units["states"], out)
                return
            row = _row_unit(obj, units["nonlinearity_inputs"])
            for k, v in obj.items():
                if k == "units":
                    continue
                if row and _number(v) and not k.endswith(_ROW_DIMENSIONLESS):
                    out[".".join(keys + [str(k)])] = row
                    continue
                walk(v, path + [str(k)], keys + [str(k)])
        elif isinstance(obj, (list, tuple)):
            if any(isinstance(v, dict) for v in obj):
                for j, v in enumerate(obj):
                    if isinstance(v, dict):
                        walk(v, path, _item_keys(keys, j, v))
            elif obj and path:
                u = _leaf_unit(path[:-1], path[-1], units)
                if u:
                    out[".".join(keys)] = u
        elif isinstance(obj, (int, float)) and not isinstance(obj, bool) and path:
            u = _leaf_unit(path[:-1], path[-1], units)
            if u:
                out[".".join(keys)] = u
    walk(record, [], [])
    return out


# the numbers of a long-format table row that are not in its quantity's unit
_ROW_DIMENSIONLESS = ("_pct", "seed", "ratio", "iterations")


def _row_unit(row: dict, z_units: dict) -> str | None:
    """The unit of a long-format table row's numbers: the one its ``quantity`` names (a nonlinearity input, or a
    label ending in ``[in]`` or ``[g]``)."""
    q = row.get("quantity")
    if not isinstance(q, str):
        return None
    if q in z_units:
        return z_units[q] or None
    return next((u for label, (u, _) in _LABELS.items() if q.endswith(label)), None)


def _item_keys(keys: list, j: int, item: dict) -> list:
    """The path of a list's item: ``name[]`` for records of one kind, ``name[j]`` for long-format table rows (each
    row its quantity's unit)."""
    tag = f"[{j}]" if isinstance(item.get("quantity"), str) else "[]"
    return keys[:-1] + [keys[-1] + tag] if keys else [tag]


def _mode_shape(shape: dict, keys: list, states: dict, out: dict) -> None:
    """A mode shape's magnitudes are relative to its largest component (magnitude 1, phase 0): each is in its
    coordinate's unit per the reference's."""
    ref = next((k for k, v in shape.items() if isinstance(v, dict) and v.get("magnitude") == 1.0), None)
    for k, v in shape.items():
        if not isinstance(v, dict):
            continue
        out[".".join(keys + [k, "phase_deg"])] = "deg"
        if ref is not None and states.get(k) != states.get(ref):
            out[".".join(keys + [k, "magnitude"])] = f"({states.get(k)})/({states.get(ref)})"


def _renamed(key: str, system: str) -> str:
    if system == "si" and _named_unit(key):
        for suffix, (_, si) in _SUFFIXES.items():
            if key.endswith(suffix):
                return key[: -len(suffix)] + si
        if key.startswith("acceleration") and "_g_" in key:
            return key.replace("_g_", "_m_s2_", 1)
    return key


def speed_in(system: str):
    """The unit of vehicle speeds in a system and the conversion from mph: ``("mph", identity)`` or
    ``("km/h", f)``."""
    if system == "us":
        return "mph", (lambda v: v)
    f = _factor("mph", "km/h")
    return "km/h", (lambda v: v * f)


def curving_units(system: str) -> dict:
    """The units a curving table prints in a system, with the conversions from the internal ones: ``length``
    (displacements: in or mm), ``length_long`` (radii: in or m), ``speed``, ``acceleration`` (in/s^2 or m/s^2),
    ``force`` (lbf or kN), ``wear`` (the wear number T gamma: lbf or N); ``to_<name>`` the conversion of each."""
    if system == "us":
        same = (lambda v: v)
        return {"length": "in", "length_long": "in", "speed": "mph", "acceleration": "in/s^2", "force": "lbf",
                "wear": "lbf", "to_length": same, "to_long": same, "to_speed": same, "to_acceleration": same,
                "to_force": same, "to_wear": same}
    f_mm, f_m, f_a, f_kn = (_factor(a, b) for a, b in (("in", "mm"), ("in", "m"), ("in/s**2", "m/s**2"),
                                                        ("lbf", "kN")))
    _, speed = speed_in("si")
    return {"length": "mm", "length_long": "m", "speed": "km/h", "acceleration": "m/s^2", "force": "kN", "wear": "N",
            "to_length": lambda v: v * f_mm, "to_long": lambda v: v * f_m, "to_speed": speed,
            "to_acceleration": lambda v: v * f_a, "to_force": lambda v: v * f_kn,
            "to_wear": lambda v: v * f_kn * 1000.0}


def rename_path(path: str, system: str) -> str:
    """A record's path (US key names) as it reads in ``system``: ``inputs.speed_mph`` -> ``inputs.speed_km_h``."""
    return ".".join(_renamed(k, system) for k in path.split("."))


def in_units(record: dict, model, system: str = "us", units: dict | None = None) -> dict:
    """A result's record in a unit system, carrying the unit of each of its numbers.

    Parameters
    ----------
    record : dict
        A result's ``to_dict()`` in the internal units.
    model : railgen.models.GeneratedModel
    system : {"us", "si"}
        ``us``: the record as it is; ``si``: every physical number converted (by pint), the keys that name their
        unit renamed (``_mph`` -> ``_km_h``, ``_g`` -> ``_m_s2``).
    units : dict, optional
        The record's US units by path (default: :func:`record_units`; :func:`sensitivity_units` for a
        sensitivity record).

    Returns
    -------
    dict
        The record with ``units_system`` and ``units`` (path -> unit, paths with the renamed keys).
    """
    if system not in UNIT_SYSTEMS:
        raise ValueError(f"unknown unit system {system!r}; use one of {', '.join(UNIT_SYSTEMS)}")
    units = record_units(record, model) if units is None else units
    if system == "us":
        return {**record, "units_system": "us", **_face_units(units)}
    factors = {path: _factor(u, si_unit(u)) for path, u in units.items()}

    def convert(obj, keys: list):
        if isinstance(obj, dict):
            out = {_renamed(str(k), system): convert(v, keys + [str(k)]) for k, v in obj.items()}
            q = out.get("quantity")
            if isinstance(q, str):                                # a row label's unit: "... [in]" -> "... [m]"
                for label, (_, si) in _LABELS.items():
                    if q.endswith(label):
                        out["quantity"] = q[: -len(label)] + si
            return out
        if isinstance(obj, (list, tuple)):
            if any(isinstance(v, dict) for v in obj):
                return [convert(v, _item_keys(keys, j, v)) if isinstance(v, dict) else v for j, v in enumerate(obj)]
            f = factors.get(".".join(keys))
            return [v * f if f is not None and _number(v) else convert(v, keys) if isinstance(v, list) else v
                    for v in obj]
        f = factors.get(".".join(keys))
        return obj * f if f is not None and _number(obj) else obj
    out = convert({k: v for k, v in record.items() if k != "units"}, [])
    renamed = {rename_path(path, system): si_unit(u) for path, u in units.items()}
    return {**out, "units_system": "si", **_face_units(renamed)}


#: what a record's ``g`` is, said once in every record that uses it (``unit_definitions``)
G_DEFINITION = f"{G_IN_S2} in/s**2 (the thesis's acceleration of gravity, Appendix C listing; 9.81456 m/s**2)"


def _face_units(units: dict) -> dict:
    """The units map as a record shows it: the thesis's g written ``g`` (pint's ``g_thesis`` inside, as ``g`` is
    pint's gram), with its definition in ``unit_definitions`` when the record uses it."""
    shown = {path: re.sub(r"\bg_thesis\b", "g", u) for path, u in units.items()}
    used = any(re.search(r"\bg_thesis\b", u) for u in units.values())
    return {"units": shown, **({"unit_definitions": {"g": G_DEFINITION}} if used else {})}


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)
