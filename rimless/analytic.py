"""The analytic solution, evaluated by the generated C library (generated/c/, via ctypes).

Every function broadcasts like NumPy over u0 and t_set:
  * all-scalar arguments return a float, or raise GaitError naming the violated condition;
  * array arguments make one C call and return arrays with NaN where the input is invalid;
    `check` gives the reason for every point.
"""
from __future__ import annotations

import ctypes

import numpy as np

from rimless import _library
from rimless.errors import GaitError
from rimless.params import default_params

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)
_INT_P = ctypes.POINTER(ctypes.c_int)


class _CParams(ctypes.Structure):
    _fields_ = [(name, ctypes.c_double) for name in _library.manifest()["parameters"]]


_STATUS_NAMES = {0: "OK", **{s["code"]: s["name"] for s in _library.manifest()["statuses"]}}
_STATUS_MESSAGES = {0: "ok", **{s["code"]: s["message"] for s in _library.manifest()["statuses"]}}
_SPECS = {f["name"]: f for f in _library.manifest()["functions"]}


class _Bound:
    """One generated function: its scalar and batch C entry points."""

    def __init__(self, spec: dict):
        lib = _library.load()
        self.spec = spec
        self.n_inputs = len(spec["inputs"])
        self.n_value = spec["n_value"]
        self.scalar = getattr(lib, f"rimless_{spec['name']}")
        self.scalar.argtypes = [ctypes.POINTER(_CParams)] + [ctypes.c_double] * self.n_inputs + [_DOUBLE_P]
        self.scalar.restype = ctypes.c_int
        if self.n_inputs:
            self.batch = getattr(lib, f"rimless_{spec['name']}_batch")
            self.batch.argtypes = ([ctypes.POINTER(_CParams)] + [_DOUBLE_P] * self.n_inputs
                                   + [ctypes.c_size_t, _DOUBLE_P, _INT_P])
            self.batch.restype = ctypes.c_int
        self.out = (ctypes.c_double * self.n_value)()


_BOUND: dict[str, _Bound] = {}


def _bound(name: str) -> _Bound:
    b = _BOUND.get(name)
    if b is None:
        b = _BOUND[name] = _Bound(_SPECS[name])
    return b


def _cparams(params) -> ctypes.POINTER(_CParams):
    # Params is frozen, so its C struct is built once and cached on the instance.
    cached = params.__dict__.get("_cparams")
    if cached is None:
        struct = _CParams(*(getattr(params, n) for n in _library.manifest()["parameters"]))
        cached = (struct, ctypes.pointer(struct))
        object.__setattr__(params, "_cparams", cached)
    return cached[1]


def _error(status: int, name: str, args: tuple, params) -> GaitError:
    reason = _STATUS_NAMES.get(status, "UNKNOWN")
    values = ", ".join(f"{k}={v:.6g}" for k, v in zip(_SPECS[name]["inputs"], args))
    where = f" at {values}" if values else ""
    return GaitError(reason, f"{_STATUS_MESSAGES.get(status, 'unknown status')}{where} "
                             f"[{reason}] ({_describe(params)})")


def _describe(params) -> str:
    return f"M={params.M:g}, l={params.l:g}, g={params.g:g}, alpha={params.alpha:.6g}, phi={params.phi:.6g}"


def _is_scalar(a) -> bool:
    return type(a) is float or type(a) is int or np.ndim(a) == 0


def _batch(b: _Bound, args: tuple, cparams, codes: bool = True) -> tuple[np.ndarray, np.ndarray | None, tuple]:
    """One batch C call over the broadcast arguments: (values (n, n_value), status codes, shape).

    Without `codes` the C call records no status (NaN marks the invalid points), which saves
    writing, and first touching, 4 bytes per point.
    """
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in args))
    flat = [np.ascontiguousarray(a.ravel()) for a in arrays]
    n = flat[0].size
    out = np.empty((n, b.n_value))
    status = np.empty(n, dtype=np.intc) if codes else None
    b.batch(cparams, *(a.ctypes.data_as(_DOUBLE_P) for a in flat), n,
            out.ctypes.data_as(_DOUBLE_P), status.ctypes.data_as(_INT_P) if codes else None)
    return out, status, arrays[0].shape


def _resolve(name: str, params):
    b = _BOUND.get(name) or _bound(name)
    if params is None:
        params = default_params()
    cparams = params.__dict__.get("_cparams")
    return b, params, (cparams[1] if cparams is not None else _cparams(params))


