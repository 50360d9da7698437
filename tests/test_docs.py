"""The documentation: every docstring example runs as a doctest and prints what it shows, and the
Sphinx site (numpydoc API pages, the sphinx-gallery examples executed) builds with warnings as
errors, with a page for every public module and function and every example."""
from __future__ import annotations

import doctest
import importlib
import inspect
import os
import pkgutil
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import rimless

# The modules whose API pages the site has (docs/conf.py lists the same, in PUBLIC_MODULES).
PUBLIC_MODULES = ("rimless", "rimless.analytic", "rimless.hybrid", "rimless.atlas", "rimless.design",
                  "rimless.params", "rimless.errors")
# The guide's pages, moved from the README (Markdown, docs/_ext/markdown_pages.py reads them).
GUIDE_PAGES = ("install", "usage", "walkers", "atlas", "design", "pipeline", "errata", "nonlinear", "performance")
# Examples compare printed numbers exactly; NORMALIZE_WHITESPACE only forgives NumPy's column padding.
DOCTEST_FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def public_functions() -> dict[str, object]:
    """Qualified name on its public module → function: a module's __all__ where it has one, else
    the functions it defines itself (the rule of docs/conf.py's API pages)."""
    found = {}
    for module_name in PUBLIC_MODULES:
        module = importlib.import_module(module_name)
        names = getattr(module, "__all__", None)
        if names is None:
            names = [n for n, v in vars(module).items()
                     if not n.startswith("_") and getattr(v, "__module__", None) == module_name]
        for name in names:
            value = getattr(module, name)
            if inspect.isfunction(inspect.unwrap(value)):
                found[f"{module_name}.{name}"] = value
    return found


def _package_modules() -> list[str]:
    """Every module of the package, private ones too (the hybrid functions live in rimless.hybrid._*)."""
    names = ["rimless"] + [m.name for m in pkgutil.walk_packages(rimless.__path__, "rimless.")]
    return [n for n in names if n != "rimless.__main__" and not n.startswith("rimless._data")]


# One test per module, so that pytest-xdist spreads the examples over both cores.
@pytest.mark.parametrize("module_name", _package_modules())
def test_docstring_examples_run_as_doctests(module_name):
    runner = doctest.DocTestRunner(optionflags=DOCTEST_FLAGS)
    reports: list[str] = []
    module = importlib.import_module(module_name)
    for test in doctest.DocTestFinder().find(module, module_name):
        if test.examples:
            runner.run(test, out=reports.append)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, "".join(reports)


def test_every_public_function_has_doctest_examples():
    """Every public function has examples, found under the name of the module that defines it
    (test_docstring_examples_run_as_doctests runs them)."""
    finder = doctest.DocTestFinder()
    with_examples = {test.name for module_name in _package_modules()
                     for test in finder.find(importlib.import_module(module_name), module_name) if test.examples}
    defined = {name: f"{fn.__module__}.{fn.__qualname__}" for name, fn in public_functions().items()}
    assert {name for name, where in defined.items() if where not in with_examples} == set()


