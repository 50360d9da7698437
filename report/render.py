"""Render report/build/report.tex and macros.tex from computed data (Jinja2, LaTeX-safe syntax).

Reads: generated/rimless_wheel/{equations.tex,errata.json}, report/build/{headline,verification,bench,deadbeat,step_map,design,atlas,posture,two_legged}.json
and the parameters file. Every number in the text arrives through these files.
"""
from __future__ import annotations

import json
import math
import os
import platform
import re
import subprocess
from pathlib import Path

import jinja2

import rimless
from report import paths
from report.cli import run

_TEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
                "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
                # OT1 text fonts have no <, > or |: they would print as ¡, ¿ and —.
                "<": r"\ensuremath{<}", ">": r"\ensuremath{>}", "|": r"\ensuremath{|}"}


def tex(value) -> str:
    """Escape any text for LaTeX: nothing from data reaches LaTeX unescaped. Characters outside
    ASCII, which pdflatex's fonts may lack (a μ in a comment of the parameter file), are written
    as their code point, [U+03BC]."""
    text = re.sub(r"[\\&%$#_{}~^<>|]", lambda m: _TEX_SPECIAL[m.group()], str(value))
    return re.sub(r"[^\x00-\x7f]", lambda m: f"[U+{ord(m.group()):04X}]", text)


def num(value, sig: int = 4) -> str:
    """A number to `sig` significant digits, in LaTeX (×10^k for very small or large values)."""
    x = float(value)
    if math.isnan(x):
        return "--"
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e5:
        digits = max(sig - 1 - int(math.floor(math.log10(abs(x)))), 0)
        return f"{x:.{digits}f}"
    mant, exp = f"{x:.{sig - 1}e}".split("e")
    return rf"{mant}\times 10^{{{int(exp)}}}"


def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(paths.TEMPLATES),
        block_start_string=r"\BLOCK{", block_end_string="}",
        variable_start_string=r"\VAR{", variable_end_string="}",
        comment_start_string=r"\#{", comment_end_string="}",
        line_statement_prefix="%%", line_comment_prefix="%#",
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True, autoescape=False,
        undefined=jinja2.StrictUndefined,
    )
    env.filters["tex"] = tex
    env.filters["num"] = num
    return env


def _git() -> dict:
    def git(*args):
        try:
            return subprocess.run(["git", *args], cwd=paths.ROOT, capture_output=True, text=True,
                                  check=True).stdout.strip()
        except (subprocess.CalledProcessError, FileNotFoundError):
            return ""
    commit = git("rev-parse", "HEAD") or "unknown"
    dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    return {"commit": commit, "dirty": dirty}


def context(experiment: rimless.Experiment, params_file: Path) -> dict:
    import casadi
    import matplotlib
    import numpy
    load = lambda p: json.loads(p.read_text())  # noqa: E731
    derived = load(paths.GENERATED / "derived.json")
    # `make report BENCH=skip` builds the report without the benchmarks (make bench measures them).
    bench = None if os.environ.get("RIMLESS_REPORT_BENCH", "measure") == "skip" else load(paths.BENCH)
    return {
        "p": experiment.params, "experiment": experiment,
        "legs": round(2 * math.pi / experiment.params.alpha),
        "headline": load(paths.HEADLINE),
        "errata": load(paths.GENERATED / "errata.json")["errata"],
        "verification": load(paths.VERIFICATION),
        "bench": bench,
        "deadbeat": load(paths.DEADBEAT),
        "step_map": load(paths.STEP_MAP),
        "design": load(paths.DESIGN),
        "atlas": load(paths.ATLAS),
        "posture": load(paths.POSTURE),
        "two_legged": load(paths.BUILD / "two_legged.json"),
        "versions": {"Python": platform.python_version(), "SymPy": derived["sympy_version"],
                     "CasADi": casadi.__version__, "NumPy": numpy.__version__,
                     "matplotlib": matplotlib.__version__, "Jinja2": jinja2.__version__},
        "git": _git(),
        "params_file": str(params_file.resolve().relative_to(paths.ROOT)) if params_file.resolve().is_relative_to(paths.ROOT) else str(params_file),
        "params_lines": params_file.read_text().splitlines(),
    }


def main(out: Path, experiment: rimless.Experiment) -> None:
    env = environment()
    ctx = context(experiment, experiment.source)
    out.write_text(env.get_template("report.tex.j2").render(**ctx))
    (out.parent / "macros.tex").write_text(env.get_template("macros.tex.j2").render(**ctx))


if __name__ == "__main__":
    run(main, __doc__)
