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


# ---- The nonlinear walker's closed-form step map (derivations/nonlinear.py) --------------------
# The torque phase of (13) as a perturbation series about the linear solution (35), to order
# ε² in sin θ = θ - θ³/3! + θ⁵/5! - …; the passive phase exact by its energy integral; the steady
# velocity by Newton in the generated code from (41). Its own validity conditions set the status.

def steady_velocity_nonlinear(u0, t_set, params=None):
    """Steady pre-impact angular velocity θ̇⁻_eq of the nonlinear walker (13), in closed form.

    The fixed point of the closed-form step map θ̇⁻_i → θ̇⁻_{i+1}: the torque phase by a
    perturbation series about the linear solution (35), the passive phase by its energy integral.

    Parameters
    ----------
    u0 : float or array_like
        Feed-forward torque [N m].
    t_set : float or array_like
        Settling time, how long the torque is held after each impact [s].
    params : rimless.Params, optional
        Model parameters; the paper's by default.

    Returns
    -------
    float or numpy.ndarray
        θ̇⁻_eq [rad/s]. Arrays broadcast like NumPy and hold NaN where the gait is invalid
        (`check_nonlinear` gives the reason).

    Raises
    ------
    rimless.GaitError
        For scalar inputs without a valid gait; `.reason` names the violated condition
        (NO_FIXED_POINT, FORWARD_VELOCITY, NO_REVERSAL_TORQUE_PHASE, SETTLING_TIME,
        BARRIER_AFTER_TORQUE, or a parameter condition).
    """
    return _call("steady_velocity_nonlinear", (u0, t_set), params)


def qbar_nonlinear(u0, t_set, params=None):
    """Transition function Q̄ = dθ̇⁻_{i+1}/dθ̇⁺_i of the nonlinear walker (13), in closed form.

    The derivative of the closed-form step map at its fixed point (`steady_velocity_nonlinear`),
    by the chain rule through the energy integral, so the impact-time correction is included.
    It approximates the exact nonlinear Floquet multiplier
    (``hybrid.floquet_qbar(u0, t_set, model="nonlinear")``) to 3e-9 at the paper's point, where
    Eq. (47) misses by 6.6e-4 (measured errors: README).

    Parameters
    ----------
    u0 : float or array_like
        Feed-forward torque [N m].
    t_set : float or array_like
        Settling time [s].
    params : rimless.Params, optional
        Model parameters; the paper's by default.

    Returns
    -------
    float or numpy.ndarray
        Q̄ [dimensionless]; NaN in arrays where the gait is invalid.

    Raises
    ------
    rimless.GaitError
        For scalar inputs without a valid gait, as `steady_velocity_nonlinear`.
    """
    return _call("qbar_nonlinear", (u0, t_set), params)


def status_nonlinear(u0, t_set, params=None):
    """The status code of the nonlinear closed form at every point (0 = valid).

    Parameters
    ----------
    u0, t_set : float or array_like
        Torque [N m] and settling time [s], broadcast like NumPy.
    params : rimless.Params, optional
        Model parameters; the paper's by default.

    Returns
    -------
    numpy.ndarray of int
        Codes shared with `status` where a condition has the same meaning; `status_message`
        and `check_nonlinear` name them.
    """
    b, _, cparams = _resolve("qbar_nonlinear", params)
    _, codes, shape = _batch(b, (u0, t_set), cparams)
    return codes.reshape(shape)


def check_nonlinear(u0, t_set, params=None):
    """Why each (u0, t_set) has no valid nonlinear closed form ("OK" where it has one).

    Parameters
    ----------
    u0, t_set : float or array_like
        Torque [N m] and settling time [s].
    params : rimless.Params, optional
        Model parameters; the paper's by default.

    Returns
    -------
    str or numpy.ndarray of str
        The violated condition's name (e.g. "SETTLING_TIME"), or "OK".
    """
    codes = status_nonlinear(u0, t_set, params)
    names = np.vectorize(lambda c: _STATUS_NAMES.get(int(c), "UNKNOWN"), otypes=[object])(codes)
    return names.item() if names.ndim == 0 else names
