"""Hand-typed SciPy reference of the compass biped that holds its impact posture (issue #20,
item 6): the four-state walker with a computed hip torque, integrated by DOP853.

This module reads nothing of `derivations/`, `walkers/` or `rimless/`: every equation below was
typed by hand from the mechanics of Goswami's compass biped (point masses m at a from each foot, b
from the hip, m_h at the hip, l = a + b, slope phi).

Coordinates: each leg's foot-to-hip direction e(q) = (sin q, cos q) at angle q from the vertical,
positive towards the downhill walking direction +x; x = (q1, q2, w1, w2), q1 the stance leg.
Lagrangian (stance foot a pivot at the origin):
    T = 1/2 [(m a^2 + (m + m_h) l^2) w1^2 + m b^2 w2^2 - 2 m l b cos(q1 - q2) w1 w2]
    V = g [(m a + (m + m_h) l) cos q1 - m b cos q2]
Euler-Lagrange, with the ankle torque u on the stance leg and the hip torque tau on the swing leg
(its reaction on the stance leg), virtual work u dq1 + tau (dq2 - dq1):
    M(q) qdd + C(q, w) + G(q) = (u - tau, tau),
    M = [[m a^2 + (m + m_h) l^2, -m l b c], [-m l b c, m b^2]],  c = cos(q1 - q2), s = sin(q1 - q2),
    C = (-m l b s w2^2, m l b s w1^2),  G = (-g (m a + (m + m_h) l) sin q1, g m b sin q2).
The hip: computed torque on y = q1 + q2 - 2 phi (the legs mirrored about the slope normal):
y'' = qdd1 + qdd2 is affine in tau; tau solves y'' = -Kp y - Kd y'.
The impact: at q1 = phi + alpha/2 (rising), the legs swap, and the whole walker's angular momentum
about the new stance foot is conserved (the ground's impulse acts there, the hip's is internal);
with the impulsive hip torque the post-impact velocities also satisfy y' = 0. The angular
momenta are computed from the masses' positions and velocities, not from a formula.

Jacobians: of the flow by the complex step (the model is written in complex-safe NumPy), the
step's by the variational equations and the saltation at the guard. `fixed_point` is Newton on
the post-impact stance velocity on the constraint; `qbar` is d w1^-/d w1^+ along (0, 0, 1, -1).
"""
from __future__ import annotations

import dataclasses

import numpy as np
from scipy.integrate import solve_ivp

RTOL, ATOL = 1e-13, 1e-14


