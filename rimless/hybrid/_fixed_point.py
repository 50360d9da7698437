"""The steady gait: the fixed point of the step map, by the generated route or by CVODES."""
from __future__ import annotations

import ctypes
import dataclasses
import functools
import math
import warnings
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from rimless import _library, _typing
from rimless._binding import (
    _DOUBLE_P,
    _STATUS_MESSAGES,
    _STATUS_NAMES,
    C_PREFIX,
    check_model,
    closed_form_start,
    cparams,
    param_vector,
)

# The generated route's binding and batch call live below rimless.analytic (rimless._hybrid_c);
# re-exported here, where the rest of rimless.hybrid and its users have always found them.
from rimless._hybrid_c import (  # noqa: F401  (re-exported: rimless.hybrid, atlas, tests)
    _HYBRID,
    _MODEL_INDEX,
    _UNDECIDED_CODES,
    BATCH_CHUNK,
    GAIT_FIELDS,
    HYBRID_ENTRY_POINTS,
    UNDECIDED,
    _gait_batch,
    _generated_api,
)
from rimless._inputs import real
from rimless._limits import MAX_TORQUE_ANGLE
from rimless.errors import GaitError
from rimless.gait import MAIN_GAIT, Gait
from rimless.hybrid._flow import casadi_errors, impact, machinery, return_map_multiplier
from rimless.hybrid._step import (
    _check_torque_end,
    checked_impact_guess,
    fail,
    gait_failure,
    min_contact_reaction,
    passive_states,
    step,
    torque_end,
    validate_inputs,
)
from rimless.params import Params, resolve_params


@dataclasses.dataclass(frozen=True, repr=False)
class WheelGait(Gait):
    """The rimless wheel's steady gait, as `fixed_point` gives it for scalar inputs: a
    `rimless.Gait` with what the wheel's route adds.

    Its `rimless.Gait` fields: ``walker`` the rimless wheel, ``name`` ``period_one``, ``inputs``
    u0 [N·m] and t_set [s], ``model``, ``state`` (θ⁺, θ̇⁺) just after impact [rad, rad/s],
    ``period`` [s], ``eigenvalues`` (λ, 0) with λ = R̄ Q̄ the return map's multiplier (R̄ = cos α,
    the impact's; the impact resets θ whatever the state, hence the 0), ``qbar`` Q̄ =
    dθ̇⁻_{i+1}/dθ̇⁺_i (the paper's quantity, exact), and the derived ``multiplier`` (λ) and
    ``stable`` (``|λ| < 1``). It is the protocol's gait too: ``rimless.walker().gait(u0=..., t_set=...)``
    equals it in every field of `rimless.Gait`.

    Attributes
    ----------
    thd_minus : float
        θ̇⁻, the velocity just before impact [rad/s].
    integrator : str
        The route that found it: "generated" (C) or "cvodes".
    thd_plus : float
        θ̇⁺ = ``state[1]``, the velocity just after impact [rad/s] (derived).

    Until 0.3, ``multiplier`` held Q̄; it is now λ, the eigenvalue of the return map. Until 0.4
    this was ``FixedPoint`` (a name kept, deprecated, in rimless.hybrid).
    """

    # The wheel's Q̄ and λ are real numbers always (its one-dimensional return map): narrowed here.
    qbar: float = math.nan
    multiplier: float = dataclasses.field(init=False)
    thd_minus: float = math.nan
    integrator: str = "cvodes"

    @property
    def thd_plus(self) -> float:
        """θ̇⁺, the velocity just after impact [rad/s]: ``state[1]``."""
        return self.state[1]

    def __reduce__(self) -> tuple[Any, ...]:
        return (_wheel_gait, (self.walker, self.name, self.params, self.inputs, self.model, self.state,
                              self.period, self.eigenvalues, self.qbar, self.thd_minus, self.integrator))


def _wheel_gait(*fields: Any) -> WheelGait:
    """A WheelGait from its fields in order (unpickling; the derived ones are recomputed)."""
    names = [f.name for f in dataclasses.fields(WheelGait) if f.init]
    return WheelGait(**dict(zip(names, fields, strict=True)))


@dataclasses.dataclass(frozen=True)
class GaitArrays:
    """The steady gaits over arrays of inputs, as `fixed_point` gives them for array inputs (the
    generated route's batch): each field an array of the broadcast inputs' shape, NaN where there
    is no gait (`status` and `check` say why).

    Attributes
    ----------
    thd_minus, thd_plus : ndarray
        θ̇⁻ and θ̇⁺ [rad/s].
    period : ndarray
        [s].
    qbar : ndarray
        Q̄ = dθ̇⁻_{i+1}/dθ̇⁺_i [1].
    multiplier : ndarray
        λ = R̄ Q̄, the return map's multiplier [1].
    integrator : str
        "generated".
    """

    thd_minus: Any
    thd_plus: Any
    period: Any
    qbar: Any
    multiplier: Any
    integrator: str = "generated"


