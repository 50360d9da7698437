"""Generated C against the exact SymPy expressions of generated/rimless_wheel/derived.json, at 50 digits.

Each C function is compared with an independent reference: the exact srepr of the result it
implements (not the rewritten form the C was generated from), parsed by SymPy and evaluated by
mpmath at 50 significant digits. Qbar is compared with the printed shape (47), the gradient with
SymPy's symbolic derivative of (47).
"""
from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import mpmath
import numpy as np
import sympy as sp

import rimless
from rimless import analytic

ROOT = Path(__file__).resolve().parent.parent
DIGITS = 50
TOLERANCE = 1e-13  # relative where |value| >= 1, absolute below

# C function -> (reference results, concatenated), as named in derived.json.
REFERENCES = {
    "eta": ("eta",), "theta_star_tset": ("theta_star_tset",), "steady_velocity": ("steady_velocity",),
    "F_coefficients": ("F_C2", "F_C1", "F_C0"), "F": ("F",), "F_min": ("F_min",), "G": ("G",),
    "dG_dtset": ("dG_dtset",), "qbar": ("qbar",), "linear_period": ("linear_period",),
    "barrier_bounds": ("slope_domain",), "deadbeat_u0": ("deadbeat_u0",),
    "steady_post_impact_velocity": ("steady_post_impact_velocity",),
    "step_map": ("step_map",), "pre_impact_velocity": ("pre_impact_velocity",),
    "step_multiplier": ("step_multiplier",), "qbar_second_order": ("qbar_second_order",),
    "paper_qbar_second_order": ("paper_qbar_second_order",),
}
# Post-impact velocities [rad/s] for the step-map functions, over each (u0, T_set) of STEP_GRID.
STEP_VELOCITIES = (0.3, 0.9, 1.2, 1.5, 3.0, 10.0)
STEP_GRID = ((-0.5, 0.1), (0.0, 0.0), (1e-8, 1e-8), (1.0, 0.1), (2.0, 0.2), (1.0, 1e-6))
INITIAL_ERRORS = (1e-3, 0.2)
STEP_COUNTS = (1.0, 5.0)
PARAMETERS = rimless.params.PARAMETER_NAMES
# The paper's wheel, a six-legged wheel on a steep slope and a heavy ten-legged one on a shallow one.
PARAMETER_SETS = (rimless.Params(), rimless.Params(alpha=math.pi / 3, phi=0.3),
                  rimless.Params(M=2.0, l=0.7, g=3.7, alpha=2 * math.pi / 10, phi=0.06))


@functools.cache
def _derived() -> dict:
    return {r["name"]: r for r in json.loads((ROOT / "generated" / "rimless_wheel" / "derived.json").read_text())["results"]}


@functools.cache
def _symbols() -> dict[str, sp.Symbol]:
    """The symbols of derived.json by name, with their assumptions, as its sreprs spell them."""
    return symbols_of(_derived().values())


def symbols_of(records) -> dict[str, sp.Symbol]:
    """The free symbols of derived.json records (their srepr), by name."""
    found: dict[str, sp.Symbol] = {}
    for rec in records:
        for text in rec["srepr"]:
            found.update({str(s): s for s in sp.sympify(text).free_symbols})
    return found


def _exact(name: str) -> list[sp.Expr]:
    """A result with its bindings substituted, exactly (srepr parsed by SymPy)."""
    rec = _derived()[name]
    exprs = [sp.sympify(e) for e in rec["srepr"]]
    subs = {}
    for sym, target in rec["bindings"].items():
        (value,) = _exact(target)
        subs[_symbols()[sym]] = value
    return [e.subs(subs) for e in exprs]


@functools.cache
def reference(name: str):
    """An mpmath function of (params..., inputs...) returning the list of exact values."""
    if name == "qbar_gradient":
        (q,) = _exact("qbar")
        exprs = [sp.diff(q, _symbols()["u0"]), sp.diff(q, _symbols()["t_set"])]
    else:
        exprs = [e for r in REFERENCES[name] for e in _exact(r)]
    spec = analytic._SPECS[name]
    args = [_symbols()[n] for n in PARAMETERS + tuple(spec["inputs"])]
    return sp.lambdify(args, exprs, modules="mpmath")


def exact_values(name: str, params: rimless.Params, inputs: tuple[float, ...]) -> list:
    with mpmath.workdps(DIGITS):
        vals = reference(name)(*(mpmath.mpf(getattr(params, p)) for p in PARAMETERS),
                               *(mpmath.mpf(x) for x in inputs))
        return [mpmath.mpf(v) for v in vals]


def error(computed: float, exact) -> float:
    """|computed - exact|, relative where |exact| >= 1."""
    scale = max(1, abs(exact))
    return float(abs(mpmath.mpf(computed) - exact) / scale)


def grid(params: rimless.Params) -> list[tuple[float, float]]:
    """(u0, t_set) over the valid domain and its edges: u0 → 0 and T_set from 1e-8 s to near T*."""
    u0s = [-1.0, -0.5, -0.1, -1e-3, -1e-8, -1e-14, 0.0, 1e-14, 1e-8, 1e-3, 0.1, 0.5, 1.0, 2.0, 4.0]
    t_sets = [0.0, 1e-8, 1e-6, 1e-4, 1e-3, 0.01, 0.03, 0.1, 0.2]
    points = [(u, t) for u in u0s for t in t_sets]
    # Near the settling-time boundary: T_set = 0.98 T*(u0, T_set), found by fixed-point iteration.
    for u in (0.0, 0.5, 1.0, 2.0):
        t = 0.1
        for _ in range(60):
            try:
                t = 0.98 * analytic.linear_period(u, t, params)
            except rimless.GaitError:
                break
        points.append((u, t))
    return points


