"""`make report` from a clean copy of the tree, and what a reader finds in the PDF."""
from __future__ import annotations

import json
import shutil
import subprocess

import pytest

from report.render import num, tex

CAPTIONS = ("Figure 1:", "Figure 3: F (u0 , Tset ) of (42)", "Figure 4:", "Figure 5:", "Figure 6:")


# One worker builds the clean copy for every test of this module (pytest-xdist's loadgroup).
pytestmark = pytest.mark.xdist_group("clean_report")


@pytest.fixture(scope="module")
def clean_build(root, tmp_path_factory, copy_checkout, verification):
    """A copy of the working tree without build outputs, as on a fresh clone, built with
    `make report BENCH=skip`. It runs every stage of the report from the copy's own files, with
    two things reused from this checkout: its .venv with the package installed from it (the same
    files, tracked or new), and the session's `make verify` result (conftest's `verification`),
    which the copy's make must then take as up to date. The benchmarks are `make bench`'s, not
    this test's."""
    if shutil.which("latexmk") is None or shutil.which("pdflatex") is None:
        pytest.fail("latexmk/pdflatex missing: .ci/run installs them (.ci/debian-packages.txt)")
    dest = copy_checkout(root, tmp_path_factory.mktemp("clean") / "repo")
    assert not (dest / "report" / "build").exists() and not (dest / "build").exists()
    # A git repository of its own, committed, so that what make leaves behind shows in git status.
    git = ["git", "-c", "user.name=rimless tests", "-c", "user.email=tests@rimless.invalid"]
    for args in (["init", "-q"], ["add", "-A"], ["commit", "-q", "-m", "the working tree"]):
        subprocess.run([*git, *args], cwd=dest, check=True, capture_output=True)
    build = dest / "report" / "build"
    build.mkdir(parents=True)
    # The parameter copy first, then the verification result: newer than everything verify reads.
    shutil.copy(root / "params" / "paper.toml", build / "params.toml")
    for name in ("verification.json", "sweeps.json"):
        shutil.copy(verification.directory / name, build / name)
    # LIB= : the package as the checkout's .venv has it installed (from these same files); nothing
    # is installed into that venv from the copy.
    make = ["make", "report", "BENCH=skip", f"VENV={root / '.venv'}", "LIB="]
    proc = subprocess.run(make, cwd=dest, capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return {"dest": dest, "make": make, "stdout": proc.stdout, "stderr": proc.stderr}


@pytest.mark.pipeline   # the second tier: the clean copy's full `make report`
def test_clean_report_regenerates_nothing_and_reuses_verify(clean_build):
    """A fresh clone's `make report` runs no derivation, no code generation, no verify (reused) and
    no bench (skipped); prints no warning and no CasADi dump; and leaves git's tree as it was."""
    log = clean_build["stdout"] + clean_build["stderr"]
    for stage in ("-m derivations", "-m codegen", "-m verify", "-m bench", "pip install", "cmake"):
        assert stage not in log, stage
    assert "stale" not in clean_build["stderr"], clean_build["stderr"]
    assert "Input 0" not in log and "Function " not in clean_build["stderr"], clean_build["stderr"][-3000:]
    status = subprocess.run(["git", "status", "--porcelain", "--ignored=no"], cwd=clean_build["dest"],
                            capture_output=True, text=True, check=True)
    assert status.stdout == "", status.stdout


@pytest.mark.pipeline   # the second tier: the clean copy's full `make report`
def test_report_pdf_has_captions_and_computed_values(clean_build):
    pdf = clean_build["dest"] / "report" / "build" / "report.pdf"
    text = subprocess.run(["pdftotext", str(pdf), "-"], capture_output=True, text=True, check=True).stdout
    for caption in CAPTIONS:
        assert caption in text, caption
    headline = json.loads((clean_build["dest"] / "report" / "build" / "headline.json").read_text())
    for key in ("qbar_analytic", "eq51_linear", "eq51_nonlinear", "exact_qbar_linear", "exact_qbar_nonlinear",
                "steady_velocity_nonlinear", "period_nonlinear"):
        assert num(headline[key], 6) in text, key
    assert "Errata" in text and "(36)" in text and "(45)" in text


@pytest.mark.pipeline   # the second tier: the clean copy's full `make report`
def test_every_figure_is_a_nonempty_image(clean_build, tmp_path):
    figures = sorted((clean_build["dest"] / "report" / "build" / "figures").glob("*.pdf"))
    assert {f.stem for f in figures} >= {"schematic", "fig3", "fig4", "fig5", "fig6"}
    import matplotlib.image
    for f in figures:
        png = tmp_path / f.stem
        subprocess.run(["pdftoppm", "-png", "-r", "40", "-singlefile", str(f), str(png)], check=True)
        pixels = matplotlib.image.imread(tmp_path / f"{f.stem}.png")[..., :3]
        ink = (pixels.min(axis=2) < 0.9).mean()
        assert ink > 0.02, (f, ink)   # a drawn figure, not a blank page


@pytest.mark.pipeline   # the second tier: the clean copy's full `make report`
def test_second_make_report_rebuilds_nothing(clean_build):
    proc = subprocess.run(clean_build["make"], cwd=clean_build["dest"], capture_output=True, text=True, check=True)
    assert "python -m" not in proc.stdout and "latexmk" not in proc.stdout, proc.stdout


# The largest overfull box the report may have [pt]: TeX's own rounding of a line is far below it,
# and any box a reader sees past the margin is above it.
OVERFULL_MAX_PT = 1.0


def _pdf_text(clean_build) -> str:
    pdf = clean_build["dest"] / "report" / "build" / "report.pdf"
    return subprocess.run(["pdftotext", str(pdf), "-"], capture_output=True, text=True, check=True).stdout


@pytest.mark.pipeline
def test_latex_log_has_no_overfull_box(clean_build):
    """No line, equation, table or figure past the margins: every overfull box of the LaTeX log
    (\\hbox or \\vbox) is at most OVERFULL_MAX_PT."""
    import re
    log = (clean_build["dest"] / "report" / "build" / "report.log").read_text(encoding="latin-1")
    overfull = [float(x) for x in re.findall(r"^Overfull \\[hv]box \(([\d.]+)pt too (?:wide|high)\)", log, re.MULTILINE)]
    assert "Overfull" not in log or overfull, "an overfull box the pattern does not read"
    assert [x for x in overfull if x > OVERFULL_MAX_PT] == [], overfull


@pytest.mark.pipeline
def test_report_speaks_of_the_walker_not_the_project(clean_build):
    """The report names no issue of the project, no machine it ran on, and no Floquet multiplier:
    every stability statement is the return map's multiplier lambda's."""
    import re
    text = _pdf_text(clean_build)
    for pattern in (r"\bissues?\b", r"#\d", r"tenant", r"this machine", r"Floquet", r"\bsession\b"):
        assert re.search(pattern, text, re.IGNORECASE) is None, (pattern, re.search(f".{{0,80}}{pattern}.{{0,80}}", text, re.IGNORECASE | re.DOTALL))


@pytest.mark.pipeline
def test_verification_table_is_an_appendix_with_a_summary_in_the_body(clean_build):
    text = _pdf_text(clean_build)
    verification = json.loads((clean_build["dest"] / "report" / "build" / "verification.json").read_text())
    checks = verification["checks"]
    summary = f"{sum(c['passed'] for c in checks)} of {len(checks)} checks pass"
    appendix = text.index("Verification checks")
    assert summary in text[:appendix] and "Appendix A lists every check" in " ".join(text[:appendix].split())
    assert text.rindex("Verification checks") == appendix           # the table's one heading
    # Every check's row is in the appendix, none in the body.
    first = checks[0]["name"].split(":")[0]
    assert first in text[appendix:] and text[:appendix].count(first) <= 1


@pytest.mark.parametrize("edit, message", [
    ("bogus = 3\n", "unknown key model.bogus"),
    ("", "missing key model.phi"),
])
def test_bad_params_file_is_one_clear_error(root, tmp_path, edit, message):
    text = (root / "params" / "paper.toml").read_text()
    if edit:
        text = text.replace("[control]", edit + "[control]")
    else:
        text = "\n".join(line for line in text.splitlines() if not line.startswith("phi"))
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    proc = subprocess.run([str(root / ".venv" / "bin" / "python"), "-m", "report.check_params", str(bad)],
                          cwd=root, capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert message in proc.stderr and proc.stderr.count("\n") == 1


def test_tex_filter_escapes_everything_active():
    nasty = r"\input{/etc/passwd} $x$ 50% #1 a_b ~ ^ & {} <> |"
    out = tex(nasty)
    for raw in ("\\input", "$x$", "a_b"):
        assert raw not in out
    import re
    for active in "$%#_&{}":
        assert not re.search(r"(?<!\\)" + re.escape(active), out.replace(r"\textbackslash{}", "").replace(
            r"\textasciitilde{}", "").replace(r"\textasciicircum{}", "").replace(r"\ensuremath{<}", "").replace(
            r"\ensuremath{>}", "").replace(r"\ensuremath{|}", "")), active
    assert out.count(r"\textbackslash{}") == 1


def test_num_formats_significant_digits():
    assert num(0.7607609540296145, 4) == "0.7608"
    assert num(1.912e-12, 3) == r"1.91\times 10^{-12}"
    assert num(float("nan")) == "--"


def test_tex_filter_writes_non_ascii_as_code_points():
    """pdflatex's fonts lack μ and friends: a parameter file's comment must not break the build."""
    assert tex("# μ: mass θ̇") == r"\# [U+03BC]: mass [U+03B8][U+0307]"


def test_long_equations_are_typeset_to_fit_without_losing_a_symbol(root):
    """report/render.py's typeset_equations: a tuple becomes one equation per component under the
    tuple's head, a min of long arguments one argument a line; every other line is unchanged, and
    no symbol of the derivation's LaTeX is lost or added (the same characters once the layout's
    own tokens are taken out)."""
    import re

    from report.render import typeset_equations
    text = (root / "generated" / "rimless_wheel" / "equations.tex").read_text(encoding="utf-8")
    out = typeset_equations(text)
    before, after = text.splitlines(), out.splitlines()
    assert len(before) == len(after)
    changed = {re.search(r"\}\{([^{}]*)\}", b).group(1): a for b, a in zip(before, after) if a != b}
    assert {"contact\\_reactions", "normal\\_reaction"} <= set(changed)
    parts = re.findall(r"\\rimlessequationpart\{(N_\{\\mathrm\{(?:rear|fore)\}\})\}", changed["contact\\_reactions"])
    assert parts == ["N_{\\mathrm{rear}}", "N_{\\mathrm{fore}}"]
    assert "\\begin{gathered}" in changed["normal\\_reaction"] and changed["normal\\_reaction"].startswith("\\rimlessequationfit")

    def symbols(line: str) -> str:
        for token in ("\\rimlessequationhead", "\\rimlessequationpart", "\\rimlessequationfit", "\\rimlessequation",
                      "\\begin{gathered}", "\\end{gathered}", "\\\\", "\\left(", "\\right)", ",\\;", "&=", "=",
                      ",", "(", ")", "{", "}", " "):
            line = line.replace(token, "")
        return "".join(sorted(line))
    for b, a in zip(before, after):
        assert symbols(a) == symbols(b), a[:120]


def test_the_scaling_fit_recovers_theta1_where_the_two_term_fit_is_biased():
    """report/two_legged_data._scaling_fit on a law with known coefficients (the simplest walker's
    long gait, rounded, and a gamma^(7/3) term the fit leaves out): with Theta0 fixed it recovers
    Theta1 to 1e-7 over the report's range (the left-out term biases it by 3e-8); the two-term fit
    with Theta0 free is off by more than 1e-4 there."""
    import numpy as np

    from report.two_legged_data import FIT_POINTS, FIT_RANGE, _scaling_fit
    theta0, theta1, theta2, theta3 = 0.9709561249, -0.18656898, 0.0643, -0.05
    slopes = np.geomspace(*FIT_RANGE, FIT_POINTS)
    theta = theta0 * slopes ** (1 / 3) + theta1 * slopes + theta2 * slopes ** (5 / 3) + theta3 * slopes ** (7 / 3)
    fit = _scaling_fit(slopes, theta, theta0)
    assert abs(fit["theta1"] - theta1) < 1e-7 and abs(fit["theta2"] - theta2) < 2e-4
    assert fit["residual"] < 1e-11
    assert abs(fit["two_term_theta1"] - theta1) > 1e-4 and abs(fit["two_term_theta0"] - theta0) > 1e-8
