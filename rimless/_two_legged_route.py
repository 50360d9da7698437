"""A two-legged walker's generated C route (capability ``generated_route``): its period-one gait
and the return map's Jacobian from the C library (<c_prefix>_fixed_point in <c_prefix>_route.h,
written by codegen/two_legged_route.py), through ctypes; the eigenvalues by numpy from that
Jacobian (the C has none: the header says why).

rimless._nstate.NStateHybrid.fixed_point takes this route by default where the walker's manifest
records one, and CVODES with route="cvodes".
"""
from __future__ import annotations

import ctypes
import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from rimless import _library
from rimless.errors import GaitError

__all__ = ["available", "fixed_point"]

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def _record(walker: str, model: str | None) -> dict:
    """The manifest's record of the walker's route, or of its variant `model`'s ({} where none)."""
    route = _library.manifest(walker).get("generated_route") or {}
    return route if model is None else route.get("variants", {}).get(model, {})


def available(walker: str, model: str | None = None) -> bool:
    """Whether the library holds the walker's generated route (its manifest records one), or
    that of its variant `model` (a closed-form flow's, codegen/two_legged_route.py)."""
    return bool(_record(walker, model))


@functools.cache
def _entry(walker: str, model: str | None = None) -> tuple[Any, dict[int, tuple[str, str]], int, int]:
    """The walker's (or its variant's) C entry point with its argument types, its statuses by
    code, its state and parameter counts."""
    manifest = _library.manifest(walker)
    route = _record(walker, model)
    if not route:
        raise ValueError(f"the walker {walker!r}{'' if model is None else f' (variant {model!r})'} has no generated "
                         "route (capability generated_route): use route='cvodes'")
    function = getattr(_library.load(), route["fixed_point"])
    function.argtypes = [_DOUBLE_P] * 5
    function.restype = ctypes.c_int
    statuses = {s["code"]: (s["name"], s["message"]) for s in route["statuses"]}
    return function, statuses, len(manifest["walker"]["state"]), len(manifest["parameters"])


def fixed_point(walker: str, guess: Sequence[float], params: Sequence[float], model: str | None = None
                ) -> tuple[tuple[float, ...], float, np.ndarray]:
    """The gait near `guess` (a post-heelstrike state) of the walker `params` (its parameters in
    the manifest's order), by the C route (of its variant `model`, None the walker's own):
    (state, period, return-map Jacobian n x n).

    Raises GaitError with the C status's reason (NO_HEELSTRIKE, NO_FIXED_POINT, STEP_TOO_LONG,
    NONFINITE_INPUT, NONFINITE_RESULT)."""
    function, statuses, n, m = _entry(walker, model)
    x0 = np.ascontiguousarray(guess, dtype=float)
    p = np.ascontiguousarray(params, dtype=float)
    if x0.shape != (n,) or p.shape != (m,):
        raise ValueError(f"{walker}: the route takes {n} state values and {m} parameters, "
                         f"got {x0.shape} and {p.shape}")
    state, period, jacobian = np.empty(n), ctypes.c_double(), np.empty((n, n))
    status = function(x0.ctypes.data_as(_DOUBLE_P), p.ctypes.data_as(_DOUBLE_P), state.ctypes.data_as(_DOUBLE_P),
                      ctypes.byref(period), jacobian.ctypes.data_as(_DOUBLE_P))
    if status != 0:
        reason, message = statuses.get(status, ("INTEGRATOR_FAILED", f"unknown status {status}"))
        raise GaitError(reason, f"{walker}: the generated route found no gait near {x0.tolist()}: {message}")
    return tuple(float(v) for v in state), float(period.value), jacobian
