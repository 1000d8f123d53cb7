"""Vehicle descriptions: a TOML file validated into typed objects.

One description holds a locomotive (or any carbody on trucks): its parameters with units, the carbody, one truck
design repeated at each truck centre, the wheelsets on each truck's axles, and the suspension elements between
bodies.  The half carbody and the full carbody come from the same description (:meth:`VehicleDescription.variant`):
the full carbody has all trucks, their bolsters and the carbody yaw; the half carbody has the first truck, half the
carbody mass and roll inertia, and no carbody yaw (docs/design.md, point 1).

Every error names the file, the entry and what is expected (:class:`DescriptionError`).
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from railgen.contract import BODY_KINDS, description_hash

from .contact_model import THESIS_CONTACT, ContactModel

__all__ = ["DescriptionError", "Element", "VehicleDescription", "load_description", "default_description",
           "builtin_description",
           "ELEMENT_KINDS", "BODY_KINDS", "VARIANTS", "parse_quantity"]

VARIANTS = ("half", "full")
#: the directions an element acts in: lateral, yaw and roll between the bodies' coordinates; ``longitudinal`` and
#: ``vertical`` elements are left/right pairs at a ``lateral_spacing`` b, whose strokes are b times the difference
#: of the bodies' yaw (roll) angles, so that a pair of springs k gives the yaw (roll) stiffness 2 k b^2
DIRECTIONS = ("lateral", "yaw", "roll", "longitudinal", "vertical")
SPACED_DIRECTIONS = ("longitudinal", "vertical")

# dimensions as exponents of (force, length, time); angles are dimensionless (rad)
_FORCE, _LENGTH, _TIME = "force", "length", "time"
DIMENSIONS = {
    "length": (0, 1, 0), "angle": (0, 0, 0), "dimensionless": (0, 0, 0), "force": (1, 0, 0),
    "mass": (1, -1, 2), "inertia": (1, 1, 2), "moment": (1, 1, 0),
    "lateral_stiffness": (1, -1, 0), "angular_stiffness": (1, 1, 0),
    "lateral_damping": (1, -1, 1), "angular_damping": (1, 1, 1),
    "force_length": (1, 1, 0), "force_length2": (1, 2, 0), "inverse_speed": (0, -1, 1),
    "pressure": (1, -2, 0), "acceleration": (0, 1, -2),
}

#: element kinds: their parameters and each parameter's dimension for a lateral (angular) element
ELEMENT_KINDS = {
    "spring": {"stiffness": ("lateral_stiffness", "angular_stiffness")},
    "damper": {"damping": ("lateral_damping", "angular_damping")},
    "deadband_spring": {"stiffness": ("lateral_stiffness", "angular_stiffness"), "clearance": ("length", "angle")},
    "hardening_spring": {"stiffness": ("lateral_stiffness", "angular_stiffness"),
                         "stiffness_outside": ("lateral_stiffness", "angular_stiffness"),
                         "linear_range": ("length", "angle")},
    "coulomb": {"breakout": ("force", "moment")},
    # a spring in series with a viscous damper: F = k (s - e) = c de/dt, e the damper's stroke (an internal state)
    "maxwell": {"stiffness": ("lateral_stiffness", "angular_stiffness"), "damping": ("lateral_damping",
                                                                                  "angular_damping")},
}


class DescriptionError(ValueError):
    """A vehicle description that cannot be used; the message names the file, the entry and what is expected."""

    def __init__(self, source: str, entry: str, message: str):
        super().__init__(f"{source}: [{entry}] {message}")
        self.source, self.entry = source, entry


def _units():
    """pint's registry: the one :func:`railgen.units.unit_registry` makes for the whole package (a registry costs
    a fifth of a second to make, and quantities of two registries do not mix)."""
    from railgen.units import unit_registry
    return unit_registry()


def _generic(q, source: str, entry: str) -> float:
    """Any quantity to the internal lb-in-s system by its own dimensions: M^a L^b T^c = F^a L^(b-a) T^(c+2a)."""
    ureg = _units()
    dim = q.dimensionality
    a, b, c = dim.get("[mass]", 0), dim.get("[length]", 0), dim.get("[time]", 0)
    if set(dim) - {"[mass]", "[length]", "[time]"}:
        raise DescriptionError(source, entry, f"{q} has units outside force, length, time and angle")
    return float(q.to(ureg.lbf**a * ureg.inch**(b - a) * ureg.second**(c + 2 * a)).magnitude)


def parse_quantity(value, dimension: str | None, source: str, entry: str) -> float:
    """Convert ``value`` (a number in internal units, or a string with a unit) to the internal lb-in-s-rad system.

    Raises
    ------
    DescriptionError
        When the string does not parse or its unit does not have the expected ``dimension``.
    """
    if isinstance(value, bool):
        raise DescriptionError(source, entry, f"expected a number or a quantity string, got {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise DescriptionError(source, entry, f"expected a number or a quantity string, got {value!r}")
    ureg = _units()
    try:
        q = ureg.Quantity(value)
    except Exception as exc:  # pint raises several types
        raise DescriptionError(source, entry, f"cannot read the quantity {value!r} ({exc})") from None
    if dimension is None:
        return _generic(q, source, entry)
    f, length, t = DIMENSIONS[dimension]
    target = ureg.lbf**f * ureg.inch**length * ureg.second**t
    try:
        return float(q.to(target).magnitude)
    except Exception:
        raise DescriptionError(source, entry, f"{value!r} does not convert to {dimension} "
                               f"(internal unit {target:~})") from None


@dataclass(frozen=True)
class Element:
    """One suspension element.

    Attributes
    ----------
    name : str
    kind : str
        One of :data:`ELEMENT_KINDS`.
    between : tuple of str
        The two body kinds; the stroke is the first's motion minus the second's.
    direction : str
        ``lateral``, ``yaw`` or ``roll``.
    heights : tuple of str
        Heights of the two attachment points above each body's c.g. (lateral elements), as parameter expressions.
    parameters : dict
        Role (e.g. ``stiffness``) -> parameter name.
    lateral_spacing : str or None
        For ``longitudinal`` and ``vertical`` elements: the parameter b, the lateral distance of each element of
        the left/right pair from the centre line.
    count : int
        Identical elements in parallel (per side, for a spaced pair).
    """

    name: str
    kind: str
    between: tuple
    direction: str
    heights: tuple
    parameters: dict
    lateral_spacing: str | None = None
    count: int = 1

    @property
    def nonlinear(self) -> bool:
        """True for the elements statistical linearization replaces by a gain."""
        return self.kind in ("deadband_spring", "hardening_spring", "coulomb")


@dataclass(frozen=True)
class VehicleDescription:
    """A validated vehicle description (see the module docstring).

    Attributes
    ----------
    name, title, level : str
    parameters : dict
        Name -> float or tuple of floats (per axle), internal units.
    carbody, truck, wheelset : dict
        Role -> parameter name (``truck`` also has ``centres`` and ``axles``: lists of position expressions).
    elements : tuple of Element
    source : str
        Where it was read from (for messages).
    builtin : bool
        A built-in vehicle of the package (checked against the package's description when loaded).
    creep_law : str
        The creep law its models have unless one is asked for (``[vehicle] creep_law``; default linear Kalker).
    gravity_roll : bool
        Whether the bodies' roll rows carry the gravitational (pendulum) stiffness of the static loads their
        vertical springs carry, from the heights those springs act at (``[vehicle] gravity_roll``; on unless the
        description says ``false``).
    gravity : str or None
        The parameter of the gravitational acceleration (``[vehicle] gravity``), needed with ``gravity_roll``.
    contact : ContactModel
        How the wheel/rail contact is modelled (``[contact]``; the thesis's by default).
    shear_modulus : str or None
        The parameter of the wheel/rail material's shear modulus G (``[contact] shear_modulus``), for creep
        coefficients from a table.
    geometry : str or None
        The vehicle's own wheel/rail geometry (``[contact] geometry``, a geometry specification such as
        ``rsgeo:FILE``, relative files read from the description's folder): the default of every analysis that
        needs one.
    text_hash : str
        SHA-256 of the canonical JSON of the description (for the generated models' manifest).
    """

    name: str
    title: str
    level: str
    parameters: dict
    carbody: dict
    truck: dict
    wheelset: dict
    elements: tuple
    source: str = "<description>"
    raw: dict = field(default_factory=dict, repr=False, compare=False)
    builtin: bool = False
    creep_law: str = "linear_kalker"
    gravity_roll: bool = False
    gravity: str | None = None
    contact: ContactModel = THESIS_CONTACT
    shear_modulus: str | None = None
    geometry: str | None = None

    @property
    def folder(self) -> Path | None:
        """The folder of the description's file (relative paths in it, such as its ``[contact] geometry``, are
        read from there); None for a built-in vehicle or a description not read from a file."""
        if self.builtin:
            return None
        p = Path(self.source)
        return p.parent if p.suffix == ".toml" and p.exists() else None

    @property
    def text_hash(self) -> str:
        """The description's identity: a hash of its content (:func:`railgen.contract.description_hash`)."""
        return description_hash(self.raw)

    def variant(self, carbody: str) -> "VehicleVariant":
        """The half- or full-carbody model of this vehicle."""
        if carbody not in VARIANTS:
            raise ValueError(f"unknown carbody variant {carbody!r}; use one of: {', '.join(VARIANTS)}")
        return VehicleVariant(self, carbody)


@dataclass(frozen=True)
class VehicleVariant:
    """A description with the half/full switch applied: which trucks, and the carbody's inertia factors."""

    description: VehicleDescription
    carbody_variant: str

    @property
    def n_trucks(self) -> int:
        return 1 if self.carbody_variant == "half" else len(self.description.truck["centres"])

    @property
    def carbody_yaw(self) -> bool:
        return self.carbody_variant == "full"

    @property
    def carbody_factor(self) -> float:
        """Share of the carbody mass and roll inertia the model carries (1/2 for the half carbody)."""
        return 0.5 if self.carbody_variant == "half" else 1.0

    @property
    def n_axles(self) -> int:
        return self.n_trucks * len(self.description.truck["axles"])


# --- loading and validation ----------------------------------------------------------------------------------------
_CARBODY_ROLES = {"mass": "mass", "roll_inertia": "inertia", "yaw_inertia": "inertia"}
_TRUCK_ROLES = {"mass": "mass", "roll_inertia": "inertia", "yaw_inertia": "inertia", "bolster_yaw_inertia": "inertia"}
_WHEELSET_ROLES = {"mass": "mass", "yaw_inertia": "inertia", "spin_inertia": "inertia", "axle_load": "force",
                   "half_gauge": "length", "rolling_radius": "length", "nominal_contact_angle": "angle",
                   "f11": "force", "f12": "force_length", "f22": "force_length2", "f33": "force",
                   "friction": "dimensionless", "flange_clearance": "length",
                   # Polach's creep law (optional; derivation/creep.py): reduction factors, falling friction
                   "polach_k_A": "dimensionless", "polach_k_S": "dimensionless", "polach_A": "dimensionless",
                   "polach_B": "inverse_speed"}
#: the optional [wheelset] entries
_WHEELSET_OPTIONAL = ("flange_clearance", "polach_k_A", "polach_k_S", "polach_A", "polach_B")


def _table(raw: dict, key: str, source: str) -> dict:
    value = raw.get(key)
    if not isinstance(value, dict):
        raise DescriptionError(source, key, f"missing table [{key}]")
    return value


def _parameter_refs(expr: str) -> list[str]:
    import re
    return re.findall(r"[A-Za-z_][A-Za-z_0-9]*", expr)


def _check_roles(table: dict, roles: dict, params_raw: dict, dims: dict, source: str, entry: str,
                 optional: tuple = ()) -> dict:
    out = {}
    for role, dim in roles.items():
        if role not in table:
            if role in optional:
                continue
            raise DescriptionError(source, entry, f"missing '{role}' (the name of a parameter, {dim})")
        name = table[role]
        if not isinstance(name, str) or name not in params_raw:
            raise DescriptionError(source, f"{entry}.{role}", f"parameter {name!r} is not defined in [parameters]")
        dims.setdefault(name, set()).add(dim)
        out[role] = name
    unknown = set(table) - set(roles) - {"centres", "axles"}
    if unknown:
        raise DescriptionError(source, entry, f"unknown entries {sorted(unknown)}; expected {sorted(roles)}")
    return out


#: a number followed by a name: a quantity such as ``0.3 m`` or ``300 mm`` inside a length expression
_NUMBER_NAME = r"(?<![A-Za-z_0-9.])(\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)\s*([A-Za-z_][A-Za-z_0-9]*)"


def _length_expression(v, params_raw: dict, source: str, entry: str, dims: dict | None = None) -> str:
    """A length as an expression of parameters and numbers with units (``"-(h2 - s2)"``, ``"a + l1 + 0.3 m"``),
    checked, with every quantity converted to inches: the expression the assembly reads."""
    import re
    if not isinstance(v, str):
        raise DescriptionError(source, entry, f"{v!r}: expected a length, a parameter expression string such as "
                               "\"-(h2 - s2)\" (numbers may carry a unit: \"a + 0.3 m\")")

    def convert(m):
        number, name = m.group(1), m.group(2)
        if name in params_raw:
            return f"{number}*{name}"                           # a number times a parameter
        try:
            inches = parse_quantity(f"{number} {name}", "length", source, entry)
        except DescriptionError:
            raise DescriptionError(source, entry, f"{v!r}: {number} {name} is neither a length (a number with a "
                                   f"unit) nor a number times a parameter of [parameters]") from None
        return f"({inches!r})"

    text = re.sub(_NUMBER_NAME, convert, v)
    numbers = r"(?<![A-Za-z_0-9.])(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
    for ref in _parameter_refs(re.sub(numbers, " ", text)):
        if ref not in params_raw:
            raise DescriptionError(source, entry, f"position {v!r} uses {ref!r}, not defined in [parameters] (nor "
                                   "a unit after a number: write a quantity as \"0.3 m\")")
        if dims is not None:
            dims.setdefault(ref, set()).add("length")
    return text


def _check_positions(values, params_raw: dict, source: str, entry: str, dims: dict | None = None) -> tuple:
    if not isinstance(values, list) or not values:
        raise DescriptionError(source, entry, "expected a non-empty list of positions (parameter expressions)")
    return tuple(_length_expression(v, params_raw, source, entry, dims) for v in values)


def parse_description(raw: dict, source: str = "<description>") -> VehicleDescription:
    """Validate a description already read from TOML (see :func:`load_description`)."""
    vehicle = _table(raw, "vehicle", source)
    for key in ("name",):
        if not isinstance(vehicle.get(key), str):
            raise DescriptionError(source, f"vehicle.{key}", "missing (a string)")
    params_raw = _table(raw, "parameters", source)
    dims: dict[str, set] = {}
    carbody = _check_roles(_table(raw, "carbody", source), _CARBODY_ROLES, params_raw, dims, source, "carbody")
    truck_raw = _table(raw, "truck", source)
    truck = _check_roles(truck_raw, _TRUCK_ROLES, params_raw, dims, source, "truck",
                         optional=("bolster_yaw_inertia",))
    truck["centres"] = _check_positions(truck_raw.get("centres"), params_raw, source, "truck.centres", dims)
    truck["axles"] = _check_positions(truck_raw.get("axles"), params_raw, source, "truck.axles", dims)
    contact, shear_modulus, geometry = _contact(raw, params_raw, dims, source)
    creep_table = contact.creep_coefficients == "table"
    wheelset = _check_roles(_table(raw, "wheelset", source), _WHEELSET_ROLES, params_raw, dims, source, "wheelset",
                            optional=_WHEELSET_OPTIONAL + (("f11", "f12", "f22", "f33") if creep_table else ()))

    elements = []
    names = set()
    if not isinstance(raw.get("elements", []), list):
        raise DescriptionError(source, "elements", "expected a list of element tables ([[elements]])")
    for k, e in enumerate(raw.get("elements", [])):
        entry = f"elements[{k}]" + (f" '{e.get('name')}'" if isinstance(e, dict) and e.get("name") else "")
        if not isinstance(e, dict):
            raise DescriptionError(source, entry, "expected a table")
        name = e.get("name")
        if not isinstance(name, str) or name in names:
            raise DescriptionError(source, entry, "needs a unique 'name'")
        names.add(name)
        kind = e.get("kind")
        if not isinstance(kind, str) or kind not in ELEMENT_KINDS:
            raise DescriptionError(source, f"{entry}.kind", f"unknown kind {kind!r}; known: {', '.join(ELEMENT_KINDS)}")
        between = e.get("between")
        if (not isinstance(between, list) or len(between) != 2
                or any(not isinstance(b, str) or b not in BODY_KINDS for b in between) or between[0] == between[1]):
            raise DescriptionError(source, f"{entry}.between", f"expected two different bodies of "
                                   f"{', '.join(BODY_KINDS)}; got {between!r}")
        if "bolster" in between and "bolster_yaw_inertia" not in truck:
            raise DescriptionError(source, f"{entry}.between", "connects to the bolster, but [truck] has no "
                                   "bolster_yaw_inertia (no bolster body)")
        pair = set(between)
        if pair not in ({"wheelset", "truck"}, {"truck", "carbody"}, {"truck", "bolster"}, {"bolster", "carbody"}):
            raise DescriptionError(source, f"{entry}.between", f"{between!r}: elements connect a wheelset to its "
                                   "truck, a truck to its bolster or carbody, or a bolster to the carbody")
        direction = e.get("direction")
        if not isinstance(direction, str) or direction not in DIRECTIONS:
            raise DescriptionError(source, f"{entry}.direction", f"expected one of {', '.join(DIRECTIONS)}")
        if direction in ("roll", "vertical") and "bolster" in between:
            raise DescriptionError(source, f"{entry}.direction", "the bolster has only a yaw degree of freedom")
        if direction != "yaw" and kind == "coulomb":
            raise DescriptionError(source, f"{entry}.kind", "coulomb elements act in yaw (the centreplate, 2.8)")
        if direction in ("roll", "vertical") and kind == "maxwell":
            raise DescriptionError(source, f"{entry}.kind", "maxwell elements act laterally, in yaw or "
                                   "longitudinally (a yaw damper)")
        spacing = e.get("lateral_spacing")
        if direction in SPACED_DIRECTIONS:
            if not isinstance(spacing, str):
                raise DescriptionError(source, f"{entry}.lateral_spacing", f"a {direction} element needs "
                                       "'lateral_spacing': a length (a parameter, or an expression such as "
                                       "\"a + l1\"), the distance of each element of the left/right pair from the "
                                       "centre line")
            try:
                spacing = _length_expression(spacing, params_raw, source, f"{entry}.lateral_spacing", dims)
            except DescriptionError as exc:
                raise DescriptionError(source, f"{entry}.lateral_spacing", f"a {direction} element needs "
                                       "'lateral_spacing': a length, the distance of each element of the left/right "
                                       f"pair from the centre line; {str(exc).split('] ', 1)[-1]}") from None
            if direction == "vertical" and "bolster" in between:
                raise DescriptionError(source, f"{entry}.direction", "the bolster has only a yaw degree of freedom")
        elif spacing is not None:
            raise DescriptionError(source, f"{entry}.lateral_spacing", f"only longitudinal and vertical elements "
                                   f"have a lateral spacing, not a {direction} one")
        count = e.get("count", 1)
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise DescriptionError(source, f"{entry}.count", f"expected a positive whole number of identical "
                                   f"elements in parallel, got {count!r}")
        if "heights" in e and direction not in ("lateral", "vertical"):
            raise DescriptionError(source, f"{entry}.heights", f"only lateral and vertical elements have heights "
                                   f"(where they act on each body), not a {direction} one")
        heights = e.get("heights", ["0", "0"])
        if direction in ("lateral", "vertical"):
            heights = _check_positions(heights, params_raw, source, f"{entry}.heights", dims)
            if len(heights) != 2:
                raise DescriptionError(source, f"{entry}.heights", "expected two heights, one per body")
        params = {}
        for role, (dim_lat, dim_ang) in ELEMENT_KINDS[kind].items():
            pname = e.get(role)
            if not isinstance(pname, str):
                raise DescriptionError(source, entry, f"missing '{role}' (a parameter name)")
            if pname not in params_raw:
                raise DescriptionError(source, f"{entry}.{role}", f"parameter {pname!r} is not defined in "
                                       "[parameters]")
            dims.setdefault(pname, set()).add(dim_lat if direction in ("lateral", *SPACED_DIRECTIONS) else dim_ang)
            params[role] = pname
        extra = set(e) - set(ELEMENT_KINDS[kind]) - {"name", "kind", "between", "direction", "heights",
                                                     "lateral_spacing", "count"}
        if extra:
            raise DescriptionError(source, entry, f"unknown entries {sorted(extra)} for a {kind}")
        elements.append(Element(name, kind, tuple(between), direction, tuple(heights), params, spacing, count))

    n_axles = len(truck["axles"])
    parameters = {}
    for pname, value in params_raw.items():
        dim = dims.get(pname, {None})       # an unreferenced parameter keeps its own dimensions
        if len(dim) > 1:
            raise DescriptionError(source, f"parameters.{pname}", f"used as {sorted(dim)}: one parameter, one "
                                   "dimension")
        (d,) = dim
        if isinstance(value, list):
            if len(value) != n_axles:
                raise DescriptionError(source, f"parameters.{pname}", f"a per-axle list needs {n_axles} values "
                                       f"(one per axle of the truck), got {len(value)}")
            parameters[pname] = tuple(parse_quantity(v, d, source, f"parameters.{pname}[{i}]")
                                      for i, v in enumerate(value))
        else:
            parameters[pname] = parse_quantity(value, d, source, f"parameters.{pname}")
        vals = parameters[pname] if isinstance(parameters[pname], tuple) else (parameters[pname],)
        if d in ("mass", "inertia") and any(v <= 0 for v in vals):
            raise DescriptionError(source, f"parameters.{pname}", f"a {d} must be positive, got {value!r}")
        if d in ("lateral_stiffness", "angular_stiffness", "lateral_damping", "angular_damping", "force_length2",
                 "inverse_speed") \
                and any(v < 0 for v in vals):
            raise DescriptionError(source, f"parameters.{pname}", f"a {d.replace('_', ' ')} cannot be negative")
    level = vehicle.get("level", "thesis")
    if not isinstance(level, str):
        raise DescriptionError(source, "vehicle.level", f"expected the name of a level (a string), got {level!r}")
    creep_law = _vehicle_creep_law(vehicle, source)
    if contact.needs_general and level != "general":
        raise DescriptionError(source, "contact", f"creep coefficients or contact points that follow a table need "
                               f"level = \"general\" in [vehicle] (the levels below assume the thesis's contact); "
                               f"the description has level {level!r}")
    gravity_roll, gravity = _gravity(vehicle, params_raw, dims, elements, source)
    if gravity_roll:
        for k, e in enumerate(raw.get("elements", [])):
            if e.get("direction") == "vertical" and e.get("kind") == "spring" and "heights" not in e:
                raise DescriptionError(source, f"elements[{k}] '{e.get('name')}'.heights", "with gravity_roll (on "
                                       "unless [vehicle] says gravity_roll = false) a vertical spring says where it "
                                       "acts: heights = [its height above the first body's c.g., above the "
                                       "second's], for the roll moments of the static load it carries")
    unknown = set(vehicle) - {"name", "title", "level", "creep_law", "gravity_roll", "gravity"}
    if unknown:
        raise DescriptionError(source, "vehicle", f"unknown entries {sorted(unknown)}; expected name, title, level, "
                               "creep_law, gravity_roll, gravity")
    return VehicleDescription(name=vehicle["name"], title=vehicle.get("title", vehicle["name"]), level=level,
                              parameters=parameters, carbody=carbody, truck=truck, wheelset=wheelset,
                              elements=tuple(elements), source=source, raw=raw, creep_law=creep_law,
                              gravity_roll=gravity_roll, gravity=gravity, contact=contact,
                              shear_modulus=shear_modulus, geometry=geometry)


def _vehicle_creep_law(vehicle: dict, source: str) -> str:
    """``[vehicle] creep_law``: the creep law of the vehicle's models unless one is asked for."""
    from .creep import CREEP_LAW_ALIASES, CREEP_LAWS
    law = vehicle.get("creep_law", "linear_kalker")
    if not isinstance(law, str) or CREEP_LAW_ALIASES.get(law, law) not in CREEP_LAWS:
        raise DescriptionError(source, "vehicle.creep_law", f"unknown creep law {law!r}; known: "
                               f"{', '.join(CREEP_LAWS)}")
    return CREEP_LAW_ALIASES.get(law, law)


def _contact(raw: dict, params_raw: dict, dims: dict, source: str):
    """``[contact]``: the :class:`ContactModel`, the shear modulus parameter and the vehicle's own geometry."""
    table = raw.get("contact", {})
    if not isinstance(table, dict):
        raise DescriptionError(source, "contact", "expected a table [contact]")
    known = ("creep_coefficients", "shear_modulus", "spin_moment", "contact_position", "roll_lever", "geometry")
    unknown = set(table) - set(known)
    if unknown:
        raise DescriptionError(source, "contact", f"unknown entries {sorted(unknown)}; expected {', '.join(known)}")
    try:
        contact = ContactModel(creep_coefficients=table.get("creep_coefficients", "constant"),
                               spin_moment=table.get("spin_moment", True),
                               contact_position=table.get("contact_position", "nominal"),
                               roll_lever=table.get("roll_lever", "exact"))
    except ValueError as exc:
        raise DescriptionError(source, "contact", str(exc)) from None
    G = table.get("shear_modulus")
    if contact.creep_coefficients == "table":
        if not isinstance(G, str) or G not in params_raw:
            raise DescriptionError(source, "contact.shear_modulus", "creep coefficients from a table need "
                                   "'shear_modulus': the name of a parameter (a pressure, e.g. \"82.7 GPa\"), the "
                                   "wheel/rail material's shear modulus G of Kalker's coefficients")
        dims.setdefault(G, set()).add("pressure")
    elif G is not None:
        raise DescriptionError(source, "contact.shear_modulus", "only creep_coefficients = \"table\" uses a shear "
                               "modulus (the constant coefficients are the description's f11..f33)")
    geometry = table.get("geometry")
    if geometry is not None and (not isinstance(geometry, str) or not geometry):
        raise DescriptionError(source, "contact.geometry", "expected a geometry specification (a string such as "
                               "\"rsgeo:FILE\" or \"pair:WHEEL,RAIL\")")
    return contact, G, geometry


def _gravity(vehicle: dict, params_raw: dict, dims: dict, elements: list, source: str):
    """``[vehicle] gravity_roll`` (default on) and ``gravity``; with gravity_roll, every vertical spring must say
    the heights it acts at."""
    on = vehicle.get("gravity_roll", True)
    if not isinstance(on, bool):
        raise DescriptionError(source, "vehicle.gravity_roll", f"expected true or false, got {on!r}")
    g = vehicle.get("gravity")
    if not on:
        if g is not None and (not isinstance(g, str) or g not in params_raw):
            raise DescriptionError(source, "vehicle.gravity", f"parameter {g!r} is not defined in [parameters]")
        if isinstance(g, str):
            dims.setdefault(g, set()).add("acceleration")
        return False, g
    if not isinstance(g, str) or g not in params_raw:
        raise DescriptionError(source, "vehicle.gravity", "gravity_roll (on unless [vehicle] says gravity_roll = "
                               "false) needs 'gravity': the name of a parameter, the gravitational acceleration "
                               "(e.g. g = \"9.81 m/s^2\"), for the weights the vertical springs carry")
    dims.setdefault(g, set()).add("acceleration")
    springs = [e for e in elements if e.direction == "vertical" and e.kind == "spring"]
    if not springs:
        raise DescriptionError(source, "vehicle.gravity_roll", "no vertical spring carries the bodies: give the "
                               "vertical springs (direction = \"vertical\", with lateral_spacing and heights) or "
                               "set gravity_roll = false")
    return True, g


def load_description(path) -> VehicleDescription:
    """Read and validate a vehicle description TOML file.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    VehicleDescription

    Raises
    ------
    DescriptionError
        With the file, the entry and what is expected.
    """
    path = Path(path)
    try:
        raw = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise DescriptionError(str(path), "file", "not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise DescriptionError(str(path), "file", f"not valid TOML: {exc}") from None
    return parse_description(raw, str(path))


def builtin_description(name: str = "sdp40") -> VehicleDescription:
    """A built-in vehicle's description (:data:`railgen.models.BUILTIN_VEHICLES`).

    Parameters
    ----------
    name : {"sdp40", "coach"}
        ``sdp40``: the EMD SDP40 locomotive (the Appendix C deck of the seed); ``coach``: a passenger coach on two
        two-axle bogies (parameters cited in its file).

    Returns
    -------
    VehicleDescription
        Marked ``builtin``: its models are checked against the package's description.
    """
    from dataclasses import replace

    from railgen.models import BUILTIN_VEHICLES, builtin_description_raw
    return replace(parse_description(builtin_description_raw(name), BUILTIN_VEHICLES[name]), builtin=True)


def default_description() -> VehicleDescription:
    """The built-in EMD SDP40 locomotive (the Appendix C deck of the seed)."""
    return builtin_description("sdp40")
