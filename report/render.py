"""Render report/build/report.tex and macros.tex from computed data (Jinja2, LaTeX-safe syntax).

Reads: generated/rimless_wheel/{equations.tex,errata.json}, generated/simplest_walker/errata.json, report/build/{headline,verification,bench,deadbeat,step_map,design,atlas,posture,two_legged,chaos}.json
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


# ---- the derivation's equations, typeset for the page -------------------------------------------
# generated/<walker>/equations.tex holds one \rimlessequation{eq}{name}{lhs}{rhs}{check} a line, as
# SymPy prints them. breqn's dmath breaks a long sum over lines, but not a single delimited group:
# a tuple \left( A,\; B \right) or a \begin{cases} … \end{cases}. The report typesets those two
# otherwise, leaving every symbol as derived: a tuple whose left-hand side is a tuple of as many
# names becomes one equation per component (\rimlessequationpart), and any other single
# group is shrunk to the line where it is wider (\rimlessequationfit).
EQUATION = re.compile(r"^\\rimlessequation\{(?P<eq>[^{}]*)\}\{(?P<name>[^{}]*)\}(?P<rest>.*)$")


def _groups(text: str, count: int) -> list[str] | None:
    """The first `count` brace groups {…} of `text` (which must hold exactly them), or None."""
    out, depth, start = [], 0, None
    for i, ch in enumerate(text):
        if ch == "{" and (i == 0 or text[i - 1] != "\\"):
            if depth == 0:
                start = i + 1
            depth += 1
        elif ch == "}" and text[i - 1] != "\\":
            depth -= 1
            if depth == 0:
                out.append(text[start:i])
    return out if len(out) == count and depth == 0 else None


def _delimited_parts(expr: str) -> list[str] | None:
    r"""The top-level components of a tuple \left( A,\; B, … \right), or None when `expr` is not
    one such group."""
    expr = expr.strip()
    if not (expr.startswith("\\left(") and expr.endswith("\\right)")):
        return None
    inner = expr[len("\\left("):-len("\\right)")]
    parts, depth, start, i = [], 0, 0, 0
    while i < len(inner):
        if inner.startswith("\\left", i) or inner.startswith("\\begin", i) or inner[i] == "{":
            depth += 1
        elif inner.startswith("\\right", i) or inner.startswith("\\end", i) or inner[i] == "}":
            depth -= 1
            if depth < 0:       # the opening \left( closes before the end: not one group
                return None
        elif inner.startswith(",\\;", i) and depth == 0:
            parts.append(inner[start:i])
            start = i + 3
        i += 1
    return [q.strip() for q in [*parts, inner[start:]]] if depth == 0 else None


def _names(lhs: str) -> list[str] | None:
    """The names of a tuple left-hand side (a, b, …), split at its top-level commas, or None."""
    lhs = lhs.strip()
    if not (lhs.startswith("(") and lhs.endswith(")")):
        return None
    names, depth, start = [], 0, 0
    inner = lhs[1:-1]
    for i, ch in enumerate(inner):
        depth += ch in "({["
        depth -= ch in ")}]"
        if ch == "," and depth == 0:
            names.append(inner[start:i].strip())
            start = i + 1
    return [*names, inner[start:].strip()]


# A \\min or \\max whose arguments are longer than this [characters of LaTeX] is set with one
# argument a line: two fractions of the size of a line side by side do not fit.
STACK_ARGUMENTS_LONGER_THAN = 150


def _stack_long_arguments(expr: str) -> str:
    """Every \\min\\left( … \\right) and \\max\\left( … \\right) of `expr` with long arguments, its
    arguments one a line (a gathered block inside the same delimiters)."""
    out, i = [], 0
    while True:
        starts = [j for j in (expr.find("\\min\\left(", i), expr.find("\\max\\left(", i)) if j >= 0]
        if not starts:
            return "".join(out) + expr[i:]
        j = min(starts)
        body_start = j + len("\\min\\left(")
        depth, k, commas = 0, body_start, []
        while k < len(expr):
            if expr.startswith("\\left", k) or expr.startswith("\\begin", k) or expr[k] == "{":
                depth += 1
            elif expr.startswith("\\right", k) or expr.startswith("\\end", k) or expr[k] == "}":
                if depth == 0:
                    break
                depth -= 1
            elif expr[k] == "," and depth == 0:
                commas.append(k)
            k += 1
        body = expr[body_start:k]
        out.append(expr[i:body_start])
        if commas and len(body) > STACK_ARGUMENTS_LONGER_THAN:
            args = [expr[a + 1:b].strip() for a, b in zip([body_start - 1, *commas], [*commas, k])]
            out.append("\\begin{gathered}" + ",\\\\ ".join(args) + "\\end{gathered}")
        else:
            out.append(body)
        i = k


def typeset_equations(text: str) -> str:
    """equations.tex with its single-group equations typeset to fit (see above)."""
    lines = []
    for line in text.splitlines():
        m = EQUATION.match(line)
        groups = _groups(m.group("rest"), 3) if m else None
        if groups is None:
            lines.append(line)
            continue
        lhs, rhs, check = groups
        names, values = _delimited_parts(lhs), _delimited_parts(rhs)
        lhs_names = _names(lhs)
        if values and lhs_names and len(lhs_names) == len(values) > 1 and names is None:
            lines.append(f"\\rimlessequationhead{{{m.group('eq')}}}{{{m.group('name')}}}{{{check}}}"
                         + "".join(f"\\rimlessequationpart{{{n}}}{{{v}}}" for n, v in zip(lhs_names, values)))
        elif values or rhs.strip().startswith("\\begin{cases}") and rhs.strip().endswith("\\end{cases}"):
            lines.append(f"\\rimlessequationfit{{{m.group('eq')}}}{{{m.group('name')}}}{{{lhs}}}"
                         f"{{{_stack_long_arguments(rhs)}}}{{{check}}}")
        else:
            lines.append(line)
    return "\n".join(lines) + "\n"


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
        "table_errata": load(paths.SIMPLEST_ERRATA)["errata"],
        "verification": load(paths.VERIFICATION),
        "bench": bench,
        "deadbeat": load(paths.DEADBEAT),
        "step_map": load(paths.STEP_MAP),
        "design": load(paths.DESIGN),
        "atlas": load(paths.ATLAS),
        "posture": load(paths.POSTURE),
        "two_legged": load(paths.BUILD / "two_legged.json"),
        "chaos": load(paths.BUILD / "chaos.json"),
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
    (out.parent / "equations.tex").write_text(typeset_equations((paths.GENERATED / "equations.tex").read_text()))


if __name__ == "__main__":
    run(main, __doc__)
