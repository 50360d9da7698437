"""The rimless wheel's numbers, bit for bit, as recorded before the walkers moved into walkers/.

`record()` evaluates every analytic function (scalar and array), the hybrid fixed point by both
routes and an atlas at a few walkers and points; floats are recorded in hex (exact).
tests/data/rimless_wheel_baseline.json was written by `python tests/walker_baseline.py
tests/data/rimless_wheel_baseline.json` at commit 1f17640, before issue #18's move, and
tests/test_walker_baseline.py holds today's library to it.
"""
import json
import sys
import numpy as np
import rimless
from rimless import analytic, hybrid, atlas, Params

def enc(x):
    if isinstance(x, (tuple, list)):
        return [enc(v) for v in x]
    if isinstance(x, np.ndarray):
        return [enc(v) for v in x.ravel().tolist()]
    if isinstance(x, (float, np.floating)):
        return float(x).hex()
    if isinstance(x, (int, np.integer)):
        return int(x)
    return str(x)

def attempt(f, *a, **k):
    try:
        return enc(f(*a, **k))
    except rimless.GaitError as e:
        return "GaitError:" + e.reason

def record() -> dict:
    walkers = {"paper": Params(), "steep": Params(phi=0.1), "heavy": Params(M=10.0, l=0.5, g=9.81, alpha=np.pi/4, phi=0.09)}
    points = [(0.0, 0.0), (-0.5, 0.2), (0.4, 0.05), (-1.0, 0.5), (0.2, 1.0), (-0.3, 1.5)]
    out = {"analytic": {}, "hybrid": {}, "atlas": {}}
    two = ["eta", "theta_star_tset", "steady_velocity", "F", "qbar", "multiplier", "qbar_gradient", "linear_period",
           "status", "check", "steady_velocity_nonlinear", "qbar_nonlinear", "status_nonlinear", "check_nonlinear",
           "steady_post_impact_velocity", "qbar_second_order", "paper_qbar_second_order"]
    one = ["F_coefficients", "F_min", "G", "dG_dtset", "deadbeat_u0", "deadbeat_u0_candidate"]
    three = ["step_map", "pre_impact_velocity", "step_multiplier"]
    ts = np.array([0.0, 0.05, 0.1, 0.3, 0.7, 1.2])
    for wn, p in walkers.items():
        rec = {}
        for n in two:
            f = getattr(analytic, n)
            rec[n] = [attempt(f, u, t, p) for u, t in points]
            U = np.array([u for u, _ in points]); T = np.array([t for _, t in points])
            rec[n + "[array]"] = attempt(f, U, T, p)
        for n in one:
            f = getattr(analytic, n)
            rec[n] = [attempt(f, t, p) for t in ts]
            rec[n + "[array]"] = attempt(f, ts, p)
        rec["barrier_bounds"] = attempt(analytic.barrier_bounds, p)
        for n in three:
            f = getattr(analytic, n)
            rec[n] = [attempt(f, 1.0 + 0.1 * i, u, t, p) for i, (u, t) in enumerate(points)]
        rec["basin"] = [attempt(lambda *a: (lambda b: (b[0], b[1], b.low_reason, b.high_reason))(analytic.basin(*a)), u, t, p) for u, t in points[:3]]
        rec["paper_qbar"] = [attempt(analytic.paper_qbar, u, t, p) for u, t in points[:3]]
        out["analytic"][wn] = rec
        h = {}
        for model in ("nonlinear", "linear"):
            h[model] = {
                "fixed_point": [attempt(lambda *a, **k: (lambda f: (f.thd_minus, f.thd_plus, f.period, f.qbar, f.multiplier, f.integrator))(hybrid.fixed_point(*a, **k)), u, t, p, model=model) for u, t in points],
                "qbar": [attempt(hybrid.qbar, u, t, p, model=model) for u, t in points],
                "multiplier": [attempt(hybrid.multiplier, u, t, p, model=model) for u, t in points],
                "status": attempt(hybrid.status, np.array([u for u, _ in points]), np.array([t for _, t in points]), p, model=model),
                "qbar_cvodes": [attempt(hybrid.qbar, u, t, p, model=model, integrator="cvodes") for u, t in points[:3]],
            }
        out["hybrid"][wn] = h
    p = walkers["paper"]
    u = np.linspace(-1.5, 1.5, 9); t = np.linspace(0.0, 1.5, 7)
    for model in ("nonlinear", "linear"):
        a = atlas.multiplier_map(u, t, p, model=model)
        out["atlas"][model] = {"value": enc(np.asarray(a.value)), "status": enc(np.asarray(a.status))}
    return out


if __name__ == "__main__":
    json.dump(record(), open(sys.argv[1], "w"), indent=0, sort_keys=True)
