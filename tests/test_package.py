"""What a user of the package relies on: one version, a licence on every generated file, run-time
imports limited to the declared dependencies, and every public function documented with units,
an example and where to look next."""
from __future__ import annotations

import importlib.metadata
import inspect
import re
import subprocess
import sys

import rimless
from rimless import analytic, atlas, design, errors, hybrid, params


def test_version_is_written_once_and_agrees_everywhere(root):
    assert importlib.metadata.version("rimless") == rimless.__version__
    assert re.search(r"^version: (\S+)$", (root / "CITATION.cff").read_text(), re.MULTILINE).group(1) == rimless.__version__
    assert f"## {rimless.__version__} " in (root / "CHANGELOG.md").read_text()
    versions = [f for f in root.rglob("*.py") if ".venv" not in f.parts
                and re.search(r"^__version__ =", f.read_text(), re.MULTILINE)]
    assert [f.relative_to(root).as_posix() for f in versions] == ["rimless/_version.py"]


def test_declared_dependencies_are_the_run_time_imports():
    requires = importlib.metadata.requires("rimless")
    assert sorted(r.split(">")[0] for r in requires if "extra ==" not in r) == ["casadi", "numpy"]
    probe = ("import sys, rimless, rimless.hybrid, rimless.cli; "
             "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))")
    loaded = set(subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout.split())
    for heavy in ("sympy", "jinja2", "matplotlib", "scipy", "mpmath", "tqdm", "derivations", "codegen", "walkers"):
        assert heavy not in loaded, heavy


def test_every_generated_file_names_the_licence(root):
    for path in sorted((root / "generated").rglob("*")):
        if path.is_file() and path.suffix != ".casadi":
            assert "SPDX-License-Identifier: MIT" in path.read_text()[:600], path
    assert "MIT License" in (root / "LICENSE").read_text()


def _public_functions():
    for module in (analytic, atlas, hybrid):
        for name, fn in inspect.getmembers(module, inspect.isfunction):
            if not name.startswith("_") and fn.__module__ == module.__name__:
                yield f"{module.__name__}.{name}", fn


# Functions of no physical quantity, whose docstrings have no unit to state.
UNITLESS = {"rimless.analytic.num_threads", "rimless.analytic.set_num_threads", "rimless.analytic.status_message"}


def test_public_functions_have_numpydoc_with_units_and_type_hints():
    undocumented = []
    for name, fn in _public_functions():
        doc = inspect.getdoc(fn) or ""
        hints = inspect.signature(fn)
        missing_hints = [p for p, v in hints.parameters.items() if v.annotation is inspect.Parameter.empty]
        sections = "Returns\n-------" in doc and ("Parameters\n----------" in doc or not hints.parameters)
        units = name in UNITLESS or re.search(r"\[(N·m|s|rad|rad/s|1)\]", doc)
        if not sections or not units or missing_hints or hints.return_annotation is inspect.Signature.empty:
            undocumented.append(name)
    assert undocumented == [], undocumented


def _every_public_function():
    """Every public function of every public module: its __all__ where it has one, else what it
    defines itself (the functions the API reference has a page for, docs/conf.py)."""
    for module in (rimless, analytic, atlas, design, errors, hybrid, params):
        names = getattr(module, "__all__", None)
        if names is None:
            names = [n for n, v in vars(module).items()
                     if not n.startswith("_") and getattr(v, "__module__", None) == module.__name__]
        for name in names:
            value = getattr(module, name)
            if inspect.isfunction(inspect.unwrap(value)):   # functools.cache wraps some
                yield f"{module.__name__}.{name}"


# numpydoc's validation codes of the two sections every public function has: no Examples (EX01),
# no See Also (SA01), and a See Also entry without a capitalised description ending in a period
# (SA02-SA04). tests/test_docs.py runs the examples as doctests.
EXAMPLES_AND_SEE_ALSO = ("EX01", "SA01", "SA02", "SA03", "SA04")


def test_public_functions_have_examples_and_see_also():
    from numpydoc.validate import validate
    names = list(_every_public_function())
    assert len(names) >= 60, names
    missing = {}
    for name in names:
        codes = [f"{code}: {message}" for code, message in validate(name)["errors"] if code in EXAMPLES_AND_SEE_ALSO]
        if codes:
            missing[name] = codes
    assert missing == {}, missing


def test_citation_file_is_valid_cff(root):
    """CITATION.cff against the Citation File Format schema (cffconvert --validate), with the
    version and release date of the package."""
    import subprocess
    import sys
    from pathlib import Path
    cffconvert = Path(sys.executable).parent / "cffconvert"
    proc = subprocess.run([str(cffconvert), "--validate", "-i", str(root / "CITATION.cff")], capture_output=True,
                          text=True, check=False)
    assert proc.returncode == 0 and "valid" in proc.stdout, proc.stdout + proc.stderr
    text = (root / "CITATION.cff").read_text()
    assert f"version: {rimless.__version__}" in text and "date-released:" in text


def test_the_library_file_name_is_cmakes_not_hard_coded():
    """The package finds its library by the name CMake gave it (librimless.dylib on macOS), written
    into rimless/_data/__init__.py at build time; no module of the package spells it."""
    import rimless._data

    from rimless import _library
    assert rimless.library_path().name == rimless._data.LIBRARY_FILE == _library.library_file()
    assert rimless.library_path().is_file()
    from pathlib import Path
    for source in Path(rimless.__file__).parent.rglob("*.py"):
        assert not re.search(r"[\"']librimless\.(so|dylib)[\"']", source.read_text()), source
