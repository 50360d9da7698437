"""The hybrid simulator against the closed forms, and the paper's claims checked on the data.

Each check returns a record {name, value, tolerance, passed, detail}; `make verify` writes them to
report/build/verification.json and the tests assert them.
"""
from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np
import sympy as sp

import rimless
from rimless import analytic, hybrid

ROOT = Path(__file__).resolve().parent.parent


def record(name: str, value: float, tolerance: float, detail: str = "", higher_is_better: bool = False) -> dict:
    passed = value >= tolerance if higher_is_better else value <= tolerance
    return {"name": name, "value": float(value), "tolerance": float(tolerance), "passed": bool(passed),
            "detail": detail}


def linear_grid(params: rimless.Params | None = None) -> list[tuple[float, float]]:
    """Valid (u0, T_set) of the analytic solution over the ranges of the paper's Figs. 5 and 6."""
    params = params or rimless.Params()
    pts = [(u, t) for u in (-0.5, 0.0, 0.5, 1.0, 2.0) for t in (0.0, 0.02, 0.1, 0.2)]
    return [(u, t) for u, t in pts if analytic.check(u, t, params) == "OK"]


def check_linear_model() -> list[dict]:
    """Linear hybrid: Floquet = (47), fixed point = (41) and T*, on both integrators."""
    out = []
    pts = linear_grid()
    for integrator in hybrid.INTEGRATORS:
        worst_q = worst_v = worst_T = 0.0
        for u, t in pts:
            fp = hybrid.fixed_point(u, t, model="linear", integrator=integrator)
            worst_q = max(worst_q, abs(fp.multiplier - analytic.qbar(u, t)))
            worst_v = max(worst_v, abs(fp.thd_minus - analytic.steady_velocity(u, t)))
            worst_T = max(worst_T, abs(fp.period - analytic.linear_period(u, t)))
        n = f"{len(pts)} points (u0, T_set), integrator {integrator}"
        out += [record(f"linear Floquet multiplier vs analytic (47), {integrator}", worst_q, 1e-10, n),
                record(f"linear fixed point vs (41), {integrator}", worst_v, 1e-10, n),
                record(f"linear step period vs closed-form T*, {integrator}", worst_T, 1e-10, n)]
    return out


def check_integrators_agree() -> list[dict]:
    """The generated RK route against the CVODES route, nonlinear model, over the Fig. 5/6 ranges."""
    worst_q = worst_v = 0.0
    pts = linear_grid() + [(1.5, 0.15), (-0.5, 0.3)]
    took_rk = eligible = 0
    omega = rimless.Params().omega
    for u, t in pts:
        fast, reference = (hybrid.fixed_point(u, t, model="nonlinear", integrator=i) for i in ("rk", "cvodes"))
        took_rk += fast.integrator == "rk"
        eligible += omega * analytic.linear_period(u, t) <= hybrid.RK_MAX_STEP_ANGLE
        worst_q = max(worst_q, abs(fast.multiplier - reference.multiplier))
        worst_v = max(worst_v, abs(fast.thd_plus - reference.thd_plus), abs(fast.period - reference.period))
    # Random parameter sets: the generated route's domain rule (ωT* ≤ RK_MAX_STEP_ANGLE) holds
    # its error below the tolerance away from the paper's parameters too.
    random_rk = 0
    for p, u, t in random_cases(60, seed=7):
        try:
            reference = hybrid.fixed_point(u, t, p, "nonlinear", integrator="cvodes")
        except rimless.GaitError:
            continue
        fast = hybrid.fixed_point(u, t, p, "nonlinear")
        random_rk += fast.integrator == "rk"
        worst_q = max(worst_q, abs(fast.multiplier - reference.multiplier))
        worst_v = max(worst_v, abs(fast.thd_plus - reference.thd_plus), abs(fast.period - reference.period))
    n = (f"{len(pts)} points (u0, T_set) and 60 random parameter sets, nonlinear model; "
         f"{took_rk} and {random_rk} took the generated route")
    return [record("nonlinear Floquet multiplier: generated RK vs CVODES", worst_q, 1e-10, n),
            record("nonlinear fixed point and period: generated RK vs CVODES", worst_v, 1e-10, n),
            # Steps longer than RK_MAX_STEP_ANGLE/ω go to CVODES by design; every other point must
            # be served by the generated route, or it is silently slow.
            record("points with omega T* <= RK_MAX_STEP_ANGLE that took the generated route", took_rk, eligible,
                   f"{eligible} of {len(pts)} points are short enough", higher_is_better=True)]


@functools.cache
def _passive_closed_form():
    derived = {r["name"]: r for r in json.loads((ROOT / "generated" / "derived.json").read_text())["results"]}
    from derivations.symbols import INPUT_ORDER
    args = [s for s in INPUT_ORDER if str(s) in ("M", "l", "g", "alpha", "phi")]
    fp = [sp.sympify(e) for e in derived["passive_fixed_point_nonlinear"]["srepr"]]
    mult = [sp.sympify(e) for e in derived["passive_multipliers_nonlinear"]["srepr"]]
    return sp.lambdify(args, fp, "mpmath"), sp.lambdify(args, mult, "mpmath")