def _copy_sources(root: Path, dest: Path) -> Path:
    """The documentation's sources alone, without a previous build's outputs, so that the build is
    fresh (every gallery example runs) and writes nothing into the checkout."""
    outputs = shutil.ignore_patterns("_build", "api", "auto_examples", "sg_execution_times.rst", "__pycache__")
    shutil.copytree(root / "docs", dest / "docs", ignore=outputs)
    shutil.copytree(root / "examples", dest / "examples", ignore=shutil.ignore_patterns("__pycache__"))
    (dest / "generated" / "rimless_wheel" / "c").mkdir(parents=True)
    for header in (root / "generated" / "rimless_wheel" / "c").glob("*.h"):   # the C API page includes them
        shutil.copy(header, dest / "generated" / "rimless_wheel" / "c")
    # The walker pages read each walker's folder, its derived parameter conditions, verify/ and the
    # paper's control.
    for name in rimless.walkers():
        shutil.copytree(root / "walkers" / name, dest / "walkers" / name,
                        ignore=shutil.ignore_patterns("__pycache__"))
        (dest / "generated" / name).mkdir(parents=True, exist_ok=True)
        shutil.copy(root / "generated" / name / "derived.json", dest / "generated" / name)
    shutil.copytree(root / "verify", dest / "verify", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(root / "params", dest / "params")
    return dest / "docs"


@pytest.mark.pipeline   # the second tier: the whole Sphinx build
def test_docs_build_without_warnings_with_every_page(root, tmp_path):
    source = _copy_sources(root, tmp_path)
    html = tmp_path / "html"
    env = dict(os.environ, MPLBACKEND="Agg")
    # SPHINXOPTS of the Makefile: warnings are errors, and --keep-going reports them all.
    run = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-W", "--keep-going",
                          "-d", str(tmp_path / "doctrees"), str(source), str(html)],
                         check=False, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "WARNING" not in run.stderr and "ERROR" not in run.stderr, run.stderr
    for page in ("index", "guide", "api", "c_api", "auto_examples/index", *GUIDE_PAGES, "walkers/index"):
        assert (html / f"{page}.html").is_file(), page
    for name in rimless.walkers():       # a page for every walker, written from its folder
        assert (html / "walkers" / f"{name}.html").is_file(), name
    for module_name in PUBLIC_MODULES:
        assert (html / "api" / f"{module_name}.html").is_file(), module_name
    for name in public_functions():
        assert (html / "api" / "generated" / f"{name}.html").is_file(), name
    examples = sorted((root / "examples" / "python").glob("plot_*.py"))
    assert len(examples) >= 6
    for example in examples:
        page = html / "auto_examples" / f"{example.stem}.html"
        assert page.is_file(), example.name
        # Executed at build time: its printed output or its figure is on the page.
        text = page.read_text(encoding="utf-8")
        assert "sphx-glr-script-out" in text or "sphx-glr-single-img" in text, example.name


@pytest.mark.parametrize("example", sorted(p.name for p in (Path(__file__).resolve().parent.parent
                                                              / "examples" / "python").glob("plot_*.py")))
def test_gallery_examples_are_short(root, example):
    lines = [l for l in (root / "examples" / "python" / example).read_text(encoding="utf-8").splitlines()
             if l.strip()]
    assert 12 <= len(lines) <= 50, (example, len(lines))


# ---- the README: short, its examples run, its tables are the library's --------------------------
README_MAX_LINES = 250


def _readme(root: Path) -> str:
    return (root / "README.md").read_text(encoding="utf-8")


def _blocks(text: str, language: str) -> list[str]:
    return [part.split("```", 1)[0] for part in text.split(f"```{language}\n")[1:]]


def test_readme_is_short_and_opens_with_the_two_commands(root):
    text = _readme(root)
    assert len(text.splitlines()) <= README_MAX_LINES
    first = _blocks(text, "sh")[0].splitlines()
    assert [line.split("#")[0].strip() for line in first] == ["make report", "make test"]
    assert text.index("make report") < text.index("## ")          # before any section
    assert "`make test` is the fast tier" in text and "`make check-generated` is the second tier" in text


def _claims_hold(source: str) -> int:
    """Runs `source` line by line; where a line's comment states a value (0.76076…, or a quoted
    reason), the line's value must show it. Returns how many claims were checked."""
    import ast
    import re
    namespace: dict[str, object] = {}
    checked = 0
    for node in ast.parse(source).body:
        line = ast.get_source_segment(source, node) or ""
        comment = source.splitlines()[node.end_lineno - 1].partition("#")[2]
        if isinstance(node, ast.Expr):
            value = eval(compile(ast.Expression(node.value), "<readme>", "eval"), namespace)
            for number in re.findall(r"(-?\d+\.\d{4,})…", comment):
                assert repr(float(value)).startswith(number), (line, value)
                checked += 1
            for reason in re.findall(r"'([A-Z_]+)'", comment):
                assert value == reason, (line, value)
                checked += 1
        else:
            exec(compile(ast.Module([node], []), "<readme>", "exec"), namespace)
    return checked


def test_readme_python_example_runs_and_shows_what_its_comments_say(root):
    block = _blocks(_readme(root), "python")[0]
    assert len([line for line in block.splitlines() if line.strip()]) <= 12
    assert _claims_hold(block) >= 3


