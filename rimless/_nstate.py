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

Inputs and a schedule (generic; the compass biped that holds its posture uses them). A walker's
flow may take inputs after its state (`inputs`: the torque u, gains, ...), and a stance may be a
schedule of phases, each with its own input values: every phase but the last lasts a given time,
the last one ends at the heelstrike (`phases`, e.g. u = u0 for T_set, then u = 0: the paper's
two-phase stance). The phase switches are at fixed times, so they add no saltation term: the
return map's Jacobian is the chain of the phases' flow Jacobians, then the heelstrike's. A
heelstrike inside a phase of fixed duration is GaitError STEP_SETTLING_TIME (the impact before
T_set). The serialised Functions' names default to the roles (flow, guard, heelstrike_condition,
reset) and may be mapped (`functions`), so a walker may ship several flows or resets. Without
inputs or a schedule the simulator is what it was: one phase to the heelstrike.

Variants and closed-form flows (generic; the linearised compass gait uses them). A walker's
variants (walker.toml `variants`, each `[variant.<model>] functions`) map roles to its serialised
Functions; `variant(model)` is the simulator of one of them, `fixed_point(..., model=...)` and
`step_map(..., model=...)` its shortcuts. The optional role `flow_closed_form`, a Function
(x0, t, inputs, parameters) -> x(t) of the flow `flow`, replaces CVODES: every step, search,
Newton and Jacobian below then evaluates the closed form (by AD for the sensitivities, so the
return map's Jacobian is the closed form's exact one, the saltation term included). The
generated C route runs the walker's own flow only, so a variant with another flow takes this
route by default.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import threading
from collections.abc import Mapping, Sequence
from typing import Any, cast

import casadi as ca
import numpy as np

from rimless import _library, _two_legged_route
from rimless._inputs import real, real_array, tolerance
from rimless._inputs import state as real_state
from rimless.errors import GaitError
from rimless.gait import GUESSED_GAIT, Gait
from rimless.hybrid._flow import casadi_errors

__all__ = ["ROLES", "Branch", "NStateHybrid", "continuation_slopes"]

# CVODES tolerances, the sensitivities under error control too. The benchmark gaits are published
# to 12 digits. Measured on the simplest walker's stable gait against its 20-digit values: at 1e-13
# the eigenvalues miss by 4.4e-10, at 1e-14 by 8.2e-11, at 3e-15 by 5.7e-12 (the state by 5.7e-13,
# the period by 2.1e-12) for 0.57 s a gait; tighter gains nothing.
TOLERANCE = 3e-15
# Samples of a step's first search for its heelstrike, over SEARCH_HORIZON time units of the walker.
SEARCH_SAMPLES = 400
# The impact time accepted where Newton's own |h| <= 1e-15 is out of CVODES's reach (`_impact_time`):
# |h| (the guard [rad]) at most this, an impact-time error of ~1e-13 of the time unit at the guard's rates.
IMPACT_TOLERANCE = 1e-13
# The one acceptance rule of a fixed point (issue #27), in the walker's scaled state (its rates times
# its time unit, `time_unit`): Newton on (x⁺, T) runs until its residual stops falling (or reaches
# rounding, NEWTON_ROUNDING), and its best iterate is a gait where max |[P(x) - x; h]| <=
# FIXED_POINT_TOLERANCE * max |x| (the gait's own scale), both scaled; then the step must have happened
# (`accept`). Measured: the benchmark gaits reach 1e-16 to 3e-15, compass_posture's full walk at
# phi = 0.1, alpha = pi/4, u0 = -2, T_set = 0.15 reaches 2e-14 where the old absolute 1e-13 on rad/s
# refused it; on level ground the small steps Newton approaches stay above it (a residual of
# 1e-10 on a step of 3e-5 rad); 1e-10 leaves the gaits within 1e-10 of the root times 1/|1 - lambda|.
FIXED_POINT_TOLERANCE = 1e-10
NEWTON_ROUNDING = 1e-15
NEWTON_MAX_ITERATIONS = 40
# Halvings of a Newton step whose residual grows (a start far from the gait, the global search's).
NEWTON_BACKTRACKS = 6
# A converged zero step is no gait (GaitError DEGENERATE_GAIT): a step time below this many time
# units of the walker, or an impact that leaves the configuration as it was (the legs together)
# to this many rad.
DEGENERATE_STEP = 1e-6
# The serialised Functions the simulator runs, by role (`NStateHybrid(functions=...)` maps them).
ROLES = ("flow", "guard", "heelstrike_condition", "reset")
# Roles a variant may add: the flow's closed form (x0, t, inputs, parameters) -> x(t), run in place of CVODES.
OPTIONAL_ROLES = ("flow_closed_form",)


# ---- the continuation over the slope (rimless.atlas.slope_map, seeded gaits) -------------------
# A continuation step changes the slope by at most this factor (a slope of the same sign), or by at
# most this fraction of the larger slope's magnitude otherwise: the simplest walker's gaits move by
# about gamma^(1/3), so a step of x1.5 changes its state by 15 %, inside Newton's reach (measured:
# from gamma = 0.009 to 1e-5 in 17 steps, each Newton converging).
CONTINUATION_RATIO = 1.5
# Continuation steps at most from the seed to a slope (at CONTINUATION_RATIO, a factor 3.7e10 in
# the slope); a slope further away is refused with NO_FIXED_POINT rather than walked to for hours.
MAX_CONTINUATION_STEPS = 60
# Halvings of a continuation step whose Newton fails before the branch counts as lost.
CONTINUATION_HALVINGS = 2
# The first steps from a seed, as fractions of a full one (the first has no secant predictor,
# each later one at most doubles the last), and how far
# a gait may lie from the secant's prediction, relative to the prediction's move from the last
# gait, before it counts as another branch (the secant's error at CONTINUATION_RATIO on the
# simplest walker's gamma^(1/3) branch is 0.24 of its move).
FIRST_STEP_FRACTIONS = (0.1, 0.3, 0.7)
# Two gaits closer in slope than this (relative) are no base for a secant (a seed at pi/60 and a
# requested 3 degrees differ by an ulp).
SECANT_MIN_STEP = 1e-9
BRANCH_TOLERANCE = 0.5


