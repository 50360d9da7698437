"""A hand-typed SciPy model of the rimless wheel, the verification route that does not read its
derivation (issue #18, item 5).

Every other simulation route of the wheel (rimless.hybrid's CVODES and generated routes, the
closed forms) evaluates the dynamics the derivation produced, so an error in the model itself
(walkers/rimless_wheel/derivation/model.py) would pass through all of them alike. This module
reads nothing of walkers/, derivations/ or generated/: the equations below were typed from the
physics of the paper's Section III.

Model (angles from the vertical, positive forward; slope phi, inter-leg angle alpha):
  stance        theta'' = (g/l) sin(theta) + u/(M l^2),  u = u0 for 0 <= t < T_set, else 0
  impact        when theta reaches phi + alpha/2: theta -> phi - alpha/2, theta' -> cos(alpha) theta'
                (angular momentum about the new contact of a point mass M at the hub)

`step` integrates one stance with DOP853 together with the variational equation
d(delta)'' = (g/l) cos(theta) delta, so that dtheta'-/dtheta'+ (the paper's Q-bar) comes with the
step: the impact happens at a state-dependent time, which adds -theta''(T) delta_theta / theta'(T)
to the velocity's sensitivity, while the torque's end, at the fixed time T_set, adds nothing.
`fixed_point` finds the gait by Newton on cos(alpha) theta'-(theta'+) = theta'+.
"""
from __future__ import annotations

import dataclasses
import math

from scipy.integrate import solve_ivp

RTOL = 1e-13
ATOL = 1e-14


@dataclasses.dataclass(frozen=True)
class RimlessWheel:
    M: float
    l: float
    g: float
    alpha: float
    phi: float

    def acceleration(self, theta: float, u: float) -> float:
        return self.g / self.l * math.sin(theta) + u / (self.M * self.l**2)

    def _flow(self, u: float):
        def f(_t, x):
            theta, thd, d_theta, d_thd = x
            return [thd, self.acceleration(theta, u), d_thd, self.g / self.l * math.cos(theta) * d_theta]
        return f

    def step(self, thd_plus: float, u0: float, t_set: float, max_time: float = 200.0) -> tuple[float, float, float]:
        """One stance from theta'+ (the impact included): (theta'- before the impact, d theta'- / d theta'+,
        the step's duration [s])."""
        theta_minus = self.phi + self.alpha / 2

        def reach(_t, x):
            return x[0] - theta_minus
        reach.terminal, reach.direction = True, 1.0
        x = [self.phi - self.alpha / 2, thd_plus, 0.0, 1.0]
        t0 = 0.0
        if t_set > 0:
            torque = solve_ivp(self._flow(u0), (0.0, t_set), x, method="DOP853", rtol=RTOL, atol=ATOL,
                               events=reach)
            if torque.t_events[0].size:
                raise ValueError("the step ends within the torque phase")
            x, t0 = torque.y[:, -1], t_set
        passive = solve_ivp(self._flow(0.0), (t0, t0 + max_time), x, method="DOP853", rtol=RTOL, atol=ATOL,
                            events=reach)
        if not passive.t_events[0].size:
            raise ValueError("the wheel does not reach its next impact")
        theta, thd, d_theta, d_thd = passive.y_events[0][0]
        if thd <= 0:
            raise ValueError("the wheel reverses")
        qbar = d_thd - self.acceleration(theta, 0.0) * d_theta / thd
        return thd, qbar, passive.t_events[0][0]

    def fixed_point(self, u0: float, t_set: float, thd_plus: float | None = None) -> dict[str, float]:
        """The gait: theta'+ with cos(alpha) theta'-(theta'+) = theta'+, by Newton from a passive
        energy estimate (or `thd_plus`); its theta'-, period, Q-bar and lambda = cos(alpha) Q-bar."""
        R = math.cos(self.alpha)
        # Passive energy balance: the drop over a step restores the impact's loss (l = leg length).
        drop = 2 * self.g / self.l * (math.cos(self.phi - self.alpha / 2) - math.cos(self.phi + self.alpha / 2))
        v = thd_plus if thd_plus is not None else R * math.sqrt(max(drop, 1e-12) / (1 - R**2))
        for _ in range(60):
            thd_minus, qbar, _ = self.step(v, u0, t_set)
            residual = R * thd_minus - v
            v_new = v - residual / (R * qbar - 1)
            if abs(v_new - v) <= 1e-15 * abs(v):
                v = v_new
                break
            v = v_new
        else:
            raise ValueError("Newton found no gait")
        thd_minus, qbar, period = self.step(v, u0, t_set)
        return {"thd_plus": v, "thd_minus": thd_minus, "period": period, "qbar": qbar, "multiplier": R * qbar}