def _gait(u0: Any, t_set: Any, model: str, thd_minus: Any, thd_plus: Any, period: Any, qbar: Any,
          params: Params | None, integrator: str) -> WheelGait | GaitArrays:
    """The gait found, with λ = R̄ Q̄, R̄ the derived impact ratio dθ̇⁺/dθ̇⁻
    (impact_velocity_ratio): a WheelGait at scalar inputs, GaitArrays at arrays."""
    params = resolve_params(params)
    multiplier = return_map_multiplier(qbar, params)
    if np.ndim(qbar):
        return GaitArrays(thd_minus, thd_plus, period, qbar, multiplier, integrator)
    theta_plus = impact(params)[0]
    return WheelGait(walker=_library.DEFAULT_WALKER, name=MAIN_GAIT, params=params,
                     inputs={"u0": u0, "t_set": t_set}, model=model, state=(theta_plus, float(thd_plus)),
                     period=float(period), eigenvalues=(complex(multiplier), 0j), qbar=float(qbar),
                     thd_minus=float(thd_minus), integrator=integrator)


def _initial_guess(u0, t_set, params, model) -> float:
    """θ̇⁺ to start Newton from: the model's closed-form gait where it exists (the nonlinear closed
    form for the nonlinear model: within about 1e-8 of its gait, where the linear one can lie outside
    a narrow basin next to the barrier), else the linear one, else a scan.

    The guess only starts the iteration; the answer is the hybrid map's own fixed point.
    """
    from rimless import analytic
    own = closed_form_start(model)   # the variant's own closed form first (walker.toml [variant.*])
    closed_forms = ((getattr(analytic, own),) if own else ()) + (analytic.steady_velocity,)
    for velocity in closed_forms:
        try:
            return impact(params)[2] * velocity(u0, t_set, params)
        except GaitError:
            continue
    return _scan_guess(u0, t_set, params, model)


@casadi_errors
def _scan_guess(u0, t_set, params, model, samples: int = 33, max_steps: int = 300,
                at_guess: GaitError | None = None) -> float:
    """Find a fixed point of P(θ̇⁺) = cos α θ̇⁻(θ̇⁺) without the analytic solution.

    Where no sampled velocity completes a step, the verdict is `at_guess` (how the step from the
    linear gait's velocity failed) when given, else the failure most samples meet.

    Sample P on a geometric grid of post-impact velocities. A sign change of P(v) - v brackets a
    fixed point. Otherwise walk: from the defined sample nearest to where P pushes the gait,
    iterate v ← P(v), as the walker itself would, until it settles (a fixed point: returned as
    the Newton guess) or a step fails (that failure, raised as GaitError, is the verdict).
    """
    candidates = list(params.omega * np.geomspace(*SCAN_RANGE, samples))
    outcomes = [_step_outcome(v, u0, t_set, params, model) for v in candidates]
    window = _narrow_window(candidates, outcomes, u0, t_set, params, model)
    if window is not None:
        candidates, outcomes = window
    values: list[tuple[float, float]] = []
    failures = [o for o in outcomes if isinstance(o, str)]
    prev = None
    for v, h in zip(candidates, outcomes):
        if isinstance(h, str):
            prev = None
            continue
        if prev is not None and np.sign(h) != np.sign(prev[1]):
            v0, h0 = prev
            return float(v0 - h0 * (v - v0) / (h - h0))
        prev = (v, h)
        values.append((v, h))
    if not values:
        reason = at_guess.reason if at_guess is not None else max(set(failures), key=failures.count)
        raise fail(reason, "no fixed point: no post-impact velocity gives a complete step",
                    u0, t_set, params, model)
    v = values[-1][0] if values[-1][1] > 0 else values[0][0]
    for _ in range(max_steps):
        try:
            nxt = step(v, u0, t_set, params, model).thd_plus
        except GaitError as exc:
            raise fail(exc.reason, f"no fixed point: walking from the defined velocities, the gait "
                        f"reaches a failed step at thd_plus={v:.4g} rad/s ({exc})", u0, t_set, params, model) from None
        if abs(nxt - v) < SCAN_SETTLED * max(1.0, v):
            return float(nxt)
        v = nxt
    raise fail("NO_FIXED_POINT", f"no fixed point: the step map did not settle in {max_steps} steps",
                u0, t_set, params, model)


