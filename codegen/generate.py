"""Build a walker's CasADi Functions from generated/<walker>/derived.json and write its C library
and .casadi files.

`generate(output_dir, walker)` reads the derivation's JSON, never SymPy, and the walker's table
and spec (walkers/<walker>/walker.toml and spec.py, loaded by name), and writes into output_dir:
  c/<prefix>_casadi.{c,h}  CasADi's generated code (one function per quantity, CSE on)
  c/<prefix>.{c,h}         the plain C API (Jinja2 templates in codegen/templates/: closed_forms.*)
  c/<prefix>_hybrid.{c,h}  the fast route's C API (fast_route.*), with <prefix>_hybrid_casadi.{c,h}
  c/manifest.json          what rimless needs to bind the library
  casadi/*.casadi          serialised Functions (analytic quantities and hybrid dynamics)
<prefix> is the walker's c_prefix (walker.toml): "rimless" for the rimless wheel. A walker with
no closed forms gets its manifest and .casadi files only.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import re
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

import casadi as ca
import jinja2
import numpy as np

from codegen.hybrid import (
    FALLBACK_STARTS,
    GAIT_FIELDS,
    MAX_PIECE_ANGLE,
    MAX_TORQUE_ANGLE,
    PIECE_COUNTS,
    PROBE_BUDGET,
    PROBE_FIELDS,
    PROBE_PASSES_FOR,
    PROBE_TOLERANCE,
    PROBE_WINDOW_NODES,
    RESIDUAL_TOLERANCE,
    TAYLOR_ORDER,
    gait_function,
    impact_function,
    omega_function,
    probe_function,
)
from codegen.function_spec import FunctionSpec
from codegen import step_map_route, two_legged_route
from codegen.c_files import WRAPPER_CODE_BASE, WRAPPER_STATUSES, casadi_c
from codegen.translate import Hoister, translate
from pipeline import atomic, freshness

ROOT = Path(__file__).resolve().parent.parent
# The library's own C API (its version, its thread count, the batch machinery every batch shares,
# the RIMLESS_API export macro) is written with the closed-form walker whose c_prefix is the
# library's name, the rimless wheel: the templates hold it beside that walker's functions.
LIBRARY_PREFIX = "rimless"
# Newton steps for a result defined as a root (the nonlinear steady velocity, from the linear
# (41)). From (41) the error at the paper's point is 1e-2 relative; Newton squares it each step,
# so four steps reach rounding and two more absorb a worse start near the validity boundaries.
# The condition `no_fixed_point` checks the residual at the answer.
NEWTON_ITERATIONS = 6


def library_version() -> tuple[int, int, int]:
    """(major, minor, patch) of the package version, read from rimless/_version.py, its one place."""
    text = (ROOT / "rimless" / "_version.py").read_text()
    match = re.search(r'^__version__ = "(\d+)\.(\d+)\.(\d+)"$', text, re.M)
    if match is None:
        raise RuntimeError('rimless/_version.py: no line __version__ = "MAJOR.MINOR.PATCH"')
    major, minor, patch = (int(g) for g in match.groups())
    return major, minor, patch


def license_line() -> str:
    """The SPDX line every generated file carries, from pyproject.toml's licence (its one place)."""
    return f"SPDX-License-Identifier: {tomllib.loads((ROOT / 'pyproject.toml').read_text())['project']['license']}"




def check_order(conditions: list[dict]) -> list[dict]:
    """Conditions in the order a status checks them: the derivation's list order, except that a
    condition with "checked_before" comes just before the condition of that name (the codes are
    list positions, so a condition appended later keeps every existing code). A point's status is
    the first violated condition in this order (README, "Which reason comes first")."""
    ordered = [c for c in conditions if not c.get("checked_before")]
    for c in conditions:
        if c.get("checked_before"):
            names = [o["name"] for o in ordered]
            if c["checked_before"] not in names:
                raise RuntimeError(f"{c['name']} is checked before {c['checked_before']}, not among its conditions")
            ordered.insert(names.index(c["checked_before"]), c)
    return ordered


