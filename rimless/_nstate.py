"""The hybrid simulator of a walker with n stance coordinates (the two-legged walkers): CVODES
through the stance flow, the heelstrike guard and the reset that the walker's derivation gives
(its serialised CasADi Functions `flow`, `guard`, `heelstrike_condition`, `reset`, `energy`).

A step from a post-heelstrike state x⁺ integrates ẋ = f(x) until the guard h(x) = 0 at a
heelstrike (the walker's `heelstrike_condition` > 0 tells it from the scuff at mid-stance, which
is ignored, as Garcia and Goswami do), then applies the reset: P(x⁺) = R(Φ(x⁺, T(x⁺))).

The gait is the fixed point of P, found by Newton on (x⁺, T) with the residual
[R(Φ(x⁺, T)) - x⁺; h(Φ(x⁺, T))], both by CasADi (its rootfinder over CVODES with forward
sensitivities). The eigenvalues are those of the full return map's Jacobian
dP/dx⁺ = R_x (Φ_x - f(x⁻) h_x Φ_x / (h_x f(x⁻))), the derivative of the impact time taken
implicitly from the guard (the saltation term), with every factor by CasADi's AD.
"""
from __future__ import annotations

import dataclasses
import threading
from collections.abc import Sequence
from typing import Any, cast

import casadi as ca
import numpy as np

from rimless import _library, _two_legged_route
from rimless._inputs import real
from rimless.errors import GaitError
from rimless.hybrid._flow import casadi_errors

__all__ = ["NStateGait", "NStateHybrid"]

# CVODES tolerances, the sensitivities under error control too. The benchmark gaits are published
# to 12 digits. Measured on the simplest walker's stable gait against its 20-digit values: at 1e-13
# the eigenvalues miss by 4.4e-10, at 1e-14 by 8.2e-11, at 3e-15 by 5.7e-12 (the state by 5.7e-13,
# the period by 2.1e-12) for 0.57 s a gait; tighter gains nothing.
TOLERANCE = 3e-15
# Samples of a step's first search for its heelstrike, over SEARCH_HORIZON time units of the walker.
SEARCH_SAMPLES = 400
NEWTON_TOLERANCE = 1e-13


@dataclasses.dataclass(frozen=True)
class NStateGait:
    """A period-one gait: the post-heelstrike state, the step's duration and every eigenvalue of
    the full return map (sorted by modulus, largest first); stable where all are inside the unit
    circle, the reset's null directions giving eigenvalues 0 (to rounding)."""

    state: tuple[float, ...]
    period: float
    eigenvalues: tuple[complex, ...]

    @property
    def stable(self) -> bool:
        """Whether every eigenvalue lies inside the unit circle."""
        return max(abs(e) for e in self.eigenvalues) < 1


