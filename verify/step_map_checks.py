"""The closed-form step map of the linearised walker (walkers/rimless_wheel/derivation/step_map.py) against the hybrid
simulator, step by step; R against a finite difference of the simulated map; the basin ends
against simulation, for both models.

Each check returns records like verify.hybrid_checks.record.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

import rimless
from rimless import analytic, hybrid
from verify.hybrid_checks import linear_grid, random_cases, record

WALK_STEPS = 8            # steps compared per walk
BASIN_OFFSET = 1e-6       # relative distance inside/outside a basin end for the simulation checks
CONVERGE_STEPS = 400      # steps allowed to come within CONVERGED of the gait from just inside
CONVERGED = 1e-6          # [rad/s]


def check_map_vs_simulator(n_random: int = 12, seed: int = 12) -> list[dict]:
    """Walks of WALK_STEPS steps by the closed-form map and by CVODES (linear model), compared at
    every step (θ̇⁺ and θ̇⁻), from the gait ± 0.2 rad/s on the Fig. 5/6 grid and from random
    velocities inside the basin on random parameter sets."""
    worst, walks = 0.0, 0
    starts = []
    for u, t in linear_grid():
        if t == 0:
            continue
        v = analytic.steady_post_impact_velocity(u, t)
        starts += [(rimless.Params(), u, t, v + d) for d in (0.2, -0.1)]
    rng = np.random.default_rng(seed)
    for p, u, t in random_cases(4 * n_random, seed):
        if walks >= n_random:
            break
        if t == 0 or analytic.check(u, t, p) != "OK":
            continue
        low, high = analytic.basin(u, t, p)
        top = min(high, 2 * analytic.steady_post_impact_velocity(u, t, p))
        starts.append((p, u, t, low + (top - low) * rng.uniform(0.05, 0.95)))
        walks += 1
    for p, u, t, v in starts:
        sim = hybrid.simulate(v, u, t, WALK_STEPS, p, "linear")
        for i in range(WALK_STEPS):
            worst = max(worst, abs(analytic.pre_impact_velocity(sim.thd_plus[i], u, t, p) - sim.thd_minus[i]),
                        abs(analytic.step_map(sim.thd_plus[i], u, t, p) - sim.thd_plus[i + 1]))
        # The closed-form walk alone, from the same start, stays on the simulated one.
        x = v
        for i in range(WALK_STEPS):
            x = analytic.step_map(x, u, t, p)
            worst = max(worst, abs(x - sim.thd_plus[i + 1]))
    return [record("closed-form step map vs linear simulation, step by step", worst, 1e-10,
                   f"{len(starts)} walks of {WALK_STEPS} steps (paper's grid and {walks} random parameter sets)")]


def second_difference(f, x: float, h: float) -> float:
    """f''(x)/2 by Richardson-extrapolated central second differences (steps h and h/2)."""
    def d2(k):
        return (f(x + k) - 2 * f(x) + f(x - k)) / k**2
    return (4 * d2(h / 2) - d2(h)) / 3 / 2


# The CVODES map is smooth to about 1e-12 (its adaptive steps change with the input): a second
# difference at h/2 = 0.005 carries 4e-12/(h/2)^2 ~ 1.6e-7 of that noise, the extrapolation
# (4 d2(h/2) - d2(h))/3 halved about 1e-7; the extrapolated truncation error is O(h^4 f^(6)) ~ 1e-9.
# Measured: 3.8e-8 over the grid. Tolerance 1e-6, ten times the noise bound.
R_STEP = 0.01
R_TOLERANCE = 1e-6


def check_second_order_coefficient() -> list[dict]:
    """R (closed form) against a finite second difference of the simulated linear map at the gait."""
    worst = 0.0
    pts = [(u, t) for u, t in linear_grid()]
    for u, t in pts:
        v = hybrid.fixed_point(u, t, model="linear").thd_plus
        fd = second_difference(lambda x, u=u, t=t: hybrid.step(x, u, t, model="linear").thd_minus, v, R_STEP)
        worst = max(worst, abs(fd - analytic.qbar_second_order(u, t)))
    return [record("R vs Richardson second difference of the simulated linear map", worst, R_TOLERANCE,
                   f"{len(pts)} points (u0, T_set), h = {R_STEP}")]


def check_paper_qbar_predicted(d0: float = 0.2, steps: int = 5) -> list[dict]:
    """Eq. (51) by iterating the closed-form map vs the linear simulation's (51): the mean, and
    every Q̄_i."""
    worst_mean = worst_step = 0.0
    pts = linear_grid()
    for u, t in pts:
        predicted = analytic.paper_qbar(u, t, d0=d0, steps=steps)
        simulated = hybrid.paper_qbar(u, t, model="linear", d0=d0, steps=steps)
        worst_mean = max(worst_mean, abs(predicted[0] - simulated[0]))
        worst_step = max(worst_step, float(np.max(np.abs(predicted[1] - simulated[1]))))
    n = f"{len(pts)} points (u0, T_set), d0 = {d0}, {steps} steps"
    # Each simulated Q_i divides CVODES' step error (~1e-12) by Δθ̇⁺_i, down to 0.2 (cos α Q̄)^4
    # ≈ 0.02 rad/s on this grid: per-step values agree to ~1e-10, their mean to a few 1e-11.
    return [record("Eq. (51) predicted by the closed-form map vs linear simulation (mean)", worst_mean, 1e-10, n),
            record("Eq. (50) per-step Q_i, closed-form map vs linear simulation", worst_step, 1e-9, n)]


def converges(v: float, u0: float, t_set: float, model: str, v_star: float,
              params: rimless.Params | None = None) -> bool:
    for _ in range(CONVERGE_STEPS):
        v = hybrid.step_map(v, u0, t_set, params, model=model)
        if abs(v - v_star) < CONVERGED:
            return True
    return False


def fails_as_named(v: float, u0: float, t_set: float, model: str, reason: str, at_step: int,
                   params: rimless.Params | None = None) -> bool:
    """From just outside: step `at_step` fails with the end's reason (hybrid.step, full CVODES)
    and the steps before it complete; below an unstable gait the walk instead slows until some
    step fails."""
    if reason == "BELOW_UNSTABLE_GAIT":
        try:
            hybrid.simulate(v, u0, t_set, CONVERGE_STEPS, params, model=model)
        except rimless.GaitError:
            return True
        return False
    for k in range(1, at_step + 1):
        try:
            v = hybrid.step(v, u0, t_set, params, model=model).thd_plus
        except rimless.GaitError as exc:
            return k == at_step and exc.reason == reason   # hybrid.step names the step condition as the basin does
    return False


BASIN_POINTS = ((1.0, 0.1), (-0.5, 0.2), (2.0, 0.2), (-0.5, 0.9), (0.0, 0.05))
# Two more wheels (a six-legged one on a steep slope, a heavy ten-legged one on a shallow slope
# under weaker gravity), with torques in units of M g l and settling times in units of the passive
# step period.
OTHER_WHEELS = (rimless.Params(alpha=math.pi / 3, phi=0.2),
                rimless.Params(M=2.0, l=0.7, g=3.7, alpha=2 * math.pi / 10, phi=0.06))
OTHER_POINTS = ((0.1, 0.1), (-0.05, 0.3), (0.0, 0.2))


def basin_cases() -> list[tuple[rimless.Params, float, float]]:
    cases = [(rimless.Params(), u, t) for u, t in BASIN_POINTS]
    for p in OTHER_WHEELS:
        T0 = analytic.linear_period(0.0, 0.0, p)
        cases += [(p, k * p.M * p.g * p.l, s * T0) for k, s in OTHER_POINTS]
    return cases


def basin_table() -> list[dict]:
    """The basin ends at every case: closed form, and the integrated route for both models."""
    rows = []
    for p, u, t in basin_cases():
        row = {"params": dataclasses.asdict(p), "u0": u, "t_set": t}
        if analytic.check(u, t, p) == "OK":
            b = analytic.basin(u, t, p)
            row["analytic"] = [b.low, b.high, b.low_reason, b.high_reason, b.low_step, b.high_step]
        for model in ("linear", "nonlinear"):
            try:
                b = hybrid.basin(u, t, p, model=model)
                row[model] = [b.low, b.high, b.low_reason, b.high_reason, b.low_step, b.high_step]
            except rimless.GaitError as exc:
                row[model] = exc.reason
        rows.append(row)
    return rows


def check_basin(rows: list[dict]) -> list[dict]:
    """Closed-form basin vs the integrated route (linear), and every end against simulation:
    from BASIN_OFFSET inside the walk converges, from BASIN_OFFSET outside the step fails with the
    end's reason."""
    worst_ends, inside_bad, outside_bad, ends = 0.0, 0, 0, 0
    for row in rows:
        p = rimless.Params(**row["params"])
        u, t = row["u0"], row["t_set"]
        if "analytic" in row and isinstance(row["linear"], list):
            worst_ends = max(worst_ends, abs(row["analytic"][0] - row["linear"][0]),
                             abs(row["analytic"][1] - row["linear"][1]))
        for model in ("linear", "nonlinear"):
            if not isinstance(row[model], list):
                continue
            low, high, low_reason, high_reason, low_step, high_step = row[model]
            v_star = hybrid.fixed_point(u, t, p, model=model).thd_plus
            for value, reason, side, at in ((low, low_reason, -1, low_step), (high, high_reason, +1, high_step)):
                if not math.isfinite(value):
                    continue
                ends += 1
                delta = BASIN_OFFSET * max(value, v_star)
                inside_bad += not converges(value - side * delta, u, t, model, v_star, p)
                outside_bad += not fails_as_named(value + side * delta, u, t, model, reason, at, p)
    n = (f"{ends} basin ends at {len(rows)} points (u0, T_set) on three wheels, both models, "
         f"offset {BASIN_OFFSET:g} relative")
    return [record("basin ends: closed form vs integrated torque phase, linear", worst_ends, 1e-10,
                   f"{len(rows)} points (u0, T_set)"),
            record("basin ends: walks from just inside that do not converge", inside_bad, 0, n),
            record("basin ends: steps from just outside that do not fail with the named reason", outside_bad, 0, n)]
