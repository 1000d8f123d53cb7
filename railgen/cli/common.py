"""What every command shares: the user error, JSON output, the choice of model, speed ranges, case options."""
from __future__ import annotations

import argparse
import json

__all__ = ["CLIError", "DeprecatedOption", "json_safe", "add_units_option", "record_in_units", "quantity", "model_for",
           "vehicle_choice", "speed_range", "sl_options", "run_case", "add_case_options", "geometry_for",
           "given_options", "refuse_unused"]


class CLIError(Exception):
    """A user error: printed as one line on stderr, exit status 2."""


class DeprecatedOption(argparse.Action):
    """An old spelling of an option: works for one release, with a warning on stderr that names the new one."""

    def __init__(self, option_strings, dest, new: str, **kwargs):
        self.new = new
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        import warnings
        # FutureWarning: the category Python shows to end users by default
        warnings.warn(f"{parser.prog}: {option_string} is deprecated and will be removed in the next release; use "
                      f"{self.new}", FutureWarning, stacklevel=2)
        setattr(namespace, self.dest, values)


def json_safe(obj):
    """What ``--json`` prints: :func:`railgen.contract.json_ready` (non-finite floats as null, numpy as lists)."""
    from ..contract import json_ready
    return json_ready(obj)


def vehicle_choice(value: str | None, carbody: str | None = None):
    """The description and carbody variants a ``--vehicle`` names: ``half``/``full`` (the built-in SDP40), a
    built-in vehicle (``sdp40``, ``coach``: both variants unless ``carbody``), or a description TOML file."""
    from ..derivation.description import DescriptionError, builtin_description, load_description
    from ..models import BUILTIN_VEHICLES

    variants = (carbody,) if carbody else ("half", "full")
    if value is None:
        return builtin_description("sdp40"), variants
    if value in ("half", "full"):
        return builtin_description("sdp40"), (value,)
    if value in BUILTIN_VEHICLES:
        return builtin_description(value), variants
    if not value.endswith(".toml"):
        raise CLIError(f"--vehicle {value!r}: use half or full (the SDP40), a built-in vehicle "
                       f"({', '.join(BUILTIN_VEHICLES)}) or a description file (.toml)")
    try:
        return load_description(value), variants
    except DescriptionError as exc:
        raise CLIError(str(exc)) from None


def model_for(vehicle: str, carbody: str | None = None, level: str | None = None,
              creep_law: str | None = None):
    """The generated model a ``--vehicle`` (and ``--carbody``, ``--level``, ``--creep-law``) names, loaded and
    checked.

    The level and the creep law default to the description's (``[vehicle] level``, ``creep_law``).  A built-in
    vehicle's own model comes from the user cache or the package; its other levels and creep laws, and a
    description file's models (identified by the file's content), are generated into the user cache when there is
    none yet (or only a stale one).
    """
    from ..derivation.creep import creep_law as creep_law_of
    from ..models import BUILTIN_VEHICLES, ModelError, creep_law_suffix, load_model
    from ..contract import models_cache_dir

    if vehicle in ("half", "full"):
        vehicle, carbody = "sdp40", carbody or vehicle
    carbody = carbody or "half"
    if carbody not in ("half", "full"):
        raise CLIError(f"--carbody {carbody!r}: use half or full")
    description, _ = vehicle_choice(vehicle, carbody)
    level = level or description.level
    try:
        creep_law = creep_law_of(creep_law or description.creep_law).name
    except ValueError as exc:
        raise CLIError(f"--creep-law: {exc}") from None
    suffix = creep_law_suffix(creep_law)
    name = f"{description.name}_{carbody}_{level}{suffix}"
    if vehicle in BUILTIN_VEHICLES:
        try:
            return load_model(name)
        except ModelError as exc:
            if level == description.level and creep_law == description.creep_law:
                raise CLIError(str(exc)) from None
    else:
        try:
            model = load_model(name)
            if model.manifest["description_hash"] == description.text_hash:
                return model
        except ModelError:                 # none yet, or a stale one (StaleModelError): generate it below
            pass
    from ..derivation.generate import generate
    try:
        generate(description, (carbody,), level, models_cache_dir(), creep_law=creep_law)
        return load_model(name, folder=models_cache_dir())
    except (ValueError, ModelError) as exc:
        raise CLIError(str(exc)) from None