def test_readme_c_example_compiles_strictly_and_prints_its_comment(root, tmp_path):
    import re
    compiler = shutil.which("cc") or shutil.which("gcc")
    assert compiler is not None, "the README's C example needs a C compiler on PATH (cc or gcc)"
    block = _blocks(_readme(root), "c")[0]
    source = tmp_path / "readme.c"
    source.write_text(block, encoding="utf-8")
    lib = rimless.library_path().parent
    subprocess.run([compiler, "-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", str(source),
                    f"-I{rimless.include_dir()}", f"-L{lib}", "-lrimless", f"-Wl,-rpath,{lib}", "-lm",
                    "-o", str(tmp_path / "readme")], check=True, capture_output=True, timeout=120)
    out = subprocess.run([str(tmp_path / "readme")], check=True, capture_output=True, text=True).stdout
    printed = re.findall(r"-?\d+\.\d+", out)
    assert printed == re.search(r"/\* ([-\d. ]+) \*/", block).group(1).split()
    assert float(printed[0]) == pytest.approx(analytic_value("qbar"), abs=1e-10)
    assert float(printed[1]) == pytest.approx(analytic_value("multiplier"), abs=1e-10)


def analytic_value(name: str) -> float:
    from rimless import analytic
    return float(getattr(analytic, name)(1.0, 0.1))