# A step from θ̇⁺ fails slow (the walker falls back) or fast (it reaches the impact before T_set,
# or leaves the ground): for θ̈ = f(θ) + u/(Ml²) with ∂f/∂θ ≥ 0 over the stance (|θ| < π/2) the
# flow is monotone in θ̇⁺, so every slow failure lies below every complete step and every fast one
# above. Between a slow and a fast sample with nothing between them, the complete steps (if any)
# form one window narrower than the grid: _narrow_window bisects for it.
SLOW_STEP_FAILURES = ("STEP_NO_REVERSAL_TORQUE_PHASE", "STEP_BARRIER_AFTER_TORQUE", "FORWARD_VELOCITY")
FAST_STEP_FAILURES = ("STEP_SETTLING_TIME", "FLIGHT")
# Bisections for that window (down to 2⁻⁵⁰ of the gap, near rounding), for its edges, and the
# samples of the step map taken across it once found.
WINDOW_BISECTIONS = 50
EDGE_BISECTIONS = 30
WINDOW_SAMPLES = 17


def _step_outcome(v: float, u0, t_set, params, model) -> float | str:
    """P(v) - v for a step from θ̇⁺ = v, or the reason the step fails."""
    try:
        return step(v, u0, t_set, params, model).thd_plus - v
    except GaitError as exc:
        return exc.reason


def _narrow_window(candidates: list[float], outcomes: list, u0, t_set, params, model
                   ) -> tuple[list[float], list] | None:
    """Where the scan found no complete step but a slow failure next to a fast one: the window of
    complete steps between them, by bisection (None where there is no such pair, or no window), as
    samples (velocities, P(v) - v) across it, its failed edges included."""
    if any(not isinstance(o, str) for o in outcomes):
        return None
    pairs = [k for k in range(len(outcomes) - 1)
             if outcomes[k] in SLOW_STEP_FAILURES and outcomes[k + 1] in FAST_STEP_FAILURES]
    if not pairs:
        return None
    slow, fast = candidates[pairs[0]], candidates[pairs[0] + 1]

    def outcome(v: float) -> float | str:
        return _step_outcome(v, u0, t_set, params, model)

    inside = None
    for _ in range(WINDOW_BISECTIONS):
        mid = 0.5 * (slow + fast)
        o = outcome(mid)
        if not isinstance(o, str):
            inside = mid
            break
        if o in SLOW_STEP_FAILURES:
            slow = mid
        elif o in FAST_STEP_FAILURES:
            fast = mid
        else:
            return None
    if inside is None:
        return None
    # The window's edges, each by bisection between a failure and a complete step (to a part in
    # 2³⁰ of the gap: the samples only bracket P(v) = v, which Newton then solves).
    edges = []
    for failed in (slow, fast):
        good = inside
        for _ in range(EDGE_BISECTIONS):
            mid = 0.5 * (failed + good)
            if isinstance(outcome(mid), str):
                failed = mid
            else:
                good = mid
        edges.append(good)
    grid = list(np.linspace(edges[0], edges[1], WINDOW_SAMPLES))
    return grid, [outcome(v) for v in grid]


# The post-impact velocities _scan_guess samples, in units of ω: from a crawl (10⁻³ ω) to ten
# times the velocity at which a step lasts about one time constant, beyond every gait of (12).
SCAN_RANGE = (1e-3, 10.0)
# The walk of _scan_guess has settled when a step changes θ̇⁺ by less than this (relative): it only
# starts Newton, which then converges to 1e-14, so a loose test saves steps near a slow gait.
SCAN_SETTLED = 1e-9

INTEGRATORS = ("generated", "cvodes")
# One gait vector's buffer type, built once (building a ctypes array type costs microseconds).
_GAIT_BUFFER = ctypes.c_double * len(GAIT_FIELDS)
# The gait vector's field "multiplier" (codegen/hybrid.py's GAIT_FIELDS) holds Q̄ = dθ̇⁻_{i+1}/dθ̇⁺_i.
_THD_MINUS, _THD_PLUS, _PERIOD, _QBAR = (GAIT_FIELDS.index(n) for n in ("thd_minus", "thd_plus", "period",
                                                                         "multiplier"))