def geometry_for(args, model, required: bool | None = None):
    """The wheel/rail geometry of a command: ``--geometry``, else the vehicle's own (its description's
    ``[contact] geometry``, files read from the description's folder).

    Parameters
    ----------
    args : argparse.Namespace
    model : railgen.models.GeneratedModel
    required : bool, optional
        Whether a geometry must be found (default: when the model reads one).  A model at a linear-profile level
        (``linear_profile``, ``conical``) without --geometry gets its level's own profile, a table of its constants
        lambda, Delta, a1 (the suspension sees the table's roll; the wheelset equations assume the constants).

    Returns
    -------
    (table, str) or (None, None)
        The table (an array on the model's grid or a :class:`railgen.geometry.WheelRailTable`) and its label.
    """
    from ..studies.specs import geometry_from_spec
    spec = getattr(args, "geometry", None)
    level = model.manifest.get("level")
    if not spec and level in ("linear_profile", "conical"):
        # the level's own profile (A.8.17, A.8.20): its constants, so that the table's roll (which the suspension
        # sees) is the one the wheelset equations assume
        from ..solvers.simulation.simulate import linear_geometry_table
        P = dict(zip(model.parameter_names, model.parameters()))
        delta = 0.0 if level == "conical" else P["Delta"]
        return (linear_geometry_table(model, P["lambda"], delta, P["a1"]),
                f"the {level} level's own profile (lambda {P['lambda']:g}, Delta {delta:g}, a1 {P['a1']:g})")
    try:
        if spec:
            return geometry_from_spec(model, spec)
        description, _ = vehicle_choice(getattr(args, "vehicle", None), getattr(args, "carbody", None))
        if description.geometry:
            return geometry_from_spec(model, description.geometry, base=description.folder)
    except ValueError as exc:
        raise CLIError(f"--geometry: {exc}") from None
    if required is None:
        required = model.reads_geometry
    if required:
        raise CLIError(f"{model.name} reads the wheel/rail geometry and its description names none: give --geometry "
                       "(pair:WHEEL,RAIL, rsgeo:FILE, conical:LAMBDA, linear:LAMBDA,DELTA,A1, heumann, new_aar or "
                       "a .csv table), or add [contact] geometry = \"...\" to the description")
    return None, None


def given_options(args) -> set:
    """The options the user typed (their ``dest`` names), as :func:`railgen.cli._run` recorded them."""
    return set(getattr(args, "_given", ()))


def refuse_unused(args, unused: dict, why: str) -> None:
    """A CLIError naming the options of ``unused`` (dest -> option string) that the user gave but the command does
    not use."""
    given = given_options(args)
    bad = [opt for dest, opt in unused.items() if dest in given]
    if bad:
        raise CLIError(f"{', '.join(bad)}: {why}; leave {'it' if len(bad) == 1 else 'them'} out")


def sl_options(args, model=None) -> dict:
    o = {"gains": args.gains, "pdf": args.pdf, "track_class": track_of(args), "grid": args.grid,
         "scheme": args.scheme}
    if getattr(args, "route", None):
        o["route"] = args.route
    if getattr(args, "order", None) is not None:
        o["order"] = args.order
    if getattr(args, "geometry", None):
        from ..studies.specs import geometry_from_spec
        o["geometry"], _ = geometry_from_spec(model, args.geometry)
    elif model is not None:
        # a vehicle whose wheels are not the SDP40's gets its own geometry's describing functions (the Appendix D
        # tables, and the geometry recovered from them, are the SDP40's wheels and are refused for others)
        from ..solvers.sl.wheel_rail_gains import check_tables_fit
        try:
            check_tables_fit(model.parameter_of("half_gauge"), model.parameter_of("rolling_radius"), args.gains)
        except ValueError:
            table, _ = geometry_for(args, model, required=False)
            if table is not None:
                o["geometry"] = table
    return o