PASSIVE_SETS = (rimless.Params(), rimless.Params(alpha=math.pi / 3, phi=0.2),
                rimless.Params(M=2.0, l=0.7, g=3.7, alpha=2 * math.pi / 10, phi=0.06))


def check_passive_nonlinear() -> list[dict]:
    """Passive nonlinear wheel: θ̇⁺* = cot α · 2ω √(sin(α/2) sin φ) and multiplier cos²α."""
    fp_f, mult_f = _passive_closed_form()
    out = []
    for integrator in hybrid.INTEGRATORS:
        worst_v = worst_m = worst_s = 0.0
        for p in PASSIVE_SETS:
            args = (p.M, p.l, p.g, p.alpha, p.phi)
            (_, v_plus), (stance, ret) = (float(x) for x in fp_f(*args)), (float(x) for x in mult_f(*args))
            fp = hybrid.fixed_point(0.0, 0.0, p, "nonlinear", integrator=integrator)
            worst_v = max(worst_v, abs(fp.thd_plus - v_plus))
            worst_m = max(worst_m, abs(math.cos(p.alpha) * fp.multiplier - ret))
            worst_s = max(worst_s, abs(fp.multiplier - stance))
        d = f"{len(PASSIVE_SETS)} parameter sets, integrator {integrator}"
        out += [record(f"passive nonlinear fixed point vs closed form, {integrator}", worst_v, 1e-10, d),
                record(f"passive nonlinear return-map multiplier vs cos^2(alpha), {integrator}", worst_m, 1e-10, d),
                record(f"passive nonlinear stance multiplier vs cos(alpha), {integrator}", worst_s, 1e-10, d)]
    return out


def finite_difference_multiplier(u0: float, t_set: float, model: str, h: float = 1e-4) -> float:
    """Central difference of the step map at the fixed point: a test-only third route."""
    fp = hybrid.fixed_point(u0, t_set, model=model)
    up = hybrid.step(fp.thd_plus + h, u0, t_set, model=model).thd_minus
    down = hybrid.step(fp.thd_plus - h, u0, t_set, model=model).thd_minus
    return (up - down) / (2 * h)


def check_three_routes() -> list[dict]:
    """Closed form, AD through the impact, and a central finite difference agree."""
    out = []
    for model in ("linear", "nonlinear"):
        worst = 0.0
        for u, t in ((1.0, 0.1), (-0.3, 0.05), (0.0, 0.0)):
            ad = hybrid.fixed_point(u, t, model=model).multiplier
            fd = finite_difference_multiplier(u, t, model)
            worst = max(worst, abs(ad - fd))
            if model == "linear":
                worst = max(worst, abs(ad - analytic.qbar(u, t)))
        # The CVODES step map is smooth only to about 1e-12 (its adaptive steps change with the
        # input): a difference quotient carries that noise / h, measured up to 4.5e-8 at h = 1e-5
        # when the base point moves by 1e-11. At h = 1e-4 noise and truncation h^2 |f'''|/6 are
        # both below 1e-9 (measured: at most 4.5e-10 at these three points): tolerance 1e-8.
        out.append(record(f"{model}: AD vs central difference" + (" vs closed form" if model == "linear" else ""),
                          worst, 1e-8, "3 points, h = 1e-4"))
    return out


# The closed-form curves of the Fig. 5/6 sweeps: key -> (legend label, f(u0, t_set, params, d0, steps)).
# report/figures/sweep_plot.py draws each one, and its difference from the exact multipliers, so a
# further closed form is one more line here.
CLOSED_FORMS = {
    "analytic": ("analytic (47)", lambda u, t, p, d0, steps: analytic.qbar(u, t, p)),
    "eq51_closed_linear": ("Eq. (51), closed-form map (linearised)",
                           lambda u, t, p, d0, steps: analytic.paper_qbar(u, t, p, d0=d0, steps=steps)[0]),
}


def sweep(values, key: str, fixed: float, models=("linear", "nonlinear"), d0: float = 0.2, steps: int = 5,
          params: rimless.Params | None = None) -> dict:
    """Q̄ along a T_set or u0 sweep: every CLOSED_FORMS curve, Eq. (51) and Floquet for each model.

    NaN where the analytic solution or the simulation has no valid gait; `reason_*` says why.
    """
    params = params or rimless.Params()
    out = {"x": list(map(float, values)), "reason_analytic": [],
           "closed_forms": {k: label for k, (label, _) in CLOSED_FORMS.items()}}
    for k in CLOSED_FORMS:
        out[k] = []
    for m in models:
        out[f"eq51_{m}"], out[f"floquet_{m}"], out[f"reason_{m}"] = [], [], []
    for x in values:
        u, t = (fixed, float(x)) if key == "t_set" else (float(x), fixed)
        out["reason_analytic"].append(analytic.check(u, t, params))
        for k, (_, f) in CLOSED_FORMS.items():
            try:
                out[k].append(float(f(u, t, params, d0, steps)))
            except rimless.GaitError:
                out[k].append(math.nan)
        for m in models:
            try:
                fp = hybrid.fixed_point(u, t, params, model=m)
                eq51 = hybrid.paper_qbar(u, t, params, model=m, d0=d0, steps=steps)[0]
                out[f"floquet_{m}"].append(fp.multiplier)
                out[f"eq51_{m}"].append(eq51)
                out[f"reason_{m}"].append("OK")
            except rimless.GaitError as exc:
                out[f"floquet_{m}"].append(math.nan)
                out[f"eq51_{m}"].append(math.nan)
                out[f"reason_{m}"].append(exc.reason)
    return out