def fixed_point(u0: ArrayLike, t_set: ArrayLike, params: Params | None = None, model: str = "nonlinear",
                guess: float | None = None, integrator: str = "generated") -> WheelGait | GaitArrays:
    """The steady gait: a fixed point of the step map, found by Newton with exact derivatives.

    integrator="generated" (default) solves it in one call of generated C (codegen/hybrid.py):
    Newton on θ̇⁺ alone, the torque phase a Taylor-series flow over T_set, the passive phase
    the stance energy integral, the multiplier by CasADi AD, the period a quadrature; within
    about 1e-11 of the CVODES route (`make verify`), with every failure check at the gait found.
    With integrator="cvodes", or where the generated route does not decide (its status is one of
    UNDECIDED: no gait from the linear start, or a step beyond its resolution), CasADi's Newton
    rootfinder on (θ̇⁺, τ) over CVODES decides (tolerance 1e-14), and the result is
    re-simulated with `step`. The gait's ``integrator`` says which route ran.

    Array inputs (broadcast like NumPy) take the generated route only, in one batch C call:
    the result is then a `GaitArrays`, its fields arrays, NaN where that route finds no checked gait, and
    `status`/`check` give the reason at each point. Where that reason is one of UNDECIDED the
    scalar call may still find a gait by CVODES; everywhere else the two agree (a gait to the
    bit, or the same reason).

    Parameters
    ----------
    u0 : float or array_like
        Torque held after each impact [N·m].
    t_set : float or array_like
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    guess : float, optional
        θ̇⁺ to start Newton from [rad/s] (default: the analytic linear gait, else a scan); scalar
        inputs only.
    integrator : {"generated", "cvodes"}
        The route (see above); "cvodes" takes scalar inputs only.

    Returns
    -------
    WheelGait or GaitArrays
        For scalar inputs a `rimless.Gait` (`WheelGait`): θ̇⁻ and θ̇⁺ [rad/s], the period [s],
        Q̄ [1], the return map's multiplier λ = R̄ Q̄ [1], every eigenvalue (λ, 0) and the route
        taken; for array inputs the same numbers as arrays (`GaitArrays`).

    Raises
    ------
    GaitError
        For scalar inputs, where the walker has no gait; `.reason` names the condition.

    See Also
    --------
    qbar : Q̄ alone.
    multiplier : The return map's multiplier λ = R̄ Q̄ alone.
    check : Why a point has no gait.
    rimless.analytic.steady_velocity : The linearised gait in closed form.

    Examples
    --------
    >>> from rimless import hybrid
    >>> gait = hybrid.fixed_point(1.0, 0.1)
    >>> round(gait.thd_plus, 6), round(gait.period, 6), round(gait.qbar, 6), gait.integrator
    (1.322659, 0.618997, 0.761423, 'generated')
    >>> round(gait.multiplier, 6)   # λ = cos α Q̄, the return map's multiplier
    0.538407
    >>> cvodes = hybrid.fixed_point(1.0, 0.1, integrator='cvodes')
    >>> abs(cvodes.multiplier - gait.multiplier) < 1e-9, cvodes.integrator
    (True, 'cvodes')
    """
    found = _solve(u0, t_set, params, model, guess, integrator)
    if isinstance(found, (WheelGait, GaitArrays)):
        return found
    return _gait(u0, t_set, model, found[_THD_MINUS], found[_THD_PLUS], found[_PERIOD], found[_QBAR], params,
                 "generated")


def _solve(u0: Any, t_set: Any, params: Params | None, model: str, guess: float | None,
           integrator: str) -> Any:
    """fixed_point's work: a WheelGait or GaitArrays, or the generated route's gait buffer where it
    decided (so that qbar reads one number without building a gait)."""
    check_model(model)
    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS}, got {integrator!r}")
    params = resolve_params(params)
    # Arrays take the generated route (one batch call); with a guess or integrator="cvodes" the
    # inputs must be scalars, and `real` refuses anything else by the one rule.
    if (integrator == "generated" and guess is None and not (type(u0) is float and type(t_set) is float)
            and (_is_array(u0) or _is_array(t_set))):
        gait, _ = _gait_batch(u0, t_set, params, model)
        return _gait(u0, t_set, model, gait["thd_minus"], gait["thd_plus"], gait["period"], gait["multiplier"], params,
                     "generated")
    u0, t_set = validate_inputs(u0, t_set)
    if params.omega * t_set > MAX_TORQUE_ANGLE:
        raise GaitError("SETTLING_TIME", f"no resolvable gait holds the torque for omega T_set = {params.omega * t_set:.4g} "
                        f"time constants (at most {MAX_TORQUE_ANGLE:g}): the step would have to start within "
                        f"e^-{MAX_TORQUE_ANGLE:g} of the unstable equilibrium's manifold (u0={u0:g}, t_set={t_set:g})")
    if integrator == "generated":
        status, gait = _generated_call(u0, t_set, params, model, None if guess is None else real("guess", guess))
        if status == 0:
            return gait
        if status not in _UNDECIDED_CODES:
            # A check failed at the gait the route converged to: the same condition, at the same
            # gait, as the CVODES route would find.
            raise _refused(status, "generated", gait, u0, t_set, params, model)
    try:
        v0 = _initial_guess(u0, t_set, params, model) if guess is None else real("guess", guess)
        return _fixed_point_cvodes(u0, t_set, params, model, v0, retry=guess is None)
    except GaitError as exc:
        # The routes step the walker from trial velocities; where every trial fails, or the gait
        # found fails a check, the step's reason is this gait's (the names of rimless.analytic).
        failure = gait_failure(exc)
        if integrator != "cvodes" or guess is not None:
            raise failure from None
    return _cvodes_verdict(u0, t_set, params, model, failure)