def accuracy_table(params_list=None) -> dict[str, dict]:
    """Max error per function over the grid (valid points only), with the worst point."""
    params_list = params_list or PARAMETER_SETS
    table = {}
    for name in [*REFERENCES, "qbar_gradient"]:
        spec = analytic._SPECS[name]
        worst, worst_rel, at, count = 0.0, 0.0, None, 0
        for params in params_list:
            pts = [()] if not spec["inputs"] else (
                [(t,) for t in sorted({t for _, t in grid(params)})] if spec["inputs"] == ["t_set"] else grid(params))
            if spec["inputs"] == ["thd_plus", "u0", "t_set"]:
                pts = [(v, u, t) for v in STEP_VELOCITIES for u, t in STEP_GRID]
            elif spec["inputs"] == ["u0", "t_set", "d0", "n_steps"]:
                pts = [(u, t, d, n) for u, t in STEP_GRID for d in INITIAL_ERRORS for n in STEP_COUNTS]
            batch = None
            if spec["inputs"]:
                # The batch path (hoisted pre/pt code) over the same points, checked alike.
                cols = list(zip(*pts))
                batch = analytic._call(name, tuple(np.array(c) for c in cols), params, vector=True)
            for idx, inputs in enumerate(pts):
                try:
                    got = analytic._call(name, inputs, params, vector=True)
                except rimless.GaitError:
                    if batch is not None and not all(np.isnan(b[idx]) for b in batch):
                        raise AssertionError(f"{name}{inputs}: batch returned a number where scalar raised")
                    continue
                got = got if isinstance(got, tuple) else (got,)
                if batch is not None:
                    got = got + tuple(float(b[idx]) for b in batch)
                exact = exact_values(name, params, inputs)
                for g_val, e_val in zip(got, exact + exact):
                    err = error(g_val, e_val)
                    count += 1
                    if e_val != 0:
                        worst_rel = max(worst_rel, float(abs(mpmath.mpf(g_val) - e_val) / abs(e_val)))
                    if err > worst:
                        worst, at = err, {"params": [getattr(params, p) for p in PARAMETERS],
                                          "inputs": list(inputs), "value": float(e_val)}
        table[name] = {"max_error": worst, "max_relative_error": worst_rel, "points": count, "worst": at}
    return table


EPS = 2.0**-52
ULPS = 8   # "a few ulps": the measured worst case is reported beside it


def conditioning_near_deadbeat(params_list=None) -> dict:
    """Q̄ near its zero (the deadbeat torque), where relative accuracy is limited by conditioning.

    κ = (|u0 ∂Q̄/∂u0| + |T_set ∂Q̄/∂T_set|)/|Q̄| is the relative condition number of (47), taken
    from mpmath's exact derivatives; a backward-stable evaluation has relative error ≲ ulps·κ·ε.
    Reports the worst ratio error/(κ ε) over points approaching u0* from both sides.
    """
    params_list = params_list or PARAMETER_SETS
    (q,) = _exact("qbar")
    S = _symbols()
    args = [S[n] for n in PARAMETERS + ("u0", "t_set")]
    fq = sp.lambdify(args, q, "mpmath")
    fu = sp.lambdify(args, sp.diff(q, S["u0"]), "mpmath")
    ft = sp.lambdify(args, sp.diff(q, S["t_set"]), "mpmath")
    worst_ratio, worst_kappa, count = 0.0, 0.0, 0
    for params in params_list:
        t_grid = np.linspace(0.01, 2 * analytic.linear_period(0.0, 0.0, params), 200)
        u_star = analytic.deadbeat_u0(t_grid, params)
        for t, us in zip(t_grid[np.isfinite(u_star)][::10], u_star[np.isfinite(u_star)][::10]):
            for rel in (1e-2, 1e-4, 1e-6, 1e-8, -1e-8, -1e-6, -1e-4, -1e-2):
                u = float(us * (1 + rel))
                try:
                    got = analytic.qbar(u, float(t), params)
                except rimless.GaitError:
                    continue
                with mpmath.workdps(DIGITS):
                    x = [mpmath.mpf(getattr(params, p)) for p in PARAMETERS] + [mpmath.mpf(u), mpmath.mpf(float(t))]
                    exact = fq(*x)
                    u_x, t_x = x[len(PARAMETERS)], x[len(PARAMETERS) + 1]
                    kappa = (abs(u_x * fu(*x)) + abs(t_x * ft(*x))) / abs(exact)
                    rel_err = abs(mpmath.mpf(got) - exact) / abs(exact)
                ratio = float(rel_err / (kappa * EPS))
                count += 1
                if ratio > worst_ratio:
                    worst_ratio, worst_kappa = ratio, float(kappa)
    return {"points": count, "worst_error_over_kappa_eps": worst_ratio, "kappa_at_worst": worst_kappa,
            "ulps_allowed": ULPS}
