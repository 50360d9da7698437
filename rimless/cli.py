"""The `rimless` command line (also `python -m rimless`): the everyday questions about a walker.

    rimless qbar 1 0.1                      # Eq. (47) at u0 = 1 N·m, T_set = 0.1 s
    rimless check -2 0.15                   # why a point has no gait
    rimless deadbeat 0.9                    # the deadbeat torque at T_set = 0.9 s
    rimless floquet 1 0.1 --model nonlinear # the exact multiplier of the simulated walker
    rimless fixed-point 1 0.1 --json        # the steady gait, for scripts
    rimless qbar 0:2:21 0.1                 # a sweep: START:STOP:NUM, as numpy.linspace
    rimless floquet --points pts.csv        # a CSV of points, columns u0,t_set

Exit status: 0 with the answer; 2 with one line naming the violated condition (the GaitError
reason) on bad input or where there is no gait. In a sweep, points without a gait give NaN and
their reason, and the exit status is 0.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from rimless import analytic, hybrid
from rimless._version import __version__
from rimless.errors import GaitError
from rimless.params import Params, default_params, load_experiment

UNITS = """units (SI): u0 [N·m], t_set [s], M [kg], l [m], g [m/s²], alpha and phi [rad];
velocities [rad/s], periods [s]; Q̄ and the multipliers are dimensionless.
A value may be a number or a sweep START:STOP:NUM (NUM points, as numpy.linspace)."""
# Sweeps of the simulator longer than this many points show a progress bar (with tqdm installed).
PROGRESS_MIN_POINTS = 20


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage error as one line and exit status 2, like every other refusal."""

    def error(self, message: str) -> NoReturn:
        _refuse("USAGE", f"{self.prog}: {message} (see --help)")


def _refuse(reason: str, message: str) -> NoReturn:
    print(f"rimless: {reason}: {message}", file=sys.stderr)
    raise SystemExit(2)


