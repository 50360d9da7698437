"""The `rimless` command line (also `python -m rimless`): the everyday questions about a walker.

    rimless qbar 1 0.1                      # Eq. (47) at u0 = 1 N·m, T_set = 0.1 s
    rimless check -2 0.15                   # why a point has no gait
    rimless deadbeat 0.9                    # the deadbeat torque at T_set = 0.9 s
    rimless multiplier 1 0.1 --model nonlinear  # the simulated walker's exact Q̄ and multiplier λ = cos α Q̄
    rimless fixed-point 1 0.1 --json        # the steady gait, for scripts
    rimless fixed-point --walker compass_gait --phi 0.06   # a two-legged walker's gait and eigenvalues
    rimless design --goal deadbeat          # a controller for a goal, confirmed by the simulator
    rimless qbar -1:2:31 0.1                # a sweep: START:STOP:NUM, as numpy.linspace
    rimless multiplier --points pts.csv     # a CSV of points, columns u0,t_set
    rimless walkers                         # every walker: its variants, state and parameters

`rimless floquet` is a deprecated alias of `rimless multiplier` (its name called Q̄ a Floquet
multiplier); it answers the same, and goes in the next release.

Exit status: 0 with the answer; 2 with one line naming the violated condition (the GaitError
reason, or USAGE for bad arguments, OUTPUT where stdout cannot take the answer) on bad input or
where there is no gait; 130 with one line on Ctrl-C. In a sweep, points without a gait give NaN
(null in JSON, which has no NaN or infinity) and their reason, and the exit status is 0.
"""
from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math
import os
import re
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

import numpy as np

from rimless import _interrupt, _library, analytic
from rimless._binding import CLOSED_FORM_MODEL, MODELS, bound, cparams
from rimless._inputs import count
from rimless._progress import progress
from rimless._version import __version__
from rimless.errors import GaitError
from rimless.params import PARAMETER_NAMES, PARAMETER_TABLE, Params, alias_value, default_params, load_params

__all__ = ["main"]

UNITS = ("units (SI): u0 [N·m], t_set [s], " + ", ".join(f"{p['name']} [{p['unit']}]" for p in PARAMETER_TABLE) + """;
velocities [rad/s], periods [s]; Q̄ and the multipliers are dimensionless.
A value may be a number or a sweep START:STOP:NUM (NUM points, as numpy.linspace);
negative values and sweeps are fine as they are: rimless qbar -1:2:31 0.1.""")
# Sweeps of the simulator of at least this many points show their progress on stderr
# (rimless._progress: a tqdm bar on a terminal, a few lines in a log).
PROGRESS_MIN_POINTS = 50
# The most points one call evaluates: 10⁷ analytic points take about a second and 80 MB; a
# simulator sweep of this size would take hours, which the progress bar then shows.
MAX_POINTS = 10_000_000
# Deprecated command names, each the alias of its new name for one release.
DEPRECATED_ALIASES = {"floquet": "multiplier"}
# The CLI's own labels of a refusal, beside the GaitError reasons (rimless.errors.reasons()):
# bad arguments, an answer stdout cannot take, Ctrl-C.
CLI_LABELS = ("USAGE", "OUTPUT", "INTERRUPTED")
# A negative number or a sweep that starts with one is an argument, not an option.
_NEGATIVE = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(:.*)?$|^-(inf|nan)$")


