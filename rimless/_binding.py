"""The generated C library as ctypes sees it: the parameter struct, the status vocabulary and
one bound entry point per generated function. Shared by rimless.params (which validates a walker
through it) and rimless.analytic (which evaluates through it), so that neither imports the other.
"""
from __future__ import annotations

import ctypes
import functools
from typing import Any, Literal, cast

from rimless import _library
from rimless.errors import GaitError

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)
_INT_P = ctypes.POINTER(ctypes.c_int)


class _CParams(ctypes.Structure):
    _fields_ = [(name, ctypes.c_double) for name in _library.manifest()["parameters"]]


_STATUS_NAMES = {0: "OK", **{s["code"]: s["name"] for s in _library.manifest()["statuses"]}}
_STATUS_MESSAGES = {0: "ok", **{s["code"]: s["message"] for s in _library.manifest()["statuses"]}}
# The walker models, in the order of rimless_model in rimless_hybrid.h (codegen/spec.py
# HYBRID_MODELS): the one list rimless.hybrid, .atlas, .design and the CLI accept.
MODELS: tuple[str, ...] = tuple(_library.manifest()["hybrid"]["models"])
# What each model is to the closed forms and the checks, as the walker's table declares it
# (walker.toml [variant.*], through the manifest): read here, never tested by a model's name.
VARIANTS: dict[str, dict[str, Any]] = {m: dict(_library.manifest()["walker"]["variant"][m]) for m in MODELS}
# The model the closed forms solve exactly (Eq. (47) is the linearised walker's gait): rimless
# answers it from them, the other by simulation.
CLOSED_FORM_MODEL = next(m for m in MODELS if VARIANTS[m]["exact_closed_forms"])
# The walker's C prefix (walker.toml c_prefix: rimless_qbar, rimless_hybrid_gait, ...), and that
# of its generated CasADi Functions (rimless_cg_qbar, ...).
C_PREFIX: str = _library.manifest()["walker"]["c_prefix"]
CG_PREFIX: str = _library.manifest()["cg_prefix"]


def has_contact_force(model: str) -> bool:
    """Whether the model has a normal reaction of its own, which the flight check (FLIGHT) tests:
    the walker (13) has; its linearisation (14) describes the motion near θ = 0, not the contact."""
    return bool(VARIANTS[model]["contact_force"])


def closed_form_start(model: str) -> str | None:
    """The name of the closed form (a pre-impact velocity) that starts the model's Newton before
    the exact closed forms' gait does, or None where it has none of its own."""
    return VARIANTS[model].get("closed_form_start")
#: The same models for a type checker (tests/test_types.py keeps the two equal).
Model = Literal["linear", "nonlinear"]
_SPECS = {f["name"]: f for f in _library.manifest()["functions"]}


class _Bound:
    """One generated function: its scalar and batch C entry points (immutable once built)."""

    def __init__(self, spec: dict):
        lib = _library.load()
        self.spec = spec
        self.n_inputs = len(spec["inputs"])
        self.n_value = spec["n_value"]
        # Each call allocates its own output buffer from this type: ctypes releases the GIL during
        # the C call, so a buffer shared between calls would be written by two threads at once.
        self.out_type = ctypes.c_double * self.n_value
        self.scalar = getattr(lib, f"{C_PREFIX}_{spec['name']}")
        self.scalar.argtypes = [ctypes.POINTER(_CParams)] + [ctypes.c_double] * self.n_inputs + [_DOUBLE_P]
        self.scalar.restype = ctypes.c_int
        if self.n_inputs:
            self.batch = getattr(lib, f"{C_PREFIX}_{spec['name']}_batch")
            self.batch.argtypes = ([ctypes.POINTER(_CParams)] + [_DOUBLE_P] * self.n_inputs
                                   + [ctypes.c_size_t, _DOUBLE_P, _INT_P])
            self.batch.restype = ctypes.c_int


@functools.cache
def bound(name: str) -> _Bound:
    """The bound entry points of the generated function `name` (built once)."""
    return _Bound(_SPECS[name])


def cparams(params: object) -> Any:
    """The C struct rimless_params of a rimless.Params (any object with the parameter attributes:
    typed `object` so that this module need not import rimless.params, which imports it)."""
    # Params is frozen, so its C struct is built once and cached on the instance (two threads
    # racing here build equal structs; either one is kept).
    cached = params.__dict__.get("_cparams")
    if cached is None:
        struct = _CParams(*param_vector(params))
        cached = (struct, ctypes.pointer(struct))
        object.__setattr__(params, "_cparams", cached)
    return cached[1]


def param_vector(params: object) -> list[float]:
    """The parameters of a rimless.Params in the order of rimless_params and of every generated
    Function's inputs (the derivation's parameter table)."""
    return [getattr(params, name) for name in _library.manifest()["parameters"]]


def check_model(model: object) -> Model:
    """`model` if it names one of MODELS: TypeError for a non-string, ValueError for another name."""
    if not isinstance(model, str):
        raise TypeError(f"model must be a string, got {type(model).__name__}")
    if model not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    return cast(Model, model)


def describe(params: object) -> str:
    return ", ".join(f"{name}={getattr(params, name):.6g}" for name in _library.manifest()["parameters"])


def check_params(params: object) -> None:
    """Raise GaitError if the parameters violate a parameter-scope condition (used by Params)."""
    b = bound("barrier_bounds")
    status = b.scalar(cparams(params), b.out_type())
    if status:
        raise GaitError(_STATUS_NAMES.get(status, "UNKNOWN"),
                        f"{_STATUS_MESSAGES.get(status, 'unknown status')} ({describe(params)})")