def _cvodes_verdict(u0: float, t_set: float, params: Params, model: str, failure: GaitError) -> WheelGait:
    """Where the CVODES route's own search found no gait: one verdict per point, whichever route.

    The generated route is asked. Where it has a gait, CVODES's Newton starts again from its θ̇⁺
    (the gait returned is still CVODES's own fixed point, or the failure stands). Where it refuses
    a fixed point by the one acceptance check, that reason is the verdict: where no gait exists
    several conditions usually fail, and the check names the first in its documented order
    (rimless_hybrid_accept_gait), where the search from trial velocities names the one its trials
    met most (measured over 200 random points of the paper's walker: 14 named SETTLING_TIME by
    the check were FLIGHT by the search, 3 NO_REVERSAL_TORQUE_PHASE were BARRIER_AFTER_TORQUE).
    Where it declines too (UNDECIDED), the search's failure stands."""
    status, gait = _generated_call(u0, t_set, params, model, None)
    if status == 0:
        try:
            return _fixed_point_cvodes(u0, t_set, params, model, float(gait[_THD_PLUS]), retry=False)
        except GaitError:
            raise failure from None
    if status in _UNDECIDED_CODES:
        raise failure from None
    refused = _refused(status, "generated", gait, u0, t_set, params, model)
    raise GaitError(refused.reason, f"no gait by CVODES ({failure}); the one check at the generated route's fixed "
                    f"point: {refused}") from None


def _is_array(value: Any) -> bool:
    return isinstance(value, (list, tuple)) or (isinstance(value, np.ndarray) and value.ndim > 0)


def generated_gait(u0: float, t_set: float, params: Params | None, model: str,
                   guess: float | None = None) -> tuple[int, dict[str, float]]:
    """One call of the generated route (rimless_hybrid_gait, C): its acceptance status and the
    gait vector by field name (GAIT_FIELDS, rimless_hybrid.h). Thread-safe: the buffers are this
    call's own, and the C call runs without the GIL.

    Parameters
    ----------
    u0 : float
        Torque [N·m].
    t_set : float
        Settling time [s].
    params : Params
        The walker.
    model : {"nonlinear", "linear"}
        The stance model.
    guess : float, optional
        Newton's start, the post-impact velocity [rad/s] (default: the closed-form linear gait).

    Returns
    -------
    (int, dict)
        The status code (0: every check passed) and the gait's fields (units in rimless_hybrid.h).
        NaN or infinite inputs are the C library's to refuse: its status is then NONFINITE_INPUT.

    Raises
    ------
    TypeError
        For a non-real u0, t_set or guess (rimless._inputs' rule), params not a Params (None
        is the paper's walker), or a model that is not a string.
    ValueError
        For an unknown model.

    See Also
    --------
    fixed_point : The checked gait, with the CVODES route where this one does not decide.
    GAIT_FIELDS : The fields of the gait vector.

    Examples
    --------
    >>> from rimless import hybrid
    >>> status, gait = hybrid.generated_gait(1.0, 0.1, None, 'nonlinear')
    >>> status, round(gait['multiplier'], 8)
    (0, 0.76142281)
    """
    check_model(model)
    params = resolve_params(params)
    u0, t_set = real("u0", u0), real("t_set", t_set)
    guess = None if guess is None else real("guess", guess)
    status, gait = _generated_call(u0, t_set, params, model, guess)
    return status, dict(zip(GAIT_FIELDS, gait))


def _generated_call(u0: float, t_set: float, params: Params, model: str, guess: float | None) -> tuple[int, Any]:
    """The C call itself, into a buffer of this call's own (ctypes releases the GIL during it)."""
    scalar, from_guess, _ = _generated_api()
    gait = _GAIT_BUFFER()
    if guess is None:
        return scalar(cparams(params), _MODEL_INDEX[model], u0, t_set, gait), gait
    return from_guess(cparams(params), _MODEL_INDEX[model], u0, t_set, guess, gait), gait


def status(u0: ArrayLike, t_set: ArrayLike, params: Params | None = None, model: str = "nonlinear") -> Any:
    """The generated route's status code at every (u0, t_set): 0 where it finds a checked gait.

    Parameters
    ----------
    u0 : float or array_like
        Torque held after each impact [N·m].
    t_set : float or array_like
        Settling time [s], broadcast against u0.
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics.

    Returns
    -------
    int or numpy.ndarray of int
        Status codes [1] of rimless.h (rimless.analytic.status_message words them); codes named
        in UNDECIDED are where a scalar `fixed_point` asks CVODES instead.

    See Also
    --------
    check : The same as names.
    rimless.analytic.status_message : A code in words.

    Examples
    --------
    >>> from rimless import hybrid
    >>> hybrid.status([-2.0, 1.0], 0.15)
    array([13,  0], dtype=int32)
    """
    _, codes = _gait_batch(u0, t_set, resolve_params(params), model)
    return int(codes) if codes.ndim == 0 else codes