@dataclasses.dataclass(frozen=True)
class Biped:
    m: float = 5.0
    m_h: float = 10.0
    a: float = 0.5
    b: float = 0.5
    g: float = 9.81
    alpha: float = 0.5
    phi: float = np.pi / 60
    Kp: float = 100.0
    Kd: float = 20.0

    @property
    def l(self) -> float:
        return self.a + self.b

    # ---- stance --------------------------------------------------------------------------------
    def _terms(self, x):
        q1, q2, w1, w2 = x
        m, mh, a, b, g, l = self.m, self.m_h, self.a, self.b, self.g, self.l
        c, s = np.cos(q1 - q2), np.sin(q1 - q2)
        M = np.array([[m * a**2 + (m + mh) * l**2, -m * l * b * c], [-m * l * b * c, m * b**2 + 0 * c]])
        C = np.array([-m * l * b * s * w2**2, m * l * b * s * w1**2])
        G = np.array([-g * (m * a + (m + mh) * l) * np.sin(q1), g * m * b * np.sin(q2)])
        return M, C, G

    def hip_torque(self, x, u):
        M, C, G = self._terms(x)
        y, yd = x[0] + x[1] - 2 * self.phi, x[2] + x[3]
        free = np.linalg.solve(M, np.array([u, 0.0]) - C - G)
        per_tau = np.linalg.solve(M, np.array([-1.0, 1.0]) + 0 * M[0])
        return (-self.Kp * y - self.Kd * yd - (free[0] + free[1])) / (per_tau[0] + per_tau[1])

    def flow(self, x, u):
        M, C, G = self._terms(x)
        tau = self.hip_torque(x, u)
        qdd = np.linalg.solve(M, np.array([u - tau, tau]) - C - G)
        return np.array([x[2], x[3], qdd[0], qdd[1]])

    def flow_jacobian(self, x, u):
        x = np.asarray(x, dtype=complex)
        h = 1e-30
        return np.column_stack([self.flow(x + 1j * h * e, u).imag / h for e in np.eye(4)])

    # ---- impact --------------------------------------------------------------------------------
    def _masses(self, q1, q2, w1, w2):
        """(mass, position, velocity) of the three point masses, the stance foot at the origin."""
        e = lambda q: np.array([np.sin(q), np.cos(q)])
        de = lambda q: np.array([np.cos(q), -np.sin(q)])
        hip, hip_v = self.l * e(q1), self.l * de(q1) * w1
        return ((self.m, self.a * e(q1), self.a * de(q1) * w1), (self.m_h, hip, hip_v),
                (self.m, hip - self.b * e(q2), hip_v - self.b * de(q2) * w2))

    def _momentum(self, masses, about):
        return sum(mass * ((r - about)[0] * v[1] - (r - about)[1] * v[0]) for mass, r, v in masses)

    def reset(self, x):
        """Legs swapped; post-impact velocities with w1+ + w2+ = 0 and the momentum about the new foot kept."""
        q1, q2, w1, w2 = x
        e = lambda q: np.array([np.sin(q), np.cos(q)])
        foot = self.l * e(q1) - self.l * e(q2)
        before = self._momentum(self._masses(q1, q2, w1, w2), foot)
        zero = 0 * foot
        per_unit = self._momentum(self._masses(q2, q1, 1.0 + 0 * w1, -1.0 + 0 * w1), zero)
        w = before / per_unit
        return np.array([q2, q1, w, -w])

    def reset_jacobian(self, x):
        x = np.asarray(x, dtype=complex)
        h = 1e-30
        return np.column_stack([self.reset(x + 1j * h * e).imag / h for e in np.eye(4)])

    def guard(self, x):
        return x[0] - self.phi - self.alpha / 2

    # ---- a step --------------------------------------------------------------------------------
    def _with_variation(self, u):
        def rhs(_t, z):
            x, P = z[:4], z[4:].reshape(4, 4)
            return np.concatenate([self.flow(x, u), (self.flow_jacobian(x, u).real @ P).ravel()])
        return rhs

    def step(self, x0, u0: float, t_set: float):
        """(x- before the impact, dx-/dx0 with the saltation, the step's duration)."""
        z = np.concatenate([np.asarray(x0, dtype=float), np.eye(4).ravel()])
        if t_set > 0:
            z = solve_ivp(self._with_variation(u0), (0, t_set), z, method="DOP853", rtol=RTOL, atol=ATOL).y[:, -1]

        def event(_t, zz):
            return self.guard(zz[:4])
        event.terminal, event.direction = True, 1.0
        sol = solve_ivp(self._with_variation(0.0), (t_set, t_set + 10), z, method="DOP853", rtol=RTOL, atol=ATOL,
                        events=event)
        if sol.status != 1:
            raise RuntimeError("no impact within 10 s")
        zt, T = sol.y_events[0][0], sol.t_events[0][0]
        x, P = zt[:4], zt[4:].reshape(4, 4)
        # Newton polish of the impact in time (the event's root to rounding).
        for _ in range(3):
            f = self.flow(x, 0.0)
            dt = -self.guard(x) / f[0]
            x, T = x + f * dt, T + dt
        f = self.flow(x, 0.0)
        h_x = np.array([1.0, 0.0, 0.0, 0.0])
        salted = P - np.outer(f, h_x @ P) / (h_x @ f)
        return x, salted, T


@dataclasses.dataclass(frozen=True)
class Gait:
    state: np.ndarray
    period: float
    thd_minus: float
    qbar: float
    eigenvalues: np.ndarray


def fixed_point(u0: float = 0.0, t_set: float = 0.0, walker: Biped | None = None, guess: float = 1.3) -> Gait:
    """The gait on the constraint: Newton on the post-impact stance velocity v, x+ = (phi - alpha/2, phi + alpha/2, v, -v)."""
    w = Biped() if walker is None else walker
    along = np.array([0.0, 0.0, 1.0, -1.0])

    def start(v):
        return np.array([w.phi - w.alpha / 2, w.phi + w.alpha / 2, v, -v])

    v = guess
    for _ in range(30):
        x, salted, T = w.step(start(v), u0, t_set)
        after = w.reset(x)
        d_after = (w.reset_jacobian(x).real @ salted @ along)[2]
        dv = (after[2] - v) / (d_after - 1)
        v -= dv
        if abs(dv) < 1e-15 * max(1.0, abs(v)):
            break
    x, salted, T = w.step(start(v), u0, t_set)
    jac = w.reset_jacobian(x).real @ salted
    eig = np.array(sorted(np.linalg.eigvals(jac), key=lambda e: -abs(e)))
    return Gait(start(v), T, float(x[2]), float((salted @ along)[2]), eig)


if __name__ == "__main__":
    for point in ((0.0, 0.0), (2.0, 0.1), (-1.0, 0.2)):
        gait = fixed_point(*point)
        print(point, gait.state[2], gait.period, gait.qbar, gait.eigenvalues)
