"""A hand-typed SciPy model of the semi-passive compass gait (issue #28, item 6): the compass gait of
Goswami, Thuilot & Espiau (1998) with Asano's ankle torque, u = u0 for 0 <= t < T_set after each
heelstrike and u = 0 after.

This module is the independent side of the walker's verification: it reads nothing of
`derivations/`, `walkers/`, `codegen/` or `rimless/`. Its compass gait is verify/two_legged_scipy's
`CompassGait` (the Lagrangian and the angular-momentum impact derived on paper and typed by hand
there); what is added here was typed from the mechanics:

- The torque. The ankle torque u of the ground on the stance leg turns the stance leg's absolute
  angle theta_st, so its virtual work is u d theta_st and its generalised force (u, 0) in
  (theta_st, theta_sw):  M(q) q'' + C(q, q') q' + G(q) = (u, 0).
- The flow's Jacobian with the torque. q'' = M^-1 ((u, 0) - bias), so dq''/dz = M^-1 (-dM/dz q'' -
  dbias/dz), with q'' now the torqued accelerations: the passive Jacobian plus
  -M^-1 (dM/dz) M^-1 (u, 0) in the angle columns (dM/dtheta_sw = -dM/dtheta_st).
- The step. DOP853 with the variational equations over [0, T_set] with u0, then from T_set with 0
  to the heelstrike. The switch is at a fixed time, so the sensitivities flow through it unchanged
  (no saltation term); at the guard the saltation term uses the flow there, u = 0. A heelstrike
  inside [0, T_set) is refused (`ImpactBeforeTset`), as is a step that reaches no heelstrike in
  `t_max` (the walker falls back or stalls: `GaitError`).
- Energy. dE/dt = u theta_st', so over a step E(x-) - E(x+) = u0 (theta_st(T_set) - theta_st(0)):
  `torque_work` gives the right-hand side for the balance check.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.integrate import DOP853, solve_ivp
from scipy.optimize import brentq

from verify.two_legged_scipy import ATOL, GUARD_TOL, RTOL, CompassGait, GaitError

__all__ = ["GaitError", "ImpactBeforeTset", "SemiPassiveCompass", "fixed_point", "step"]


class ImpactBeforeTset(GaitError):
    """The heelstrike comes while the torque is still on (t < T_set)."""


@dataclasses.dataclass(frozen=True)
class SemiPassiveCompass(CompassGait):
    """The compass gait with the ankle torque; u0 [N m] and t_set [s] are the step's inputs."""

    u0: float = 0.0
    t_set: float = 0.1
    t_max: float = 10.0

    def _torque(self, u: float) -> np.ndarray:
        return np.array([u, 0.0])

    def f_u(self, x: np.ndarray, u: float) -> np.ndarray:
        qdd = self._solve_mass(x[:2], self._torque(u) - self.bias(x[:2], x[2:]))
        return np.concatenate((x[2:], qdd))

    def A_u(self, x: np.ndarray, u: float) -> np.ndarray:
        """df/dx with the torque u: the passive Jacobian plus the torque's term through M(q)."""
        out = self.A(x)
        if u == 0.0:
            return out
        mlb = self.m * self.l * self.b
        s = math.sin(x[0] - x[1])
        dM_dst = np.array([[0.0, mlb * s], [mlb * s, 0.0]])
        extra = -self._solve_mass(x[:2], dM_dst @ self._solve_mass(x[:2], self._torque(u)))
        out[2:, 0] += extra
        out[2:, 1] -= extra
        return out


@dataclasses.dataclass(frozen=True)
class Step:
    x_plus: np.ndarray       # the next post-heelstrike state
    x_minus: np.ndarray      # the state just before the heelstrike
    x_switch: np.ndarray     # the state at t = T_set, where the torque ends
    period: float            # the step's duration
    jacobian: np.ndarray     # d x_plus / d x0


@dataclasses.dataclass(frozen=True)
class FixedPoint:
    state: np.ndarray
    period: float
    jacobian: np.ndarray
    eigenvalues: np.ndarray


def _rhs(walker: SemiPassiveCompass, u: float):
    def rhs(t, y):
        x = y[:4]
        return np.concatenate((walker.f_u(x, u), (walker.A_u(x, u) @ y[4:].reshape(4, 4)).ravel()))
    return rhs


