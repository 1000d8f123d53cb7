"""``railgen equations``, ``levels``, ``generate`` and ``models``: the derivation and the generated models."""
from __future__ import annotations

import argparse
import json

from .common import CLIError, vehicle_choice


def _cmd_equations(args: argparse.Namespace) -> int:
    from ..derivation.compare import FORMATS, diff_levels, format_equations
    from ..derivation.levels import LEVELS, derive, level

    if args.format not in FORMATS:
        raise CLIError(f"--format {args.format!r} is not known; use one of: {', '.join(FORMATS)}")
    names = args.diff if args.diff else [args.level]
    for name in names:
        try:
            level(name)
        except ValueError:
            raise CLIError(f"unknown level {name!r}; known levels: {', '.join(LEVELS)}") from None
    if args.diff:
        d = diff_levels(*args.diff)
        print(json.dumps(d.to_dict(), indent=2) if args.json else d.format(args.format))
        return 0
    eqs = derive(args.level)
    if args.json:
        out = {"level": eqs.level.name, "equations": eqs.level.equations,
               "lateral": str(eqs.equations()["lateral"]), "yaw": str(eqs.equations()["yaw"]),
               "definitions": {str(k): str(v) for k, v in eqs.definitions.items()},
               "track_inputs": {k: str(v) for k, v in eqs.track_inputs.items()},
               "assumptions": [a.name for a in eqs.level.all_assumptions()]}
        print(json.dumps(out, indent=2))
    else:
        print(format_equations(eqs, args.format), end="")
    return 0


def _cmd_levels(args: argparse.Namespace) -> int:
    from ..derivation.levels import LEVELS

    for lv in LEVELS.values():
        parent = f" <- {lv.parent}" if lv.parent else ""
        print(f"{lv.name:15s} {lv.equations:15s} {lv.title}{parent}")
    return 0


def _cmd_generate(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    from ..contract import models_cache_dir
    from ..models import BUILTIN_VEHICLES, check_model, default_model_name, generated_dir, list_models

    if args.check:
        folder = Path(args.out) if args.out else generated_dir()
        manifests = list_models(folder) if folder.is_dir() else []
        stale = 0
        present = {m["model"] for m in manifests}
        if not args.out:                   # the package ships the built-in vehicles' models
            from ..derivation.description import builtin_description
            for vehicle in BUILTIN_VEHICLES:
                d = builtin_description(vehicle)
                for variant in ("half", "full"):
                    name = default_model_name(variant, d.level, vehicle, d.creep_law)
                    if name not in present:
                        print(f"{name}: missing; generate it with: railgen generate --vehicle {vehicle} "
                              f"--carbody {variant} --out {folder}")
                        stale += 1
        for m in manifests:
            problems = check_model(m, folder / m["model"])
            if problems:
                stale += 1
                print(f"{m['model']}: stale: {'; '.join(problems)}")
            else:
                print(f"{m['model']}: up to date")
        return 1 if stale else 0
    from ..derivation.creep import creep_law as creep_law_of
    from ..derivation.generate import generate
    from ..derivation.levels import LEVELS

    if args.level is not None and args.level not in LEVELS:
        raise CLIError(f"unknown level {args.level!r}; known levels: {', '.join(LEVELS)}")
    description, variants = vehicle_choice(args.vehicle, args.carbody)
    t0 = time.perf_counter()
    creep_law = args.creep_law or description.creep_law
    try:
        creep_law = creep_law_of(creep_law).name
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    out = Path(args.out) if args.out else models_cache_dir()
    level = args.level or description.level
    todo = []
    for variant in variants:
        name = default_model_name(variant, level, description.name, creep_law)
        folder = out / name
        if not args.force and (folder / "manifest.json").is_file():
            manifest = json.loads((folder / "manifest.json").read_text())
            if manifest.get("description_hash") == description.text_hash and not check_model(manifest, folder):
                print(f"up to date: {folder} (--force writes it again)")
                continue
        todo.append(variant)
    folders = []
    if todo:
        try:
            folders = generate(description, tuple(todo), args.level, out, creep_law=creep_law)
        except ValueError as exc:
            raise CLIError(str(exc)) from None
    for f in folders:
        print(f"wrote {f}")
    print(f"generated {len(folders)} model(s) in {time.perf_counter() - t0:.1f} s")
    return 0


def _cmd_models(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..models import ModelError, check_model, list_models, model_search_path
    # the package's models first, then the user cache's (where load_model looks first)
    folders = [Path(args.dir)] if args.dir else [f for f in reversed(model_search_path()) if f.is_dir()]
    folder = ", ".join(str(f) for f in folders)
    rows = []
    try:
        manifests = [(f, m) for f in folders for m in list_models(f)]
    except ModelError as exc:
        raise CLIError(str(exc)) from None
    for where, m in manifests:
        problems = check_model(m, where / m["model"])
        rows.append({"model": m["model"], "vehicle": m["vehicle"], "variant": m["variant"], "level": m["level"],
                     "equations": m.get("level_equations"), "states": len(m["states"]),
                     "gains": len(m["gains"]), "up_to_date": not problems, "problems": problems, "folder": str(where),
                     "assumptions": [a["name"] for a in m["assumptions"]]})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    if not rows:
        print(f"no generated models in {folder}; run: railgen generate")
    for r in rows:
        status = "up to date" if r["up_to_date"] else "STALE: " + "; ".join(r["problems"])
        print(f"{r['model']}: {r['variant']} carbody, level {r['level']} ({r['equations']}), "
              f"{r['states']} states, {r['gains']} gains -- {status}")
        print(f"    assumptions: {', '.join(r['assumptions'])}")
    return 0