class Derived:
    """The derived results, translated to SX on demand with their bindings resolved."""

    def __init__(self, data: dict, cg_prefix: str):
        self.results = {r["name"]: r for r in data["results"]}
        self.conditions = data["conditions"]
        self.symbols = {name: ca.SX.sym(name) for name in data["input_order"]}
        # The walker's parameters (its table, carried by derived.json), in the order of its C
        # struct and of every Function's inputs.
        self.parameter_table: tuple[dict, ...] = tuple(data["parameters"])
        self.parameter_names = tuple(p["name"] for p in self.parameter_table)
        # The prefix of every generated CasADi Function (rimless_cg_qbar, ...).
        self.cg_prefix = cg_prefix

    def _env(self, bindings: dict[str, str], overrides: dict[str, ca.SX], hoist: Hoister | None,
             inherited: dict[str, ca.SX] | None = None) -> dict[str, ca.SX]:
        """Symbols → SX: overrides first, then this record's bindings, in order, then what the
        caller's bindings already fixed (`inherited`), then the bare symbols.

        Each binding is resolved with the ones before it inherited, so that a result a binding
        uses (the amplitudes of the nonlinear end state) sees the gait velocity bound before it.
        """
        scope = dict(inherited or {})
        env = {**self.symbols, **scope, **overrides}
        for symbol, target in bindings.items():
            if symbol not in overrides:
                env[symbol] = scope[symbol] = self.result(target, overrides, hoist, scope)
        return env

    def result(self, name: str, overrides: dict[str, ca.SX] | None = None, hoist: Hoister | None = None,
               inherited: dict[str, ca.SX] | None = None) -> ca.SX:
        overrides = overrides or {}
        rec = self.results[name]
        if "root" in rec:
            return self._root(rec, overrides, hoist, inherited)
        env = self._env(rec["bindings"], overrides, hoist, inherited)
        exprs = rec.get("srepr_numeric", rec["srepr"])
        return ca.vertcat(*(translate(e, env, hoist) for e in exprs))

    def _root(self, rec: dict, overrides: dict[str, ca.SX], hoist: Hoister | None,
              inherited: dict[str, ca.SX] | None) -> ca.SX:
        """A result defined as the root of its expression in one unknown: NEWTON_ITERATIONS
        unrolled Newton steps from the guess result, as straight-line SX (derivative by AD).

        The unknown stays the bare symbol inside the residual and everything it binds; the
        validity conditions check the residual at the answer."""
        unknown_name, guess = rec["root"]["unknown"], rec["root"]["guess"]
        unknown = self.symbols[unknown_name]
        outer = {k: v for k, v in overrides.items() if k != unknown_name}
        below = {k: v for k, v in (inherited or {}).items() if k != unknown_name}
        env = self._env(rec["bindings"], outer, hoist, below)
        env[unknown_name] = unknown
        (expr,) = rec.get("srepr_numeric", rec["srepr"])
        residual = translate(expr, env, hoist)
        step = residual / ca.jacobian(residual, unknown)
        x = self.result(guess, outer, hoist, below)
        for _ in range(NEWTON_ITERATIONS):
            x = x - ca.substitute(step, unknown, x)
        return x

    def status(self, scope: str, overrides: dict[str, ca.SX], available: set[str],
               hoist: Hoister | None = None) -> ca.SX:
        """Status: 0, or the code of the first violated condition (NaN counts as violated).

        Conditions on inputs a function does not take (T_set ≥ 0 for barrier_bounds) are skipped;
        a "gait" function checks the parameter and gait conditions, a "step" function the parameter
        and per-step ones.
        """
        active = check_order([c for c in self.conditions if c["scope"] in ("parameters", scope)
                              and set(c["inputs"]) - set(c["bindings"]) <= available])
        parameter_only = [c for c in active if set(c["inputs"]) <= set(self.parameter_names)]
        per_point = [c for c in active if c not in parameter_only]

        def chain(conditions, status, hoister):
            for c in reversed(conditions):
                value = translate(c.get("srepr_numeric", c["srepr"]), self._env(c["bindings"], overrides, hoister),
                                  hoister)
                holds = value > 0 if c["relation"] == ">" else value >= 0
                status = ca.if_else(holds, status, c["code"])
            return status

        # The conditions on the parameters alone come first in the list, so their combined status
        # is the first violated one among them, or else the first violated per-point condition.
        # With a Hoister that combined parameter status is a single value computed once per batch.
        if parameter_only and active.index(parameter_only[-1]) != len(parameter_only) - 1:
            raise RuntimeError("parameter-only conditions must precede the others")
        params_status = chain(parameter_only, ca.SX(0), None)
        if hoist is not None:
            params_status = hoist.symbol("parameter status", params_status)
        point_status = chain(per_point, ca.SX(0), hoist)
        status = ca.if_else(params_status == 0, point_status, params_status)
        return status


def _outputs(derived: Derived, spec: FunctionSpec, hoist: Hoister | None) -> tuple[ca.SX, ca.SX]:
    inputs = [derived.symbols[n] for n in spec.inputs]
    overrides = {sym: derived.result(target, hoist=hoist) for sym, target in spec.bind}
    available = set(derived.parameter_names) | set(spec.inputs) | {sym for sym, _ in spec.bind}
    status = derived.status(spec.scope, overrides, available, hoist)
    if not spec.outputs and not spec.gradient_of:
        value = status  # the status as a number, so that a C caller can read it from out[0]
    elif spec.gradient_of:
        value = ca.jacobian(derived.result(spec.gradient_of, overrides, hoist), ca.vertcat(*inputs)).T
    else:
        value = ca.vertcat(*(derived.result(o, overrides, hoist) for o in spec.outputs))
    if spec.root_of:
        status = _root_status(derived, spec, value, status, hoist)
    return value, status


# A root is verified when its residual is within ROOT_ROUNDING units of rounding of the residual's
# first-order sensitivity, ε (1 + |u ∂r/∂u| + |t ∂r/∂t|). Over 3 walkers and 2 200 T_set the
# closed-form deadbeat torque stays within 1.3 such units; where the closed form has lost every
# digit (ωT_set near 1e-160, where u0* is -0.0 and Qbar = cos α) it is off by about 4e15.
ROOT_ROUNDING = 64.0