def check(u0: ArrayLike, t_set: ArrayLike, params: Params | None = None, model: str = "nonlinear") -> Any:
    """The reason the generated route finds no gait at each (u0, t_set): "OK" where it finds one.

    Parameters
    ----------
    u0 : float or array_like
        Torque held after each impact [N·m].
    t_set : float or array_like
        Settling time [s], broadcast against u0.
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics.

    Returns
    -------
    str or numpy.ndarray of str
        The condition's name (the GaitError reason a scalar call raises, unless it is in UNDECIDED).

    See Also
    --------
    status : The same as codes.
    fixed_point : The gait where there is one.

    Examples
    --------
    >>> from rimless import hybrid
    >>> hybrid.check([-2.0, 1.0], 0.15)
    array(['BARRIER_AFTER_TORQUE', 'OK'], dtype=object)
    >>> hybrid.check(1.0, 0.1)
    'OK'
    """
    names = np.vectorize(lambda c: _STATUS_NAMES.get(int(c), "UNKNOWN"), otypes=[object])(
        np.asarray(status(u0, t_set, params, model)))
    return names.item() if names.ndim == 0 else names


@casadi_errors
def _fixed_point_cvodes(u0: float, t_set: float, params: Params, model: str, v0: float,
                        retry: bool) -> WheelGait:
    m = machinery(model)

    def newton(v_start: float) -> float:
        # τ is guessed from this model's own flow (by angle), never from the linear closed form:
        # the nonlinear period can differ from T* by tens of percent near the barrier.
        tau_start = checked_impact_guess(v_start, u0, t_set, params, model)
        p = param_vector(params)
        om = float(m.omega(p))      # Newton works on (θ̇⁺/ω, ωτ): see _machinery
        try:
            v = float(np.array(m.fixed_point_scaled([v_start / om, tau_start * om], [u0, t_set, *p])).ravel()[0]) * om
        except RuntimeError:
            # Where the passive phase creeps over the barrier's top, Newton along t stalls at the
            # flow's amplified error (machinery's step_along): the polish below starts from v_start.
            v = v_start
        return _newton_along(v, u0, t_set, params, model)

    try:
        sol = newton(v0)
    except (RuntimeError, GaitError) as first:
        if not retry:
            raise fail("NO_FIXED_POINT", f"Newton on the step map failed from the given guess: "
                        f"{str(first).splitlines()[0]}", u0, t_set, params, model) from None
        # The linear guess can lie outside this model's basin: search the model's own step map.
        try:
            sol = newton(_scan_guess(u0, t_set, params, model,
                                     at_guess=first if isinstance(first, GaitError) else None))
        except RuntimeError as exc:
            raise fail("NO_FIXED_POINT", f"Newton on the step map failed: {str(exc).splitlines()[0]}",
                        u0, t_set, params, model) from None
    gait = _cvodes_gait(sol, u0, t_set, params, model)
    status = _accept_api()(_MODEL_INDEX[model], (ctypes.c_double * len(gait))(*gait))
    if status:
        raise _refused(status, "cvodes", gait, u0, t_set, params, model)
    return cast(WheelGait, _gait(u0, t_set, model, gait[_THD_MINUS], gait[_THD_PLUS], gait[_PERIOD], gait[_QBAR],
                                 params, "cvodes"))


# Newton on θ̇⁺ alone along step_along: at most this many steps (from the (θ̇⁺, τ) root it takes
# 1-2, from a start at the barrier's edge 5-8), each step halved at most ALONG_BACKTRACKS times
# where it leaves the complete steps; it has converged when a step moves θ̇⁺ by at most
# ALONG_STEP_TOLERANCE, relative: Newton converges quadratically, so the point after such a step is
# off by about its square, far below the flow's noise (1e-14), where a tighter test could wait on it.
ALONG_MAX_ITER = 30
ALONG_BACKTRACKS = 30
ALONG_STEP_TOLERANCE = 1e-12


def _newton_along(v: float, u0: float, t_set: float, params: Params, model: str) -> float:
    """The fixed point θ̇⁺ of the step map by Newton on θ̇⁺ alone, each step along θ (machinery's
    step_along: no impact time, no error growth however long the passive phase creeps over the
    barrier), from v. Every iterate is first checked as a step (`_check_torque_end`), so that the
    passive phase along θ is defined there; an iterate that fails is halved back towards the last.
    The first failure at the start is the verdict (GaitError); a Newton that does not settle is
    NO_FIXED_POINT."""
    m = machinery(model)
    p = param_vector(params)
    ratio = impact(params)[2]

    def residual(x: float) -> tuple[float, float]:
        _check_torque_end(torque_end(x, u0, t_set, params, model), u0, t_set, params, model)
        thd_minus, _, slope = (float(y) for y in m.step_along(x, u0, t_set, p))
        return ratio * thd_minus - x, ratio * slope - 1.0

    g, dg = residual(v)
    for _ in range(ALONG_MAX_ITER):
        delta = -g / dg
        if not math.isfinite(delta):
            break
        for _ in range(ALONG_BACKTRACKS):
            try:
                g_new, dg_new = residual(v + delta)
                break
            except GaitError:
                delta /= 2
        else:
            break
        v, g, dg = v + delta, g_new, dg_new
        if abs(delta) <= ALONG_STEP_TOLERANCE * abs(v) or g == 0:
            return v
    raise fail("NO_FIXED_POINT", f"Newton on the step map (passive phase along theta) did not settle from "
                f"thd_plus={v:.6g} rad/s (residual {g:.3g} rad/s)", u0, t_set, params, model)


