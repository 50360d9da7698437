"""The types of rimless's public functions, for type checkers: what goes in and what comes out.

Every analytic function broadcasts like NumPy: floats in, a float out; any array in, an ndarray
out. The Protocols below say so with overloads, so that ``mypy --strict`` on a user's code knows
``analytic.qbar(1.0, 0.1)`` is a float and ``analytic.qbar(np.linspace(0, 1, 5), 0.1)`` an array,
and refuses ``analytic.qbar("1", 0.1)``. At run time the functions are the plain functions they
decorate (``typed`` only casts).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, Literal, Protocol, TypeVar, cast, overload

import numpy as np
import numpy.typing as npt

from rimless import _binding

if TYPE_CHECKING:
    from rimless.params import Params

#: The walker models (defined beside their run-time list, rimless._binding.MODELS).
Model = _binding.Model
#: A real array: an ndarray of floats or integers, or a (nested) sequence of floats.
RealArray = npt.NDArray[np.floating[Any]] | npt.NDArray[np.integer[Any]] | Sequence[float] | Sequence[Sequence[float]]
#: The array every array call returns.
FloatArray = npt.NDArray[np.float64]

S_co = TypeVar("S_co", covariant=True)   # the result of an all-scalar call
A_co = TypeVar("A_co", covariant=True)   # the result of a call with an array


class PointFunction(Protocol[S_co, A_co]):
    """A function of (u0 [N·m], t_set [s]) and the walker."""

    @overload
    def __call__(self, u0: float, t_set: float, params: Params | None = None) -> S_co: ...
    @overload
    def __call__(self, u0: RealArray, t_set: float | RealArray, params: Params | None = None) -> A_co: ...
    @overload
    def __call__(self, u0: float, t_set: RealArray, params: Params | None = None) -> A_co: ...


class SettlingTimeFunction(Protocol[S_co, A_co]):
    """A function of t_set [s] and the walker."""

    @overload
    def __call__(self, t_set: float, params: Params | None = None) -> S_co: ...
    @overload
    def __call__(self, t_set: RealArray, params: Params | None = None) -> A_co: ...


class StepFunction(Protocol[S_co, A_co]):
    """A function of (θ̇⁺ [rad/s], u0 [N·m], t_set [s]) and the walker."""

    @overload
    def __call__(self, thd_plus: float, u0: float, t_set: float, params: Params | None = None) -> S_co: ...
    @overload
    def __call__(self, thd_plus: RealArray, u0: float | RealArray, t_set: float | RealArray,
                 params: Params | None = None) -> A_co: ...
    @overload
    def __call__(self, thd_plus: float, u0: RealArray, t_set: float | RealArray, params: Params | None = None) -> A_co: ...
    @overload
    def __call__(self, thd_plus: float, u0: float, t_set: RealArray, params: Params | None = None) -> A_co: ...


class GaitFunction(Protocol[S_co, A_co]):
    """A function of (u0 [N·m], t_set [s]), the walker, the model and the route (rimless.hybrid)."""

    @overload
    def __call__(self, u0: float, t_set: float, params: Params | None = None, model: Model = "nonlinear",
                 integrator: Literal["generated", "cvodes"] = "generated") -> S_co: ...
    @overload
    def __call__(self, u0: RealArray, t_set: float | RealArray, params: Params | None = None,
                 model: Model = "nonlinear", integrator: Literal["generated", "cvodes"] = "generated") -> A_co: ...
    @overload
    def __call__(self, u0: float, t_set: RealArray, params: Params | None = None, model: Model = "nonlinear",
                 integrator: Literal["generated", "cvodes"] = "generated") -> A_co: ...


#: The arrays of status codes and of reason names (Python strings).
IntArray = npt.NDArray[np.intc]
StrArray = npt.NDArray[np.object_]


# The decorators: each casts a function to its Protocol (nothing happens at run time).
def points(fn: Callable[..., Any]) -> PointFunction[float, FloatArray]:
    return cast("PointFunction[float, FloatArray]", fn)


def point_codes(fn: Callable[..., Any]) -> PointFunction[int, IntArray]:
    return cast("PointFunction[int, IntArray]", fn)


def point_reasons(fn: Callable[..., Any]) -> PointFunction[str, StrArray]:
    return cast("PointFunction[str, StrArray]", fn)


def settling_times(fn: Callable[..., Any]) -> SettlingTimeFunction[float, FloatArray]:
    return cast("SettlingTimeFunction[float, FloatArray]", fn)


def steps(fn: Callable[..., Any]) -> StepFunction[float, FloatArray]:
    return cast("StepFunction[float, FloatArray]", fn)


def gaits(fn: Callable[..., Any]) -> GaitFunction[float, FloatArray]:
    return cast("GaitFunction[float, FloatArray]", fn)