class _Parser(argparse.ArgumentParser):
    """argparse, with a usage error as one line and exit status 2, like every other refusal, and
    negative numbers (and sweeps from one) read as values."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE

    def error(self, message: str) -> NoReturn:
        _refuse("USAGE", f"{message} (see {self.prog} --help)")


class _Refusal(Exception):
    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason


def _refuse(reason: str, message: str) -> NoReturn:
    raise _Refusal(reason, message)


def _values(text: str) -> np.ndarray:
    """A number, or START:STOP:NUM."""
    parts = text.split(":")
    try:
        if len(parts) == 1:
            return np.array([float(text)])
        if len(parts) == 3:
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if 1 <= num <= MAX_POINTS:
                return np.linspace(start, stop, num)
            raise argparse.ArgumentTypeError(f"{text!r}: NUM must be between 1 and {MAX_POINTS}")
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"{text!r} is neither a number nor START:STOP:NUM")


def _params(args: argparse.Namespace) -> Params:
    base = load_params(Path(args.params)) if args.params else default_params()
    changes = {name: getattr(args, name) for name in PARAMETER_NAMES if getattr(args, name) is not None}
    if args.legs is not None:
        if args.alpha is not None:
            _refuse("USAGE", "give --legs or --alpha, not both")
        try:
            name, value = alias_value("legs", count("--legs", args.legs, 4, 10**6))
        except ValueError as exc:
            _refuse("USAGE", f"{exc} (alpha = 2 pi/legs must be at most pi/2)")
        changes[name] = value
    if not changes:
        return base
    return dataclasses.replace(base, **changes)


def _read_points(path: str, names: Sequence[str]) -> dict[str, np.ndarray]:
    """The columns `names` of a CSV file with a header row; a bad row is refused with its line."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            reader = csv.DictReader(f)
            if reader.fieldnames is None or any(n not in reader.fieldnames for n in names):
                _refuse("USAGE", f"{path}: needs a header row with the columns {', '.join(names)}, "
                                 f"found {reader.fieldnames or 'none'}")
            columns: dict[str, list[float]] = {n: [] for n in names}
            for row in reader:
                for n in names:
                    try:
                        columns[n].append(float(row[n]))
                    except (TypeError, ValueError):
                        _refuse("USAGE", f"{path}, line {reader.line_num}: {n} = {row[n]!r} is not a number")
    except UnicodeDecodeError as exc:
        _refuse("USAGE", f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})")
    except csv.Error as exc:           # a field beyond the csv module's limit (128 KB), a NUL byte
        _refuse("USAGE", f"{path}: not a CSV file of numbers ({exc})")
    except OSError as exc:
        _refuse("USAGE", f"{path}: {exc.strerror}")
    if not columns[names[0]]:
        _refuse("USAGE", f"{path}: no points below the header")
    if len(columns[names[0]]) > MAX_POINTS:
        _refuse("USAGE", f"{path}: more than {MAX_POINTS} points")
    return {n: np.array(v) for n, v in columns.items()}


def _points(args: argparse.Namespace, names: Sequence[str]) -> tuple[dict[str, np.ndarray], bool]:
    """The points to evaluate, one array per input name, and whether it is a sweep."""
    given = [getattr(args, n) for n in names]
    if args.points:
        if any(g is not None for g in given):
            _refuse("USAGE", "give the values or --points FILE.csv, not both")
        return _read_points(args.points, names), True
    if any(g is None for g in given):
        _refuse("USAGE", f"give {' '.join(n.upper() for n in names)}, or --points FILE.csv")
    if math.prod(len(g) for g in given) > MAX_POINTS:
        _refuse("USAGE", f"the sweep has more than {MAX_POINTS} points")
    grids = np.meshgrid(*given, indexing="ij")
    return {n: g.ravel() for n, g in zip(names, grids)}, any(len(g) > 1 for g in given)


def _progress(items: Iterable, total: int, enabled: bool) -> Iterable:
    return progress(items, total, unit="pt", enabled=enabled and total >= PROGRESS_MIN_POINTS)