def _refused(status: int, route: str, gait: Any, u0: float, t_set: float, params: Params, model: str) -> GaitError:
    """The GaitError of a gait vector the acceptance check refused (route: an INTEGRATORS name),
    with the margins it read."""
    fields = dict(zip(GAIT_FIELDS, gait))
    if math.isnan(fields["thd_plus"]):
        # The C route's certificate decided without a fixed point (certified_failure in
        # codegen/templates/fast_route.c.j2): there are no gait values to show.
        return fail(_STATUS_NAMES.get(status, "UNKNOWN"),
                    f"{_STATUS_MESSAGES.get(status, 'unknown status')} ({route} route: every fixed point of the "
                    f"step map fails this check, shown by probing steps without Newton)", u0, t_set, params, model)
    return fail(_STATUS_NAMES.get(status, "UNKNOWN"),
                f"{_STATUS_MESSAGES.get(status, 'unknown status')} ({route} route, at the gait "
                f"thd_plus={fields['thd_plus']:.6g} rad/s: residual {fields['residual']:.3g} rad/s, least contact "
                f"reaction {fields['min_normal_reaction']:.3g} N, energy margin {fields['energy_margin']:.3g} "
                f"rad^2/s^2, settling margin {fields['settling_margin']:.3g} rad)", u0, t_set, params, model)


@functools.cache
def _accept_api() -> Any:
    """<prefix>_hybrid_accept_gait (ctypes): the one acceptance check of a gait, both routes'."""
    fn = getattr(_library.load(), f"{C_PREFIX}_hybrid_{HYBRID_ENTRY_POINTS[3]}")
    fn.argtypes = [ctypes.c_int, _DOUBLE_P]
    fn.restype = ctypes.c_int
    return fn


@casadi_errors
def _cvodes_gait(v: float, u0: float, t_set: float, params: Params, model: str) -> list[float]:
    """The gait vector (GAIT_FIELDS) of the CVODES route's fixed point θ̇⁺ = v, for
    rimless_hybrid_accept_gait: re-integrated by CVODES, the torque phase at its samples, the
    passive phase along θ (machinery's step_along: θ̇⁻, the period and Q̄ with its sensitivities).
    What cannot be computed (the passive phase of a walker that does not pass the barrier) is NaN:
    the check fails earlier."""
    m = machinery(model)
    p = param_vector(params)
    th_plus, th_minus, ratio = impact(params)
    omega = float(m.omega(p))
    states = np.hstack([np.array([[th_plus], [v]]), torque_end(v, u0, t_set, params, model)])
    x_T = states[:, -1]
    record = dict.fromkeys(GAIT_FIELDS, math.nan)
    record.update(thd_plus=v, theta_torque_end=x_T[0], thd_torque_end=x_T[1],
                  min_thd_torque_phase=float(states[1].min()), settling_margin=th_minus - float(states[0].max()),
                  energy_margin=float(m.margin(x_T[0], x_T[1], *p)), torque_angle=omega * t_set)
    if record["min_thd_torque_phase"] > 0 and record["energy_margin"] > 0 and record["settling_margin"] > 0:
        thd_minus, period, multiplier = (float(x) for x in m.step_along(v, u0, t_set, p))
        record.update(thd_minus=thd_minus, period=period, tau=period - t_set, multiplier=multiplier,
                      residual=ratio * thd_minus - v, step_angle=omega * period)
        passive = passive_states(x_T, params, model)
        record["min_normal_reaction"] = min_contact_reaction(states, passive, u0, params)
    return [record[name] for name in GAIT_FIELDS]


