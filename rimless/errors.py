"""The one exception users catch, and the one table of the reasons it carries."""
from __future__ import annotations

from typing import Any

__all__ = [
    "PYTHON_REASONS", "GaitError", "reasons",
]

# Reasons that exist only in Python, beside the C library's status enum (rimless.h, listed with
# its codes in the package manifest): together they are every `GaitError.reason`. `reasons()`
# gives the whole table; the README's table of reasons is checked against it.
PYTHON_REASONS = {
    "PARAMS_FILE": "the parameters file is not valid UTF-8 TOML of the expected sections, keys and bounds",
    # rimless.design: why no design meets the goal, where no validity condition is what binds.
    "U0_BOUNDS": "design: the goal is out of reach within the u0 bounds (a bound binds)",
    "T_SET_BOUNDS": "design: the goal is out of reach within the T_set bounds (a bound binds)",
    "UNSTABLE_GAIT": "design: the designs meeting the goal are not stable gaits (abs(lambda) >= 1; design bound 0.99)",
    "GOAL_UNREACHED": "design: no design meets the goal to its tolerance, or none the simulator confirms",
    # The n-state simulator of the two-legged walkers (rimless.walker(name).hybrid).
    "PARAMETER_SIGN": "a parameter is not of the sign the walker's table gives (positive, non-negative)",
    "NO_HEELSTRIKE": "the step reaches no heelstrike within the search horizon (the walker falls or stalls)",
    "DEGENERATE_GAIT": "the fixed point is a zero step (no step time, or the legs together at the impact): no gait",
    # The generated step maps of the two-legged walkers (rimless._batch, rimless.chaos: their
    # manifests' step_map_route statuses, whose codes are each header's own).
    "FALLS_FORWARD": "the walker falls forward: the stance leg passes the horizontal ahead before any heelstrike",
    "FALLS_BACKWARD": "the walker falls backward: the stance leg passes the horizontal behind before any heelstrike",
    "BAD_STEP_COUNT": "a batch's step count is below 1",
}


class GaitError(ValueError):
    """An input for which no valid gait (or no valid parameter set) exists.

    `reason` is the violated condition's identifier (e.g. "SETTLING_TIME", "BARRIER_AFTER_TORQUE"),
    the same name as the C status enum without its ``RIMLESS_ERR_`` prefix, or one of PYTHON_REASONS;
    the message says it in words, with the values involved. `reasons()` lists them all.
    """

    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason

    def __reduce__(self) -> tuple[Any, ...]:
        # BaseException pickles as cls(*self.args), which would lose the reason (args holds the
        # message only); so a GaitError raised in a worker process (a ProcessPoolExecutor, a Dask
        # process scheduler) reaches the caller as itself, with its reason, its message and any
        # attribute a caller attached (its context), instead of breaking the pool.
        state = {k: v for k, v in self.__dict__.items() if k != "reason"}
        return (type(self), (self.reason, str(self)), state or None)


def reasons() -> dict[str, tuple[int | None, str]]:
    """Every reason a GaitError may carry: name → (C status code, or None if Python-only; meaning).

    Returns
    -------
    dict
        The C library's statuses in code order, then PYTHON_REASONS.

    See Also
    --------
    GaitError : The exception whose `reason` is one of these names.
    rimless.analytic.status_message : The sentence for one C status code.

    Examples
    --------
    >>> from rimless import errors
    >>> errors.reasons()['SETTLING_TIME']
    (14, 'settling-time condition T* > T_set violated')
    >>> errors.reasons()['U0_BOUNDS'][0] is None
    True
    """
    from rimless import _library
    table: dict[str, tuple[int | None, str]] = {s["name"]: (s["code"], s["message"])
                                                for s in _library.manifest()["statuses"]}
    table.update({name: (None, meaning) for name, meaning in PYTHON_REASONS.items()})
    return table