def _root_status(derived: Derived, spec: FunctionSpec, value: ca.SX, status: ca.SX, hoist: Hoister | None) -> ca.SX:
    """The status of a function whose value is a root u of `spec.root_of` in its bound input:
    ROOT_UNRESOLVED where the residual at u is not zero to rounding (after every other check)."""
    (symbol, _), = spec.bind
    root_input = derived.symbols[symbol]
    inputs = ca.vertcat(root_input, *(derived.symbols[n] for n in spec.inputs))
    residual = derived.result(spec.root_of, {}, hoist)
    sensitivity = ca.sum1(ca.fabs(inputs * ca.jacobian(residual, inputs).T))
    at_root = ca.substitute(ca.vertcat(residual, sensitivity), root_input, value[0])
    tolerance = ROOT_ROUNDING * float(np.finfo(float).eps) * (1 + at_root[1])
    code = next(i for i, (n, _) in enumerate(WRAPPER_STATUSES) if n == "ROOT_UNRESOLVED") + WRAPPER_CODE_BASE
    return ca.if_else(ca.logic_and(status == 0, ca.fabs(at_root[0]) > tolerance), code, status)


def build_function(derived: Derived, spec: FunctionSpec) -> ca.Function:
    """The whole quantity and its status as one Function of (parameters, inputs)."""
    names = derived.parameter_names
    params = [derived.symbols[n] for n in names]
    inputs = [derived.symbols[n] for n in spec.inputs]
    value, status = _outputs(derived, spec, None)
    return ca.Function(derived.cg_prefix + spec.name, params + inputs, [value, status],
                       list(names) + list(spec.inputs), ["value", "status"], {"cse": True})


def build_batch_pair(derived: Derived, spec: FunctionSpec) -> tuple[ca.Function, ca.Function]:
    """The same quantity split for batches: pre(parameters) → k, once; pt(k, inputs), per point."""
    names = derived.parameter_names
    params = [derived.symbols[n] for n in names]
    inputs = [derived.symbols[n] for n in spec.inputs]
    hoist = Hoister(set(names))
    value, status = _outputs(derived, spec, hoist)
    k = ca.vertcat(*hoist.symbols)
    pre = ca.Function(derived.cg_prefix + spec.name + "_pre", params, [ca.vertcat(*hoist.values)],
                      list(names), ["k"], {"cse": True})
    pt = ca.Function(derived.cg_prefix + spec.name + "_pt", [k] + inputs, [value, status],
                     ["k"] + list(spec.inputs), ["value", "status"], {"cse": True})
    return pre, pt


def build_dynamics(derived: Derived, name: str, state: tuple[str, ...]) -> ca.Function:
    names = state + derived.parameter_names
    args = [derived.symbols[n] for n in names]
    return ca.Function(name, args, [derived.result(name)], list(names), ["value"],
                       {"cse": True})


# Unit changes probing each margin's dimension: (factor on M, l, g). u0 scales as M g l and
# T_set as 1/ω = sqrt(l/g), so that the walker's dimensionless state is unchanged.
_UNIT_PROBES = ((2.0, 1.0, 1.0), (1.0, 2.0, 1.0), (1.0, 1.0, 2.0))
# A margin's exponents are half-integers; the probe must find them to this accuracy. (The
# nonlinear closed form's no_fixed_point margin carries Newton's residual, a rounding-level term
# that is not homogeneous: about 1e-6 of the margin.)
_EXPONENT_TOLERANCE = 1e-3


def _reference_point(derived: Derived, walker: dict) -> tuple[list[float], list[float]]:
    """The paper's walker and control (the parameter file the walker's table names as its paper
    point, their one place; a parameter given by its alias (legs) is converted by the table's
    rule, and one the paper does not give takes the table's default): a valid gait of every
    model, where every margin is non-zero, to probe the margins' dimensions at."""
    paper = tomllib.loads((ROOT / walker["paper_point"]).read_text())
    m, c = paper["model"], paper["control"]
    by_alias = {a["sets"]: a for a in walker.get("aliases", ())}

    def value(row: dict) -> float:
        name = row["name"]
        if name in m:
            return float(m[name])
        if name in by_alias and by_alias[name]["name"] in m:
            return by_alias[name]["factor"] / m[by_alias[name]["name"]]
        return float(row["default"])

    return [value(row) for row in derived.parameter_table], [float(c["u0"]), float(c["t_set"])]


def _unit_factor(unit: str, kM: float, kl: float, kg: float) -> float:
    """How a quantity of `unit` scales when mass, length and acceleration scale by kM, kl, kg
    (time then scales as sqrt(kl/kg)): the units rimless's parameters and inputs use."""
    factors = {"kg": kM, "m": kl, "m/s^2": kg, "rad": 1.0, "1": 1.0, "s": np.sqrt(kl / kg), "N m": kM * kl * kg,
               "rad/s": np.sqrt(kg / kl)}
    if unit not in factors:
        raise RuntimeError(f"no scaling known for the unit {unit!r}: add it to _unit_factor")
    return factors[unit]


