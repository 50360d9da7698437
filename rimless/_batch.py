"""The generated C step map of a two-legged walker, for many states at once (issue #29): the
engine of rimless.chaos (basins, the bifurcation diagram, where walking ends).

<c_prefix>_step_map and <c_prefix>_step_map_batch in <c_prefix>_step_map.h (written by
codegen/step_map_route.py, recorded in the walker's manifest as `step_map_route`), bound through
ctypes. A state's step is the same bits alone or in a batch, on any thread count
(rimless_set_num_threads). The statuses are the manifest's: their names are the reasons a
`GaitError` of the same step carries (`status_names`).

It agrees with the walker's CVODES step map (`w.step_map`) to rounding of the integrations
(tests/test_step_map_batch.py: 1e-9), except that it stops a step where the stance leg passes the
horizontal (FALLS_FORWARD, FALLS_BACKWARD: codegen/step_map_route.py), where the CVODES step map
searches on.
"""
from __future__ import annotations

import ctypes
import functools
from typing import Any, NamedTuple

import numpy as np

from rimless import _library
from rimless._inputs import count
from rimless.errors import GaitError

__all__ = ["Batch", "available", "status_names", "step_map", "step_map_batch"]

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)
_INT_P = ctypes.POINTER(ctypes.c_int)
# The largest step count of one batch call (the protocol's simulate takes at most 10000 too).
MAX_STEPS = 100_000


class Batch(NamedTuple):
    """A batch step map's result: per state, the state after the steps that succeeded (`states`,
    n x n_state), their total time (`times`), the status of the step that failed (`status`, 0
    where all did; `status_names` names them) and how many succeeded (`completed`)."""

    states: np.ndarray
    times: np.ndarray
    status: np.ndarray
    completed: np.ndarray


def _record(walker: str) -> dict:
    return _library.manifest(walker).get("step_map_route") or {}


def available(walker: str) -> bool:
    """Whether the library holds the walker's generated step map (its manifest records one)."""
    return bool(_record(walker))


@functools.cache
def _entry(walker: str) -> tuple[Any, Any, int, int]:
    record = _record(walker)
    if not record:
        raise ValueError(f"the walker {walker!r} has no generated step map (capability generated_route): "
                         "use its step_map")
    lib = _library.load()
    single = getattr(lib, record["step_map"])
    single.argtypes = [_DOUBLE_P] * 4
    single.restype = ctypes.c_int
    batch = getattr(lib, record["step_map_batch"])
    batch.argtypes = [_DOUBLE_P, ctypes.c_size_t, _DOUBLE_P, ctypes.c_size_t, ctypes.c_int,
                      _DOUBLE_P, _DOUBLE_P, _INT_P, _INT_P]
    batch.restype = ctypes.c_int
    manifest = _library.manifest(walker)
    return single, batch, len(manifest["walker"]["state"]), len(manifest["parameters"])


@functools.cache
def status_names(walker: str) -> dict[int, str]:
    """The step map's statuses by code (0: "OK"), from the walker's manifest."""
    return {0: "OK", **{s["code"]: s["name"] for s in _record(walker)["statuses"]}}


def status_code(walker: str, name: str) -> int:
    """The code of the step map's status `name` (e.g. "FALLS_FORWARD")."""
    codes = {v: k for k, v in status_names(walker).items()}
    if name not in codes:
        raise ValueError(f"the step map of {walker!r} has no status {name!r}; it has {sorted(codes)}")
    return codes[name]


def _message(walker: str, code: int) -> str:
    return next((s["message"] for s in _record(walker)["statuses"] if s["code"] == code), f"status {code}")


def _walker_name(walker: Any) -> str:
    name = getattr(walker, "name", None)
    if not isinstance(name, str) or not hasattr(walker, "Params"):
        raise TypeError(f"walker must be a rimless walker (rimless.walker(name)), got {type(walker).__name__}")
    return name


def _check_model(walker: Any, model: Any, inputs: dict) -> None:
    if inputs:
        raise TypeError(f"the walker {walker.name!r} takes no input {', '.join(map(repr, inputs))} in its "
                        "generated step map: it is passive")
    if model is not None and model != walker.variants[0]:
        raise ValueError(f"the generated step map runs the walker's own flow (variant {walker.variants[0]!r}); "
                         f"model {model!r} needs step_map(..., model={model!r})")


def param_vector(walker: Any, params: Any) -> np.ndarray:
    """The walker's parameters (an instance of walker.Params, or None for its defaults) in the
    manifest's order, as the C step map takes them."""
    name = _walker_name(walker)
    if params is None:
        params = walker.Params()
    if not isinstance(params, walker.Params):
        raise TypeError(f"params must be a {walker.Params.__name__} (rimless.walker({name!r}).Params) or None, "
                        f"got {type(params).__name__}")
    return np.array([float(getattr(params, p)) for p in _library.manifest(name)["parameters"]])