def _call(name: str, args: tuple, params, vector: bool = False):
    b, params, cparams = _resolve(name, params)
    if all(map(_is_scalar, args)):
        # Scalar fast path: one ctypes call, no NumPy.
        status = b.scalar(cparams, *args, b.out)
        if status:
            raise _error(status, name, tuple(float(a) for a in args), params)
        if b.n_value == 1 and not vector:
            return b.out[0]
        return tuple(b.out[k] for k in range(b.n_value))
    out, _, shape = _batch(b, args, cparams, codes=False)
    if b.n_value == 1 and not vector:
        return out[:, 0].reshape(shape)
    return tuple(out[:, k].reshape(shape) for k in range(b.n_value))


def _check_params(params) -> None:
    """Raise GaitError if the parameters violate a parameter-scope condition (used by Params)."""
    b = _bound("barrier_bounds")
    status = b.scalar(_cparams(params), b.out)
    if status:
        raise GaitError(_STATUS_NAMES.get(status, "UNKNOWN"),
                        f"{_STATUS_MESSAGES.get(status, 'unknown status')} ({_describe(params)})")


def eta(u0, t_set, params=None):
    """η = ∫_0^{T_set} e^{-As} B u0 ds, Eq. (17): returns (η1, η2)."""
    return _call("eta", (u0, t_set), params)


def theta_star_tset(u0, t_set, params=None):
    """θ*(T_set), the steady stance angle when the torque ends, Eq. (36) (corrected) [rad]."""
    return _call("theta_star_tset", (u0, t_set), params)


def steady_velocity(u0, t_set, params=None):
    """θ̇⁻_eq, the steady pre-impact angular velocity of the linearised gait, Eq. (41) [rad/s]."""
    return _call("steady_velocity", (u0, t_set), params)


def F(u0, t_set, params=None):
    """F(u0, T_set) = C2 u0² + C1 u0 + C0, Eq. (42). Its sign is not checked: F < 0 is a value here."""
    return _call("F", (u0, t_set), params)


def F_coefficients(t_set, params=None):
    """(C2, C1, C0) of Eq. (42). They depend on T_set only."""
    return _call("F_coefficients", (t_set,), params)


def F_min(t_set, params=None):
    """min over u0 of F, Eq. (43)."""
    return _call("F_min", (t_set,), params)


def G(t_set, params=None):
    """G(T_set), Eq. (44): F_min has its sign."""
    return _call("G", (t_set,), params)


def dG_dtset(t_set, params=None):
    """∂G/∂T_set, Eq. (45) (corrected)."""
    return _call("dG_dtset", (t_set,), params)


def qbar(u0, t_set, params=None):
    """The analytic transition function Q̄(u0, T_set) of the velocity error, Eq. (47)."""
    return _call("qbar", (u0, t_set), params)


def qbar_gradient(u0, t_set, params=None):
    """(∂Q̄/∂u0, ∂Q̄/∂T_set) of Eq. (47), by CasADi's AD in the generated code."""
    return _call("qbar_gradient", (u0, t_set), params)


def linear_period(u0, t_set, params=None):
    """T*, the steady step period of the linearised model, in closed form [s]."""
    return _call("linear_period", (u0, t_set), params)


def barrier_bounds(params=None):
    """(φ_min, φ_max) of Eq. (12): the slopes over which the passive gait passes the barrier."""
    return _call("barrier_bounds", (), params, vector=True)


def deadbeat_u0(t_set, params=None):
    """u0*(T_set): the torque for which Q̄(u0*, T_set) = 0, a deadbeat gait [N m].

    Raises GaitError (or gives NaN) where that torque violates a validity condition.
    """
    return _call("deadbeat_u0", (t_set,), params)


def deadbeat_u0_candidate(t_set, params=None):
    """The physical root of the deadbeat quadratic, whether or not its gait is valid [N m].

    For starting iterations and mapping; use `deadbeat_u0` for a checked deadbeat torque.
    """
    return _call("deadbeat_u0_candidate", (t_set,), params)


def status(u0, t_set, params=None):
    """The status code of every point (0 = valid); see `check` for names."""
    b, _, cparams = _resolve("validity", params)
    _, codes, shape = _batch(b, (u0, t_set), cparams)
    return codes.reshape(shape)


def check(u0, t_set, params=None):
    """The reason each (u0, t_set) is invalid ("OK" where it is valid): a str, or an array of str."""
    codes = status(u0, t_set, params)
    names = np.vectorize(lambda c: _STATUS_NAMES.get(int(c), "UNKNOWN"), otypes=[object])(codes)
    return names.item() if names.ndim == 0 else names