class NStateHybrid:
    """The simulator of one walker (`rimless.walker(name).hybrid` for a walker with capability
    ``hybrid_n``): `step_map`, `simulate` and `fixed_point` over its state and parameters."""

    def __init__(self, walker: str, state: Sequence[str], parameters: Sequence[str], params_class: type,
                 search_horizon: float, slope_parameter: str | None = None,
                 functions: Mapping[str, str] | None = None, inputs: Sequence[str] = (),
                 variants: Mapping[str, Mapping[str, str]] | None = None, model: str | None = None):
        self.walker = walker
        self.slope_parameter = slope_parameter
        self.state_names = tuple(state)
        self.parameter_names = tuple(parameters)
        self.params_class = params_class
        # [the walker's time unit]: every search runs over this many of its own time units (`time_unit`).
        self.search_horizon = search_horizon
        # The walker's own units (walker.toml [units]): its time unit sqrt(l/g), l the sum of the
        # `length` parameters and g the `gravity` one (none: nondimensional, 1); its `rates`, the
        # state's entries in rad per time unit (the rest are angles [rad]).
        units = _library.manifest(walker)["walker"].get("units", {})
        self._length = tuple(self.parameter_names.index(n) for n in units.get("length", ()))
        self._gravity = self.parameter_names.index(units["gravity"]) if "gravity" in units else None
        self.rates = tuple(i for i, n in enumerate(self.state_names) if n in units.get("rates", ()))
        # The serialised Function of each role (default: the role's name) and the flow's inputs
        # between its state and its parameters (default: none).
        unknown = set(functions or {}) - set(ROLES) - set(OPTIONAL_ROLES)
        if unknown:
            raise ValueError(f"functions maps unknown roles {sorted(unknown)}; the roles are {ROLES + OPTIONAL_ROLES}")
        self.function_names = {**{role: role for role in ROLES}, **dict(functions or {})}
        self.input_names = tuple(inputs)
        # The walker's variants (model -> its role-to-Function map); the generated C route runs
        # the walker's own flow only.
        self.variants = {model: dict(roles) for model, roles in (variants or {}).items()}
        self.own_flow = self.function_names["flow"] == "flow" and "flow_closed_form" not in self.function_names
        # The variant this simulator runs (None: the walker's own functions), whose generated C
        # route, if the library holds one, fixed_point takes by default.
        self.model = None if self.own_flow else model
        # The variant its gaits are of (`rimless.Gait.model`): the one asked for, else the walker's
        # default (its first); a simulator of no declared variant (the posture's phases) has none.
        self.model_name = model if model is not None else next(iter(self.variants), "")
        self._variants: dict[str, NStateHybrid] = {}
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
        load = {role: ca.Function.load(str(folder / f"{name}.casadi")) for role, name in self.function_names.items()}
        n, m, k = len(self.state_names), len(self.parameter_names), len(self.input_names)
        x, w, p, T = ca.SX.sym("x", n), ca.SX.sym("w", k), ca.SX.sym("p", m), ca.SX.sym("T")

        def call(name: str, at: ca.SX) -> ca.SX:
            return load[name](*ca.vertsplit(at), *ca.vertsplit(p))

        f = load["flow"](*ca.vertsplit(x), *ca.vertsplit(w), *ca.vertsplit(p))
        # The flow over [0, 1] in scaled time, T the duration: Φ(x0, T) as a Function of (x0, [T; w; p]).
        ode = {"x": x, "p": ca.vertcat(T, w, p), "ode": T * f}
        # A failed integration raises and becomes a GaitError naming it; CVODES's and CasADi's own
        # messages on the way there (a failed Function's inputs, mxstep warnings) only flood stderr.
        options = {"abstol": TOLERANCE, "reltol": TOLERANCE, "max_num_steps": 200000, "fsens_err_con": True,
                   "disable_internal_warnings": True, "show_eval_warnings": False}
        if "flow_closed_form" in load:
            # The closed form in place of CVODES, with the integrator's calling convention.
            flow = self._closed_form_flow(ode, load["flow_closed_form"], [1.0])
            grid = self._closed_form_flow(ode, load["flow_closed_form"], list(np.linspace(0, 1, SEARCH_SAMPLES + 1)[1:]))
        else:
            flow = ca.integrator("flow", "cvodes", ode, 0.0, 1.0, options)
            grid = ca.integrator("flow_grid", "cvodes", ode, 0.0, list(np.linspace(0, 1, SEARCH_SAMPLES + 1)[1:]),
                                 options)
        h, hc, R = call("guard", x), call("heelstrike_condition", x), call("reset", x)
        guard = ca.Function("guard", [x, p], [h, hc])
        x0, Tm, wm, pm = ca.MX.sym("x0", n), ca.MX.sym("T"), ca.MX.sym("w", k), ca.MX.sym("p", m)
        end = flow(x0=x0, p=ca.vertcat(Tm, wm, pm))["xf"]
        guard_mx = ca.Function("h", [x, p], [h])
        # The impact time from a bracket: Newton on h(Φ(x0, T)) = 0 in T alone (w: the last phase's inputs).
        time_residual = ca.Function("time_residual", [Tm, x0, ca.vertcat(wm, pm)], [guard_mx(end, pm)])
        impact_time = ca.rootfinder("impact_time", "newton", time_residual,
                                    {"abstol": 1e-15, "max_iter": 30, "error_on_fail": True})
        # Where that Newton fails (CVODES's own noise on h, ~3e-15 at TOLERANCE, can keep 1e-15 out
        # of reach), the same Newton run to the end (no early stop on a short step) and accepted by
        # IMPACT_TOLERANCE on |h| (`_impact_time`): only the steps that failed before change.
        impact_time_to_rounding = ca.rootfinder("impact_time_to_rounding", "newton", time_residual,
                                                {"abstol": 1e-15, "abstolStep": 0.0, "max_iter": 30,
                                                 "error_on_fail": False})
        return {"grid": grid, "guard": guard, "impact_time": impact_time, "flow": flow, "options": options,
                "impact_time_to_rounding": impact_time_to_rounding, "time_residual": time_residual,
                "ode": ode, "f": ca.Function("f", [x, w, p], [f]), "h": guard_mx,
                "R": ca.Function("R", [x, p], [R]), "chains": {}, "grids": {},
                "closed_form": load.get("flow_closed_form")}

    @staticmethod
    def _closed_form_flow(ode: dict[str, Any], closed_form: Any, times: list[float]) -> Any:
        """A Function (x0, [T; w; p]) -> xf, the flow's closed form at the scaled times `times`
        (one column each), called as the CVODES integrator is."""
        x, q = ode["x"], ode["p"]
        args = ca.vertsplit(q)
        columns = [closed_form(*ca.vertsplit(x), args[0] * tau, *args[1:]) for tau in times]
        return ca.Function("flow_closed_form", [x, q], [ca.horzcat(*columns)], ["x0", "p"], ["xf"])

    def _chain(self, phases: int) -> dict[str, Any]:
        """The gait's Newton, the return map's Jacobians and the step, for a stance of `phases` phases.

        Their parameter vector is q = [durations of the fixed phases; every phase's inputs; p]."""
        fns = self._functions()
        if phases in fns["chains"]:
            return fns["chains"][phases]
        n, m, k = len(self.state_names), len(self.parameter_names), len(self.input_names)
        flow, guard_mx, reset_mx, f_fn = fns["flow"], fns["h"], fns["R"], fns["f"]
        q = ca.MX.sym("q", (phases - 1) + phases * k + m)
        durations, pm = q[:phases - 1], q[(phases - 1) + phases * k:]

        def inputs(j: int) -> ca.MX:
            if k == 0:              # an empty slice of an MX is 1x0, which vertcat refuses
                return ca.MX(0, 1)
            return q[(phases - 1) + j * k:(phases - 1) + (j + 1) * k]

        def run(x0: ca.MX, last: ca.MX) -> tuple[ca.MX, ca.MX]:
            """(the last phase's start, the state at the heelstrike) from x0."""
            xs = x0
            for j in range(phases - 1):
                xs = flow(x0=xs, p=ca.vertcat(durations[j], inputs(j), pm))["xf"]
            return xs, flow(x0=xs, p=ca.vertcat(last, inputs(phases - 1), pm))["xf"]

        # The gait: Newton on z = (x0, T of the last phase).
        z = ca.MX.sym("z", n + 1)
        _, end_z = run(z[:n], z[n])
        residual = ca.vertcat(reset_mx(end_z, pm) - z[:n], guard_mx(end_z, pm))
        gait_residual = ca.Function("gait_residual", [z, q], [residual])
        gait = ca.Function("gait_newton", [z, q], [residual, ca.jacobian(residual, z)])
        # The return map's Jacobian with the impact time implicit (saltation), by AD.
        x0, Tm = ca.MX.sym("x0", n), ca.MX.sym("T")
        _, end = run(x0, Tm)
        phi_x = ca.jacobian(end, x0)
        x_end = ca.MX.sym("x_end", n)
        f_end = f_fn(x_end, inputs(phases - 1), pm)
        h_x = ca.jacobian(guard_mx(x_end, pm), x_end)
        R_x = ca.jacobian(reset_mx(x_end, pm), x_end)
        salted = phi_x - f_end @ (h_x @ phi_x) / (h_x @ f_end)
        jac = ca.Function("return_map_jacobian", [x0, Tm, q],
                          [ca.substitute(R_x @ salted, x_end, end), ca.substitute(salted, x_end, end)])
        step_fn = ca.Function("step", [x0, Tm, q], [reset_mx(end, pm), end])
        built = {"gait": gait, "residual": gait_residual, "jacobian": jac, "step": step_fn}
        fns["chains"][phases] = built
        return built

    def _grid(self, samples: int) -> Any:
        """The flow sampled at `samples` equal steps of [0, 1] in scaled time (cached per count)."""
        fns = self._functions()
        if samples not in fns["grids"]:
            times = list(np.linspace(0, 1, samples + 1)[1:])
            fns["grids"][samples] = (self._closed_form_flow(fns["ode"], fns["closed_form"], times) if fns["closed_form"] else
                                     ca.integrator("flow_samples", "cvodes", fns["ode"], 0.0, times, fns["options"]))
        return fns["grids"][samples]

    # ---- variants ------------------------------------------------------------------------------
    def variant(self, model: str) -> NStateHybrid:
        """The simulator of one of the walker's variants (walker.toml `variants`).

        Parameters
        ----------
        model : str
            A variant's name, e.g. ``"linear"`` for the compass gait linearised about the upright
            stance (its flow in closed form).

        Returns
        -------
        NStateHybrid
            The same walker with the variant's Functions in their roles (cached: one per model).

        Raises
        ------
        ValueError
            Where the walker has no such variant.

        See Also
        --------
        fixed_point : its ``model`` argument is a shortcut for ``variant(model).fixed_point``.

        Examples
        --------
        >>> import rimless
        >>> h = rimless.walker("compass_gait").hybrid
        >>> gait = h.variant("linear").fixed_point((-0.22, 0.32, 1.09, 0.38))
        >>> round(gait.period, 6) > 0
        True
        """
        if model not in self.variants:
            raise ValueError(f"the walker {self.walker!r} has no variant {model!r}; its variants are {list(self.variants)}")
        if model not in self._variants:
            roles = self.variants[model]
            self._variants[model] = self if {**self.function_names, **roles} == self.function_names else NStateHybrid(
                self.walker, self.state_names, self.parameter_names, self.params_class, self.search_horizon,
                self.slope_parameter, {**self.function_names, **roles}, self.input_names, self.variants, model)
        return self._variants[model]

    # ---- inputs --------------------------------------------------------------------------------
    def _params(self, params: Any) -> list[float]:
        if params is None:
            params = self.params_class()
        if not isinstance(params, self.params_class):
            raise TypeError(f"params must be a {self.params_class.__name__} or None, got {type(params).__name__}")
        return [getattr(params, name) for name in self.parameter_names]

    def _state(self, state: Any) -> list[float]:
        # A mapping, a set or a masked array is refused (rimless._inputs.state), not read.
        return real_state("state", state, self.state_names)

    def _phases(self, phases: Any) -> tuple[list[float], list[list[float]]]:
        """(the fixed phases' durations, every phase's input values) of a schedule.

        `phases` is a sequence of (duration, inputs) pairs: every duration but the last a real
        number >= 0 [the walker's time unit], the last one None (the phase ends at the heelstrike),
        each `inputs` a sequence of len(input_names) numbers. None: one phase, every input 0."""
        k = len(self.input_names)
        if phases is None:
            return [], [[0.0] * k]
        if isinstance(phases, (str, bytes)) or not isinstance(phases, Sequence) or len(phases) == 0:
            raise TypeError(f"phases must be a non-empty sequence of (duration, inputs) pairs, got {phases!r:.60}")
        durations, values = [], []
        for j, phase in enumerate(phases):
            if isinstance(phase, (str, bytes)) or not isinstance(phase, Sequence) or len(phase) != 2:
                raise TypeError(f"phase {j} must be a (duration, inputs) pair, got {phase!r:.60}")
            duration, inputs = phase
            if j == len(phases) - 1:
                if duration is not None:
                    raise ValueError(f"the last phase ends at the heelstrike: its duration must be None, got {duration!r}")
            else:
                d = real(f"phase {j} duration", duration)
                if not np.isfinite(d):
                    raise GaitError("NONFINITE_INPUT", f"phase {j} duration must be finite, got {d}")
                if d < 0:
                    raise ValueError(f"phase {j} duration must be >= 0, got {d}")
                durations.append(d)
            vals = np.asarray(inputs, dtype=object).ravel() if not isinstance(inputs, (str, bytes)) else None
            if vals is None or vals.size != k:
                raise ValueError(f"phase {j} must give {k} inputs {self.input_names}, got {inputs!r:.60}")
            row = [real(name, v) for name, v in zip(self.input_names, vals)]
            if not all(np.isfinite(row)):
                raise GaitError("NONFINITE_INPUT", f"phase {j} inputs must be finite, got {row}")
            values.append(row)
        return durations, values

    @staticmethod
    def _q(durations: list[float], values: list[list[float]], p: list[float]) -> list[float]:
        return [*durations, *(v for row in values for v in row), *p]

    # ---- a step --------------------------------------------------------------------------------
    def _first_heelstrike(self, x0: list[float], p: list[float], durations: list[float] | None = None,
                          values: list[list[float]] | None = None) -> tuple[float, list[float]]:
        """(the last phase's duration to the first heelstrike, the last phase's start state) from
        x0: a sampled search over each fixed phase (a heelstrike there is STEP_SETTLING_TIME) and
        over the horizon in the last, then Newton on the guard in time from the first sign change
        at a heelstrike."""
        fns = self._functions()
        durations = [] if durations is None else durations
        values = [[]] if values is None else values
        horizon = self.search_horizon * self.time_unit(p)
        start, previous = list(x0), None
        for j, row in enumerate(values):
            last = j == len(values) - 1
            span = horizon if last else durations[j]
            if span == 0:
                continue
            try:
                states = np.asarray(fns["grid"](x0=start, p=[span, *row, *p])["xf"])
            except RuntimeError as exc:
                raise GaitError("INTEGRATOR_FAILED", f"{self.walker}: CVODES failed on the step ({exc!s:.120})") from None
            h, hc = np.array([[float(v) for v in fns["guard"](states[:, i], p)] for i in range(states.shape[1])]).T
            times = span * np.linspace(0, 1, SEARCH_SAMPLES + 1)[1:]
            if previous is not None:      # the sample before this phase: the end of the one before
                h, hc, times = np.r_[previous[0], h], np.r_[previous[1], hc], np.r_[0.0, times]
            stance = self._stance_angles(states, previous)
            for i in range(len(times)):
                if stance is not None and i >= len(times) - states.shape[1]:   # a fall first, as the C step map
                    self._check_fall(stance[i], x0)
                if i > 0 and np.sign(h[i]) != np.sign(h[i - 1]) and hc[i] > 0:
                    if not last:
                        raise GaitError("STEP_SETTLING_TIME", f"{self.walker}: the heelstrike comes within phase "
                                        f"{j} of fixed duration {span:g} (before the schedule's last phase) from {x0}")
                    # Linear interpolation inside the bracket, then Newton.
                    t0 = times[i - 1] + (times[i] - times[i - 1]) * h[i - 1] / (h[i - 1] - h[i])
                    return self._impact_time(fns, t0, start, [*row, *p]), start
            if not last:
                previous = (h[-1], hc[-1])
                start = [float(v) for v in states[:, -1]]
        raise GaitError("NO_HEELSTRIKE", f"{self.walker}: no heelstrike within {self.search_horizon:g} time units "
                                         f"of the walker from {x0} (it falls or stalls)")

    def _impact_time(self, fns: dict[str, Any], t0: float, start: list[float], q: list[float]) -> float:
        """Newton's impact time from t0 (to |h| <= 1e-15), or, where CVODES's noise keeps that out of
        reach, the end of Newton run to rounding if |h| <= IMPACT_TOLERANCE there."""
        try:
            return float(fns["impact_time"](t0, start, q))
        except RuntimeError:
            pass
        try:
            t = float(fns["impact_time_to_rounding"](t0, start, q))
            residual = abs(float(fns["time_residual"](t, start, q)))
        except RuntimeError:
            residual = math.nan
        if not residual <= IMPACT_TOLERANCE:
            raise GaitError("INTEGRATOR_FAILED", f"{self.walker}: Newton on the impact time failed "
                            f"(|h| = {residual:.3g} > {IMPACT_TOLERANCE:g} at its end)")
        return t

    @functools.cached_property
    def _fall(self) -> tuple[int, int, float] | None:
        """(the stance angle's index, its sign when the walker falls forward, the fall angle) as the
        walker's generated step map declares them (its manifest's step_map_route), or None."""
        record = _library.manifest(self.walker).get("step_map_route") or {}
        if not record or record.get("stance") not in self.state_names:
            return None
        return self.state_names.index(record["stance"]), int(record["forward_sign"]), float(record["fall_angle"])

    def _stance_angles(self, states: Any, previous: Any) -> Any:
        """The stance angle at the search's samples (aligned with h: the previous phase's last sample
        first where there is one), or None where the walker declares no fall."""
        if self._fall is None:
            return None
        angles = np.asarray(states[self._fall[0], :], dtype=float).ravel()
        return angles if previous is None else np.r_[np.nan, angles]

    def _check_fall(self, angle: float, x0: Any) -> None:
        """FALLS_FORWARD or FALLS_BACKWARD where the stance leg has passed the fall angle (the
        generated step map's test, the same reasons)."""
        _, forward, limit = self._fall  # type: ignore[misc]
        if forward * angle >= limit:
            raise GaitError("FALLS_FORWARD", f"{self.walker}: the walker falls forward from {x0}: the stance leg "
                                             f"passes {limit:g} rad ahead before any heelstrike")
        if forward * angle <= -limit:
            raise GaitError("FALLS_BACKWARD", f"{self.walker}: the walker falls backward from {x0}: the stance leg "
                                              f"passes {limit:g} rad behind before any heelstrike")

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def step_map(self, state: Sequence[float], params: Any = None, *,
                 phases: Sequence[tuple[float | None, Sequence[float]]] | None = None,
                 model: str | None = None) -> tuple[tuple[float, ...], float]:
        """One step from a post-heelstrike state: the next post-heelstrike state and the step's
        duration [the walker's time unit], every phase of the schedule `phases` included
        (`_phases`: None for one phase, every input 0); `model` a variant's (`variant`)."""
        if model is not None:
            return self.variant(model).step_map(state, params, phases=phases)
        p, x0 = self._params(params), self._state(state)
        durations, values = self._phases(phases)
        T, _ = self._first_heelstrike(x0, p, durations, values)
        after, _ = self._chain(len(values))["step"](x0, T, self._q(durations, values, p))
        return tuple(float(v) for v in np.asarray(after).ravel()), T + sum(durations)

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def simulate(self, state: Sequence[float], steps: int, params: Any = None, *,
                 phases: Sequence[tuple[float | None, Sequence[float]]] | None = None
                 ) -> list[tuple[tuple[float, ...], float]]:
        """`steps` steps from a post-heelstrike state: each one's (next state, duration)."""
        if isinstance(steps, bool) or not isinstance(steps, int):
            raise TypeError(f"steps must be an integer, got {type(steps).__name__}")
        if not 1 <= steps <= 10_000:
            raise ValueError(f"steps must be between 1 and 10000, got {steps}")
        out = []
        for _ in range(steps):
            state, T = self.step_map(state, params, phases=phases)
            out.append((state, T))
        return out

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def fixed_point(self, guess: Sequence[float], params: Any = None, *,
                    phases: Sequence[tuple[float | None, Sequence[float]]] | None = None,
                    route: str | None = None, model: str | None = None) -> Gait:
        """The period-one gait near a post-heelstrike state `guess`: Newton on (x⁺, T), then every
        eigenvalue of the return map's Jacobian (`phases`: the stance's schedule, as `step_map`).

        `route`: "c", the C library's generated route (rimless._two_legged_route: one phase, the
        walker's own flow or a variant's closed form), or "cvodes", CasADi here (CVODES, or the
        variant's closed-form flow); None takes "c" where the library holds one for this
        simulator's flow and no `phases` are given. `model`: one of the walker's variants
        (`variant`), e.g. "linear"."""
        if model is not None:
            return self.variant(model).fixed_point(guess, params, phases=phases, route=route)
        p, x0 = self._params(params), self._state(guess)
        if route not in (None, "c", "cvodes"):
            raise ValueError(f"route must be 'c', 'cvodes' or None, got {route!r}")
        if route == "c" and phases is not None:
            raise ValueError("the generated route runs the walker's one-phase stance: phases need route='cvodes'")
        has_route = self.has_c_route()
        if route == "c" and not self.own_flow and not has_route:
            raise ValueError("the library holds no generated route for this variant's flow: it needs route='cvodes'")
        if route != "cvodes" and phases is None and (route == "c" or has_route):
            try:
                state, period, jacobian = self.c_fixed_point(x0, p)
                self.accept(state, period, p, first_heelstrike=False)    # the route searched for it
            except GaitError as exc:
                # The generated route's own Newton stops at an absolute residual: where it finds
                # none, or one the acceptance refuses by its residual, CVODES's Newton decides (a
                # zero step or a step past the first heelstrike stays refused).
                if route == "c" or exc.reason not in ("NO_FIXED_POINT", "NO_HEELSTRIKE", "STEP_TOO_LONG"):
                    raise
            else:
                eig = sorted(np.linalg.eigvals(jacobian), key=lambda e: -abs(e))
                return self._gait(params, self._phases(None)[1], state, period, eig)
        durations, values = self._phases(phases)
        T0, _ = self._first_heelstrike(x0, p, durations, values)
        chain, q = self._chain(len(values)), self._q(durations, values, p)
        x, T = self._newton(chain, x0, T0, q, p)
        self.accept(x, T, p, durations, values)
        jac = np.asarray(chain["jacobian"](x, T, q)[0])
        eig = sorted(np.linalg.eigvals(jac), key=lambda e: -abs(e))
        return self._gait(params, values, tuple(x), T + sum(durations), eig)

    # ---- the walker's own units and the one acceptance rule (issue #27) --------------------------
    def has_c_route(self) -> bool:
        """Whether the library holds a generated route for this simulator's flow (the walker's own,
        or its variant's closed form)."""
        return (self.own_flow or self.model is not None) and _two_legged_route.available(self.walker, self.model)

    def time_unit(self, p: Sequence[float]) -> float:
        """The walker's time unit [s] at the parameter values `p` (the manifest's order): sqrt(l/g)
        of its declared length and gravity (walker.toml [units]), 1 for a nondimensional walker."""
        if self._gravity is None:
            return 1.0
        return math.sqrt(sum(p[i] for i in self._length) / p[self._gravity])

    def state_scale(self, p: Sequence[float]) -> np.ndarray:
        """Per state entry, the factor to the walker's scaled state: its time unit for a rate, 1 for an angle."""
        w = np.ones(len(self.state_names))
        w[list(self.rates)] = self.time_unit(p)
        return w

    def _newton(self, chain: dict[str, Any], x0: Sequence[float], T0: float, q: list[float],
                p: Sequence[float]) -> tuple[list[float], float]:
        """Newton on z = (x⁺, T) with the residual's exact Jacobian (AD through the flow), each step
        halved while the residual grows (NEWTON_BACKTRACKS); the best iterate where the residual
        stops falling, accepted by the rule of FIXED_POINT_TOLERANCE in the scaled state."""
        weight = np.r_[self.state_scale(p), 1.0]      # [P(x) - x; h]: the state's, then an angle

        def measure(z: np.ndarray) -> tuple[float, float]:
            f = np.asarray(chain["residual"](z, q)).ravel()
            size = float(np.max(np.abs(z[:-1] * weight[:-1])))
            r = float(np.max(np.abs(f * weight))) if np.all(np.isfinite(f)) else math.inf
            return r, size

        z = np.array([*x0, T0], dtype=float)
        r, size = measure(z)
        best = (r, size, z)
        for _ in range(NEWTON_MAX_ITERATIONS):
            if r <= NEWTON_ROUNDING * size:
                break
            f, jac = (np.asarray(v) for v in chain["gait"](z, q))
            try:
                dz = np.linalg.solve(jac, -f.ravel())
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(dz)):
                break
            for _ in range(NEWTON_BACKTRACKS + 1):
                trial = z + dz
                r_trial, size_trial = measure(trial) if trial[-1] > 0 else (math.inf, size)
                if r_trial < r:
                    break
                dz = dz / 2
            else:
                break
            improved = r_trial < 0.5 * r
            z, r, size = trial, r_trial, size_trial
            if r < best[0]:
                best = (r, size, z)
            if not improved and r <= FIXED_POINT_TOLERANCE * size:
                break          # at the residual's noise floor
        r, size, z = best
        if not r <= FIXED_POINT_TOLERANCE * size:
            raise GaitError("NO_FIXED_POINT", f"{self.walker}: Newton found no gait near {list(x0)} (its best "
                            f"residual {r:.3g} > {FIXED_POINT_TOLERANCE:g} x the gait's scale {size:.3g}, "
                            "in the walker's scaled state)")
        return [float(v) for v in z[:-1]], float(z[-1])

    def accept(self, state: Sequence[float], period: float, p: Sequence[float],
               durations: list[float] | None = None, values: list[list[float]] | None = None, *,
               first_heelstrike: bool = True) -> None:
        """The one acceptance rule of a fixed point (issue #27), by this simulator's own step: the
        step really happened (its duration and the impact's change of configuration above
        DEGENERATE_STEP, else DEGENERATE_GAIT; the heelstrike is the first one, by the walker's
        heelstrike condition), and P(x) - x is within FIXED_POINT_TOLERANCE of the gait's scale
        in the walker's scaled state (else NO_FIXED_POINT). `period` is the last phase's duration;
        `first_heelstrike` False leaves out the first-heelstrike search for a gait whose route
        made it (the generated route's)."""
        durations = [] if durations is None else durations
        values = [[0.0] * len(self.input_names)] if values is None else values
        x, T, tau, p = [float(v) for v in state], float(period), self.time_unit(p), list(p)
        chain, q = self._chain(len(values)), self._q(durations, values, p)
        after, before = (np.asarray(v).ravel() for v in chain["step"](x, T, q))
        angles = [i for i in range(len(x)) if i not in self.rates]
        moved = float(np.max(np.abs(after[angles] - before[angles]))) if angles else math.inf
        if T + sum(durations) <= DEGENERATE_STEP * tau or moved <= DEGENERATE_STEP:
            raise GaitError("DEGENERATE_GAIT", f"{self.walker}: the fixed point at {x} is a zero step (step time "
                            f"{(T + sum(durations)) / tau:.3g} time units, the impact moves the configuration by "
                            f"{moved:.3g} rad; both must exceed {DEGENERATE_STEP:g})")
        w = self.state_scale(p)
        size = float(np.max(np.abs(np.asarray(x) * w)))
        r = float(np.max(np.abs((after - x) * w)))
        if not r <= FIXED_POINT_TOLERANCE * size:
            raise GaitError("NO_FIXED_POINT", f"{self.walker}: P(x) - x is {r:.3g} at {x}, above "
                            f"{FIXED_POINT_TOLERANCE:g} x the gait's scale {size:.3g} (the walker's scaled state)")
        # The step must end at the *first* heelstrike (by the heelstrike condition), not a later zero of the guard.
        if not first_heelstrike:
            return
        first, _ = self._first_heelstrike(x, p, durations, values)
        if abs(first - T) > 1e-8 * max(tau, T):
            raise GaitError("NO_FIXED_POINT", f"{self.walker}: the fixed point at {x} is a step past the first "
                            f"heelstrike (at {first:.6g}, not {T:.6g})")

    def c_fixed_point(self, guess: Sequence[float], p: Sequence[float]) -> tuple[tuple[float, ...], float, np.ndarray]:
        """The generated C route's gait near `guess` (rimless._two_legged_route), run in the walker's
        own units: at its parameters with g = l (time unit 1, so that its search horizon and fixed
        steps are the walker's time units whatever g), its state, period and Jacobian mapped back
        (the passive flow depends on g only through the time unit; the impact is linear in the
        rates). (state, period [s], return-map Jacobian)."""
        w = self.state_scale(p)
        scaled = list(p)
        if self._gravity is not None:
            scaled[self._gravity] = sum(p[i] for i in self._length)
        state, period, jacobian = _two_legged_route.fixed_point(self.walker, np.asarray(guess, float) * w, scaled,
                                                                self.model)
        tau = self.time_unit(p)
        return (tuple(float(v) for v in np.asarray(state) / w), period * tau,
                np.asarray(jacobian) * w[None, :] / w[:, None])

    def _gait(self, params: Any, values: list[list[float]], state: Sequence[float], period: float,
              eigenvalues: Any) -> Gait:
        """The `rimless.Gait` Newton found from a guess: its inputs those of a one-phase stance
        (none for a schedule of phases, whose inputs change over the stance)."""
        inputs = dict(zip(self.input_names, values[0])) if len(values) == 1 else {}
        return Gait(walker=self.walker, name=GUESSED_GAIT, params=self.params_class() if params is None else params,
                    inputs=inputs, model=self.model_name, state=tuple(state), period=period,
                    eigenvalues=tuple(complex(e) for e in eigenvalues))

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def jacobians(self, state: Sequence[float], params: Any = None, *,
                  phases: Sequence[tuple[float | None, Sequence[float]]] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(dx⁻/dx⁺, dP/dx⁺): the Jacobians of the pre-heelstrike state and of the next
        post-heelstrike state with respect to the post-heelstrike state `state`, the impact time
        implicit (saltation), by AD. At a gait the second one's eigenvalues are `fixed_point`'s."""
        p, x0 = self._params(params), self._state(state)
        durations, values = self._phases(phases)
        T, _ = self._first_heelstrike(x0, p, durations, values)
        full, pre = self._chain(len(values))["jacobian"](x0, T, self._q(durations, values, p))
        return np.asarray(pre), np.asarray(full)

    @casadi_errors   # CasADi's failures as GaitError; Ctrl-C as KeyboardInterrupt (rimless._interrupt)
    def trajectory(self, state: Sequence[float], params: Any = None, *,
                   phases: Sequence[tuple[float | None, Sequence[float]]] | None = None,
                   samples: int = 100) -> list[tuple[np.ndarray, np.ndarray]]:
        """The step from a post-heelstrike state, sampled: per phase, (times from the step's start,
        states as columns), `samples` equal steps each, the phase's start included, the last phase
        ending at the heelstrike (before the reset)."""
        if isinstance(samples, bool) or not isinstance(samples, int):
            raise TypeError(f"samples must be an integer, got {type(samples).__name__}")
        if not 1 <= samples <= 100_000:
            raise ValueError(f"samples must be between 1 and 100000, got {samples}")
        p, x0 = self._params(params), self._state(state)
        durations, values = self._phases(phases)
        T, _ = self._first_heelstrike(x0, p, durations, values)
        grid, out, start, t0 = self._grid(samples), [], list(x0), 0.0
        for j, row in enumerate(values):
            span = T if j == len(values) - 1 else durations[j]
            states = np.asarray(grid(x0=start, p=[span, *row, *p])["xf"]) if span > 0 else \
                np.repeat(np.asarray(start, dtype=float)[:, None], samples, axis=1)
            states = np.column_stack([start, states])
            out.append((t0 + span * np.linspace(0, 1, samples + 1), states))
            start, t0 = [float(v) for v in states[:, -1]], t0 + span
        return out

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
                                params: Any = None) -> list[Gait]:
        """The gait at each slope of `slopes` (in order), each Newton started from the one before
        (from `guess` at the first): a branch followed by continuation."""
        gaits, start = [], guess
        values = real_array("slopes", slopes)
        if values.ndim != 1 or values.size == 0:
            raise ValueError(f"slopes must be a non-empty 1-D sequence of slopes, got shape {values.shape}")
        for slope in values:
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
        xtol = tolerance("xtol", xtol)      # inf would stop at the first iterate, NaN never
        state = {"x": tuple(real_state("guess", guess, self.state_names))}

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


def continuation_slopes(start: float, stop: float) -> list[float]:
    """Slopes from `start` (excluded) to `stop` (included), each step within CONTINUATION_RATIO."""
    out, s = [], start
    while s != stop:
        if s * stop > 0:
            ratio = stop / s
            nxt = s * CONTINUATION_RATIO if ratio > CONTINUATION_RATIO else (
                s / CONTINUATION_RATIO if ratio < 1 / CONTINUATION_RATIO else stop)
        else:
            reach = (CONTINUATION_RATIO - 1) * max(abs(s), abs(stop), 1e-3)
            nxt = stop if abs(stop - s) <= reach else s + math.copysign(reach, stop - s)
        out.append(nxt)
        s = nxt
        if len(out) > MAX_CONTINUATION_STEPS:
            raise GaitError("NO_FIXED_POINT", f"the slope {stop!r} is more than {MAX_CONTINUATION_STEPS} "
                                              f"continuation steps from the gait's seed at {start!r}")
    return out


class Branch:
    """A gait followed by continuation over the slope: the last two gaits predict the next (secant)."""

    def __init__(self, hybrid: NStateHybrid, params: Any, slope: float, state: Sequence[float],
                 phases: Sequence[tuple[float | None, Sequence[float]]] | None = None):
        # phases: the stance's schedule at every slope (`NStateHybrid.step_map`; None: one phase).
        self.hybrid, self.params, self.phases = hybrid, params, phases
        self.points: list[tuple[float, Any]] = []
        self.slope, self.guess = slope, tuple(state)

    def _secant(self) -> bool:
        """Whether the last two gaits are a base for a secant (at distinct slopes)."""
        if len(self.points) < 2:
            return False
        (s0, _), (s1, _) = self.points[-2:]
        return abs(s1 - s0) > SECANT_MIN_STEP * max(abs(s1), 1e-3)

    def _predict(self, slope: float) -> tuple[float, ...]:
        if not self._secant():
            return self.points[-1][1].state if self.points else self.guess
        (s0, g0), (s1, g1) = self.points[-2:]
        w = (slope - s1) / (s1 - s0)
        return tuple(b + w * (b - a) for a, b in zip(g0.state, g1.state))

    def _solve(self, slope: float) -> Any:
        if self.points and slope == self.points[-1][0]:
            return self.points[-1][1]
        predicted = self._predict(slope)
        gait = self.hybrid.fixed_point(predicted, self.hybrid._with_slope(self.params, slope), phases=self.phases)
        if self._secant():
            # The secant's error is of second order in the step, the step's change of first: a
            # gait much further from the prediction than the prediction is from the last gait is
            # another branch (the simplest walker's short gait lies 0.04 from the long one).
            moved = max(abs(a - b) for a, b in zip(predicted, self.points[-1][1].state))
            missed = max(abs(a - b) for a, b in zip(predicted, gait.state))
            if missed > BRANCH_TOLERANCE * moved + 1e-9:
                raise GaitError("NO_FIXED_POINT", f"the continuation left its branch at slope {slope:.6g}: "
                                f"the gait is {missed:.3g} from the prediction, which moved {moved:.3g}")
        self.points = [*self.points[-1:], (slope, gait)]
        self.slope = slope
        return gait

    def reach(self, slope: float) -> Any:
        """The gait at `slope`: first at the seed's slope, then by steps of at most
        CONTINUATION_RATIO, each halved up to CONTINUATION_HALVINGS times where Newton fails."""
        if not self.points:
            self._solve(self.slope)
        targets = continuation_slopes(self.slope, slope)
        if not self._secant() and targets:
            # No secant yet: a short first step, the seed's gait its predictor (a full step from
            # the seed took the simplest walker's long gait to its short one, 0.04 away), then
            # steps that at most double, so that no secant extrapolates far beyond its base.
            targets = [self.slope + f * (targets[0] - self.slope) for f in FIRST_STEP_FRACTIONS] + targets
        for target in targets:
            self._step(target, 0)
        return self.points[-1][1]

    def _step(self, target: float, depth: int) -> Any:
        try:
            return self._solve(target)
        except GaitError:
            if depth == CONTINUATION_HALVINGS:
                raise
            self._step(self.slope + (target - self.slope) / 2, depth + 1)
            return self._step(target, depth + 1)


def __getattr__(name: str) -> Any:
    # NStateGait: the n-state simulator's gait type until the walker protocol (issue #26), now `rimless.Gait`.
    if name == "NStateGait":
        import warnings
        warnings.warn("rimless._nstate.NStateGait is deprecated: the n-state simulator returns rimless.Gait",
                      DeprecationWarning, stacklevel=2)
        return Gait
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