def check_paper_claims(fig5: dict, fig6: dict) -> list[dict]:
    """'(51) lies slightly above (47)' and 'Q̄ is monotone in T_set and u0', on the data."""
    out = []
    for label, data in (("T_set sweep (Fig. 5)", fig5), ("u0 sweep (Fig. 6)", fig6)):
        a = np.array(data["analytic"])
        for m in ("linear", "nonlinear"):
            e = np.array(data[f"eq51_{m}"])
            ok = np.isfinite(a) & np.isfinite(e)
            gap = e[ok] - a[ok]
            out.append(record(f"{label}: min of Eq. (51) {m} - analytic (must be > 0)", float(gap.min()), 0.0,
                              f"{ok.sum()} points, max gap {gap.max():.4f}", higher_is_better=True))
        for series in ["analytic"] + [f"{k}_{m}" for k in ("eq51", "floquet") for m in ("linear", "nonlinear")]:
            y = np.array(data[series])
            y = y[np.isfinite(y)]
            out.append(record(f"{label}: min increment of {series} (monotone increasing)",
                              float(np.diff(y).min()), 0.0, f"{y.size} points", higher_is_better=True))
    return out


ANALYTIC_CATEGORY = {"OK": "walks", "SETTLING_TIME": "violates settling time"}


def category(reason: str) -> str:
    return ANALYTIC_CATEGORY.get(reason, "falls back")


def random_cases(n: int, seed: int = 51):
    rng = np.random.default_rng(seed)
    cases = []
    while len(cases) < n:
        a = rng.uniform(0.35, 1.45)
        lo, hi = a / 2 * math.tan(a / 2) ** 2, a / 2
        phi = rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo))
        p = rimless.Params(M=rng.uniform(0.5, 3), l=rng.uniform(0.5, 2), g=rng.uniform(3, 15), alpha=a, phi=phi)
        T0 = analytic.linear_period(0.0, 0.0, p)
        u0 = p.M * p.g * p.l * rng.uniform(-0.25, 0.25)
        t_set = T0 * rng.uniform(0.0, 1.2)
        cases.append((p, u0, t_set))
    return cases


def _simulated_category(p, u0, t_set) -> tuple[str, str]:
    """(category, how) from the linear simulation alone, plus the analytic guess when it exists."""
    if analytic.check(u0, t_set, p) == "OK":
        try:
            hybrid.fixed_point(u0, t_set, p, "linear")   # Newton on the simulated map, then re-simulated
            return "walks", "Newton on the simulated step map from the analytic guess"
        except rimless.GaitError:
            pass
    try:
        v = hybrid._scan_guess(u0, t_set, p, "linear")
        hybrid.fixed_point(u0, t_set, p, "linear", guess=v)
        return "walks", "scan of the step map, then Newton"
    except rimless.GaitError as exc:
        how = "no complete step at any sampled velocity" if "no post-impact velocity" in str(exc) else "walk"
        return (category(exc.reason) if exc.reason in ("SETTLING_TIME", "FALLS_BACK") else exc.reason), how


def check_consistency(n: int = 500, seed: int = 51) -> tuple[list[dict], list[dict]]:
    """analytic.check against the linear simulation, case by case.

    Existence (walks or not) must agree everywhere. Among gaits that do not exist, the failure the
    simulation meets first can differ from the first violated analytic condition only where no
    velocity gives a complete step at all (both failures bound an empty range); such cases are
    listed and counted, and any other mismatch fails the check.
    """
    existence, unexplained, explained = [], [], []
    counts: dict[str, int] = {}
    for p, u0, t_set in random_cases(n, seed):
        predicted = category(analytic.check(u0, t_set, p))
        counts[predicted] = counts.get(predicted, 0) + 1
        simulated, how = _simulated_category(p, u0, t_set)
        row = {"params": [p.M, p.l, p.g, p.alpha, p.phi], "u0": u0, "t_set": t_set,
               "analytic": predicted, "simulation": simulated, "how": how}
        if (predicted == "walks") != (simulated == "walks"):
            existence.append(row)
        elif predicted != simulated:
            (explained if how == "no complete step at any sampled velocity" else unexplained).append(row)
    recs = [record("analytic check vs linear simulation: gait existence disagreements", len(existence), 0,
                   f"{n} random parameter sets; analytic categories {counts}"),
            record("analytic check vs linear simulation: unexplained failure-mode disagreements",
                   len(unexplained), 0,
                   f"{len(explained)} cases where no velocity completes a step (both failure modes bound an "
                   "empty range) are listed as explained")]
    return recs, existence + unexplained + [{**r, "explained": True} for r in explained]