def status_message(code: int) -> str:
    """The sentence for a status code."""
    return _STATUS_MESSAGES.get(int(code), "unknown status")


def _threads_api():
    lib = _library.load()
    lib.rimless_set_num_threads.argtypes = [ctypes.c_int]
    lib.rimless_set_num_threads.restype = ctypes.c_int
    lib.rimless_get_num_threads.argtypes = []
    lib.rimless_get_num_threads.restype = ctypes.c_int
    return lib


def num_threads() -> int:
    """Threads an array call may use: the online CPUs, RIMLESS_NUM_THREADS, or `set_num_threads`.

    An array call splits its points into one contiguous chunk per thread (at least 16 384 points
    each), so small arrays run on the calling thread. Results do not depend on the thread count.
    """
    return _threads_api().rimless_get_num_threads()


def set_num_threads(n: int | None) -> int:
    """Use up to `n` threads for array calls (None or 0: the default); returns the previous value."""
    if n is not None and (not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 0):
        raise ValueError(f"set_num_threads needs a non-negative integer or None, got {n!r}")
    return _threads_api().rimless_set_num_threads(int(n or 0))


# ---- The whole step map of the linearised walker (derivations/step_map.py) ----------------------
# Once the torque ends the stance is conservative (θ̇² - ω²θ² is constant), so a step from any
# post-impact velocity θ̇⁺ is a closed form of the state at T_set: no passive-phase integration
# and no impact time. The functions below broadcast over thd_plus, u0 and t_set like the others.


def step_map(thd_plus, u0, t_set, params=None):
    """The step map P(θ̇⁺) of the linearised walker: the next step's post-impact velocity.

    Parameters
    ----------
    thd_plus : float or array_like
        Post-impact velocity θ̇⁺_i of this step [rad/s].
    u0 : float or array_like
        Torque of the torque phase [N m].
    t_set : float or array_like
        Settling time T_set [s].
    params : rimless.Params, optional
        Model parameters (default: the paper's).

    Returns
    -------
    float or ndarray
        θ̇⁺_{i+1} = cos α θ̇⁻_{i+1} [rad/s].

    Raises
    ------
    GaitError
        (scalar call) when the step does not complete; ``reason`` is the first violated per-step
        condition: FORWARD_POST_IMPACT (θ̇⁺ ≤ 0), STEP_NO_REVERSAL_TORQUE_PHASE (the walker falls
        back before T_set), STEP_SETTLING_TIME (impact before T_set), STEP_BARRIER_AFTER_TORQUE
        (it cannot pass θ = 0 after T_set). Arrays give NaN there.
    """
    return _call("step_map", (thd_plus, u0, t_set), params)


def pre_impact_velocity(thd_plus, u0, t_set, params=None):
    """θ̇⁻_{i+1}: the velocity just before the impact that ends the step from θ̇⁺ [rad/s].

    Parameters and errors as `step_map`; thd_plus in rad/s, u0 in N m, t_set in s.
    """
    return _call("pre_impact_velocity", (thd_plus, u0, t_set), params)


def step_multiplier(thd_plus, u0, t_set, params=None):
    """dθ̇⁻_{i+1}/dθ̇⁺_i of the step from θ̇⁺ (dimensionless): (θ̇⁺ + η2)/θ̇⁻_{i+1}.

    At the fixed point it is Q̄ of (47) (proved in derivations/step_map.py). Parameters and errors
    as `step_map`.
    """
    return _call("step_multiplier", (thd_plus, u0, t_set), params)


def steady_post_impact_velocity(u0, t_set, params=None):
    """θ̇⁺_eq = cos α θ̇⁻_eq, the fixed point of `step_map` [rad/s] (u0 in N m, t_set in s)."""
    return _call("steady_post_impact_velocity", (u0, t_set), params)


def qbar_second_order(u0, t_set, params=None):
    """R of Δθ̇⁻_{i+1} = Q̄ Δθ̇⁺_i + R (Δθ̇⁺_i)² + …, in closed form: R = (1 - Q̄²)/(2 θ̇⁻_eq).

    Parameters
    ----------
    u0 : float or array_like
        Torque [N m].
    t_set : float or array_like
        Settling time [s].
    params : rimless.Params, optional

    Returns
    -------
    float or ndarray
        R [s/rad] (Δθ̇ in rad/s).

    Raises
    ------
    GaitError
        Where the linearised gait does not exist (the reasons of `check`).
    """
    return _call("qbar_second_order", (u0, t_set), params)