def _states(name: str, states: Any, n: int) -> np.ndarray:
    if isinstance(states, (str, bytes)):
        raise TypeError("states must be an array of states, got a string")
    try:
        array = np.asarray(states, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"states must be an array of real numbers, shape (count, {n})") from None
    if array.ndim == 1 and array.shape == (n,):
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != n:
        raise ValueError(f"{name}: states must have shape (count, {n}) (its state is {n} values), got {array.shape}")
    return np.ascontiguousarray(array)


def step_map(walker: Any, state: Any, params: Any = None) -> tuple[tuple[float, ...], float]:
    """One step by the C step map: (the next post-heelstrike state, the step's time). Raises
    GaitError with the status's reason (FALLS_FORWARD, FALLS_BACKWARD, NO_HEELSTRIKE, ...)."""
    name = _walker_name(walker)
    single, _, n, _ = _entry(name)
    x0 = _states(name, state, n)
    if x0.shape[0] != 1:
        raise ValueError(f"{name}: step_map takes one state, got {x0.shape[0]}")
    p = param_vector(walker, params)
    out, time = np.empty(n), ctypes.c_double()
    status = single(x0.ctypes.data_as(_DOUBLE_P), p.ctypes.data_as(_DOUBLE_P), out.ctypes.data_as(_DOUBLE_P),
                    ctypes.byref(time))
    if status:
        raise GaitError(status_names(name).get(status, "INTEGRATOR_FAILED"),
                        f"{name}: the step from {x0[0].tolist()} fails: {_message(name, status)}")
    return tuple(float(v) for v in out), float(time.value)


def run(name: str, states: np.ndarray, p: np.ndarray, steps: int) -> Batch:
    """The C batch over states (n x n_state, contiguous) with one parameter row `p` (m,) for all
    or one per state (n x m): the checked arrays, no further checks."""
    _, batch, n_state, m = _entry(name)
    n = states.shape[0]
    p = np.ascontiguousarray(p, dtype=float)
    stride = 0 if p.ndim == 1 else m
    if p.shape not in ((m,), (n, m)):
        raise ValueError(f"{name}: the parameters must be ({m},) or ({n}, {m}), got {p.shape}")
    out, times = np.empty((n, n_state)), np.empty(n)
    status, completed = np.empty(n, dtype=np.intc), np.empty(n, dtype=np.intc)
    code = batch(states.ctypes.data_as(_DOUBLE_P), n, p.ctypes.data_as(_DOUBLE_P), stride, steps,
                 out.ctypes.data_as(_DOUBLE_P), times.ctypes.data_as(_DOUBLE_P), status.ctypes.data_as(_INT_P),
                 completed.ctypes.data_as(_INT_P))
    if code:
        raise GaitError(status_names(name).get(code, "INTEGRATOR_FAILED"), f"{name}: the batch step map refused "
                        f"its arguments: {_message(name, code)}")
    return Batch(out, times, status, completed)


def step_map_batch(walker: Any, states: Any, params: Any = None, *, model: str | None = None, steps: int = 1,
                   **inputs: float) -> Batch:
    """`steps` steps from each of many post-heelstrike states, by the generated C step map on the
    library's threads (rimless_set_num_threads).

    Parameters
    ----------
    walker : rimless walker
        A two-legged walker with a generated route (``rimless.walker("simplest_walker")``).
    states : array_like, shape (count, n_state) or (n_state,)
        Post-heelstrike states in the walker's state order.
    params : walker.Params or None
        One parameter set for every state (None: the walker's defaults).
    model : str or None
        The walker's own variant only (its first; the generated step map runs its own flow).
    steps : int
        Steps from each state, 1 to MAX_STEPS; a state stops at the first step that fails.

    Returns
    -------
    Batch
        (states, times, status, completed): each state after its completed steps, their total
        time, the failing step's status code (0: none failed; `status_names` gives the reasons)
        and the count of completed steps.

    Examples
    --------
    >>> import rimless
    >>> from rimless import _batch
    >>> w = rimless.walker("simplest_walker")
    >>> g = w.gait()
    >>> out = _batch.step_map_batch(w, [g.state], steps=3)
    >>> bool(abs(out.states[0] - g.state).max() < 1e-9), int(out.status[0])
    (True, 0)
    """
    name = _walker_name(walker)
    _check_model(walker, model, inputs)
    steps = count("steps", steps, 1, MAX_STEPS)
    _, _, n, _ = _entry(name)
    return run(name, _states(name, states, n), param_vector(walker, params), steps)