def test_readme_tables_name_every_walker_and_link_pages_that_exist(root):
    import re
    text = _readme(root)
    section = text.split("## The walkers", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^\| `([a-z_]+)` \|.*\| `docs/_build/html/walkers/([a-z_]+)\.html` \|$", section, re.M)
    assert [a for a, _ in listed] == sorted(rimless.walkers()) or {a for a, _ in listed} == set(rimless.walkers())
    assert all(a == b for a, b in listed)
    links = re.findall(r"\]\(([^)]+)\)", text)
    assert len(links) >= 10
    for link in links:
        assert (root / link).is_file(), link
    # Every guide page the README links to is in the docs' table of contents.
    index = (root / "docs" / "index.rst").read_text(encoding="utf-8")
    for link in links:
        if link.startswith("docs/") and link.endswith(".md"):
            assert f"\n   {Path(link).stem}\n" in index, link


# ---- a page per walker, written from its folder ---------------------------------------------------
def _walker_pages(tmp_path: Path) -> dict[str, str]:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
    try:
        from walker_pages import write_walker_pages
    finally:
        sys.path.pop(0)
    return {p.stem: p.read_text(encoding="utf-8") for p in write_walker_pages(tmp_path)}


def test_every_walker_gets_a_page_from_its_folder(root, tmp_path):
    from rimless import _library
    pages = _walker_pages(tmp_path)
    assert sorted(pages) == sorted(rimless.walkers())
    index = (tmp_path / "index.rst").read_text(encoding="utf-8")
    for name, text in pages.items():
        w = rimless.walker(name)
        assert f"   {name}\n" in index
        assert w.source in text and f"walkers/{name}/" in text
        for row in _library.manifest(name)["parameter_table"]:     # the parameter table, with units
            assert f"   * - ``{row['name']}``\n     - {row['unit']}\n     - {row['meaning']}\n" in text, (name, row)
        for variant in w.variants:
            assert f"``{variant}``" in text
        for state in w.state:
            assert f"``{state}``" in text
        for section in ("The model", "Parameters", "Variants, inputs and state", "Gaits at the defaults",
                        "Analyses", "Independent reference and literature"):
            assert f"\n{section}\n" in text, (name, section)
        assert "verify/" in text


def test_walker_pages_give_the_gaits_at_the_defaults_with_their_multipliers(tmp_path):
    pages = _walker_pages(tmp_path)
    # Bhounsule et al.'s long gait of the simplest walker at gamma = 0.009: period 3.8824637528,
    # eigenvalues -0.1900998410 ± 0.5575987766j (their published table), to the page's 10 digits.
    assert "     - 3.882463753\n" in pages["simplest_walker"]
    assert "-0.1900998411 + 0.5575987767j" in pages["simplest_walker"]
    # The rimless wheel's linearised gait at the paper's control: λ = cos α Q̄ of the closed form (47).
    from rimless import analytic
    assert f"     - {analytic.multiplier(1.0, 0.1):.10g}\n" in pages["rimless_wheel"]
    assert f"     - {analytic.qbar(1.0, 0.1):.10g}\n" in pages["rimless_wheel"]
    assert "stable (every \\|λ\\| < 1)\n     - False" in pages["simplest_walker"]      # the short gait


def _walker_pages_module():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs"))
    try:
        import walker_pages
    finally:
        sys.path.pop(0)
    return walker_pages


def test_every_walker_page_has_its_figure_drawn_from_its_folder(tmp_path):
    pages = _walker_pages(tmp_path)
    for name, text in pages.items():
        assert f".. figure:: {name}.png\n" in text and f"drawn from walkers/{name.replace('_', chr(92) + '_')}/drawing.toml" \
            in text, name
        png = (tmp_path / f"{name}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000, name


def test_walker_figures_stand_on_their_slope_at_the_gait():
    """The drawing is the gait's geometry: just after heelstrike both feet touch the slope (the
    swing foot's height above it is zero at the gait's state, to rounding); the wheel has
    2 pi / alpha legs of length l from its hub."""
    import math
    walker_pages = _walker_pages_module()
    swing_feet = 0
    for name in rimless.walkers():
        data = walker_pages.figure_data(name)
        assert data is not None, f"walkers/{name}/drawing.toml is missing"
        ends = {label: end for label, _, end in data.lines}
        for label, _, end in data.lines:
            if label == "swing leg":
                swing_feet += 1
                height = end[0] * math.sin(data.slope) + end[1] * math.cos(data.slope)
                assert abs(height) < 1e-12, (name, end)
                assert end[0] < 0, name        # the old stance foot is uphill, behind
        assert "stance leg" in ends, name
    assert swing_feet == 4       # the four two-legged walkers (semi_passive_compass the fourth)
    wheel = walker_pages.figure_data("rimless_wheel")
    p = rimless.walker("rimless_wheel").Params()
    legs = [line for line in wheel.lines if line[0] in ("stance leg", "other legs")]
    assert len(legs) == round(2 * math.pi / p.alpha)
    assert all(math.isclose(math.dist(a, b), p.l, rel_tol=1e-12) for _, a, b in legs)


@pytest.mark.parametrize("expression, names, message", [
    ("theta + x", {"theta": 1.0}, "no value named 'x'"),
    ("__import__('os')", {}, "is not arithmetic"),
    ("theta.real", {"theta": 1.0}, "is not arithmetic"),
])
def test_drawing_expressions_are_arithmetic_only(expression, names, message):
    import math
    walker_pages = _walker_pages_module()
    assert walker_pages.evaluate("round(2 * pi / alpha) - 1", {"alpha": math.pi / 4}) == 7.0
    with pytest.raises(ValueError, match=message):
        walker_pages.evaluate(expression, names)


# ---- the Markdown pages' converter ----------------------------------------------------------------
def test_markdown_pages_convert_to_restructuredtext_without_warnings():
    import docutils.core
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "_ext"))
    try:
        from markdown_pages import markdown_to_rst
    finally:
        sys.path.pop(0)
    text = ("# Title\n\nStable where |λ| < 1, T* > T_set and `code`s;\n|Q̄| at a line's start, **bold**, *it*,\n"
            "[a link](https://example.org).\n\n- an item\n  continued\n- another\n\n"
            "| a | b |\n|---|---|\n| `x` | 1 \\| 2 |\n\n```python\nx = 1\n```\n")
    rst = markdown_to_rst(text)
    html = docutils.core.publish_string(rst, writer="html5",
                                        settings_overrides={"halt_level": 2, "report_level": 2}).decode()
    for shown in ("|λ| &lt; 1", "T* &gt; T_set", "<code", "<strong>bold</strong>", "<em>it</em>",
                  'href="https://example.org"', "<li><p>an item continued</p></li>", "1 | 2", "<pre", "|Q̄| at"):
        assert shown in html, (shown, rst)


# ---- one vocabulary: λ decides stability, Q̄ is the paper's transition ----------------------------
def _prose_files(root: Path) -> list[Path]:
    return [root / "README.md", *sorted((root / "docs").glob("*.md")), *sorted((root / "docs").glob("*.rst")),
            *sorted((root / "examples" / "python").glob("*.py")), *sorted((root / "examples" / "python").glob("*.rst")),
            *sorted((root / "examples" / "c").glob("*.c")),
            *sorted((root / "report" / "templates").glob("*.j2")), *sorted((root / "report" / "figures").glob("*.py")),
            *sorted((root / "rimless").rglob("*.py"))]


def test_floquet_appears_only_where_a_deprecated_alias_is_documented(root):
    """The word "Floquet" (not an identifier such as a data key) only in a paragraph that says
    "deprecated"; every other stability statement is λ's."""
    import re
    offending = []
    for path in _prose_files(root):
        for paragraph in re.split(r"\n\s*\n", path.read_text(encoding="utf-8")):
            if re.search(r"\bfloquet\b", paragraph, re.IGNORECASE) and "deprecat" not in paragraph.lower():
                offending.append(f"{path.relative_to(root)}: {paragraph.strip()[:120]}")
    assert offending == []