def paper_qbar(u0: float, t_set: float, params=None, d0: float = 0.2, steps: int = 5) -> tuple[float, np.ndarray]:
    """Eq. (51) of the linearised walker, predicted exactly by iterating the closed-form step map.

    The mean of Q̄_i = Δθ̇⁻_{i+1}/Δθ̇⁺_i (50) over the first `steps` steps from
    θ̇⁺_0 = θ̇⁺_eq + d0, like `rimless.hybrid.paper_qbar(model="linear")`, which integrates the
    same walk. Each step is one call of the generated C step map; the loop is in Python because
    d0 and the number of steps are run-time choices (a generated function would unroll a fixed
    number of steps).

    Parameters
    ----------
    u0 : float
        Torque [N m].
    t_set : float
        Settling time [s].
    params : rimless.Params, optional
    d0 : float
        Initial error Δθ̇⁺_0 [rad/s], finite and non-zero.
    steps : int
        Number of steps averaged (the paper: 5).

    Returns
    -------
    (float, ndarray)
        The mean (dimensionless) and the per-step Q̄_i.

    Raises
    ------
    GaitError
        Where the gait does not exist, or a step of the walk fails (its per-step reason).
    """
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a positive integer, got {steps}")
    if d0 == 0 or not np.isfinite(d0):
        raise GaitError("NONFINITE_INPUT", f"initial error d0 must be finite and non-zero, got {d0}")
    u0, t_set = float(u0), float(t_set)
    v_eq = steady_post_impact_velocity(u0, t_set, params)
    thd_minus_eq = steady_velocity(u0, t_set, params)
    v = v_eq + float(d0)
    q_i = np.empty(int(steps))
    for i in range(int(steps)):
        q_i[i] = (pre_impact_velocity(v, u0, t_set, params) - thd_minus_eq) / (v - v_eq)
        v = step_map(v, u0, t_set, params)
    return float(np.mean(q_i)), q_i


def paper_qbar_second_order(u0, t_set, params=None, d0=0.2, steps=5):
    """The second-order estimate of Eq. (51): Q̄ + R d0 (1 - λ^N)/(N(1 - λ)), λ = cos α Q̄.

    The mean of Q̄_i ≈ Q̄ + R Δθ̇⁺_i over N = `steps` steps with Δθ̇⁺_i ≈ λ^i d0; its error against
    `paper_qbar` is O(d0²).

    Parameters
    ----------
    u0, t_set : float or array_like
        Torque [N m] and settling time [s].
    params : rimless.Params, optional
    d0 : float or array_like
        Initial error [rad/s].
    steps : int or array_like
        Number of steps averaged.

    Returns
    -------
    float or ndarray
        The estimate (dimensionless).
    """
    return _call("paper_qbar_second_order", (u0, t_set, d0, steps), params)


class Basin(tuple):
    """The basin of attraction (low, high) in θ̇⁺ [rad/s]; unpacks as ``low, high = basin``.

    ``low_reason`` and ``high_reason`` name the condition that bounds each end (the status names
    of `check`; ``BELOW_UNSTABLE_GAIT`` where the lower end is the unstable fixed point and
    ``FLIGHT`` where the stance leg would leave the ground, nonlinear model). ``low_step`` and
    ``high_step`` say at which step a walk from just outside fails that way: 1 where the end bounds
    the step itself, 2 or more where the end is a preimage of the other end (the step completes but
    lands outside the basin, as when Q̄ < 0 makes the map decreasing).
    """

    def __new__(cls, low: float, high: float, low_reason: str, high_reason: str,
                low_step: int = 1, high_step: int = 1):
        self = super().__new__(cls, (float(low), float(high)))
        self.low_reason, self.high_reason = low_reason, high_reason
        self.low_step, self.high_step = int(low_step), int(high_step)
        return self

    @property
    def low(self) -> float:
        return self[0]

    @property
    def high(self) -> float:
        return self[1]

    def __repr__(self) -> str:
        return (f"Basin(low={self[0]!r} [{self.low_reason}, step {self.low_step}], "
                f"high={self[1]!r} [{self.high_reason}, step {self.high_step}])")