def _values(text: str) -> np.ndarray:
    """A number, or START:STOP:NUM."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return np.array([float(text)])
        if len(parts) == 3:
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1:
                raise ValueError
            return np.linspace(start, stop, num)
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"{text!r} is neither a number nor START:STOP:NUM")


def _params(args: argparse.Namespace) -> Params:
    base = load_experiment(Path(args.params)).params if args.params else default_params()
    changes = {name: getattr(args, name) for name in ("M", "l", "g", "alpha", "phi")
               if getattr(args, name) is not None}
    if args.legs is not None:
        if args.alpha is not None:
            _refuse("USAGE", "give --legs or --alpha, not both")
        changes["alpha"] = 2 * math.pi / args.legs
    if not changes:
        return base
    values = {name: getattr(base, name) for name in ("M", "l", "g", "alpha", "phi")}
    return Params(**{**values, **changes})


def _points(args: argparse.Namespace, names: Sequence[str]) -> tuple[dict[str, np.ndarray], bool]:
    """The points to evaluate, one array per input name, and whether it is a sweep."""
    if args.points:
        with open(args.points, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        missing = [n for n in names if rows and n not in rows[0]]
        if not rows or missing:
            _refuse("USAGE", f"{args.points}: needs a header row with the columns {', '.join(names)}")
        try:
            return {n: np.array([float(r[n]) for r in rows]) for n in names}, True
        except ValueError as exc:
            _refuse("USAGE", f"{args.points}: {exc}")
    given = [getattr(args, n) for n in names]
    if any(g is None for g in given):
        _refuse("USAGE", f"give {' '.join(n.upper() for n in names)}, or --points FILE.csv")
    grids = np.meshgrid(*given, indexing="ij")
    return {n: g.ravel() for n, g in zip(names, grids)}, any(len(g) > 1 for g in given)


def _progress(items: Iterable, total: int, enabled: bool) -> Iterable:
    if enabled and total >= PROGRESS_MIN_POINTS:
        try:
            from tqdm import tqdm
        except ImportError:  # the [cli] extra is not installed: no bar, same answers
            return items
        return tqdm(items, total=total, file=sys.stderr, unit="pt")
    return items


def _evaluate(fn: Callable[..., dict[str, float]], points: dict[str, np.ndarray], sweep: bool,
              fields: Sequence[str], progress: bool) -> list[dict[str, Any]]:
    """Call fn at every point; in a sweep, a point without a gait gets NaN and its reason."""
    n = len(next(iter(points.values())))
    rows = []
    for k in _progress(range(n), n, progress and sweep):
        inputs = {name: float(v[k]) for name, v in points.items()}
        try:
            rows.append({**inputs, **fn(**inputs), "reason": "OK"})
        except GaitError as exc:
            if not sweep:
                _refuse(exc.reason, str(exc))
            rows.append({**inputs, **{f: math.nan for f in fields}, "reason": exc.reason})
    return rows


def _print(rows: list[dict[str, Any]], sweep: bool, as_json: bool, fields: Sequence[str]) -> None:
    if as_json:
        clean = [{k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()} for r in rows]
        print(json.dumps(clean if sweep else clean[0], indent=None if sweep else 2))
    elif sweep:
        writer = csv.DictWriter(sys.stdout, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerows({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()} for r in rows)
    else:
        for key in fields:    # a single point: its answer only, one "name value" line per field
            print(f"{key} {rows[0][key]!r}")


def _commands(p: Params, args: argparse.Namespace) -> dict[str, tuple[Sequence[str], Sequence[str], Callable]]:
    """name -> (inputs, output fields, function of the inputs returning the fields)."""
    model = args.model

    def fixed(u0: float, t_set: float) -> dict[str, float]:
        fp = hybrid.fixed_point(u0, t_set, p, model=model)
        return {"thd_minus": fp.thd_minus, "thd_plus": fp.thd_plus, "period": fp.period,
                "multiplier": fp.multiplier}

    def deadbeat(t_set: float) -> dict[str, float]:
        if model == "linear":
            return {"u0": analytic.deadbeat_u0(t_set, p)}
        return {"u0": hybrid.deadbeat_u0(t_set, p, model=model)}

    def check(u0: float, t_set: float) -> dict[str, float]:
        reason = analytic.check(u0, t_set, p)
        if reason != "OK":
            raise GaitError(reason, f"{analytic.status_message(analytic.status(u0, t_set, p))} "
                                    f"at u0={u0:g}, t_set={t_set:g}")
        return {}

    return {
        "qbar": (("u0", "t_set"), ("qbar",), lambda u0, t_set: {"qbar": analytic.qbar(u0, t_set, p)}),
        "check": (("u0", "t_set"), (), check),
        "deadbeat": (("t_set",), ("u0",), deadbeat),
        "floquet": (("u0", "t_set"), ("multiplier",),
                    lambda u0, t_set: {"multiplier": hybrid.floquet_qbar(u0, t_set, p, model=model)}),
        "fixed-point": (("u0", "t_set"), ("thd_minus", "thd_plus", "period", "multiplier"), fixed),
    }


HELP = {
    "qbar": "Q̄(u0, T_set), the analytic transition function, Eq. (47)",
    "check": "OK, or the condition a point violates (exit 2 on a single point without a gait)",
    "deadbeat": "the deadbeat torque u0* [N·m] with Q̄ = 0 (closed form; Newton on the simulator with --model nonlinear)",
    "floquet": "the exact Floquet multiplier of the simulated walker",
    "fixed-point": "the steady gait of the simulated walker: θ̇⁻, θ̇⁺ [rad/s], period [s], multiplier",
}


def parser() -> argparse.ArgumentParser:
    """The argument parser of `rimless`."""
    common = _Parser(add_help=False)
    walker = common.add_argument_group("the walker (default: the paper's, params/paper.toml)")
    walker.add_argument("--params", metavar="FILE.toml", help="a parameter file like params/paper.toml")
    walker.add_argument("--M", type=float, help="total mass [kg]")
    walker.add_argument("--l", type=float, help="leg length [m]")
    walker.add_argument("--g", type=float, help="gravitational acceleration [m/s²]")
    walker.add_argument("--legs", type=int, help="legs per wheel (alpha = 2π/legs)")
    walker.add_argument("--alpha", type=float, help="angle between legs [rad]")
    walker.add_argument("--phi", type=float, help="slope [rad]")
    out = common.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="JSON instead of text (CSV for sweeps)")
    out.add_argument("--no-progress", action="store_true", help="no progress bar on long sweeps")
    out.add_argument("--points", metavar="FILE.csv", help="evaluate the points of a CSV file (header: u0,t_set)")

    top = _Parser(prog="rimless", description=__doc__.split("\n\n")[0], epilog=UNITS,
                  formatter_class=argparse.RawDescriptionHelpFormatter)
    top.add_argument("--version", action="version", version=f"rimless {__version__}")
    sub = top.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, text in HELP.items():
        cmd = sub.add_parser(name, parents=[common], help=text, description=text, epilog=UNITS,
                             formatter_class=argparse.RawDescriptionHelpFormatter)
        if name != "deadbeat":
            cmd.add_argument("u0", type=_values, nargs="?", help="torque [N·m], or START:STOP:NUM")
        cmd.add_argument("t_set", type=_values, nargs="?", help="settling time [s], or START:STOP:NUM")
        linear_default = name in ("deadbeat",)
        if name in ("floquet", "fixed-point", "deadbeat"):
            cmd.add_argument("--model", choices=hybrid.MODELS, default="linear" if linear_default else "nonlinear",
                             help="walker model (default: %(default)s)")
        else:
            cmd.set_defaults(model="linear")
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Run `rimless` with `argv` (default: sys.argv[1:]); returns the exit status."""
    args = parser().parse_args(argv)
    try:
        p = _params(args)
        inputs, fields, fn = _commands(p, args)[args.command]
        points, sweep = _points(args, inputs)
        rows = _evaluate(fn, points, sweep, fields, progress=not args.no_progress)
    except GaitError as exc:
        _refuse(exc.reason, str(exc))
    except OSError as exc:
        _refuse("USAGE", str(exc))
    if args.command == "check" and not sweep:
        print("OK")
        return 0
    _print(rows, sweep, args.json, fields)
    return 0


if __name__ == "__main__":
    sys.exit(main())