def _flow(rhs, y0: np.ndarray, t0: float, t1: float) -> np.ndarray:
    if t1 == t0:
        return y0.copy()
    sol = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=RTOL, atol=ATOL)
    if not sol.success:
        raise GaitError(f"DOP853 failed on [{t0}, {t1}]: {sol.message}")
    return sol.y[:, -1]


def _hits(walker: SemiPassiveCompass, rhs, y0: np.ndarray, t0: float, t1: float):
    """DOP853 from (t0, y0) towards t1, stepping until a heelstrike: (t_old, y_old, t_new, dense) of
    the step that brackets it, or None where [t0, t1] holds none."""
    solver = DOP853(rhs, t0, y0, t_bound=t1, rtol=RTOL, atol=ATOL)
    g_before = walker.guard(y0[:4])
    while solver.status == "running":
        t_old, y_old = solver.t, solver.y.copy()
        msg = solver.step()
        if solver.status == "failed":
            raise GaitError(f"DOP853 failed at t = {t_old}: {msg}")
        g_after = walker.guard(solver.y[:4])
        if walker.is_heelstrike(solver.y[:4], g_before, g_after):
            return t_old, y_old, solver.t, solver.dense_output()
        g_before = g_after
    return None


def step(walker: SemiPassiveCompass, x0) -> Step:
    """One step from the post-heelstrike state x0: the torque phase, the free phase to the
    heelstrike (bracketed on DOP853's steps, located on its dense output, re-integrated and
    polished by Newton on the guard), the reset; the Jacobian with the guard's saltation term."""
    x0 = np.asarray(x0, dtype=float)
    y0 = np.concatenate((x0, np.eye(4).ravel()))
    torque, free = _rhs(walker, walker.u0), _rhs(walker, 0.0)
    if walker.t_set > 0:
        if _hits(walker, torque, y0, 0.0, walker.t_set) is not None:
            raise ImpactBeforeTset(f"the heelstrike comes before T_set = {walker.t_set} s from {x0.tolist()}")
        y_switch = _flow(torque, y0, 0.0, walker.t_set)
    else:
        y_switch = y0
    found = _hits(walker, free, y_switch, walker.t_set, walker.t_max)
    if found is None:
        raise GaitError(f"no heelstrike before t_max = {walker.t_max} s from {x0.tolist()} (falls or stalls)")
    t_old, y_old, t_new, dense = found
    t_hit = brentq(lambda t: walker.guard(dense(t)[:4]), t_old, t_new, xtol=1e-16, rtol=4 * np.finfo(float).eps)
    y = _flow(free, y_old, t_old, t_hit)
    for _ in range(4):
        h = walker.guard(y[:4])
        if abs(h) <= GUARD_TOL:
            break
        dt = -h / (walker.guard_gradient(y[:4]) @ walker.f_u(y[:4], 0.0))
        y = _flow(free, y, t_hit, t_hit + dt)
        t_hit += dt
    x_minus = y[:4].copy()
    Phi = y[4:].reshape(4, 4)
    fx, dh = walker.f_u(x_minus, 0.0), walker.guard_gradient(x_minus)
    saltated = Phi - np.outer(fx, dh @ Phi) / (dh @ fx)
    return Step(walker.reset(x_minus), x_minus, y_switch[:4].copy(), t_hit, walker.reset_jacobian(x_minus) @ saltated)


def torque_work(walker: SemiPassiveCompass, s: Step, x0) -> float:
    """The torque's work over the step: u0 (theta_st(T_set) - theta_st(0)) [J]."""
    return walker.u0 * (s.x_switch[0] - float(np.asarray(x0, float)[0]))


def fixed_point(walker: SemiPassiveCompass, x_guess, tol: float = 1e-13, max_iter: int = 30) -> FixedPoint:
    """Newton on P(x) - x = 0 with the variational Jacobian; every eigenvalue of dP/dx."""
    x = np.asarray(x_guess, dtype=float).copy()
    for _ in range(max_iter):
        s = step(walker, x)
        dx = np.linalg.solve(s.jacobian - np.eye(4), x - s.x_plus)
        x = x + dx
        if np.max(np.abs(dx)) < tol:
            s = step(walker, x)
            eigs = np.linalg.eigvals(s.jacobian)
            return FixedPoint(x, s.period, s.jacobian, eigs[np.argsort(-np.abs(eigs), kind="stable")])
    raise GaitError(f"Newton on the step map did not converge in {max_iter} iterations from {x_guess}")