def _unit_exponents(f: ca.Function, params: list[float], inputs: list[float], units: list[str]
                    ) -> list[tuple[float, float, float]]:
    """For each scalar output of f(parameters, inputs): the exponents (a, b, c) with
    output = M^a l^b g^c × (a function of the dimensionless walker), found by changing units."""
    base = np.array([float(v) for v in f(*params, *inputs)])
    if not np.all(np.isfinite(base) & (base != 0)):
        raise RuntimeError(f"{f.name()}: a margin is zero or not finite at the reference point: {base}")
    exponents = []
    for probe in _UNIT_PROBES:
        scaled = [v * _unit_factor(unit, *probe) for v, unit in zip([*params, *inputs], units)]
        ratio = np.array([float(v) for v in f(*scaled)]) / base
        if np.any(ratio <= 0):
            raise RuntimeError(f"{f.name()}: a margin changed sign under a change of units")
        exponents.append(np.log2(ratio))
    table = np.array(exponents).T          # one row (a, b, c) per output
    rounded = np.round(2 * table) / 2
    if np.max(np.abs(table - rounded)) > _EXPONENT_TOLERANCE:
        raise RuntimeError(f"{f.name()}: a margin is not homogeneous in M, l, g: exponents {table}")
    return [tuple(float(e) for e in row) for row in rounded]


def build_margins(derived: Derived, spec: FunctionSpec, walker: dict, input_units: dict[str, str]
                  ) -> tuple[ca.Function, list[dict]]:
    """The validity margins of one scope as a Function of (parameters, u0, t_set), one output per
    condition (named by it), each divided by the walker's unit of its expression so that it is
    dimensionless; and a record per output (name, status code, relation, exponents)."""
    names = derived.parameter_names
    params = [derived.symbols[n] for n in names]
    inputs = [derived.symbols[n] for n in spec.inputs]
    conditions = [c for c in derived.conditions if c["scope"] == spec.scope and c.get("margin", True)]
    raw = [translate(c.get("srepr_numeric", c["srepr"]), derived._env(c["bindings"], {}, None)) for c in conditions]
    unscaled = ca.Function(derived.cg_prefix + spec.name + "_unscaled", params + inputs, raw)
    units = [row["unit"] for row in derived.parameter_table] + [input_units[n] for n in spec.inputs]
    exponents = _unit_exponents(unscaled, *_reference_point(derived, walker), units)
    M, l, g = (derived.symbols[n] for n in ("M", "l", "g"))
    scaled = [m / (ca.power(M, a) * ca.power(l, b) * ca.power(g, c)) if (a, b, c) != (0, 0, 0) else m
              for m, (a, b, c) in zip(raw, exponents)]
    f = ca.Function(derived.cg_prefix + spec.name, params + inputs, scaled, list(names) + list(spec.inputs),
                    [c["name"] for c in conditions], {"cse": True})
    records = [{"name": c["name"], "reason": c["name"].upper(), "code": c["code"], "relation": c["relation"],
                "unit_exponents_M_l_g": list(e)} for c, e in zip(conditions, exponents)]
    return f, records


def casadi_entry_points(casadi_header: str, names: list[str]) -> list[str]:
    """The declarations, in CasADi's generated header, of the Functions `names` in CasADi's calling
    convention (the function and its _checkout, _sparsity_in, _work, ... companions), in the
    header's order, with CasADi's type macros (casadi_real, casadi_int) spelled out as the header
    defines them: what a public header declares for casadi.external."""
    types = dict(re.findall(r"^#define (casadi_real|casadi_int) (.+)$", casadi_header, re.M))
    if set(types) != {"casadi_real", "casadi_int"}:
        raise RuntimeError(f"CasADi's header no longer defines casadi_real and casadi_int: found {types}")
    pattern = re.compile(r"^.*\b(?:" + "|".join(map(re.escape, names)) + r")(?:_[a-z_]+)?\(.*\);$", re.M)
    declarations = [re.sub(r"\b(casadi_real|casadi_int)\b", lambda m: types[m.group(1)], line)
                    for line in pattern.findall(casadi_header)]
    found = {re.search(r"\b(\w+)\(", d).group(1) for d in declarations}
    if not set(names) <= found:
        raise RuntimeError(f"CasADi's header declares none of {sorted(set(names) - found)}")
    return declarations


def _layout(f: ca.Function) -> dict:
    """A serialised Function's inputs and outputs by name, each with its size [rows, columns]."""
    return {"inputs": f.name_in(), "outputs": f.name_out(),
            "input_sizes": [list(f.size_in(i)) for i in range(f.n_in())],
            "output_sizes": [list(f.size_out(i)) for i in range(f.n_out())]}


def _templates() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(ROOT / "codegen" / "templates"),
        undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True,
        keep_trailing_newline=True,
    )


def route_headers() -> list[str]:
    """The public headers of every walker's generated route (codegen/two_legged_route.py), step
    map (codegen/step_map_route.py) and closed forms in C (`closed_form_headers`), walker by walker
    in freshness.walkers()'s order, from the walkers' tables (walkers/*/walker.toml): what
    <prefix>.h includes after its own declarations, so that one include gives the whole C API."""
    return [h for name in freshness.walkers() for table in [load_walker_table(name)]
            for h in (*two_legged_route.headers(table), *step_map_route.headers(table),
                      *closed_form_headers(table))]


def closed_form_headers(walker: dict) -> list[str]:
    """The public header of a two-legged walker's closed forms in C (walker.toml ``c_closed_forms``,
    `_write_closed_forms`), or none."""
    return [f"{walker['c_prefix']}_closed_forms.h"] if walker.get("c_closed_forms") else []


