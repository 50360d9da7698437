"""An independent reference for the steady gait of the active rimless wheel, for the tests.

Written from the paper alone, sharing no code with rimless: the stance ODE (13) (or its
linearisation (14)) with u = u0 held for T_set after the impact, integrated by SciPy's DOP853 at
rtol 1e-13 together with its variational equation in θ̇⁺; then the passive phase by its energy
integral (exact for either model) up to θ⁻ = φ + α/2; the impact θ̇⁺ = cos α θ̇⁻ (Section III.B).
The fixed point θ̇⁺ = cos α θ̇⁻(θ̇⁺) is bracketed and solved by brentq, and
Q̄ = dθ̇⁻_{i+1}/dθ̇⁺_i comes from the variational equation (no finite difference).
"""
from __future__ import annotations

import functools
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

RTOL, ATOL = 1e-13, 1e-15


def _torque_phase(v, u0, t_set, p, model):
    """(θ, θ̇, ∂θ/∂θ̇⁺, ∂θ̇/∂θ̇⁺) at T_set from θ⁺ = φ - α/2, θ̇⁺ = v, and the least θ̇ and
    greatest θ on the way (sampled densely) for the no-reversal and settling-time conditions."""
    w2 = p.g / p.l
    b = u0 / (p.M * p.l**2)

    def rhs(_, x):
        restoring, slope = (math.sin(x[0]), math.cos(x[0])) if model == "nonlinear" else (x[0], 1.0)
        return [x[1], w2 * restoring + b, x[3], w2 * slope * x[2]]

    x0 = [p.phi - p.alpha / 2, v, 0.0, 1.0]
    if t_set == 0:
        return np.array(x0), v, x0[0]
    sol = solve_ivp(rhs, (0.0, t_set), x0, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    assert sol.success, sol.message
    samples = sol.sol(np.linspace(0.0, t_set, 401))
    return sol.y[:, -1], float(samples[1].min()), float(samples[0].max())


def _pre_impact(v, u0, t_set, p, model):
    """θ̇⁻ and dθ̇⁻/dθ̇⁺ of one step from θ̇⁺ = v, or None where the step fails."""
    w2 = p.g / p.l
    (th, thd, dth, dthd), least_thd, most_th = _torque_phase(v, u0, t_set, p, model)
    th_minus = p.phi + p.alpha / 2
    if least_thd <= 0 or most_th >= th_minus:
        return None                       # falls back, or reaches the impact posture, before T_set
    # The passive phase's energy integral, ½θ̇² + V(θ) conserved: V = ω² cos θ (13), -ω²θ²/2 (14).
    potential = (lambda x: w2 * math.cos(x)) if model == "nonlinear" else (lambda x: -w2 * x * x / 2)
    force = (lambda x: w2 * math.sin(x)) if model == "nonlinear" else (lambda x: w2 * x)
    energy = thd * thd / 2 + potential(th)
    top = max(th, 0.0)                    # the barrier at θ = 0, when the torque ends before it
    if energy - potential(top) <= 0:
        return None
    thd_minus = math.sqrt(2 * (energy - potential(th_minus)))
    # d(θ̇⁻²/2) = dE = θ̇ dθ̇ + V'(θ) dθ at T_set, with V' = -ω² sin θ (or -ω² θ): minus the force.
    return thd_minus, (thd * dthd - force(th) * dth) / thd_minus


@functools.lru_cache(maxsize=64)
def gait(u0: float, t_set: float, p, model: str = "nonlinear", bracket: tuple[float, float] | None = None):
    """(θ̇⁺, Q̄) of the steady gait [rad/s, 1], or None where a scan finds none.

    bracket: (low, high) in θ̇⁺ where the step completes and the residual r(v) = v - cos α θ̇⁻(v)
    changes sign (brentq raises ValueError otherwise: the claimed gait is not there); default, a
    scan of θ̇⁺ over ω (0.05 … 8) with the edges where steps stop completing refined, taking the
    upper sign change (the stable one of the two gaits (40) gives). Solved by brentq to 1e-15."""
    omega = math.sqrt(p.g / p.l)

    def residual(v):
        step = _pre_impact(v, u0, t_set, p, model)
        return math.nan if step is None else v - math.cos(p.alpha) * step[0]

    if bracket is None:
        grid = list(omega * np.linspace(0.05, 8.0, 320))
        values = [residual(v) for v in grid]
        # Where a step starts or stops completing between two grid points, the edge (found by
        # bisection to 1e-13) joins the grid: a gait in a window narrower than the grid is found.
        for k in range(len(grid) - 1, 0, -1):
            lo, hi = grid[k - 1], grid[k]
            if np.isfinite(values[k - 1]) == np.isfinite(values[k]):
                continue
            inside_hi = np.isfinite(values[k])
            while hi - lo > 1e-13 * hi:
                mid = (lo + hi) / 2
                if np.isfinite(residual(mid)) == inside_hi:
                    hi = mid
                else:
                    lo = mid
            edge = hi if inside_hi else lo
            grid.insert(k, edge)
            values.insert(k, residual(edge))
        brackets = [(a, b) for a, b, ra, rb in zip(grid, grid[1:], values, values[1:])
                    if np.isfinite(ra) and np.isfinite(rb) and ra * rb <= 0]
        if not brackets:
            return None
        bracket = brackets[-1]             # the upper root: the stable one of the two (40) gives
    v = brentq(residual, *bracket, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    _, qbar = _pre_impact(v, u0, t_set, p, model)
    return v, qbar
