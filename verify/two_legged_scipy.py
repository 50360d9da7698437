"""Hand-typed SciPy reference models of the two classic passive walkers (issue #19, item 5).

This module is the independent side of the two-legged verification: it reads nothing of
`derivations/` or `rimless/`. Every equation below was typed by hand from the physics (the
compass gait's Lagrangian and its angular-momentum impact were derived on paper, see the
docstrings), integrated with SciPy's DOP853 together with the variational equations.

Walkers
-------
`SimplestWalker(gamma)`
    Garcia, Chatterjee, Ruina & Coleman (1998), "The simplest walking model", in the limit
    foot mass / hip mass -> 0, nondimensional (g = l = 1, time in sqrt(l/g)). State
    x = (theta, thetadot, phi, phidot) in Garcia's conventions: theta is the stance leg's angle
    from the slope normal, phi the angle between the legs (swing relative to stance),
    so that at heelstrike phi = 2 theta.
`CompassGait(m, m_h, a, b, g, phi, k=0)`
    Goswami, Thuilot & Espiau (1998): point masses m at a from the foot and b from the hip on each
    leg, m_h at the hip, l = a + b, slope phi; optionally a torsional spring of stiffness k >= 0
    [N m/rad] between the legs at the hip, rest angle 0 (the compass gait with a hip spring of
    tests/test_new_walker.py; k = 0, the default, is Goswami's walker, unchanged). State x = (theta_st, theta_sw, theta_st_dot,
    theta_sw_dot): each leg's foot-to-hip direction measured from the vertical, positive
    towards the downhill walking direction. This is exactly Drake's `CompassGaitContinuousState`
    (stance, swing, stancedot, swingdot) and Goswami's q = (theta_ns, theta_s) in the other order.

Each walker is a stance flow f(x), its Jacobian A(x) = df/dx (hand-typed), a heelstrike guard
h(x) = 0 with a geometric condition that tells heelstrike from the other zeros of h, and a reset
x+ = R(x-) with its Jacobian. `step` maps one post-heelstrike state to the next together with the
Jacobian of that map (variational equations plus the saltation correction at the guard),
`fixed_point` finds a period-one gait by Newton on the step map, and `eigenvalues` are every
eigenvalue of the full (4 x 4) return map.

Checks (tests/test_two_legged_reference.py): Bhounsule et al.'s table, the same gaits in 20-digit
arithmetic (`simplest_step_mpmath`, `HIGH_PRECISION`), Garcia's small-slope law against its
leading term, finite differences, a passive walk, stance energy, the impact's angular momenta and a
floating-base impulse, the compass gait's massless-leg limit (a = 0, b = l, m/m_h -> 0), which is
the simplest walker, and Drake's CompassGait (verify/drake_compass_gait.py) where pydrake installs.

Foot scuffing: both walkers have legs of equal length, so the swing foot passes through the slope
near mid-stance. As Garcia and Goswami do, that is ignored: only the heelstrike zero of the guard
ends a step.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from scipy.integrate import DOP853, solve_ivp
from scipy.optimize import brentq

RTOL = 1e-13
ATOL = 1e-14
# DOP853's step control needs some room above double precision; the guard is then polished by
# Newton to this residual.
GUARD_TOL = 1e-15

# Bhounsule, Cortell, Grewal, Hendriksen, Karssen, Paul & Ruina (2014), "Numerical accuracy of two
# benchmark models of walking", Table for the simplest walker at gamma = 0.009 (post-heelstrike
# state and eigenvalues of the full return map).
BHOUNSULE_GAMMA = 0.009
BHOUNSULE_STABLE_STATE = (0.200310900544287, -0.199832473004977, 0.400621801088574, -0.015822999948318)
BHOUNSULE_STABLE_EIGS = (complex(-0.190099841069399, 0.557598776679489),
                         complex(-0.190099841069399, -0.557598776679489))
BHOUNSULE_UNSTABLE_STATE = (0.193937369810184, -0.203866927442010, 0.387874739620369, -0.015144260853192)
BHOUNSULE_UNSTABLE_EIGS = (4.003864358929642, 0.459589589797698)

# Garcia, Chatterjee, Ruina & Coleman (1998), "The simplest walking model", Appendix A.2, Table 1:
# the asymptotic period-one gaits theta* = Theta0 gamma^(1/3) + Theta1 gamma + ... (and tau0, the
# leading-order step time). Transcribed here, the one place they live, for the report's comparison
# (report/two_legged_data.py). Source as read: the table as reproduced, with its caption, in a public
# reimplementation of the paper (Garcia's own PDF is not reachable from this machine).
GARCIA_TABLE1 = {
    "short": {"tau0": math.pi, "Theta0": 0.943976, "Theta1": -0.264561},
    "long": {"tau0": 3.812092, "Theta0": 0.970956, "Theta1": -0.270837},
}
# The table's digits: its values are printed to six decimals.
GARCIA_TABLE1_RESOLUTION = 5e-7

# The same fixed points and eigenvalues to 20 digits: Newton on `simplest_step_mpmath` (mpmath's
# Taylor-series integrator with the variational equations) at 22 and at 32 digits, which agree to
# every digit shown. Bhounsule's stable eigenvalue pair differs from these by 3.5e-12.
HIGH_PRECISION = {
    "long": {"state": ("0.20031090054424708936", "-0.19983247300495235454", "0.40062180108849417872",
                       "-0.01582299994830938219"),
             "period": "3.8824637528513741376",
             "eigenvalues": ("-0.19009984106588814607+0.55759877668206826877j",
                             "-0.19009984106588814607-0.55759877668206826877j")},
    "short": {"state": ("0.19393736981018180853", "-0.2038669274420069268", "0.38787473962036361706",
                        "-0.015144260853191568082"),
              "period": "3.0961058680781636999",
              "eigenvalues": ("4.0038643589297071788", "0.45958958979767158751")},
}


class GaitError(RuntimeError):
    """A step or a fixed point that could not be found."""


# ---------------------------------------------------------------------------------------------
# Garcia's simplest walker
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class SimplestWalker:
    """Garcia et al. (1998), foot/hip mass -> 0, g = l = 1.

    Stance (Garcia's Eq. (3) in the limit beta -> 0):
        theta'' = sin(theta - gamma)
        phi''   = theta'' + theta'^2 sin(phi) - cos(theta - gamma) sin(phi)
    Heelstrike guard: phi - 2 theta = 0, taken only where it rises through zero with the stance
    leg past the normal (theta < 0). That skips the zero at the start of the step (phi+ = 2 theta+
    exactly) and the one near mid-stance, where phi - 2 theta falls through zero with
    phi ~ theta ~ 0 as the swing leg passes the stance leg (foot scuffing, ignored as Garcia does).
    Reset (Garcia's transition rule in the limit, legs swapped):
        theta+ = -theta-,  theta'+ = cos(2 theta-) theta'-,
        phi+ = -2 theta-,  phi'+ = cos(2 theta-) (1 - cos(2 theta-)) theta'-.
    """

    gamma: float = BHOUNSULE_GAMMA
    t_max: float = 12.0

    def f(self, x: np.ndarray) -> np.ndarray:
        th, thd, ph, phd = x
        thdd = math.sin(th - self.gamma)
        phdd = thdd + thd * thd * math.sin(ph) - math.cos(th - self.gamma) * math.sin(ph)
        return np.array([thd, thdd, phd, phdd])

    def A(self, x: np.ndarray) -> np.ndarray:
        th, thd, ph, _ = x
        c, s = math.cos(th - self.gamma), math.sin(th - self.gamma)
        sp, cp = math.sin(ph), math.cos(ph)
        return np.array([
            [0.0, 1.0, 0.0, 0.0],
            [c, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            # d phi''/d(theta, theta', phi, phi')
            [c + s * sp, 2.0 * thd * sp, thd * thd * cp - c * cp, 0.0],
        ])

    def guard(self, x: np.ndarray) -> float:
        return x[2] - 2.0 * x[0]

    def guard_gradient(self, x: np.ndarray) -> np.ndarray:
        return np.array([-2.0, 0.0, 1.0, 0.0])

    def is_heelstrike(self, x: np.ndarray, g_before: float, g_after: float) -> bool:
        # phi - 2 theta starts at 0, grows, falls through 0 near mid-stance (phi ~ theta ~ 0, the
        # legs nearly parallel, where the swing foot scuffs), and heelstrike is the next zero,
        # where it rises through 0 again with the stance leg past the slope normal.
        return g_before < 0.0 <= g_after and x[0] < 0.0

    def reset(self, x: np.ndarray) -> np.ndarray:
        th, thd, _, _ = x
        c2 = math.cos(2.0 * th)
        return np.array([-th, c2 * thd, -2.0 * th, c2 * (1.0 - c2) * thd])

    def reset_jacobian(self, x: np.ndarray) -> np.ndarray:
        th, thd, _, _ = x
        c2, s2 = math.cos(2.0 * th), math.sin(2.0 * th)
        # d/dtheta of c2 (1 - c2) = -2 s2 (1 - c2) + c2 * 2 s2 = 2 s2 (2 c2 - 1)
        return np.array([
            [-1.0, 0.0, 0.0, 0.0],
            [-2.0 * s2 * thd, c2, 0.0, 0.0],
            [-2.0, 0.0, 0.0, 0.0],
            [2.0 * s2 * (2.0 * c2 - 1.0) * thd, c2 * (1.0 - c2), 0.0, 0.0],
        ])

    def energy(self, x: np.ndarray) -> float:
        """Hip-mass energy (per M, nondimensional); the only energy in the limit beta -> 0."""
        return 0.5 * x[1] ** 2 + math.cos(x[0] - self.gamma)


# ---------------------------------------------------------------------------------------------
# The compass gait
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class CompassGait:
    """Goswami, Thuilot & Espiau (1998); x = (theta_st, theta_sw, theta_st', theta_sw').

    Positions, stance toe at the origin, x forward (downhill), y up, u(q) = (sin q, cos q):
        stance-leg mass  a u(theta_st),   hip  l u(theta_st),
        swing-leg mass   l u(theta_st) - b u(theta_sw),  swing foot  l u(theta_st) - l u(theta_sw).
    Lagrangian T - V with
        T = 1/2 [(m_h + m) l^2 + m a^2] theta_st'^2 + 1/2 m b^2 theta_sw'^2
            - m l b cos(theta_st - theta_sw) theta_st' theta_sw'
        V = g [(m_h l + m a + m l) cos(theta_st) - m b cos(theta_sw)]
    gives M(q) q'' + C(q, q') q' + G(q) = 0 with
        M = [[(m_h + m) l^2 + m a^2, -m l b c], [-m l b c, m b^2]],   c = cos(theta_st - theta_sw)
        C q' = [-m l b s theta_sw'^2, m l b s theta_st'^2],            s = sin(theta_st - theta_sw)
        G = [-(m_h l + m a + m l) g sin(theta_st), m b g sin(theta_sw)].
    Swing-foot height above the slope: l [cos(theta_st - phi) - cos(theta_sw - phi)], zero at the
    symmetric configuration theta_st + theta_sw = 2 phi (heelstrike, the guard used here) and at
    theta_st = theta_sw (scuffing, ignored).

    The hip spring (k >= 0, rest angle 0) adds V_k = k/2 (theta_st - theta_sw)^2 to V, so
    G += k (theta_st - theta_sw) (1, -1); the impact is unchanged (a spring's force is finite,
    so its impulse over the instant of impact vanishes).
    """

    m: float = 5.0
    m_h: float = 10.0
    a: float = 0.5
    b: float = 0.5
    g: float = 9.81
    phi: float = math.radians(3.0)
    t_max: float = 5.0
    k: float = 0.0

    def __post_init__(self) -> None:
        if not self.k >= 0.0:
            raise ValueError(f"the hip spring's stiffness must be k >= 0 N m/rad: k = {self.k}")

    @property
    def l(self) -> float:
        return self.a + self.b

    # -- stance ---------------------------------------------------------------------------

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        m, l, a, b = self.m, self.l, self.a, self.b
        c = math.cos(q[0] - q[1])
        return np.array([[(self.m_h + m) * l * l + m * a * a, -m * l * b * c],
                         [-m * l * b * c, m * b * b]])

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """C(q, q') q' + G(q)."""
        m, l, a, b, g = self.m, self.l, self.a, self.b, self.g
        s = math.sin(q[0] - q[1])
        spring = self.k * (q[0] - q[1])   # dV_k/dtheta_st = -dV_k/dtheta_sw
        return np.array([-m * l * b * s * qd[1] ** 2 - (self.m_h * l + m * a + m * l) * g * math.sin(q[0]) + spring,
                         m * l * b * s * qd[0] ** 2 + m * b * g * math.sin(q[1]) - spring])

    def _solve_mass(self, q: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """M(q)^-1 rhs by the 2 x 2 inverse (np.linalg.solve costs more than the whole flow here)."""
        M = self.mass_matrix(q)
        det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
        inv = np.array([[M[1, 1], -M[0, 1]], [-M[1, 0], M[0, 0]]]) / det
        return inv @ rhs

    def accel(self, x: np.ndarray) -> np.ndarray:
        return self._solve_mass(x[:2], -self.bias(x[:2], x[2:]))

    def f(self, x: np.ndarray) -> np.ndarray:
        return np.concatenate((x[2:], self.accel(x)))

    def A(self, x: np.ndarray) -> np.ndarray:
        """df/dx: q'' = M^-1 (-bias), so dq''/dz = M^-1 (-dM/dz q'' - dbias/dz)."""
        m, l, a, b, g = self.m, self.l, self.a, self.b, self.g
        q, qd = x[:2], x[2:]
        qdd = self._solve_mass(q, -self.bias(q, qd))
        c, s = math.cos(q[0] - q[1]), math.sin(q[0] - q[1])
        mlb = m * l * b
        # dM/dtheta_st = -dM/dtheta_sw = [[0, mlb s], [mlb s, 0]]
        dM_dst = np.array([[0.0, mlb * s], [mlb * s, 0.0]])
        k = self.k   # the hip spring's G terms, k (theta_st - theta_sw) (1, -1)
        dbias_dst = np.array([-mlb * c * qd[1] ** 2 - (self.m_h * l + m * a + m * l) * g * math.cos(q[0]) + k,
                              mlb * c * qd[0] ** 2 - k])
        dbias_dsw = np.array([mlb * c * qd[1] ** 2 - k,
                              -mlb * c * qd[0] ** 2 + m * b * g * math.cos(q[1]) + k])
        dbias_dqd = np.array([[0.0, -2.0 * mlb * s * qd[1]],
                              [2.0 * mlb * s * qd[0], 0.0]])
        rhs = np.column_stack((-dM_dst @ qdd - dbias_dst, dM_dst @ qdd - dbias_dsw, -dbias_dqd))
        out = np.zeros((4, 4))
        out[0, 2] = out[1, 3] = 1.0
        out[2:, :] = self._solve_mass(q, rhs)
        return out

    def energy(self, x: np.ndarray) -> float:
        """T + V with the stance toe at height 0."""
        q, qd = x[:2], x[2:]
        T = 0.5 * qd @ self.mass_matrix(q) @ qd
        V = self.g * ((self.m_h * self.l + self.m * self.a + self.m * self.l) * math.cos(q[0])
                      - self.m * self.b * math.cos(q[1])) + 0.5 * self.k * (q[0] - q[1]) ** 2
        return T + V

    # -- heelstrike ------------------------------------------------------------------------

    def guard(self, x: np.ndarray) -> float:
        return x[0] + x[1] - 2.0 * self.phi

    def guard_gradient(self, x: np.ndarray) -> np.ndarray:
        return np.array([1.0, 1.0, 0.0, 0.0])

    def is_heelstrike(self, x: np.ndarray, g_before: float, g_after: float) -> bool:
        # The swing foot, ahead of the stance foot (theta_sw < theta_st), comes down onto the
        # slope: its height l[cos(theta_st - phi) - cos(theta_sw - phi)] is positive while
        # theta_st + theta_sw < 2 phi, so the guard goes from negative to >= 0.
        return g_before < 0.0 <= g_after and x[1] < x[0]

    def impact_matrices(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Q+ qd+ = Q- qd-, qd = (theta_st', theta_sw') before and after the legs swap.

        Row 1: angular momentum of the whole walker about the impacting (new stance) foot.
        Row 2: angular momentum of the trailing leg (old stance, new swing) about the hip.
        With c = cos(theta_st- - theta_sw-) = cos(2 alpha), alpha the half inter-leg angle:
            Q+ = [[m_h l^2 + m a^2 + m l (l - b c), m b (b - l c)], [m l b c, -m b^2]]
            Q- = [[(m_h l^2 + 2 m a l) c - m a b, -m a b], [m a b, 0]]
        (Goswami et al.'s Q matrices with the rows' and columns' order (s, ns).)
        """
        m, l, a, b = self.m, self.l, self.a, self.b
        c = math.cos(x[0] - x[1])
        Qp = np.array([[self.m_h * l * l + m * a * a + m * l * (l - b * c), m * b * (b - l * c)],
                       [m * l * b * c, -m * b * b]])
        Qm = np.array([[(self.m_h * l * l + 2.0 * m * a * l) * c - m * a * b, -m * a * b],
                       [m * a * b, 0.0]])
        return Qp, Qm

    def reset(self, x: np.ndarray) -> np.ndarray:
        Qp, Qm = self.impact_matrices(x)
        qd_plus = np.linalg.solve(Qp, Qm @ x[2:])
        return np.array([x[1], x[0], qd_plus[0], qd_plus[1]])

    def reset_jacobian(self, x: np.ndarray) -> np.ndarray:
        m, l, a, b = self.m, self.l, self.a, self.b
        Qp, Qm = self.impact_matrices(x)
        qd_plus = np.linalg.solve(Qp, Qm @ x[2:])
        s = math.sin(x[0] - x[1])
        # d/dc of Q+ and Q-, times dc/dtheta_st = -s (and +s for theta_sw)
        dQp_dc = np.array([[-m * l * b, -m * b * l], [m * l * b, 0.0]])
        dQm_dc = np.array([[self.m_h * l * l + 2.0 * m * a * l, 0.0], [0.0, 0.0]])
        dqd_dc = np.linalg.solve(Qp, dQm_dc @ x[2:] - dQp_dc @ qd_plus)
        J = np.zeros((4, 4))
        J[0, 1] = J[1, 0] = 1.0
        J[2:, 0] = -s * dqd_dc
        J[2:, 1] = s * dqd_dc
        J[2:, 2:] = np.linalg.solve(Qp, Qm)
        return J

    # -- kinematics, for the conservation checks --------------------------------------------

    def points(self, x: np.ndarray, stance_foot: np.ndarray | None = None) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Positions and velocities of the point masses and feet, stance foot at rest."""
        st, sw, std, swd = x
        p0 = np.zeros(2) if stance_foot is None else np.asarray(stance_foot, float)
        u = lambda q: np.array([math.sin(q), math.cos(q)])
        e = lambda q: np.array([math.cos(q), -math.sin(q)])
        l, a, b = self.l, self.a, self.b
        hip = p0 + l * u(st)
        v_hip = l * std * e(st)
        return {
            "stance_foot": (p0, np.zeros(2)),
            "stance_mass": (p0 + a * u(st), a * std * e(st)),
            "hip": (hip, v_hip),
            "swing_mass": (hip - b * u(sw), v_hip - b * swd * e(sw)),
            "swing_foot": (hip - l * u(sw), v_hip - l * swd * e(sw)),
        }


# ---------------------------------------------------------------------------------------------
# Step map, its Jacobian, fixed points
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Step:
    x_plus: np.ndarray     # post-heelstrike state of the next step
    x_minus: np.ndarray    # state just before the heelstrike
    period: float          # step time
    jacobian: np.ndarray | None  # d x_plus / d x0, or None if not asked for
    monodromy: np.ndarray | None  # the flow's sensitivity Phi(T) at the guard


@dataclasses.dataclass(frozen=True)
class FixedPoint:
    state: np.ndarray
    period: float
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    residual: float
    iterations: int


def _rhs(walker, with_variational: bool):
    if not with_variational:
        return lambda t, y: walker.f(y)

    def rhs(t, y):
        x = y[:4]
        Phi = y[4:].reshape(4, 4)
        return np.concatenate((walker.f(x), (walker.A(x) @ Phi).ravel()))
    return rhs


def _flow(rhs, y0: np.ndarray, t0: float, t1: float) -> np.ndarray:
    if t1 == t0:
        return y0.copy()
    sol = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=RTOL, atol=ATOL)
    if not sol.success:
        raise GaitError(f"DOP853 failed on [{t0}, {t1}]: {sol.message}")
    return sol.y[:, -1]


def step(walker, x0, jacobian: bool = True) -> Step:
    """One step: flow from the post-heelstrike state x0 to the heelstrike guard, then reset.

    The guard time is bracketed on DOP853's own steps, located on its dense output, then the state
    at it is re-integrated from the last step's end and polished by Newton on h(x(t)) = 0, so the
    result carries the integrator's step accuracy rather than the interpolant's.
    Jacobian: dx+/dx0 = dR/dx (Phi - f (dh/dx Phi) / (dh/dx f)), with Phi = dx(T)/dx0.
    """
    x0 = np.asarray(x0, dtype=float)
    rhs = _rhs(walker, jacobian)
    y0 = np.concatenate((x0, np.eye(4).ravel())) if jacobian else x0.copy()
    solver = DOP853(rhs, 0.0, y0, t_bound=walker.t_max, rtol=RTOL, atol=ATOL)
    g_before = walker.guard(x0)
    while True:
        t_old, y_old = solver.t, solver.y.copy()
        msg = solver.step()
        if solver.status == "failed":
            raise GaitError(f"DOP853 failed at t = {t_old}: {msg}")
        g_after = walker.guard(solver.y[:4])
        if walker.is_heelstrike(solver.y[:4], g_before, g_after):
            break
        if solver.status == "finished":
            raise GaitError(f"no heelstrike before t_max = {walker.t_max} from x0 = {x0.tolist()}")
        g_before = g_after
    dense = solver.dense_output()
    t_hit = brentq(lambda t: walker.guard(dense(t)[:4]), t_old, solver.t, xtol=1e-16, rtol=4 * np.finfo(float).eps)
    y = _flow(rhs, y_old, t_old, t_hit)
    for _ in range(4):
        x = y[:4]
        h = walker.guard(x)
        if abs(h) <= GUARD_TOL:
            break
        dt = -h / (walker.guard_gradient(x) @ walker.f(x))
        y = _flow(rhs, y, t_hit, t_hit + dt)
        t_hit += dt
    x_minus = y[:4].copy()
    x_plus = walker.reset(x_minus)
    if not jacobian:
        return Step(x_plus, x_minus, t_hit, None, None)
    Phi = y[4:].reshape(4, 4)
    fx = walker.f(x_minus)
    dh = walker.guard_gradient(x_minus)
    saltated = Phi - np.outer(fx, dh @ Phi) / (dh @ fx)
    return Step(x_plus, x_minus, t_hit, walker.reset_jacobian(x_minus) @ saltated, Phi)


def step_map(walker, x0) -> np.ndarray:
    return step(walker, x0, jacobian=False).x_plus


def fixed_point(walker, x_guess, tol: float = 1e-13, max_iter: int = 30) -> FixedPoint:
    """Newton on P(x) - x = 0 with the variational Jacobian; returns every eigenvalue of dP/dx."""
    x = np.asarray(x_guess, dtype=float).copy()
    for it in range(1, max_iter + 1):
        s = step(walker, x)
        r = s.x_plus - x
        dx = np.linalg.solve(s.jacobian - np.eye(4), -r)
        x = x + dx
        if np.max(np.abs(dx)) < tol:
            s = step(walker, x)
            res = float(np.max(np.abs(s.x_plus - x)))
            eigs = np.linalg.eigvals(s.jacobian)
            eigs = eigs[np.argsort(-np.abs(eigs), kind="stable")]
            return FixedPoint(x, s.period, s.jacobian, eigs, res, it)
    raise GaitError(f"Newton on the step map did not converge in {max_iter} iterations from {x_guess}; "
                    f"last |dx| = {np.max(np.abs(dx)):.3g}")


def walk(walker, x0, n_steps: int) -> np.ndarray:
    """Passive walk: the post-heelstrike states of n_steps successive steps."""
    out = [np.asarray(x0, float)]
    for _ in range(n_steps):
        out.append(step_map(walker, out[-1]))
    return np.array(out)


def finite_difference_jacobian(walker, x0, h: float = 1e-6) -> np.ndarray:
    """Central differences of the step map, column by column."""
    x0 = np.asarray(x0, float)
    J = np.zeros((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        J[:, j] = (step_map(walker, x0 + e) - step_map(walker, x0 - e)) / (2.0 * h)
    return J


# ---------------------------------------------------------------------------------------------
# Gaits and continuation
# ---------------------------------------------------------------------------------------------


def simplest_guess(gamma: float, gait: str) -> np.ndarray:
    """A start for Newton: theta from the small-slope expansion (see `small_slope_theta0`, with the
    Theta_1 of SMALL_SLOPE_THETA1), theta' from the exact period-one energy balance."""
    th = small_slope_theta0(gait) * gamma ** (1.0 / 3.0) + SMALL_SLOPE_THETA1[gait] * gamma
    thd_minus = -math.sqrt(4.0 * math.sin(th) * math.sin(gamma)) / math.sin(2.0 * th)
    thd = math.cos(2.0 * th) * thd_minus
    return np.array([th, thd, 2.0 * th, (1.0 - math.cos(2.0 * th)) * thd])


# Theta_1 as fitted by the test of the scaling law (theta* against gamma in [1e-6, 1e-3]); used
# only to start Newton.
SMALL_SLOPE_THETA1 = {"long": -0.18657, "short": -0.26456}


def small_slope_tau0(gait: str) -> float:
    """Leading-order step time as gamma -> 0.

    Linearised stance theta'' = theta, phi'' + phi = theta with the leading-order symmetric gait
    theta(0) = t0, theta(tau) = -t0, theta'(0) = theta'(tau) = -t0 coth(tau/2), phi(0) = 2 t0,
    phi'(0) = 0, phi(tau) = -2 t0. The swing solution phi = theta/2 + (3/2) t0 cos t
    + (t0/2) coth(tau/2) sin t then needs cos(tau/2) [3 cos(tau/2) + coth(tau/2) sin(tau/2)] = 0:
    the short gait tau = pi, the long gait tan(tau/2) = -3 tanh(tau/2).
    """
    if gait == "short":
        return math.pi
    if gait == "long":
        return 2.0 * brentq(lambda s: math.sin(s) + 3.0 * math.tanh(s) * math.cos(s), math.pi / 2 + 1e-9, math.pi - 1e-9,
                            xtol=1e-16, rtol=4 * np.finfo(float).eps)
    raise ValueError(f"gait must be 'long' or 'short', not {gait!r}")


def small_slope_theta0(gait: str) -> float:
    """Theta_0 of theta* = Theta_0 gamma^(1/3) + Theta_1 gamma + ...

    Stance conserves 1/2 theta'^2 + cos(theta - gamma), and a period-one gait has theta- = -theta+,
    theta'+ = cos(2 theta-) theta'-, so exactly
        1/2 theta'-^2 sin^2(2 theta*) = 2 sin(theta*) sin(gamma).
    To leading order theta'- = -theta* coth(tau0/2), hence theta*^3 coth^2(tau0/2) = gamma and
    Theta_0 = tanh(tau0/2)^(2/3).
    """
    return math.tanh(small_slope_tau0(gait) / 2.0) ** (2.0 / 3.0)


def energy_balance_residual(gamma: float, state) -> float:
    """The exact period-one energy balance above, as a check on a fixed point."""
    th, thd = state[0], state[1]
    thd_minus = thd / math.cos(2.0 * th)
    return 0.5 * thd_minus ** 2 * math.sin(2.0 * th) ** 2 - 2.0 * math.sin(th) * math.sin(gamma)


def simplest_fixed_point(gamma: float, gait: str, guess=None) -> FixedPoint:
    return fixed_point(SimplestWalker(gamma), simplest_guess(gamma, gait) if guess is None else guess)


def compass_guess() -> np.ndarray:
    """A post-heelstrike state near Goswami's stable gait at 3 degrees (found by a passive walk)."""
    return np.array(COMPASS_DEFAULT_GUESS)


# The end of a 40-step passive walk from COMPASS_WALK_START at Goswami's defaults, rounded, kept as
# a start for Newton; the test re-derives the fixed point by walking.
COMPASS_WALK_START = (math.radians(3.0) - 0.2, math.radians(3.0) + 0.2, 1.0, -0.5)
COMPASS_DEFAULT_GUESS = (-0.22, 0.32, 1.09, 0.38)


def timed(fn, repeat: int = 5) -> tuple[float, object]:
    """Median wall time of fn() over `repeat` calls, and its last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


# ---------------------------------------------------------------------------------------------
# The simplest walker in extended precision (a check on the double-precision integration)
# ---------------------------------------------------------------------------------------------


def simplest_step_mpmath(gamma, x0, period_guess: float, dps: int = 20):
    """One step of the simplest walker and its Jacobian in `dps`-digit arithmetic.

    The same equations as `SimplestWalker`, typed again in mpmath, integrated by mpmath's Taylor
    series method (`mpmath.odefun`) with the variational equations, the guard located by
    `findroot` on the series. Returns (x_plus, jacobian, period) as mpmath objects; this checks the
    digits that DOP853 at rtol 1e-13 can give, not the model.
    """
    import mpmath as mp

    with mp.workdps(dps):
        gam = mp.mpf(gamma)

        def rhs(t, y):
            th, thd, ph = y[0], y[1], y[2]
            c, s = mp.cos(th - gam), mp.sin(th - gam)
            sp, cp = mp.sin(ph), mp.cos(ph)
            A = ((0, 1, 0, 0), (c, 0, 0, 0), (0, 0, 0, 1), (c + s * sp, 2 * thd * sp, thd ** 2 * cp - c * cp, 0))
            dphi = [sum(A[i][k] * y[4 + 4 * k + j] for k in range(4)) for i in range(4) for j in range(4)]
            return [thd, s, y[3], s + thd ** 2 * sp - c * sp, *dphi]

        y0 = [mp.mpf(v) for v in x0] + [mp.mpf(int(i == j)) for i in range(4) for j in range(4)]
        sol = mp.odefun(rhs, 0, y0)
        T = mp.findroot(lambda t: sol(t)[2] - 2 * sol(t)[0], mp.mpf(period_guess))
        y = sol(T)
        th, thd = y[0], y[1]
        Phi = mp.matrix([[y[4 + 4 * i + j] for j in range(4)] for i in range(4)])
        f = mp.matrix(rhs(T, y)[:4])
        dh = mp.matrix([[-2, 0, 1, 0]])
        saltated = Phi - f * (dh * Phi) / (dh * f)[0]
        c2, s2 = mp.cos(2 * th), mp.sin(2 * th)
        x_plus = mp.matrix([-th, c2 * thd, -2 * th, c2 * (1 - c2) * thd])
        dR = mp.matrix([[-1, 0, 0, 0], [-2 * s2 * thd, c2, 0, 0], [-2, 0, 0, 0],
                        [2 * s2 * (2 * c2 - 1) * thd, c2 * (1 - c2), 0, 0]])
        return x_plus, dR * saltated, T


# ---------------------------------------------------------------------------------------------
# Derived quantities and a summary
# ---------------------------------------------------------------------------------------------


def agreeing_digits(value, reference) -> float:
    """Significant digits of agreement, -log10(|value - reference| / |reference|) (inf if equal)."""
    err = abs(complex(value) - complex(reference))
    return math.inf if err == 0.0 else -math.log10(err / abs(complex(reference)))


def compass_fixed_point(phi: float | None = None, guess=None, **params) -> FixedPoint:
    walker = CompassGait(**params) if phi is None else CompassGait(phi=phi, **params)
    return fixed_point(walker, COMPASS_DEFAULT_GUESS if guess is None else guess)


# Brackets the compass gait's period doubling at Goswami's masses and lengths (found by a 0.1 degree scan).
PERIOD_DOUBLING_BRACKET = (math.radians(4.3), math.radians(4.5))


def period_doubling_slope(bracket=PERIOD_DOUBLING_BRACKET, xtol: float = 1e-12, **params) -> float:
    """The slope phi where the compass gait's most negative multiplier crosses -1 (Brent on phi).

    The fixed point is continued from the last one found, starting from 3 degrees.
    """
    state = {"x": compass_fixed_point(math.radians(3.0), **params).state}
    for deg in np.arange(3.25, math.degrees(bracket[0]), 0.25):
        state["x"] = compass_fixed_point(math.radians(deg), guess=state["x"], **params).state

    def crossing(phi: float) -> float:
        fp = compass_fixed_point(phi, guess=state["x"], **params)
        state["x"] = fp.state
        return float(np.min(fp.eigenvalues.real)) + 1.0

    return brentq(crossing, *bracket, xtol=xtol, rtol=4 * np.finfo(float).eps)


def summary(repeat: int = 5) -> dict:
    """Fixed points, eigenvalues, agreement with Bhounsule and median timings (for the report)."""
    out = {}
    for gait, ref_state, ref_eigs in (("long", BHOUNSULE_STABLE_STATE, BHOUNSULE_STABLE_EIGS),
                                      ("short", BHOUNSULE_UNSTABLE_STATE, BHOUNSULE_UNSTABLE_EIGS)):
        wall, fp = timed(lambda gait=gait: simplest_fixed_point(BHOUNSULE_GAMMA, gait), repeat)
        big = fp.eigenvalues[:2]
        if np.iscomplexobj(ref_eigs[0]) and ref_eigs[0].imag:
            big = big[np.argsort(-big.imag)]
        out[f"simplest_{gait}"] = {
            "state": fp.state.tolist(), "period": fp.period, "eigenvalues": [complex(e) for e in fp.eigenvalues],
            "state_digits": [agreeing_digits(v, r) for v, r in zip(fp.state, ref_state)],
            "eigenvalue_digits": [agreeing_digits(v, r) for v, r in zip(big, ref_eigs)],
            "seconds": wall,
        }
    wall, fp = timed(lambda: compass_fixed_point(), repeat)
    out["compass_3deg"] = {"state": fp.state.tolist(), "period": fp.period,
                           "eigenvalues": [complex(e) for e in fp.eigenvalues], "seconds": wall}
    return out


if __name__ == "__main__":
    import pprint
    pprint.pprint(summary(), width=110)
    print("period-doubling slope [deg]:", math.degrees(period_doubling_slope()))
