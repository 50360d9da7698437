"""The independent side of the basin maps (issue #29): a basin verdict per cell by the hand-typed
SciPy models of verify/two_legged_scipy.py, which read nothing of derivations/ or rimless/.

A step is two_legged_scipy.step's (DOP853 at rtol 1e-13 with its own heelstrike rule, the impact
polished by Newton), with the fall check of the generated step map (codegen/step_map_route.py)
typed again here: the walker falls where its stance leg's angle (`stance`, state index 0 in
both models) passes ±π/2 before the heelstrike, forward where it has the sign `forward_sign`
(the simplest walker's theta falls forward below -π/2, the compass gait's theta_st above π/2).
The check runs on DOP853's own (adaptive) steps, not on the C step map's samples: a state whose
stance angle grazes ±π/2, or whose swing foot grazes the slope, may be told apart differently.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.integrate import DOP853
from scipy.optimize import brentq

from verify import two_legged_scipy as models

HALF_PI = math.pi / 2
# The sign of each model's stance angle when it falls forward (the docstring says why).
FORWARD_SIGN = {models.SimplestWalker: -1, models.CompassGait: 1}


def step(walker, x0) -> tuple[str, np.ndarray | None, float]:
    """One step: ("OK", x+, T), or ("FALLS_FORWARD" | "FALLS_BACKWARD" | "NO_HEELSTRIKE", None, t)."""
    x0 = np.asarray(x0, dtype=float)
    forward = FORWARD_SIGN[type(walker)]
    solver = DOP853(lambda t, y: walker.f(y), 0.0, x0.copy(), t_bound=walker.t_max, rtol=models.RTOL, atol=models.ATOL)
    g_before = walker.guard(x0)
    while True:
        t_old, y_old = solver.t, solver.y.copy()
        solver.step()
        if solver.status == "failed":
            return "NO_HEELSTRIKE", None, solver.t
        y = solver.y
        g_after = walker.guard(y)
        if walker.is_heelstrike(y, g_before, g_after):
            break
        if forward * y[0] >= HALF_PI:
            return "FALLS_FORWARD", None, solver.t
        if forward * y[0] <= -HALF_PI:
            return "FALLS_BACKWARD", None, solver.t
        if solver.status == "finished":
            return "NO_HEELSTRIKE", None, solver.t
        g_before = g_after
    dense = solver.dense_output()
    t_hit = brentq(lambda t: walker.guard(dense(t)), t_old, solver.t, xtol=1e-16, rtol=4 * np.finfo(float).eps)
    y = models._flow(lambda t, v: walker.f(v), y_old, t_old, t_hit)
    for _ in range(4):
        h = walker.guard(y)
        if abs(h) <= models.GUARD_TOL:
            break
        dt = -h / (walker.guard_gradient(y) @ walker.f(y))
        y = models._flow(lambda t, v: walker.f(v), y, t_hit, t_hit + dt)
        t_hit += dt
    return "OK", walker.reset(y), t_hit


def verdict(walker, x0, gait_state, steps: int, closeness: float) -> tuple[str, int]:
    """The cell's verdict: ("CONVERGES", k) where the k-th state after heelstrike comes within
    `closeness` (largest coordinate) of gait_state, (the fall's name, k) where step k fails, or
    ("UNDECIDED", steps)."""
    x, target = np.asarray(x0, dtype=float), np.asarray(gait_state, dtype=float)
    for k in range(1, steps + 1):
        status, x_next, _ = step(walker, x)
        if status != "OK":
            return status, k
        x = x_next
        if np.max(np.abs(x - target)) < closeness:
            return "CONVERGES", k
    return "UNDECIDED", steps