# Pull-backs allowed before the basin is invariant. The map is a contraction on the valid interval
# in every case met (|P'| < cos α there unless an unstable gait bounds it), which has no 2-cycle,
# so the nested intervals stop shrinking after a few pull-backs; more means something is wrong.
BASIN_MAX_PULLBACKS = 20
BASIN_XTOL = 1e-13   # brentq tolerance on θ̇⁺ [rad/s]
BASIN_INSIDE = 1e-6   # relative distance inside an end at which the map is evaluated (> BASIN_XTOL). At a
#                       reversal end the simulator's barrier margin ½θ̇² + V(θ) - V(0) is lost in the
#                       rounding of V (~ω²) until θ̇(T_set) ~ 1e-7, i.e. 1e-7 inside the end.


def invariant_basin(first: Basin, step, v_star: float) -> Basin:
    """The largest interval around the gait v* that the step map `step` keeps inside itself.

    `first` is the interval on which a step completes (and no unstable gait lies between its lower
    end and v*). Where the map sends an end outside the interval (P(low) > high or P(high) < low,
    as on a decreasing branch), that end is pulled back to the preimage of the other end on its
    side of v* (brentq on `step`), and the reason is the other end's, one step later. Repeated
    until P(low) ≤ high and P(high) ≥ low. Used by both `basin` and `rimless.hybrid.basin`.
    """
    from scipy.optimize import brentq
    lo, hi = first.low, first.high
    lo_reason, hi_reason, lo_step, hi_step = first.low_reason, first.high_reason, first.low_step, first.high_step

    def inside(v, side):
        # A root is found to BASIN_XTOL and may lie on the failing side: evaluate just inside.
        return v + side * BASIN_INSIDE * max(1.0, abs(v))

    for _ in range(BASIN_MAX_PULLBACKS):
        p_lo = step(inside(lo, +1))
        p_hi = step(inside(hi, -1)) if np.isfinite(hi) else -np.inf
        if p_lo > hi:
            lo = brentq(lambda v: step(v) - hi, inside(lo, +1), v_star, xtol=BASIN_XTOL)
            lo_reason, lo_step = hi_reason, hi_step + 1
        elif np.isfinite(hi) and p_hi < lo:
            hi = brentq(lambda v: step(v) - lo, v_star, inside(hi, -1), xtol=BASIN_XTOL)
            hi_reason, hi_step = lo_reason, lo_step + 1
        else:
            return Basin(lo, hi, lo_reason, hi_reason, lo_step, hi_step)
    raise GaitError("NO_FIXED_POINT", f"basin: no invariant interval after {BASIN_MAX_PULLBACKS} pull-backs")


def basin(u0: float, t_set: float, params=None) -> Basin:
    """The basin of attraction of the linearised gait, in closed form.

    The interval of post-impact velocities θ̇⁺ from which the walk converges to the gait. Its lower
    end is the largest of: θ̇⁺ = 0, the velocity below which the walker falls back before T_set,
    the one below which it cannot pass the barrier after T_set, and the unstable fixed point (the
    smaller root of (40)), if positive. Its upper end is the velocity above which the impact comes
    before T_set. That interval comes from the generated C function (`rimless_basin`). Where the
    map sends one end beyond the other (Q̄ < 0, the map decreasing), the end is replaced by the
    preimage of the other end (`invariant_basin`, brentq on the closed-form map), so that the
    interval is mapped into itself.

    Parameters
    ----------
    u0 : float
        Torque [N m].
    t_set : float
        Settling time [s], > 0 (at T_set = 0 the walker is passive and has no settling-time end:
        the call raises NONFINITE_RESULT).
    params : rimless.Params, optional

    Returns
    -------
    Basin
        (low, high) [rad/s], with ``low_reason`` and ``high_reason``.

    Raises
    ------
    GaitError
        Where the gait does not exist (the reasons of `check`).
    """
    u0, t_set = float(u0), float(t_set)
    low, high, low_code, high_code = _call("basin", (u0, t_set), params)
    first = Basin(low, high, _STATUS_NAMES[int(low_code)], _STATUS_NAMES[int(high_code)])
    return invariant_basin(first, lambda v: step_map(v, u0, t_set, params),
                           steady_post_impact_velocity(u0, t_set, params))


def basin_arrays(u0, t_set, params=None) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the C closed form over arrays of u0 [N m] and t_set [s], one C call, NaN
    where no gait: the interval on which a step completes, before `invariant_basin` (equal to
    `basin` wherever P maps it into itself, in particular wherever Q̄ ≥ 0 and P(low) ≤ high)."""
    low, high, _, _ = _call("basin", (u0, t_set), params, vector=True)
    return np.asarray(low), np.asarray(high)