def track_of(args):
    """The track input of ``--track`` (any :data:`railgen.solvers.simulation.track.TRACK_SPECS`), else ``--track-class``."""
    spec = getattr(args, "track", None)
    if not spec:
        return args.track_class
    from ..solvers.simulation.track import track_input
    try:
        return track_input(spec)
    except (ValueError, OSError) as exc:
        raise CLIError(f"--track {spec!r}: {exc}") from None


def add_units_option(p) -> None:
    """``--units si|us``: the system of every printed and JSON number (default: the description's own)."""
    p.add_argument("--units", choices=("si", "us"), help="the units of what is printed and of the JSON: si (m, N, "
                   "rad, km/h, m/s^2) or us (in, lbf, rad, mph, g = 386.4 in/s^2 as in the thesis); default: the vehicle description's own (us for "
                   "the SDP40, si for the coach)")


def record_in_units(args, model, record: dict) -> dict:
    """A result's record in the system of ``--units`` (default: the description's own), carrying its units
    (:func:`railgen.units.in_units`)."""
    from ..units import description_unit_system, in_units
    system = getattr(args, "units", None) or description_unit_system(model.description_raw())
    return in_units(json_safe(record), model, system)


def quantity(record: dict, path: str, fmt: str = ".5g") -> str:
    """A number of a record with its unit (``0.1264 in``, ``64.37 km/h``): ``path`` as in the record's ``units``
    but with the US key names (``inputs.speed_mph``); the SI names are found from them."""
    from ..units import rename_path
    path = rename_path(path, record.get("units_system", "us"))
    obj = record
    for k in path.split("."):
        obj = obj[k]
    unit = record.get("units", {}).get(path, "")
    return f"{obj:{fmt}}" + (f" {unit}" if unit else "")


def run_case(args, solve):
    """Run an analysis on the chosen model; a ValueError is a user error.  Returns (model, result, dict): the
    dict in the units of ``--units``."""
    model = model_for(args.vehicle, getattr(args, "carbody", None), getattr(args, "level", None),
                      getattr(args, "creep_law", None))
    try:
        result = solve(model)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    out = result.to_dict()
    out["inputs"]["vehicle"] = args.vehicle
    if getattr(args, "geometry", None):
        out["inputs"]["geometry"] = args.geometry
    out = record_in_units(args, model, out)
    if args.json:
        print(json.dumps(out, indent=2))
    return model, result, out


def floats(text: str, option: str) -> list:
    """A comma-separated list of numbers from an option, or a CLIError naming the option."""
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise CLIError(f"{option} {text!r}: expected comma-separated numbers") from None
    if not vals:
        raise CLIError(f"{option} {text!r}: an empty list")
    return vals


def speed_range(text: str) -> list:
    """The speeds [mph] of ``--speeds-mph``: START:STOP:STEP, or a comma-separated list of increasing speeds."""
    import numpy as np
    if "," in str(text):
        vals = floats(text, "--speeds-mph")
        if any(v <= 0 for v in vals) or any(b <= a for a, b in zip(vals, vals[1:])):
            raise CLIError(f"--speeds-mph {text!r}: the speeds must be positive and increasing")
        return vals
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise CLIError(f"--speeds-mph {text!r}: expected START:STOP:STEP (e.g. 30:130:5) or a list (40,60,80)") \
            from None
    if step <= 0 or hi < lo or lo <= 0:
        raise CLIError(f"--speeds-mph {text!r}: an empty or invalid speed range (START > 0, STOP >= START, "
                       "STEP > 0)")
    return list(np.round(np.arange(lo, hi + step / 2, step), 10))


def _units():
    from ..units import unit_registry
    return unit_registry()


def speed_in_mph(text: str, option: str = "--speed") -> float:
    """A speed given as a quantity (``160km/h``, ``45m/s``, ``100mph``; pint parses it) in mph, rounded to 1e-9 mph
    so that the same speed in any unit gives the same number."""
    import pint
    try:
        q = _units().Quantity(str(text).strip())
    except (pint.errors.PintError, ValueError, TypeError, AttributeError, SyntaxError):
        raise CLIError(f"{option} {text!r}: not a quantity; give a number with a unit, e.g. 160km/h, 45m/s, "
                       "100mph") from None
    if not isinstance(q, pint.Quantity) or q.dimensionless:
        raise CLIError(f"{option} {text!r}: give the unit, e.g. 160km/h, 45m/s or 100mph")
    try:
        return round(float(q.to("mph").magnitude), 9)
    except pint.errors.DimensionalityError:
        raise CLIError(f"{option} {text!r}: {q.units} is not a speed; give e.g. 160km/h, 45m/s or 100mph") from None