class _Command:
    """One subcommand: its inputs, output fields, and how to evaluate a point (or all at once)."""

    def __init__(self, inputs: Sequence[str], fields: Sequence[str], point: Callable[..., dict[str, float]],
                 batch: Callable[..., tuple[dict[str, np.ndarray], np.ndarray]] | None = None):
        self.inputs, self.fields, self.point, self.batch = tuple(inputs), tuple(fields), point, batch

    def table(self, points: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Points by one array call, as columns (inputs, fields, "reason"); for a command with
        a batch."""
        assert self.batch is not None
        values, reasons = self.batch(**points)
        return {**{n: points[n] for n in self.inputs}, **{f: values[f] for f in self.fields}, "reason": reasons}

    def tables(self, points: dict[str, np.ndarray]) -> Iterator[dict[str, np.ndarray]]:
        """A sweep as `table`s of SWEEP_CHUNK points each, computed as they are written."""
        n = len(next(iter(points.values())))
        for start in range(0, n, SWEEP_CHUNK):
            yield self.table({name: v[start:start + SWEEP_CHUNK] for name, v in points.items()})

    def rows(self, points: dict[str, np.ndarray], sweep: bool, progress: bool) -> Iterator[dict[str, Any]]:
        """The answer at every point; in a sweep, a point without a gait gets NaN and its reason."""
        n = len(next(iter(points.values())))
        for k in _progress(range(n), n, progress and sweep):
            inputs = {name: float(v[k]) for name, v in points.items()}
            try:
                yield {**inputs, **self.point(**inputs), "reason": "OK"}
            except GaitError as exc:
                if not sweep:
                    raise
                yield {**inputs, **{f: math.nan for f in self.fields}, "reason": exc.reason}


def _commands(p: Params, model: str) -> dict[str, _Command]:
    from rimless import hybrid  # CasADi, for the simulator's commands only

    def fixed(u0: float, t_set: float) -> dict[str, float]:
        fp = hybrid.fixed_point(u0, t_set, p, model=model)
        return {"thd_minus": fp.thd_minus, "thd_plus": fp.thd_plus, "period": fp.period, "qbar": fp.qbar,
                "multiplier": fp.multiplier}

    def multiplier(u0: float, t_set: float) -> dict[str, float]:
        fp = hybrid.fixed_point(u0, t_set, p, model=model)
        return {"qbar": fp.qbar, "multiplier": fp.multiplier}

    def deadbeat_closed_form(t_set: float) -> dict[str, float]:
        return {"u0": analytic.deadbeat_u0(t_set, p)}

    def deadbeat_simulated(t_set: float) -> dict[str, float]:
        return {"u0": hybrid.deadbeat_u0(t_set, p, model=model)}

    def check(u0: float, t_set: float) -> dict[str, float]:
        code = analytic.status(u0, t_set, p)
        if code:
            raise GaitError(analytic.check(u0, t_set, p), f"{analytic.status_message(code)} at u0={u0:g}, t_set={t_set:g}")
        return {}

    def qbar_batch(u0: np.ndarray, t_set: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
        return {"qbar": analytic.qbar(u0, t_set, p)}, analytic.check(u0, t_set, p)

    def check_batch(u0: np.ndarray, t_set: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
        return {}, analytic.check(u0, t_set, p)

    def deadbeat_batch(t_set: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
        # The closed form's own status per point, as the scalar call's GaitError would name it.
        values, codes, _ = analytic._batch(bound("deadbeat_u0"), (t_set,), cparams(p))
        return {"u0": values[:, 0]}, analytic._reason_names(codes)

    commands = {
        "qbar": _Command(("u0", "t_set"), ("qbar",), lambda u0, t_set: {"qbar": analytic.qbar(u0, t_set, p)},
                         qbar_batch),
        "check": _Command(("u0", "t_set"), (), check, check_batch),
        # The linearised walker's deadbeat torque has a closed form (and an array call); the
        # nonlinear one's is Newton on the simulator, point by point.
        "deadbeat": (_Command(("t_set",), ("u0",), deadbeat_closed_form, deadbeat_batch) if model == CLOSED_FORM_MODEL
                     else _Command(("t_set",), ("u0",), deadbeat_simulated)),
        "multiplier": _Command(("u0", "t_set"), ("qbar", "multiplier"), multiplier),
        "fixed-point": _Command(("u0", "t_set"), ("thd_minus", "thd_plus", "period", "qbar", "multiplier"), fixed),
    }
    return {**commands, **{old: commands[new] for old, new in DEPRECATED_ALIASES.items()}}


def _json_value(v: Any) -> Any:
    """A value for JSON, which has no NaN or infinity: a non-finite number is null (where there is
    no gait the row's "reason" says why; an unbounded basin end is null too)."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: _json_value(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_value(x) for x in v]
    return v


def _json(value: Any, indent: int | None = None) -> str:
    return json.dumps(_json_value(value), indent=indent, allow_nan=False)


# Points per array call of a sweep (its columns then take about 40 MB).
SWEEP_CHUNK = 1 << 20
# Rows formatted per write of an array sweep: large enough that the per-call cost vanishes, small
# enough to hold a few MB of text at a time.
TABLE_CHUNK = 1 << 16


def _write_table(tables: Iterable[dict[str, np.ndarray]], as_json: bool, out: TextIO) -> None:
    """An array sweep's columns, computed a chunk of rows at a time (`tables`), as CSV or a JSON
    list: the same text as row by row (floats by repr, JSON null for non-finite numbers), a few
    times faster, in the memory of one chunk."""
    first = True
    template = ""
    for table in tables:
        names = list(table)
        if first:
            if as_json:
                template = "{" + ", ".join(f"{json.dumps(name)}: %s" for name in names) + "}"
                out.write("[")
            else:
                template = ",".join("%s" for _ in names)
                out.write(",".join(names) + "\n")
        _write_rows(table, names, template, as_json, first, out)
        first = False
    if as_json:
        out.write("]\n")


def _write_rows(table: dict[str, np.ndarray], names: list[str], template: str, as_json: bool, first: bool,
                out: TextIO) -> None:
    n = len(table["reason"])
    for start in range(0, n, TABLE_CHUNK):
        columns = []
        for name in names:
            # Each distinct value spelled once (repr of a float costs about a microsecond; a grid's
            # inputs, the NaNs and the reasons repeat): the same text, in a fraction of the time.
            distinct, where = np.unique(table[name][start:start + TABLE_CHUNK], return_inverse=True)
            if name == "reason":
                spelled = [json.dumps(str(r)) if as_json else str(r) for r in distinct.tolist()]
            else:
                spelled = [repr(v) if not as_json or math.isfinite(v) else "null" for v in distinct.tolist()]
            columns.append(np.array(spelled + [""], dtype=object)[np.ravel(where)].tolist())
        lines = [template % row for row in zip(*columns)]
        if as_json:
            out.write(("" if first and not start else ", ") + ", ".join(lines))
        else:
            out.write("\n".join(lines) + "\n")


def _write(rows: Iterator[dict[str, Any]], sweep: bool, as_json: bool, fields: Sequence[str], out: TextIO) -> None:
    """Text: `name value` lines for one point, CSV for a sweep (written as it is computed);
    JSON: one object for a point, a list for a sweep."""
    if as_json and sweep:          # streamed: the same text as json.dumps of the whole list
        out.write("[")
        for k, row in enumerate(rows):
            out.write((", " if k else "") + _json(row))
            out.flush()
        out.write("]\n")
        return
    if as_json:
        print(_json(next(iter(rows)), indent=2), file=out)
        return
    if not sweep:
        row = next(iter(rows))
        for key in fields or ("reason",):
            print(f"{key} {row[key]!r}" if isinstance(row[key], float) else row[key], file=out)
        return
    writer = None
    for r in rows:
        if writer is None:
            writer = csv.DictWriter(out, fieldnames=list(r), lineterminator="\n")
            writer.writeheader()
        writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
        out.flush()


HELP = {
    "qbar": "Q̄(u0, T_set), the analytic transition function, Eq. (47)",
    "check": "OK, or the condition a point violates (exit 2 on a single point without a gait)",
    "deadbeat": "the deadbeat torque u0* [N·m] with Q̄ = 0 (closed form; Newton on the simulator with --model nonlinear)",
    "multiplier": "the simulated walker's exact Q̄ and the return map's multiplier λ = cos α Q̄ (|λ| < 1: stable)",
    **{old: f"deprecated alias of `rimless {new}` (it answers the same; it goes in the next release)"
       for old, new in DEPRECATED_ALIASES.items()},
    "fixed-point": "the steady gait of the simulated walker: θ̇⁻, θ̇⁺ [rad/s], period [s], Q̄, multiplier λ",
}


def parser() -> argparse.ArgumentParser:
    """The argument parser of `rimless`."""
    top = _Parser(prog="rimless", description=(__doc__ or "").split("\n\n")[0] + "\n\n" + _walkers_help(),
                  epilog=UNITS, formatter_class=argparse.RawDescriptionHelpFormatter)
    top.add_argument("--version", action="version", version=f"rimless {__version__}")
    sub = top.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, text in HELP.items():
        cmd = sub.add_parser(name, help=text, description=text, epilog=UNITS,
                             formatter_class=argparse.RawDescriptionHelpFormatter)
        columns = "t_set" if name == "deadbeat" else "u0,t_set"
        if name != "deadbeat":
            cmd.add_argument("u0", type=_values, nargs="?", help="torque [N·m], or START:STOP:NUM")
        cmd.add_argument("t_set", type=_values, nargs="?", help="settling time [s], or START:STOP:NUM")
        _walker_arguments(cmd)
        out = cmd.add_argument_group("input and output")
        out.add_argument("--json", action="store_true",
                         help="JSON instead of text (a list for sweeps; an object with the reason on refusal)")
        out.add_argument("--no-progress", action="store_true", help="no progress bar on long sweeps")
        out.add_argument("--points", metavar="FILE.csv", help=f"evaluate the points of a CSV file (header: {columns})")
        if name == "fixed-point":
            _two_legged_arguments(cmd)
        if name == "fixed-point":
            # Every walker's variants: the wheel's (default: its first), a two-legged walker's (default: its first).
            models = tuple(dict.fromkeys((*MODELS, *(m for w in _two_legged_walkers()
                                                     for m in _library.manifest(w)["walker"]["variants"]))))
            cmd.add_argument("--model", choices=models, default=None,
                             help=f"walker model (default: the walker's first, {MODELS[0]} for the rimless wheel)")
        elif name in ("multiplier", *DEPRECATED_ALIASES, "deadbeat"):
            default = CLOSED_FORM_MODEL if name == "deadbeat" else MODELS[0]   # the walker's default variant first
            cmd.add_argument("--model", choices=MODELS, default=default, help="walker model (default: %(default)s)")
        else:
            cmd.set_defaults(model="linear")
    text = "every walker of rimless.walkers(): its title, source, variants, state and parameters"
    cmd = sub.add_parser("walkers", help=text, description=text, formatter_class=argparse.RawDescriptionHelpFormatter)
    cmd.add_argument("--json", action="store_true", help="JSON instead of text")
    text = ("design a controller (u0 [N·m], T_set [s]) for a goal: IPOPT on the closed form under its "
            "validity margins, confirmed by the CVODES simulator")
    cmd = sub.add_parser("design", help=text, description=text, epilog=UNITS + DESIGN_EPILOG,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    cmd.add_argument("--goal", default="deadbeat",
                     help="deadbeat, min_qbar, qbar=VALUE (a target Q̄) or speed=VALUE (a target speed along "
                          "the slope [m/s]) (default: %(default)s)")
    cmd.add_argument("--model", choices=MODELS, default="linear", help="walker model (default: %(default)s)")
    cmd.add_argument("--u0-bounds", type=_pair, default=(-1.0, 1.0), metavar="LO:HI",
                     help="allowed torques [N·m] (default: -1:1)")
    cmd.add_argument("--t-set-bounds", type=_pair, default=(0.0, 1.2), metavar="LO:HI",
                     help="allowed settling times [s] (default: 0:1.2)")
    _walker_arguments(cmd)
    cmd.add_argument("--json", action="store_true", help="JSON instead of text (an object with the reason on refusal)")
    return top


DESIGN_EPILOG = """

The design printed is the simulator's: qbar is its exact Q̄ and multiplier λ = cos α Q̄, period and speed its gait;
qbar_closed_form is what the optimiser saw. Exit 2 with the binding condition where no design
meets the goal (U0_BOUNDS, T_SET_BOUNDS, UNSTABLE_GAIT or a validity condition)."""


def _walkers_help() -> str:
    """The walkers, one line each, for `rimless --help`."""
    lines = ["walkers (rimless walkers for their variants and parameters; --walker NAME where a command takes one):"]
    for name in _library.walkers():
        lines.append(f"  {name:18s} {_library.manifest(name)['walker'].get('title', '')}")
    return "\n".join(lines)


def _walkers(args: argparse.Namespace, out: TextIO) -> None:
    """`rimless walkers`: every walker, from its manifest."""
    from rimless._walkers import walker
    found: list[dict[str, Any]] = []
    for name in _library.walkers():
        w = walker(name)
        found.append({"name": w.name, "title": w.title, "source": w.source, "variants": list(w.variants),
                      "state": list(w.state),
                      "parameters": [{k: row.get(k) for k in ("name", "unit", "meaning", "sign", "default")}
                                     for row in w.parameters]})
    if args.json:
        print(_json(found, indent=2), file=out)
        return
    for k, entry in enumerate(found):
        if k:
            print(file=out)
        print(f"{entry['name']}: {entry['title']}", file=out)
        print(f"  source: {entry['source']}", file=out)
        print(f"  variants: {', '.join(entry['variants'])} (the default first)", file=out)
        print(f"  state: {', '.join(entry['state'])}", file=out)
        for row in entry["parameters"]:
            default = "" if row["default"] is None else f", default {row['default']!r}"
            print(f"  parameter {row['name']} [{row['unit']}]: {row['meaning']}{default}", file=out)


def _pair(text: str) -> tuple[float, float]:
    """LO:HI as two floats."""
    parts = text.split(":")
    try:
        if len(parts) == 2:
            return float(parts[0]), float(parts[1])
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"expected LO:HI, got {text!r}")


def _walker_arguments(cmd: argparse.ArgumentParser) -> None:
    walker = cmd.add_argument_group("the walker (default: the paper's)")
    walker.add_argument("--params", metavar="FILE.toml",
                        help="a parameter file: its [model] section (M, l, g, legs, phi; d optional), as in the "
                             "source's params/paper.toml")
    for row in PARAMETER_TABLE:   # one option per parameter of the model, as the derivation lists them
        walker.add_argument(f"--{row['name']}", type=float, help=f"{row['meaning']} [{row['unit']}]")
    walker.add_argument("--legs", type=int, help="legs per wheel, at least 4 (alpha = 2π/legs)")


# The two-legged walkers `fixed-point --walker` serves: those whose gaits rimless.atlas seeds.
def _two_legged_walkers() -> tuple[str, ...]:
    from rimless._slope_atlas import GAIT_SEEDS
    return tuple(w for w in GAIT_SEEDS if w in _library.walkers())


def _two_legged_arguments(cmd: argparse.ArgumentParser) -> None:
    """--walker, --gait and every two-legged walker's parameters by its table's names (a name the
    rimless wheel's table has too, g and phi, is the same option)."""
    group = cmd.add_argument_group("a two-legged walker (instead of u0 and t_set)")
    names = _two_legged_walkers()
    group.add_argument("--walker", choices=(_library.DEFAULT_WALKER, *names), default=_library.DEFAULT_WALKER,
                       help="the walker (default: %(default)s): a two-legged walker prints its post-heelstrike "
                            "state, step period and every eigenvalue of its return map")
    group.add_argument("--gait", help="the gait of a two-legged walker by name: simplest_walker long or short; "
                                      "compass_gait period_one or period_one_short (default: its first stable gait)")
    group.add_argument("--all", action="store_true", help="every gait of a two-legged walker, each with its stability")
    seen = {row["name"] for row in PARAMETER_TABLE}
    for w in names:
        for row in _library.manifest(w)["parameter_table"]:
            if row["name"] not in seen:
                seen.add(row["name"])
                group.add_argument(f"--{row['name']}", type=float,
                                   help=f"{w}: {row['meaning']} [{row['unit']}]")


def _walker_fixed_point(args: argparse.Namespace, out: TextIO) -> None:
    """`fixed-point --walker NAME`: the gaits of a two-legged walker at the parameters given, found
    without a guess (`gaits`): its first stable one by default (an unstable one only where it has
    no stable one, and then said so), `--gait NAME` by name, `--all` every one."""
    from rimless._walkers import walker
    w = walker(args.walker)
    own = [row["name"] for row in w.parameters]
    if args.u0 is not None or args.t_set is not None or args.points:
        _refuse("USAGE", f"--walker {w.name} takes no u0, t_set or --points: give its parameters "
                         f"({', '.join('--' + n for n in own)})")
    if args.params:
        _refuse("USAGE", "--params is the rimless wheel's parameter file; give a two-legged walker's "
                         "parameters as options")
    options = {*PARAMETER_NAMES, "legs", *(row["name"] for v in _two_legged_walkers()
                                            for row in _library.manifest(v)["parameter_table"])}
    others = sorted(n for n in options if n not in own and getattr(args, n, None) is not None)
    if others:
        _refuse("USAGE", f"--{others[0]} is not a parameter of {w.name} (its parameters: "
                         f"{', '.join('--' + n for n in own)})")
    model = w.variants[0] if args.model is None else args.model
    if model not in w.variants:
        _refuse("USAGE", f"--model {model} is not a variant of {w.name} (its variants: {', '.join(w.variants)})")
    if args.all and args.gait is not None:
        _refuse("USAGE", "--all prints every gait: give it or --gait NAME, not both")
    if args.gait is not None and args.gait not in w.gait_names:
        _refuse("USAGE", f"--gait {args.gait} is not a gait of {w.name} (its gaits: {', '.join(w.gait_names)})")
    params = w.Params(**{n: getattr(args, n) for n in own if getattr(args, n) is not None})
    if args.gait is not None:
        gaits = [w.gait(params, name=args.gait, model=model)]
    else:
        gaits = w.gaits(params, model=model)
        if not gaits:
            w.gait(params, model=model)     # raises the reason there is none
        gaits = gaits if args.all else gaits[:1]
    found: list[dict[str, Any]] = [{"walker": w.name, "model": model, "gait": g.name,
              "params": {n: float(getattr(params, n)) for n in own},
              "state": dict(zip(w.state, g.state)), "period": g.period,
              "eigenvalues": [{"real": e.real, "imag": e.imag} for e in g.eigenvalues], "stable": g.stable}
             for g in gaits]
    if args.gait is None and not args.all and not gaits[0].stable:
        found[0]["note"] = "no stable gait at these parameters: this gait is unstable"
    if args.json:
        print(_json(found if args.all else found[0], indent=2), file=out)
        return
    for k, one in enumerate(found):
        if k:
            print(file=out)
        print(f"walker {one['walker']}", file=out)
        print(f"model {one['model']}", file=out)
        print(f"gait {one['gait']}", file=out)
        for name, value in one["params"].items():
            print(f"{name} {value!r}", file=out)
        for name, value in one["state"].items():
            print(f"{name} {value!r}", file=out)
        print(f"period {one['period']!r}", file=out)
        for e in one["eigenvalues"]:
            print(f"eigenvalue {e['real']!r} {e['imag']!r}", file=out)
        print(f"stable {one['stable']}", file=out)
        if "note" in one:
            print(f"note {one['note']}", file=out)


def _design(args: argparse.Namespace, p: Params, out: TextIO) -> None:
    from rimless import design  # CasADi and IPOPT, for this command only
    found = design.optimize(p, goal=args.goal, model=args.model, u0_bounds=args.u0_bounds,
                            t_set_bounds=args.t_set_bounds).to_dict()
    if args.json:
        print(_json(found, indent=2), file=out)
        return
    for key, value in found.items():
        if key == "margins":
            for name, margin in value.items():
                print(f"margin.{name} {margin!r}", file=out)
        elif key in ("basin", "basin_reasons"):
            print(f"{key} " + (" ".join(repr(v) if isinstance(v, float) else str(v) for v in value)
                               if value is not None else "None"), file=out)
        else:
            print(f"{key} {value!r}" if isinstance(value, float) else f"{key} {value}", file=out)


def _run(argv: Sequence[str] | None, out: TextIO) -> int:
    args = parser().parse_args(argv)
    try:
        # A walker that declares gait seeds (its table's [[gaits]]) answers by its own gaits.
        if args.command == "fixed-point" and args.walker in _two_legged_walkers():
            _walker_fixed_point(args, out)
            return 0
        elif args.command == "fixed-point" and (args.gait is not None or args.all):
            _refuse("USAGE", "--gait and --all are for a two-legged walker (--walker)")
        elif args.command == "fixed-point" and args.model is None:
            args.model = MODELS[0]          # the rimless wheel's default variant
        elif args.command == "fixed-point" and args.model not in MODELS:
            _refuse("USAGE", f"--model {args.model} is not a model of the rimless wheel (its models: {', '.join(MODELS)})")
        if args.command == "walkers":
            _walkers(args, out)
            return 0
        p = _params(args)
        if args.command == "design":
            _design(args, p, out)
            return 0
        command = _commands(p, args.model)[args.command]
        points, sweep = _points(args, command.inputs)
        if sweep and command.batch is not None:      # array calls, a chunk of the sweep each
            _write_table(command.tables(points), args.json, out)
            return 0
        rows = command.rows(points, sweep, progress=not args.no_progress)
        if not sweep:
            rows = iter([next(rows)])      # evaluate now, so that a refusal comes before any output
        _write(rows, sweep, args.json, command.fields, out)
    except GaitError as exc:
        if getattr(args, "json", False):
            print(_json({"reason": exc.reason, "message": str(exc)}), file=out)
        _refuse(exc.reason, str(exc).replace(f" [{exc.reason}]", ""))
    except (TypeError, ValueError) as exc:
        _refuse("USAGE", str(exc))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run `rimless` with `argv` (default: sys.argv[1:]); returns the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name.

    Returns
    -------
    int
        0 with the answer; 2 after one line on stderr naming the violated condition (USAGE for
        bad arguments, OUTPUT where stdout cannot take the answer); 130 after one line
        ("rimless: INTERRUPTED: …") on Ctrl-C.
    """
    if sys.stdout is None:             # started with stdout closed (>&-)
        return _say("OUTPUT", "cannot write the answer: stdout is closed", 2)
    try:
        code = _run(argv, sys.stdout)
        sys.stdout.flush()             # a full disk shows here, not at exit as a traceback
        _interrupt.cli_answered()      # a Ctrl-C after the whole answer: exit as answered
        return code
    except _Refusal as exc:
        return _say(exc.reason, str(exc), 2)
    except BrokenPipeError:
        # The reader stopped (rimless ... | head): nothing is wrong, and nothing more to say.
        _discard_stdout()
        return 0
    except OSError as exc:
        # stdout cannot take the answer (a full disk, /dev/full, a closed descriptor).
        _discard_stdout()
        return _say("OUTPUT", f"cannot write the answer to stdout: {exc.strerror or exc}", 2)
    except KeyboardInterrupt:
        _interrupt.release()
        return _say(_interrupt.CLI_REASON, _interrupt.CLI_MESSAGE, _interrupt.CLI_STATUS)
    except RecursionError:
        return _say("USAGE", "input nested too deeply to read", 2)


def _say(reason: str, message: str, code: int) -> int:
    """One line on stderr, and the exit status; a stderr that cannot take it changes neither."""
    try:
        print(f"rimless: {reason}: {message}", file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass
    return code


def _discard_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's flush at exit has nowhere to fail
    (it would print "Exception ignored ..." on stderr)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


if __name__ == "__main__":
    sys.exit(main())