class NStateHybrid:
    """The simulator of one walker (`rimless.walker(name).hybrid` for a walker with capability
    ``hybrid_n``): `step_map`, `simulate` and `fixed_point` over its state and parameters."""

    def __init__(self, walker: str, state: Sequence[str], parameters: Sequence[str], params_class: type,
                 search_horizon: float, slope_parameter: str | None = None):
        self.walker = walker
        self.slope_parameter = slope_parameter
        self.state_names = tuple(state)
        self.parameter_names = tuple(parameters)
        self.params_class = params_class
        self.search_horizon = search_horizon
        self._local = threading.local()     # each thread its own CasADi Functions (they keep memory)

    # ---- the machinery, built per thread -----------------------------------------------------
    def _functions(self) -> dict[str, Any]:
        built = getattr(self._local, "functions", None)
        if built is None:
            built = self._build()
            self._local.functions = built
        return built

    def _build(self) -> dict[str, Any]:
        folder = _library.casadi_dir(self.walker)
        load = {name: ca.Function.load(str(folder / f"{name}.casadi"))
                for name in ("flow", "guard", "heelstrike_condition", "reset")}
        n, m = len(self.state_names), len(self.parameter_names)
        x, p, T = ca.SX.sym("x", n), ca.SX.sym("p", m), ca.SX.sym("T")

        def call(name: str, at: ca.SX) -> ca.SX:
            return load[name](*ca.vertsplit(at), *ca.vertsplit(p))

        f = call("flow", x)
        # The flow over [0, 1] in scaled time, T the duration: Φ(x0, T) as a Function of (x0, [T; p]).
        ode = {"x": x, "p": ca.vertcat(T, p), "ode": T * f}
        options = {"abstol": TOLERANCE, "reltol": TOLERANCE, "max_num_steps": 200000, "fsens_err_con": True}
        flow = ca.integrator("flow", "cvodes", ode, 0.0, 1.0, options)
        grid = ca.integrator("flow_grid", "cvodes", ode, 0.0, list(np.linspace(0, 1, SEARCH_SAMPLES + 1)[1:]),
                             options)
        h, hc, R = call("guard", x), call("heelstrike_condition", x), call("reset", x)
        guard = ca.Function("guard", [x, p], [h, hc])
        x0, Tm, pm = ca.MX.sym("x0", n), ca.MX.sym("T"), ca.MX.sym("p", m)
        end = flow(x0=x0, p=ca.vertcat(Tm, pm))["xf"]
        guard_mx = ca.Function("h", [x, p], [h])
        reset_mx = ca.Function("R", [x, p], [R])
        # The impact time from a bracket: Newton on h(Φ(x0, T)) = 0 in T alone.
        time_residual = ca.Function("time_residual", [Tm, x0, pm], [guard_mx(end, pm)])
        impact_time = ca.rootfinder("impact_time", "newton", time_residual,
                                    {"abstol": 1e-15, "max_iter": 30, "error_on_fail": True})
        # The gait: Newton on z = (x0, T).
        z = ca.MX.sym("z", n + 1)
        end_z = flow(x0=z[:n], p=ca.vertcat(z[n], pm))["xf"]
        gait_residual = ca.Function("gait_residual", [z, pm],
                                    [ca.vertcat(reset_mx(end_z, pm) - z[:n], guard_mx(end_z, pm))])
        gait = ca.rootfinder("gait", "newton", gait_residual,
                             {"abstol": NEWTON_TOLERANCE, "max_iter": 40, "error_on_fail": True})
        # The return map's Jacobian with the impact time implicit (saltation), by AD.
        phi_x = ca.jacobian(end, x0)
        x_end = ca.MX.sym("x_end", n)
        f_end = ca.Function("f", [x, p], [f])(x_end, pm)
        h_x = ca.jacobian(guard_mx(x_end, pm), x_end)
        R_x = ca.jacobian(reset_mx(x_end, pm), x_end)
        salted = phi_x - f_end @ (h_x @ phi_x) / (h_x @ f_end)
        jac = ca.Function("return_map_jacobian", [x0, Tm, pm], [ca.substitute(R_x @ salted, x_end, end)])
        step_fn = ca.Function("step", [x0, Tm, pm], [reset_mx(end, pm), end])
        return {"grid": grid, "guard": guard, "impact_time": impact_time, "gait": gait, "jacobian": jac,
                "step": step_fn}

    # ---- inputs --------------------------------------------------------------------------------
    def _params(self, params: Any) -> list[float]:
        if params is None:
            params = self.params_class()
        if not isinstance(params, self.params_class):
            raise TypeError(f"params must be a {self.params_class.__name__} or None, got {type(params).__name__}")
        return [getattr(params, name) for name in self.parameter_names]

    def _state(self, state: Any) -> list[float]:
        values = np.asarray(state, dtype=object).ravel() if not isinstance(state, (str, bytes)) else None
        if values is None or values.size != len(self.state_names):
            raise ValueError(f"state must hold {len(self.state_names)} numbers {self.state_names}, got {state!r:.60}")
        out = [real(name, v) for name, v in zip(self.state_names, values)]
        if not all(np.isfinite(out)):
            raise GaitError("NONFINITE_INPUT", f"state must be finite, got {out}")
        return out

    # ---- a step --------------------------------------------------------------------------------
    def _first_heelstrike(self, x0: list[float], p: list[float]) -> float:
        """The duration to the first heelstrike from x0: a sampled search over the horizon, then
        Newton on the guard in time from the first sign change at a heelstrike."""
        fns = self._functions()
        horizon = self.search_horizon
        try:
            states = np.asarray(fns["grid"](x0=x0, p=[horizon, *p])["xf"])
        except RuntimeError as exc:
            raise GaitError("INTEGRATOR_FAILED", f"{self.walker}: CVODES failed on the step ({exc!s:.120})") from None
        h, hc = np.array([[float(v) for v in fns["guard"](states[:, k], p)] for k in range(states.shape[1])]).T
        times = horizon * np.linspace(0, 1, SEARCH_SAMPLES + 1)[1:]
        for k in range(1, len(times)):
            if np.sign(h[k]) != np.sign(h[k - 1]) and hc[k] > 0:
                # Linear interpolation inside the bracket, then Newton.
                t0 = times[k - 1] + (times[k] - times[k - 1]) * h[k - 1] / (h[k - 1] - h[k])
                try:
                    return float(fns["impact_time"](t0, x0, p))
                except RuntimeError:
                    raise GaitError("INTEGRATOR_FAILED", f"{self.walker}: Newton on the impact time failed") from None
        raise GaitError("NO_HEELSTRIKE", f"{self.walker}: no heelstrike within {horizon:g} time units "
                                         f"of the walker from {x0} (it falls or stalls)")

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def step_map(self, state: Sequence[float], params: Any = None) -> tuple[tuple[float, ...], float]:
        """One step from a post-heelstrike state: the next post-heelstrike state and the step's
        duration [the walker's time unit]."""
        p, x0 = self._params(params), self._state(state)
        T = self._first_heelstrike(x0, p)
        after, _ = self._functions()["step"](x0, T, p)
        return tuple(float(v) for v in np.asarray(after).ravel()), T

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def simulate(self, state: Sequence[float], steps: int, params: Any = None) -> list[tuple[tuple[float, ...], float]]:
        """`steps` steps from a post-heelstrike state: each one's (next state, duration)."""
        if isinstance(steps, bool) or not isinstance(steps, int):
            raise TypeError(f"steps must be an integer, got {type(steps).__name__}")
        if not 1 <= steps <= 10_000:
            raise ValueError(f"steps must be between 1 and 10000, got {steps}")
        out = []
        for _ in range(steps):
            state, T = self.step_map(state, params)
            out.append((state, T))
        return out

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def fixed_point(self, guess: Sequence[float], params: Any = None, route: str | None = None) -> NStateGait:
        """The period-one gait near a post-heelstrike state `guess`: Newton on (x⁺, T), then every
        eigenvalue of the return map's Jacobian.

        `route`: "c", the C library's generated route (rimless._two_legged_route), or "cvodes",
        CasADi's CVODES here; None takes "c" where the walker has it."""
        p, x0 = self._params(params), self._state(guess)
        if route not in (None, "c", "cvodes"):
            raise ValueError(f"route must be 'c', 'cvodes' or None, got {route!r}")
        if route != "cvodes" and (route == "c" or _two_legged_route.available(self.walker)):
            state, period, jacobian = _two_legged_route.fixed_point(self.walker, x0, p)
            eig = sorted(np.linalg.eigvals(jacobian), key=lambda e: -abs(e))
            return NStateGait(state, period, tuple(complex(e) for e in eig))
        T0 = self._first_heelstrike(x0, p)
        fns = self._functions()
        try:
            z = np.asarray(fns["gait"](ca.vertcat(*x0, T0), p)).ravel()
        except RuntimeError:
            raise GaitError("NO_FIXED_POINT", f"{self.walker}: Newton found no gait near {x0}") from None
        x, T = [float(v) for v in z[:-1]], float(z[-1])
        # The gait must be a step to the *first* heelstrike, not a later zero of the guard.
        if abs(self._first_heelstrike(x, p) - T) > 1e-8 * max(1.0, T):
            raise GaitError("NO_FIXED_POINT", f"{self.walker}: Newton converged to a step past the first heelstrike")
        jac = np.asarray(fns["jacobian"](x, T, p))
        eig = sorted(np.linalg.eigvals(jac), key=lambda e: -abs(e))
        return NStateGait(tuple(x), T, tuple(complex(e) for e in eig))

    # ---- over the slope --------------------------------------------------------------------------
    def _with_slope(self, params: Any, slope: float) -> Any:
        if self.slope_parameter is None:
            raise ValueError(f"the walker {self.walker!r} names no slope parameter")
        base: Any = self.params_class() if params is None else params
        if not isinstance(base, self.params_class):
            raise TypeError(f"params must be a {self.params_class.__name__} or None, got {type(base).__name__}")
        return dataclasses.replace(cast(Any, base), **{self.slope_parameter: real(self.slope_parameter, slope)})

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def fixed_points_over_slope(self, slopes: Sequence[float], guess: Sequence[float],
                                params: Any = None) -> list[NStateGait]:
        """The gait at each slope of `slopes` (in order), each Newton started from the one before
        (from `guess` at the first): a branch followed by continuation."""
        gaits, start = [], guess
        for slope in slopes:
            gait = self.fixed_point(start, self._with_slope(params, slope))
            gaits.append(gait)
            start = gait.state
        return gaits

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def period_doubling_slope(self, bracket: tuple[float, float], guess: Sequence[float], params: Any = None,
                              xtol: float = 1e-11) -> float:
        """The slope in `bracket` where an eigenvalue of the gait's return map crosses -1 (a
        period-doubling bifurcation): the root of det(I + dP/dx) over the slope, by bisection
        refined by the secant (Brent's method written out here on the continued branch; the gait
        at bracket[0] is found from `guess`). Accurate to `xtol` in the slope.

        Raises GaitError NO_FIXED_POINT where the branch is lost, and ValueError where det(I + J)
        does not change sign over the bracket."""
        low, high = (real("bracket", b) for b in bracket)
        if not low < high:
            raise ValueError(f"bracket must be (low, high) with low < high, got {bracket}")
        state = {"x": tuple(guess)}

        def crossing(slope: float) -> float:
            gait = self.fixed_point(state["x"], self._with_slope(params, slope))
            state["x"] = gait.state
            return float(np.prod([1 + e for e in gait.eigenvalues]).real)

        f_low, f_high = crossing(low), crossing(high)
        if np.sign(f_low) == np.sign(f_high):
            raise ValueError(f"no eigenvalue crosses -1 over the slopes {bracket}: det(I + J) is "
                             f"{f_low:.3g} and {f_high:.3g} at its ends")
        # Illinois regula falsi: superlinear, every iterate inside the bracket (SciPy's brentq would do,
        # but SciPy is no run-time dependency of rimless).
        side = 0
        for _ in range(200):
            mid = (low * f_high - high * f_low) / (f_high - f_low)
            f_mid = crossing(mid)
            if np.sign(f_mid) == np.sign(f_low):
                low, f_low = mid, f_mid
                if side == -1:
                    f_high /= 2
                side = -1
            else:
                high, f_high = mid, f_mid
                if side == 1:
                    f_low /= 2
                side = 1
            if high - low <= xtol or f_mid == 0:
                return mid
        raise GaitError("NO_FIXED_POINT", f"{self.walker}: the period-doubling search did not converge")

