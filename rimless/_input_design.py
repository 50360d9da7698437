"""A design written once over the walker protocol (issue #26): the inputs, within their bounds, whose
gait converges fastest, i.e. that minimise |λ| (λ the return map's dominant eigenvalue), for any
walker with inputs that declares no design of its own (``rimless.walker(name).design``,
rimless._facade). It calls `Walker.gait` and nothing of a walker's internals; the rimless wheel's
own design (rimless.design: smooth margins, an NLP, the deadbeat goal) is its closed-form fast path.

The search: |λ| on a grid over the bounds (`rimless._gait_map.gait_map`), then a compass search
from the grid's best point, which halves its step along each input until the step is below
`XTOL` of the bounds' width. Derivative-free, since |λ| is not smooth where two eigenvalues meet.

An analysis layer: it imports the registry (rimless._walkers) through rimless._gait_map.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from rimless._gait_map import gait_map
from rimless._inputs import count, real
from rimless.errors import GaitError
from rimless.gait import Gait

__all__ = ["GRID_POINTS", "MAX_EVALUATIONS", "XTOL", "ProtocolDesign", "least_multiplier"]

#: Grid points per bounded input before the compass search: 9 resolves a minimum of |λ| that is at
#: least an eighth of the box wide, and costs 81 gaits over two inputs.
GRID_POINTS = 9
#: The compass search stops when its step is below this fraction of each input's bounds: the
#: multiplier's own accuracy is about 1e-11 (the generated routes) and 1e-13 (Newton on the n-state
#: walkers), so a step of 1e-9 of the box moves |λ| by no more than it can resolve.
XTOL = 1e-9
#: Gaits at most in the compass search (about 4 per halving of the step, 30 halvings to XTOL).
MAX_EVALUATIONS = 2000


def _bounds(walker: Any, bounds: Any) -> dict[str, tuple[float, float]]:
    if not isinstance(bounds, Mapping) or not 1 <= len(bounds) <= 2:
        raise ValueError(f"bounds must map one or two of the walker's inputs {walker.inputs} to (low, high), "
                         f"got {bounds!r:.80}")
    out = {}
    for name, pair in bounds.items():
        if name not in walker.inputs:
            raise ValueError(f"bounds names {name!r}, not an input of the walker {walker.name!r}: {walker.inputs}")
        try:
            low, high = pair
        except (TypeError, ValueError):
            raise ValueError(f"bounds[{name!r}] must be a pair (low, high), got {pair!r:.60}") from None
        low, high = real(f"bounds[{name!r}] low", low), real(f"bounds[{name!r}] high", high)
        if not (math.isfinite(low) and math.isfinite(high) and low < high):
            raise ValueError(f"bounds[{name!r}] must be finite with low < high, got ({low}, {high})")
        out[str(name)] = (low, high)
    return out


def least_multiplier(walker: Any, bounds: Mapping[str, tuple[float, float]], params: Any = None, *,
                     gait: str | None = None, model: str | None = None, grid: int = GRID_POINTS,
                     **inputs: float) -> Gait:
    """The gait of least |λ| over one or two of a walker's inputs within bounds.

    Parameters
    ----------
    walker : rimless.walker object
        A walker with inputs.
    bounds : mapping of str to (float, float)
        One or two of its inputs, each with its (low, high).
    params, gait, model
        As `Walker.gait`.
    grid : int
        Grid points per bounded input, 2 to 101, before the compass search.
    **inputs : float
        Its inputs that are not bounded, by keyword.

    Returns
    -------
    rimless.Gait
        The gait at the inputs found (``gait.inputs``), its ``multiplier`` the least |λ| found.

    Raises
    ------
    GaitError
        GOAL_UNREACHED where no point of the grid has a gait.
    TypeError, ValueError
        For bounds that are not one or two of its inputs with finite low < high, or an input
        missing or unknown (as `Walker.gait`).

    Examples
    --------
    >>> import rimless
    >>> from rimless._input_design import least_multiplier
    >>> g = least_multiplier(rimless.walker("rimless_wheel"), {"u0": (-1.0, 1.0)}, t_set=1.07)
    >>> abs(g.multiplier) < 1e-8, round(g.inputs["u0"], 6)      # the deadbeat torque at T_set = 1.07 s
    (True, -0.239728)
    """
    box = _bounds(walker, bounds)
    grid = count("grid", grid, 2, 101)
    names = tuple(box)
    axes = {n: np.linspace(*box[n], grid) for n in names}
    found = gait_map(walker, axes, params, gait=gait, model=model, executor=None, progress=False, **inputs)
    modulus = np.where(found.reason == "OK", np.abs(np.nan_to_num(found.multiplier, nan=np.inf)), np.inf)
    if not np.isfinite(modulus).any():
        raise GaitError("GOAL_UNREACHED", f"the walker {walker.name!r} has no gait on a {grid}-point grid over "
                        f"{box}: no design within the bounds")
    best = np.unravel_index(int(np.argmin(modulus)), modulus.shape)
    point = {n: float(axes[n][i]) for n, i in zip(names, best)}

    def evaluate(at: dict[str, float]) -> tuple[float, Gait | None]:
        try:
            g = walker.gait(params, name=gait, model=model, **inputs, **at)
        except GaitError:
            return math.inf, None
        return abs(g.multiplier), g

    value, here = evaluate(point)
    step = {n: (box[n][1] - box[n][0]) / (grid - 1) for n in names}
    evaluations = 1
    while any(step[n] > XTOL * (box[n][1] - box[n][0]) for n in names) and evaluations < MAX_EVALUATIONS:
        moved = False
        for n in names:
            for sign in (1.0, -1.0):
                trial = {**point, n: min(max(point[n] + sign * step[n], box[n][0]), box[n][1])}
                if trial[n] == point[n]:
                    continue
                trial_value, trial_gait = evaluate(trial)
                evaluations += 1
                if trial_value < value:
                    point, value, here, moved = trial, trial_value, trial_gait, True
                    break
        if not moved:
            step = {n: s / 2 for n, s in step.items()}
    if here is None:   # the grid's best point had a gait in gait_map; this is its own call again
        raise GaitError("GOAL_UNREACHED", f"the walker {walker.name!r} has no gait at the grid's best point {point}")
    return here


@dataclasses.dataclass(frozen=True)
class ProtocolDesign:
    """The design of a walker with inputs that declares none of its own: `least_multiplier` over
    its protocol (``rimless.walker(name).design`` for such a walker).

    Attributes
    ----------
    walker : rimless.walker object
        The walker it designs.
    """

    walker: Any

    def optimize(self, params: Any = None, *, bounds: Mapping[str, tuple[float, float]],
                 gait: str | None = None, model: str | None = None, grid: int = GRID_POINTS,
                 **inputs: float) -> Gait:
        """The gait of least |λ| with its inputs within `bounds` (`least_multiplier`)."""
        return least_multiplier(self.walker, bounds, params, gait=gait, model=model, grid=grid, **inputs)
