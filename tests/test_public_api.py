"""The curated public API: lazily importable, documented (numpydoc sections), and cheap to import."""
import subprocess
import sys

import railgen


def test_exports_resolve_and_are_documented():
    for name in railgen.__all__:
        obj = getattr(railgen, name)
        if callable(obj) and not isinstance(obj, type(railgen)):
            doc = obj.__doc__ or ""
            assert doc.strip(), f"{name} has no docstring"


def test_functions_have_numpydoc_sections():
    import inspect
    functions = [n for n in railgen.__all__ if inspect.isfunction(getattr(railgen, n))]
    assert len(functions) >= 20
    for name in functions:
        doc = getattr(railgen, name).__doc__
        assert "Parameters\n" in doc and "Returns\n" in doc, name


def test_import_does_not_load_sympy():
    code = "import sys, railgen; import railgen.cli; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_former_module_paths_import_the_moved_modules_and_warn_once():
    """Every flat module path of solvers/ before the topics (issue 24) imports as the module at its new path, with
    one DeprecationWarning; the former ``railgen.solvers.stability`` names are answered by the new package."""
    code = r'''
import importlib, json, warnings
from railgen.solvers import MOVED_MODULES
out = {}
for old, new in MOVED_MODULES.items():
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        a = importlib.import_module(f"railgen.solvers.{old}")
        b = importlib.import_module(f"railgen.solvers.{old}")          # imported once: no second warning
    out[old] = [a is importlib.import_module(f"railgen.solvers.{new}"), a is b,
                [str(x.message) for x in w if issubclass(x.category, DeprecationWarning)]]
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    from railgen.solvers.stability import least_damped_mode
    from railgen.solvers.stability import least_damped_mode as again
from railgen.solvers.modes import least_damped_mode as new
out["stability"] = [least_damped_mode is new, again is new,
                    [str(x.message) for x in w if issubclass(x.category, DeprecationWarning)]]
print(json.dumps(out))
'''
    import json
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    out = json.loads(r.stdout)
    from railgen.solvers import MOVED_MODULES
    assert len(out) == len(MOVED_MODULES) + 1 == 29
    for old, (same, once, messages) in out.items():
        new = MOVED_MODULES.get(old, "modes")
        assert same and once, old
        assert len(messages) == 1 and f"moved to railgen.solvers.{new}" in messages[0], (old, messages)
