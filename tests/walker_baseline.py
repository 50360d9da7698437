"""The rimless wheel's numbers, bit for bit, as recorded before the walkers moved into walkers/.

`record()` evaluates every analytic function (scalar and array), the hybrid fixed point by both
routes and an atlas at a few walkers and points; floats are recorded in hex (exact).
tests/data/rimless_wheel_baseline.json was written by `python tests/walker_baseline.py
tests/data/rimless_wheel_baseline.json` at commit 1f17640, before issue #18's move, and
tests/test_walker_baseline.py holds today's library to it.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

import rimless
from rimless import Params, analytic, atlas, hybrid

WALKERS = {"paper": {}, "steep": {"phi": 0.1},
           "heavy": {"M": 10.0, "l": 0.5, "g": 9.81, "alpha": np.pi / 4, "phi": 0.09}}
POINTS = [(0.0, 0.0), (-0.5, 0.2), (0.4, 0.05), (-1.0, 0.5), (0.2, 1.0), (-0.3, 1.5)]
OF_U0_AND_T_SET = ["eta", "theta_star_tset", "steady_velocity", "F", "qbar", "multiplier", "qbar_gradient",
                   "linear_period", "status", "check", "steady_velocity_nonlinear", "qbar_nonlinear",
                   "status_nonlinear", "check_nonlinear", "steady_post_impact_velocity", "qbar_second_order",
                   "paper_qbar_second_order"]
OF_T_SET = ["F_coefficients", "F_min", "G", "dG_dtset", "deadbeat_u0", "deadbeat_u0_candidate"]
OF_A_STEP = ["step_map", "pre_impact_velocity", "step_multiplier"]
T_SET = np.array([0.0, 0.05, 0.1, 0.3, 0.7, 1.2])


def encode(x):
    """Floats as hex (exact), arrays and tuples as lists, anything else as its string."""
    if isinstance(x, (tuple, list)):
        return [encode(v) for v in x]
    if isinstance(x, np.ndarray):
        return [encode(v) for v in x.ravel().tolist()]
    if isinstance(x, (float, np.floating)):
        return float(x).hex()
    if isinstance(x, (int, np.integer)):
        return int(x)
    return str(x)


def attempt(f, *args, **kwargs):
    """f's value, encoded, or the reason of the GaitError it raised."""
    try:
        return encode(f(*args, **kwargs))
    except rimless.GaitError as e:
        return "GaitError:" + e.reason


def _basin(u0, t_set, params):
    b = analytic.basin(u0, t_set, params)
    return b[0], b[1], b.low_reason, b.high_reason


def _fixed_point(u0, t_set, params, model):
    f = hybrid.fixed_point(u0, t_set, params, model=model)
    return f.thd_minus, f.thd_plus, f.period, f.qbar, f.multiplier, f.integrator


def record() -> dict:
    out: dict = {"analytic": {}, "hybrid": {}, "atlas": {}}
    u_points = np.array([u for u, _ in POINTS])
    t_points = np.array([t for _, t in POINTS])
    for walker, values in WALKERS.items():
        p = Params(**values)
        rec = {}
        for name in OF_U0_AND_T_SET:
            f = getattr(analytic, name)
            rec[name] = [attempt(f, u, t, p) for u, t in POINTS]
            rec[name + "[array]"] = attempt(f, u_points, t_points, p)
        for name in OF_T_SET:
            f = getattr(analytic, name)
            rec[name] = [attempt(f, t, p) for t in T_SET]
            rec[name + "[array]"] = attempt(f, T_SET, p)
        rec["barrier_bounds"] = attempt(analytic.barrier_bounds, p)
        for name in OF_A_STEP:
            f = getattr(analytic, name)
            rec[name] = [attempt(f, 1.0 + 0.1 * i, u, t, p) for i, (u, t) in enumerate(POINTS)]
        rec["basin"] = [attempt(_basin, u, t, p) for u, t in POINTS[:3]]
        rec["paper_qbar"] = [attempt(analytic.paper_qbar, u, t, p) for u, t in POINTS[:3]]
        out["analytic"][walker] = rec
        out["hybrid"][walker] = {model: {
            "fixed_point": [attempt(_fixed_point, u, t, p, model) for u, t in POINTS],
            "qbar": [attempt(hybrid.qbar, u, t, p, model=model) for u, t in POINTS],
            "multiplier": [attempt(hybrid.multiplier, u, t, p, model=model) for u, t in POINTS],
            "status": attempt(hybrid.status, u_points, t_points, p, model=model),
            "qbar_cvodes": [attempt(hybrid.qbar, u, t, p, model=model, integrator="cvodes") for u, t in POINTS[:3]],
        } for model in ("nonlinear", "linear")}
    u = np.linspace(-1.5, 1.5, 9)
    t = np.linspace(0.0, 1.5, 7)
    for model in ("nonlinear", "linear"):
        a = atlas.multiplier_map(u, t, Params(), model=model)
        out["atlas"][model] = {"value": encode(np.asarray(a.value)), "status": encode(np.asarray(a.status))}
    return out


if __name__ == "__main__":
    Path(sys.argv[1]).write_text(json.dumps(record(), indent=0, sort_keys=True))
