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