_CLOSED_FORMS_HEADER = """/* {header} */
/* The closed forms of the walker {walker} ({title}) in CasADi's calling convention: each
   Function's entry point name(arg, res, iw, w, mem) with arg its inputs in order, each a scalar
   (the state, its other inputs, then the parameters {parameters}), and res its one output; the
   _work companion gives the sizes of arg, res, iw and w, _n_in/_n_out/_sparsity_* their shapes.
   casadi.external(name, rimless.library_path()) loads each one.
{documented} */
#ifndef {guard}
#define {guard}

#ifndef RIMLESS_API
#if defined(__GNUC__) && __GNUC__ >= 4
#define RIMLESS_API __attribute__((visibility("default")))
#else
#define RIMLESS_API
#endif
#endif

#ifdef __cplusplus
extern "C" {{
#endif

{declarations}

#ifdef __cplusplus
}}
#endif

#endif
"""


def _write_closed_forms(c_dir: Path, dynamics: dict[str, ca.Function], walker: dict, parameters: Sequence[str],
                        header: str) -> list[str]:
    """A two-legged walker's closed forms in C (walker.toml ``c_closed_forms``: names of its DYNAMICS),
    each under the walker's C prefix (<c_prefix>_<name>), exported by <c_prefix>_closed_forms.h;
    returns the exported names."""
    names = list(walker.get("c_closed_forms", ()))
    if not names:
        return []
    missing = [n for n in names if n not in dynamics]
    if missing:
        raise SystemExit(f"walker {walker['name']!r}: c_closed_forms names {missing}, which its spec's DYNAMICS lack")
    prefix = walker["c_prefix"]
    renamed = []
    for name in names:
        f = dynamics[name]
        args = f.sx_in()
        renamed.append(ca.Function(f"{prefix}_{name}", args, f.call(args), f.name_in(), f.name_out(), {"cse": True}))
    public = closed_form_headers(walker)[0]
    stem = f"{prefix}_closed_forms_casadi"
    casadi_c(stem, renamed, c_dir, header, public_header=public)
    exported = [f.name() for f in renamed]
    documented = "\n".join(f"   {f.name()}({', '.join(f.name_in())}) -> {f.name_out()[0]} [{f.size1_out(0)}]"
                           for f in renamed)
    (c_dir / public).write_text(_CLOSED_FORMS_HEADER.format(
        header=header, walker=walker["name"], title=walker["title"], parameters=", ".join(parameters),
        documented=documented, guard=public.upper().replace(".", "_"),
        declarations="\n".join(f"RIMLESS_API {d}" for d in casadi_entry_points((c_dir / f"{stem}.h").read_text(),
                                                                               exported))))
    return exported


def c_sources(prefix: str, header: str, functions: list[dict], statuses: list[dict], parameter_table: Sequence[dict],
              wiring: ModuleType, hybrid: dict, casadi_exported: list[str], routes: Sequence[str]) -> dict[str, str]:
    """The closed-form walker's C library, file name to text: its header and source of the
    analytic functions (<prefix>.h/.c) and of the fast route (<prefix>_hybrid.h/.c), every
    walker-level name (functions, parameter struct, status block, models, gait fields) under the
    walker's C prefix, from the manifest's records of its functions, statuses and route; <prefix>.h
    ends by including <prefix>_hybrid.h and the two-legged walkers' route headers `routes`."""
    context = {"header": header, "functions": functions, "statuses": statuses, "route_headers": list(routes),
               "version": library_version(), "casadi_exported": casadi_exported,
               "parameters": [p["name"] for p in parameter_table],
               "parameter_fields": [(p["name"], p["unit"], p["meaning"]) for p in parameter_table],
               "input_units": wiring.INPUT_UNITS, "value_units": wiring.VALUE_UNITS,
               "hybrid": hybrid, "gait_fields": GAIT_FIELDS, "prefix": prefix, "PREFIX": prefix.upper()}
    env = _templates()
    return {out: env.get_template(template).render(**context) for template, out in (
        ("closed_forms.h.j2", f"{prefix}.h"), ("closed_forms.c.j2", f"{prefix}.c"),
        ("fast_route.h.j2", f"{prefix}_hybrid.h"), ("fast_route.c.j2", f"{prefix}_hybrid.c"))}


def load_walker_table(walker_name: str) -> dict:
    """The walker's table (walkers/<name>/walker.toml), loaded by name."""
    if walker_name not in freshness.walkers():
        raise SystemExit(f"no walker {walker_name!r}: walkers/ holds {', '.join(freshness.walkers())}")
    return tomllib.loads((ROOT / "walkers" / walker_name / "walker.toml").read_text(encoding="utf-8"))


def load_walker(walker_name: str) -> tuple[dict, ModuleType]:
    """The walker's table (walkers/<name>/walker.toml) and its spec (walkers/<name>/spec.py),
    loaded by name: codegen knows no walker."""
    return load_walker_table(walker_name), importlib.import_module(f"walkers.{walker_name}.spec")