def speeds_in_mph(text: str, option: str = "--speeds") -> str:
    """A speed range START:STOP:STEP, or a list A,B,C, with a unit after it (``80:200:10km/h``, ``20,60,100m/s``)
    as the same speeds in mph (the form of ``--speeds-mph``)."""
    import re
    m = re.fullmatch(r"\s*([-+0-9.eE]+):([-+0-9.eE]+):([-+0-9.eE]+)\s*([^\s:,].*)", str(text))
    if m:
        unit = m.group(4)
        lo, hi, step = (speed_in_mph(f"{v} {unit}", option) for v in m.groups()[:3])
        return f"{lo!r}:{hi!r}:{step!r}"
    m = re.fullmatch(r"\s*((?:[-+0-9.eE]+,)+[-+0-9.eE]+)\s*([^\s:,].*)", str(text))
    if m:
        return ",".join(repr(speed_in_mph(f"{v} {m.group(2)}", option)) for v in m.group(1).split(","))
    raise CLIError(f"{option} {text!r}: expected START:STOP:STEP followed by a unit, e.g. 80:200:10km/h (or a list "
                   "A,B,C followed by a unit, e.g. 20,60,100m/s)")


class _SpeedAction(argparse.Action):
    convert = staticmethod(speed_in_mph)

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            setattr(namespace, self.dest, self.convert(values, option_string))
        except CLIError as exc:
            raise argparse.ArgumentError(self, str(exc).split(": ", 1)[-1]) from None


class _SpeedsAction(_SpeedAction):
    convert = staticmethod(speeds_in_mph)


def add_speed_options(p, required: bool) -> None:
    """``--speed-mph`` or ``--speed QUANTITY`` (any unit pint knows), both into ``speed_mph``."""
    g = p.add_mutually_exclusive_group(required=required)
    g.add_argument("--speed-mph", type=float, dest="speed_mph", help="the speed [mph]")
    g.add_argument("--speed", action=_SpeedAction, dest="speed_mph", metavar="QUANTITY",
                   help="the speed with its unit, e.g. 160km/h, 45m/s, 100mph")