@_typing.gaits
def qbar(u0: ArrayLike, t_set: ArrayLike, params: Params | None = None, model: str = "nonlinear",
         integrator: str = "generated") -> Any:
    """The simulated walker's exact Q̄ = dθ̇⁻_{i+1}/dθ̇⁺_i at its gait: the paper's stance-phase
    transition of the velocity error, Eq. (47) for the linearised walker.

    Q̄ is not the return map's multiplier: a step is the stance phase and then the impact, so the
    error of the post-impact velocity changes by λ = R̄ Q̄ a step (R̄ = cos α), and ``|λ| < 1`` decides
    stability (`multiplier`). CasADi sensitivities (no finite differences); see `fixed_point` for
    the two routes and for how array inputs are treated.

    Parameters
    ----------
    u0 : float or array_like
        Torque held after each impact [N·m].
    t_set : float or array_like
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    integrator : {"generated", "cvodes"}
        "generated": the generated C route, with CVODES where it does not decide; "cvodes": CVODES only.

    Returns
    -------
    float or numpy.ndarray
        Q̄ [1] (dimensionless). For array inputs, NaN where the generated route finds no gait
        (`status` says why).

    Raises
    ------
    GaitError
        For scalar inputs, where the walker has no gait; `.reason` names the condition.

    See Also
    --------
    fixed_point : The whole gait.
    rimless.analytic.qbar : Eq. (47), the linearised walker's closed form.
    rimless.analytic.qbar_nonlinear : The nonlinear walker's closed form.
    multiplier : The return map's multiplier λ = R̄ Q̄.
    rimless.atlas.multiplier_map : The map of Q̄ over a grid.

    Examples
    --------
    >>> from rimless import hybrid
    >>> round(hybrid.qbar(1.0, 0.1, model='nonlinear'), 8)
    0.76142281
    >>> round(hybrid.qbar(1.0, 0.1, model='linear'), 8)   # Eq. (47)
    0.76076095
    >>> hybrid.qbar([1.0, -2.0], 0.15).round(6)
    array([0.787202,      nan])
    """
    found = _solve(u0, t_set, params, model, None, integrator)
    return found.qbar if isinstance(found, (WheelGait, GaitArrays)) else found[_QBAR]


@_typing.gaits
def multiplier(u0: ArrayLike, t_set: ArrayLike, params: Params | None = None, model: str = "nonlinear",
               integrator: str = "generated") -> Any:
    """The return map's multiplier λ = dθ̇⁺_{i+1}/dθ̇⁺_i = R̄ Q̄ at the gait: its eigenvalue, which
    decides stability (``|λ| < 1``: an error of the post-impact velocity shrinks by ``|λ|`` a step).

    R̄ = cos α is the impact's ratio dθ̇⁺/dθ̇⁻ (the derivation's ``impact_velocity_ratio``), and
    `walkers/rimless_wheel/derivation/step_map.py` proves λ = R̄ Q̄ from the step map; the passive wheel has λ = cos²α.

    Parameters
    ----------
    u0 : float or array_like
        Torque held after each impact [N·m].
    t_set : float or array_like
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    integrator : {"generated", "cvodes"}
        "generated": the generated C route, with CVODES where it does not decide; "cvodes": CVODES only.

    Returns
    -------
    float or numpy.ndarray
        λ [1] (dimensionless). For array inputs, NaN where the generated route finds no gait.

    Raises
    ------
    GaitError
        For scalar inputs, where the walker has no gait; `.reason` names the condition.

    See Also
    --------
    qbar : The stance phase's transition Q̄.
    rimless.analytic.multiplier : The linearised walker's λ in closed form.

    Examples
    --------
    >>> import math
    >>> import rimless
    >>> from rimless import hybrid
    >>> round(hybrid.multiplier(1.0, 0.1), 8)
    0.53840724
    >>> round(hybrid.multiplier(0.0, 0.1) - math.cos(rimless.Params().alpha) ** 2, 10)   # passive: cos²α
    0.0
    """
    return return_map_multiplier(cast(Any, qbar)(u0, t_set, params, model, integrator), resolve_params(params))


@_typing.gaits
def floquet_qbar(u0: ArrayLike, t_set: ArrayLike, params: Params | None = None, model: str = "nonlinear",
                 integrator: str = "generated") -> Any:
    """Deprecated alias of `qbar` (its old name called Q̄ a Floquet multiplier, which it is not:
    the return map's multiplier is λ = R̄ Q̄, `multiplier`).

    Parameters
    ----------
    u0 : float or array_like
        Torque held after each impact [N·m].
    t_set : float or array_like
        Settling time: how long the torque is held [s].
    params : Params, optional
        The walker (default: the paper's).
    model : {"nonlinear", "linear"}
        The stance dynamics: (13), or its linearisation (14).
    integrator : {"generated", "cvodes"}
        As for `qbar`.

    Returns
    -------
    float or numpy.ndarray
        Q̄ [1], exactly as `qbar` returns it.

    See Also
    --------
    qbar : The same value under its right name.
    multiplier : The return map's multiplier λ = R̄ Q̄, which decides stability.

    Examples
    --------
    >>> import warnings
    >>> from rimless import hybrid
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", DeprecationWarning)
    ...     hybrid.floquet_qbar(1.0, 0.1) == hybrid.qbar(1.0, 0.1)
    True
    """
    warnings.warn("rimless.hybrid.floquet_qbar is deprecated: it returns Q̄, which is not the Floquet "
                  "multiplier; use hybrid.qbar (the same value) or hybrid.multiplier (λ = cos α Q̄)",
                  DeprecationWarning, stacklevel=2)
    return cast(Any, qbar)(u0, t_set, params, model, integrator)