def generate(output_dir: Path, walker_name: str, derived_path: Path | None = None) -> list[Path]:
    """Write the walker's C library, its manifest and its .casadi files into output_dir/{c,casadi}
    (generated/<walker>/), from its derivation (derived_path, by default output_dir/derived.json).

    Both directories are built in a scratch directory beside them and swapped into place only
    when complete (pipeline.atomic): a reader never sees a partial tree, and an interrupted run
    leaves the old one. c/manifest.json records the digests of every file this stage read
    (pipeline.freshness), derived.json as read here."""
    walker, wiring = load_walker(walker_name)
    stage = freshness.stages(walker_name)["codegen"]
    derived_name = stage.inputs[0]           # generated/<walker>/derived.json, the stage's first input
    derived_bytes = (derived_path or output_dir / "derived.json").read_bytes()
    inputs = {**freshness.digests(stage), derived_name: hashlib.sha256(derived_bytes).hexdigest()}
    data = json.loads(derived_bytes)
    with atomic.replaced_directories(output_dir, ("casadi", "c")) as scratch:
        _write(scratch, data, inputs, walker, wiring, derived_name)
    return sorted(p for sub in ("c", "casadi") for p in (output_dir / sub).rglob("*") if p.is_file())


def _write(output_dir: Path, data: dict, inputs: dict[str, str], walker: dict, wiring: ModuleType,
           derived_name: str) -> None:
    """Everything codegen writes for one walker, into output_dir/{c,casadi} (new, empty directories)."""
    prefix = walker["c_prefix"]
    derived = Derived(data, prefix + "_cg_")
    parameter_names = derived.parameter_names
    models = tuple(walker["variants"])
    sympy_version = data["sympy_version"]
    header = (f"generated by codegen/generate.py from {derived_name} "
              f"(SymPy {sympy_version}, CasADi {ca.__version__}) — do not edit; {license_line()}")
    c_dir, casadi_dir = output_dir / "c", output_dir / "casadi"
    for d in (c_dir, casadi_dir):
        d.mkdir(parents=True)
    if not walker["capabilities"].get("fast_route"):
        # No closed forms and no generated one-degree-of-freedom route (the two-legged walkers):
        # the walker's dynamics as serialised Functions for rimless's n-state simulator, and the
        # manifest that names them. No C: the C templates are the one-DOF walker's.
        _write_dynamics_only(c_dir, casadi_dir, derived, walker, wiring, header, inputs)
        return

    if prefix != LIBRARY_PREFIX:
        # Not a limit of the names (every walker-level name below is the prefix's), but of where
        # the library-level C lives: a second closed-form walker needs it moved to a file of its own.
        raise SystemExit(f"walker {walker['name']!r}: the closed-form templates also write the library's shared C "
                         f"API, so only the walker with c_prefix {LIBRARY_PREFIX!r} may use them, not {prefix!r}")
    variant = _variant_table(walker, models)
    functions = [(spec, build_function(derived, spec)) for spec in wiring.ANALYTIC]
    batch_pairs = {spec.name: build_batch_pair(derived, spec) for spec in wiring.ANALYTIC if spec.inputs}
    dynamics = [build_dynamics(derived, name, state) for name, state in wiring.DYNAMICS]
    margins = [(spec, *build_margins(derived, spec, walker, wiring.INPUT_UNITS)) for spec in wiring.MARGINS]

    # CasADi's code generator writes into a scratch folder; the header line is prepended after.
    analytic_code = [f for spec, f in functions for f in (f, *batch_pairs.get(spec.name, ()))]
    by_name = {f.name(): f for f in dynamics}
    routes = {model: [gait_function(prefix, model, by_name)] for model in models}
    hybrid_functions = [f for model in models for f in routes[model]]
    omega = omega_function(by_name)
    # ω for the C route's choice of piece count, renamed into the hybrid library's namespace.
    p_sx = ca.SX.sym("p", len(parameter_names))
    omega_c = ca.Function(f"{prefix}_hybrid_omega", [p_sx], [omega(p_sx)], ["p"], ["omega"])
    post_impact_c = impact_function(prefix, by_name)
    # The step probe of the certificate of failure, for the models that search from fixed starts.
    probes = {model: probe_function(prefix, model, by_name) for model in models if variant[model]["fallback_starts"]}
    casadi_c(f"{prefix}_hybrid_casadi", [*hybrid_functions, omega_c, post_impact_c, *probes.values()], c_dir, header,
              public_header=f"{prefix}_hybrid.h", null_status=f"{prefix.upper()}_ERR_NULL_POINTER")
    casadi_c(f"{prefix}_casadi", analytic_code, c_dir, header)
    # The fast route as one CasADi Function of (u0, t_set, p), started from the derivation's own
    # linear gait, for graphs that embed it (nlpsol): the generated C's gait, with the guess inside.
    guess_spec = next(spec for spec in wiring.ANALYTIC if spec.name == wiring.EXACT_GAIT)
    guess_function = {spec.name: f for spec, f in functions}[guess_spec.name]
    u0_mx, t_set_mx, p_mx = ca.MX.sym("u0"), ca.MX.sym("t_set"), ca.MX.sym("p", len(parameter_names))
    guess_value, guess_status = guess_function(*ca.vertsplit(p_mx), u0_mx, t_set_mx)
    guess_value = ca.if_else(guess_status == 0, guess_value, np.nan)
    exported_routes = [ca.Function(f"hybrid_gait_{model}", [u0_mx, t_set_mx, p_mx],
                                   [routes[model][-1](guess_value, u0_mx, t_set_mx, p_mx)], ["u0", "t_set", "p"],
                                   ["gait"])
                       for model in models]

    # One status per condition name: the nonlinear closed form's conditions reuse the codes of
    # the linear ones with the same meaning.
    first = {}
    for c in data["conditions"]:
        first.setdefault(c["code"], c)
    statuses = [{"name": c["name"].upper(), "code": code, "message": c["message"]}
                for code, c in sorted(first.items())]
    next_code = max(s["code"] for s in statuses) + 1
    statuses += [{"name": n, "code": WRAPPER_CODE_BASE + i, "message": m} for i, (n, m) in enumerate(WRAPPER_STATUSES)]
    if next_code >= WRAPPER_CODE_BASE:
        raise RuntimeError("derived condition codes collide with the wrapper's")
    manifest_functions = []
    for spec, f in functions:
        manifest_functions.append({
            "name": spec.name, "cg_name": f.name(), "inputs": list(spec.inputs),
            "n_value": int(f.size1_out(0)), "value_names": list(spec.value_names or spec.outputs),
            "scope": spec.scope, "doc": spec.doc,
            "n_k": int(batch_pairs[spec.name][0].size1_out(0)) if spec.name in batch_pairs else 0,
        })
    hybrid = {"functions": {model: [f.name() for f in routes[model]] for model in models},
              "models": list(models), "piece_counts": list(PIECE_COUNTS), "max_piece_angle": MAX_PIECE_ANGLE,
              "omega_function": omega_c.name(), "post_impact_function": post_impact_c.name(),
              "gait_fields": [name for name, _, _ in GAIT_FIELDS],
              "gait_field_units": [unit for _, unit, _ in GAIT_FIELDS],
              "residual_tolerance": RESIDUAL_TOLERANCE,
              "max_torque_angle": MAX_TORQUE_ANGLE, "taylor_order": TAYLOR_ORDER,
              "fallback_starts": list(FALLBACK_STARTS),
              "probe_functions": {model: f.name() for model, f in probes.items()},
              "probe_fields": [name for name, _, _ in PROBE_FIELDS],
              "probe_budget": PROBE_BUDGET, "probe_tolerance": PROBE_TOLERANCE,
              "probe_window_nodes": PROBE_WINDOW_NODES, "probe_passes_for": list(PROBE_PASSES_FOR),
              # The variants' properties, as the template's tests of `model` (walker.toml [variant.*]).
              "exact_gait": wiring.EXACT_GAIT,
              "exact_models": [m for m in models if variant[m]["exact_closed_forms"]],
              "fallback_models": [m for m in models if variant[m]["fallback_starts"]],
              "contact_force_models": [m for m in models if variant[m]["contact_force"]],
              "closed_form_starts": {m: variant[m]["closed_form_start"] for m in models
                                     if "closed_form_start" in variant[m]},
              "exported": {f.name(): {"inputs": f.name_in(), "outputs": f.name_out()} for f in exported_routes},
              "work_size": {f.name(): [int(n) for n in (f.sz_arg(), f.sz_res(), f.sz_iw(), f.sz_w())]
                            for f in hybrid_functions}}
    # The fast route's Functions in CasADi's calling convention, exported for casadi.external.
    casadi_exported = casadi_entry_points((c_dir / f"{prefix}_hybrid_casadi.h").read_text(),
                                          [name for model in models for name in hybrid["functions"][model]])
    route_files = route_headers()
    for out, text in c_sources(prefix, header, manifest_functions, statuses, derived.parameter_table, wiring,
                               hybrid, casadi_exported, route_files).items():
        (c_dir / out).write_text(text)
    # rimless reads the parameters (rimless.Params, the file check, the CLI) from this table;
    # route_headers: the other walkers' headers that <prefix>.h includes.
    manifest = {"header": header, freshness.KEY: inputs, "walker": _walker_record(walker),
                "cg_prefix": derived.cg_prefix, "parameters": list(parameter_names),
                "parameter_table": list(derived.parameter_table),
                "functions": manifest_functions, "statuses": statuses, "hybrid": hybrid, "route_headers": route_files}
    (c_dir / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")

    for f in [f for _, f in functions] + dynamics + [omega] + exported_routes + list(probes.values()) + [f for _, f, _ in margins]:
        f.save(str(casadi_dir / f"{f.name()}.casadi"))
    (casadi_dir / "MANIFEST.json").write_text(json.dumps({
        "header": header,
        # Every Function takes the walker's parameters in this order (as scalars, or as p).
        "parameter_order": list(parameter_names),
        "analytic": {f.name(): _layout(f) for _, f in functions},
        "dynamics": {f.name(): _layout(f) for f in dynamics + [omega]},
        "hybrid": {f.name(): _layout(f) for f in exported_routes},
        # The certificate's step probe (codegen/hybrid.py PROBE_FIELDS), per model that has one.
        "probes": {f.name(): {**_layout(f), "model": model, "fields": [name for name, _, _ in PROBE_FIELDS]}
                   for model, f in probes.items()},
        # Output i of a margin Function is the margin of condition i: its name, status code and
        # the exponents of M, l, g it was divided by.
        "margins": {f.name(): {**_layout(f), "scope": spec.scope, "doc": spec.doc, "conditions": records}
                    for spec, f, records in margins},
    }, indent=1) + "\n")


# What walker.toml's [variant.<model>] tables hold, for a walker with closed forms: which model the
# closed forms solve exactly, its Newton starts, its contact check, and its closed forms' names.
VARIANT_KEYS = {"exact_closed_forms": bool, "fallback_starts": bool, "contact_force": bool, "qbar": str,
                "margins": str, "closed_form_start": str}
VARIANT_OPTIONAL = ("closed_form_start",)


def _variant_table(walker: dict, models: tuple[str, ...]) -> dict[str, dict]:
    """walker.toml's [variant.*] tables, checked: one per model and no other, each with every key
    of VARIANT_KEYS (closed_form_start optional) of its type, and exactly one exact model."""
    table = walker.get("variant", {})
    if set(table) != set(models):
        raise SystemExit(f"walker {walker['name']!r}: [variant.*] tables {sorted(table)} must be its variants {list(models)}")
    for model, row in table.items():
        missing = [k for k in VARIANT_KEYS if k not in row and k not in VARIANT_OPTIONAL]
        unknown = [k for k in row if k not in VARIANT_KEYS]
        wrong = [k for k, v in row.items() if k in VARIANT_KEYS and type(v) is not VARIANT_KEYS[k]]
        if missing or unknown or wrong:
            raise SystemExit(f"walker {walker['name']!r}, [variant.{model}]: missing {missing}, unknown {unknown}, "
                             f"of the wrong type {wrong}")
    exact = [m for m in models if table[m]["exact_closed_forms"]]
    if len(exact) != 1:
        raise SystemExit(f"walker {walker['name']!r}: exactly one variant has exact_closed_forms, not {exact}")
    return {m: dict(table[m]) for m in models}


def _walker_record(walker: dict) -> dict:
    """The walker's table as rimless reads it from its manifest: what it is, its models and
    capabilities, its variants' properties, and the other names its parameters may be given by."""
    about = {key: walker[key] for key in ("name", "title", "source", "c_prefix", "variants", "state", "capabilities")}
    about["aliases"] = walker.get("aliases", [])
    about["variant"] = walker.get("variant", {})
    for key in ("search_horizon", "slope_parameter", "gaits", "schedule", "units", "search", "gait_order",
                "documented_range"):
        # the n-state simulator's search [time unit], its slope, the gaits named by their seeds
        # (rimless.atlas.slope_map), the stance's schedule of input phases (rimless._routes.NStateRoute),
        # its own units, its global search's section, naming rule and documented range (rimless._search)
        if key in walker:
            about[key] = walker[key]
    return about


def _write_dynamics_only(c_dir: Path, casadi_dir: Path, derived: Derived, walker: dict, wiring: ModuleType,
                         header: str, inputs: dict[str, str]) -> None:
    """A walker without generated C: its DYNAMICS as .casadi files, their MANIFEST.json, and
    c/manifest.json (the walker's table, its parameters and its conditions' statuses)."""
    dynamics = [build_dynamics(derived, name, tuple(state)) for name, state in wiring.DYNAMICS]
    for f in dynamics:
        f.save(str(casadi_dir / f"{f.name()}.casadi"))
    statuses = [{"name": c["name"].upper(), "code": c["code"], "message": c["message"]} for c in derived.conditions]
    # A two-legged walker's generated C route (capability generated_route): codegen/two_legged_route.py.
    route = (two_legged_route.write(c_dir, {f.name(): f for f in dynamics}, walker, derived.parameter_names, header)
             if walker["capabilities"].get("generated_route") else {})
    closed_forms = _write_closed_forms(c_dir, {f.name(): f for f in dynamics}, walker, derived.parameter_names, header)
    # Its generated C step map and batch (issue #29): codegen/step_map_route.py.
    steps = (step_map_route.write(c_dir, {f.name(): f for f in dynamics}, walker, wiring, derived.parameter_names,
                                  header) if walker["capabilities"].get("generated_route") else {})
    manifest = {"header": header, freshness.KEY: inputs, "walker": _walker_record(walker),
                "parameters": list(derived.parameter_names), "parameter_table": list(derived.parameter_table),
                "functions": [], "statuses": statuses, "hybrid": {}, "generated_route": route,
                **({"c_closed_forms": closed_forms} if closed_forms else {})}
    if steps:
        manifest["step_map_route"] = steps
    (c_dir / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    (casadi_dir / "MANIFEST.json").write_text(json.dumps({
        "header": header, "parameter_order": list(derived.parameter_names),
        "analytic": {}, "dynamics": {f.name(): _layout(f) for f in dynamics}, "hybrid": {}, "margins": {},
    }, indent=1) + "\n")


if __name__ == "__main__":
    # python -m codegen.generate OUTPUT_DIR [WALKER ...]: each walker (all of walkers/ by default)
    # into OUTPUT_DIR/<walker>/{c,casadi}, from OUTPUT_DIR/<walker>/derived.json.
    atomic.exit_on_interrupt()
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "generated"
    for name in sys.argv[2:] or freshness.walkers():
        for p in generate(out / name, name):
            print(f"wrote {p}")