def add_speeds_options(p, default: str) -> None:
    """``--speeds-mph START:STOP:STEP`` or ``--speeds START:STOP:STEPunit``, both into ``speeds_mph``."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("--speeds-mph", default=default, dest="speeds_mph",
                   help=f"START:STOP:STEP [mph] (default {default})")
    g.add_argument("--speeds", action=_SpeedsAction, dest="speeds_mph", metavar="RANGE",
                   help="START:STOP:STEP with a unit, e.g. 80:200:10km/h")


def add_case_options(p, speed: bool):
    p.add_argument("--vehicle", default="half", help="half (default) or full: the SDP40; or a built-in vehicle "
                   "(sdp40, coach) or a description file, with --carbody")
    p.add_argument("--carbody", choices=("half", "full"), help="the carbody variant of --vehicle (default half)")
    p.add_argument("--gains", default="heumann", help="the wheel/rail gain tables of Appendix D: heumann (default) "
                   "or new_aar (the SDP40's wheels; for another vehicle give --geometry)")
    p.add_argument("--profile", dest="gains", action=DeprecatedOption, new="--gains", help=argparse.SUPPRESS)
    p.add_argument("--pdf", default="gaussian", help="density of the inputs to the nonlinearities: gaussian "
                   "(default), trapezoidal, trapezoidal_gaussian or a registered density")
    p.add_argument("--track-class", type=int, default=6, help="FRA class 1-6 (default 6)")
    p.add_argument("--track", help="the track input, instead of --track-class: fra:N, erri:low, erri:high (ERRI "
                   "B176), psd:FILE (a PSD table) or measured:FILE (a measured track geometry file's spectrum)")
    p.add_argument("--grid", default="thesis", choices=("thesis", "dense"),
                   help="frequency grid: thesis (default; 0.4-10 Hz, 50 log points, trapezoidal, Chapter 5) or "
                   "dense (0.05-40 Hz, 801 points, with its quadrature error)")
    p.add_argument("--thesis-grid", dest="grid", action="store_const", const="thesis",
                   help="the same as --grid thesis (the default)")
    p.add_argument("--scheme", default="newton", choices=("newton", "anderson", "thesis"),
                   help="how sigma = S(sigma) is solved: newton (default, exact Jacobian), anderson, or thesis "
                   "(the listing's (4.26)-(4.27))")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--start-mph", type=float, default=30.0,
                   help="speed where the branch of fixed points starts (default 30 mph); higher speeds are reached "
                   "by continuation")
    g.add_argument("--start-speed", action=_SpeedAction, dest="start_mph", metavar="QUANTITY",
                   help="the same with a unit, e.g. 50km/h")
    p.add_argument("--geometry", help="a wheel/rail geometry whose describing functions replace the Appendix D "
                   "tables: pair:WHEEL,RAIL[,GAUGE_MM[,R0_MM]], conical:LAMBDA, linear:LAMBDA,DELTA,A1 or a CSV table")
    p.add_argument("--level", help="wheelset equation level (default thesis): general, linear_creep, thesis, "
                   "small_angle, linear_profile or conical (generated into the user cache when needed)")
    p.add_argument("--creep-law", help="linear_kalker, heuristic_saturation (alias shen_hedrick_elkins, she) or "
                   "polach (level general); default the description's (linear_kalker for the built-in SDP40)")
    p.add_argument("--route", choices=("tables", "elements"),
                   help="how the equivalent gains are made: tables (the thesis level's describing functions; its "
                   "default) or elements (Gaussian gains of the generated wheel/rail elements by quadrature; every "
                   "level, the default off the thesis level)")
    p.add_argument("--order", type=int, help="elements route: the Gauss-Hermite order in an element's "
                   "non-polynomial inputs besides the excursion (default by the node budget)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", help="folder for the figures (PNG and SVG)")
    if speed:
        add_speed_options(p, required=True)


def lengths_in(text: str, option: str, unit: str) -> list:
    """A comma-separated list of lengths with their units (``1600m,800m``; pint parses each) in ``unit``, or a
    CLIError naming the option."""
    import pint
    out = []
    for part in str(text).split(","):
        try:
            q = _units().Quantity(part.strip())
            if not isinstance(q, pint.Quantity) or q.dimensionless:
                raise ValueError
            out.append(float(q.to(unit).magnitude))
        except (pint.errors.PintError, ValueError, TypeError, AttributeError, SyntaxError):
            raise CLIError(f"{option} {text!r}: {part.strip()!r} is not a length with its unit, e.g. 1600m") from None
    return out


def cant_of(text: str, base: str) -> float:
    """The cant angle [rad] from ``--cant``: a height of the outer rail (over ``--cant-base``) or an angle."""
    import pint
    from ..solvers.simulation.route import cant_angle
    ureg = _units()
    try:
        q = ureg.Quantity(str(text).strip())
    except (pint.errors.PintError, ValueError, TypeError, AttributeError, SyntaxError):
        raise CLIError(f"--cant {text!r}: give the outer rail's height with its unit (110mm) or an angle "
                       "(0.0734rad, 4.2deg)") from None
    if not isinstance(q, pint.Quantity):
        q = ureg.Quantity(float(q), "dimensionless")
    if q.check("[length]"):
        b = lengths_in(base, "--cant-base", "mm")[0]
        try:
            return cant_angle(float(q.to("mm").magnitude), b)
        except ValueError as exc:
            raise CLIError(f"--cant {text!r}: {exc}") from None
    if q.dimensionless and q.units != ureg.dimensionless:                  # an angle: rad, deg
        return float(q.to("radian").magnitude)
    raise CLIError(f"--cant {text!r}: give the outer rail's height with its unit (110mm) or an angle with its unit "
                   "(0.0734rad, 4.2deg)")
