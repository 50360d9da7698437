"""A gait map written once over the walker protocol (issue #26): any walker's named gait over one or
two axes, each axis one of its inputs or one of its parameters, with the multiplier λ, the period
and every eigenvalue at each point, or the reason there is no gait.

It calls `Walker.gait` and nothing of a walker's internals, so a walker that answers the protocol
gets the map without writing one: the rimless wheel and compass_posture over (u0, t_set), the
two-legged walkers over their parameters. (rimless.atlas's maps are the wheel's fast batch routes;
this one is the general case, a Newton solve per point.) `ProtocolAtlas` is the atlas of a walker
with inputs that declares none of its own (``rimless.walker(name).atlas``, rimless._facade).

An analysis layer: it imports the registry (rimless._walkers) and the task runner (rimless._tasks).
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from rimless._inputs import flag, real_array
from rimless._tasks import executor_of, run
from rimless.errors import GaitError

__all__ = ["MAX_POINTS", "GaitMap", "ProtocolAtlas", "gait_map"]

# Points at most in one map: each is a Newton solve (a few milliseconds on the generated routes,
# up to a second for an n-state walker continued from its seed), so a larger grid belongs to a
# batch route of the walker's own (rimless.atlas for the rimless wheel).
MAX_POINTS = 100_000


@dataclasses.dataclass(frozen=True)
class GaitMap:
    """A walker's gait over a grid (`gait_map`): the point [i, j] at (axes[0][i], axes[1][j]).

    Attributes
    ----------
    walker, gait, model : str
        The walker, the gait's name and the variant.
    names : tuple of str
        The axes' names (inputs or parameters of the walker), one or two.
    axes : tuple of ndarray
        The axes' values, as given.
    multiplier : ndarray of complex
        λ, the dominant eigenvalue of the return map at each point; NaN where there is no gait.
    period : ndarray
        The step's duration [the walker's time unit]; NaN where there is no gait.
    eigenvalues : ndarray of complex, shape (*grid, n)
        Every eigenvalue, largest modulus first; NaN where there is no gait.
    reason : ndarray of str
        "OK", or the GaitError reason there is no gait at that point.
    """

    walker: str
    gait: str
    model: str
    names: tuple[str, ...]
    axes: tuple[np.ndarray, ...]
    multiplier: np.ndarray
    period: np.ndarray
    eigenvalues: np.ndarray
    reason: np.ndarray

    @property
    def stable(self) -> np.ndarray:
        """Where there is a gait and |λ| < 1."""
        return (self.reason == "OK") & (np.abs(np.nan_to_num(self.multiplier, nan=np.inf)) < 1)


def _row(walker_name: str, gait: str | None, model: str | None, values: dict[str, float],
         fixed: dict[str, float], points: list[dict[str, float]]) -> list[tuple[Any, ...]]:
    """One task: the gait at each point (each a dict of axis values), as plain numbers (the
    parameters travel as their values: a walker's Params class is built at run time)."""
    from rimless._walkers import walker as by_name
    w = by_name(walker_name)
    parameters = {row["name"] for row in w.parameters}
    out: list[tuple[Any, ...]] = []
    for point in points:
        inputs: dict[str, Any] = {**fixed, **{k: v for k, v in point.items() if k not in parameters}}
        try:   # a parameter out of its scope is the point's reason too
            params = w.Params(**{**values, **{k: v for k, v in point.items() if k in parameters}})
            g = w.gait(params, name=gait, model=model, **inputs)
        except GaitError as exc:
            out.append((exc.reason, math.nan, ()))
            continue
        out.append(("OK", g.period, g.eigenvalues))
    return out


def gait_map(walker: Any, axes: Mapping[str, Any], params: Any = None, *, gait: str | None = None,
             model: str | None = None, executor: Any = None, progress: bool = False,
             **inputs: float) -> GaitMap:
    """A walker's gait over one or two axes, each one of its inputs or parameters.

    Parameters
    ----------
    walker : str or rimless.walker object
        Any walker of rimless.walkers().
    axes : mapping of str to array_like
        One or two axes in order, each an input's or a parameter's name and its 1-D values.
    params : the walker's Params, optional
        The parameters off the axes (default: its table's defaults).
    gait, model : str, optional
        As `Walker.gait` (its main gait and default variant by default).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where to compute: None here, else one task per row of the first axis.
    progress : bool
        A progress bar on stderr (with tqdm installed).
    **inputs : float
        The walker's inputs that are not on an axis.

    Returns
    -------
    GaitMap

    Raises
    ------
    TypeError
        For a walker or params of the wrong type, or an input missing or unknown (as `Walker.gait`).
    ValueError
        For an axis that is neither an input nor a parameter, or given as a keyword too; for
        none or more than two axes, or more than MAX_POINTS points.

    Examples
    --------
    >>> from rimless._gait_map import gait_map
    >>> m = gait_map("rimless_wheel", {"u0": [1.0, 2.0], "t_set": [0.1]})
    >>> m.reason.tolist(), [round(float(v.real), 6) for v in m.multiplier[:, 0]]
    ([['OK'], ['OK']], [0.538407, 0.570677])
    """
    from rimless._walkers import Walker
    from rimless._walkers import walker as by_name
    w = by_name(walker) if isinstance(walker, str) else walker
    if not isinstance(w, Walker):
        raise TypeError(f"walker must be a walker's name or rimless.walker(name), got {type(walker).__name__}")
    params = w.Params() if params is None else params
    if not isinstance(params, w.Params):
        raise TypeError(f"params must be a {w.Params.__name__} or None, got {type(params).__name__}")
    if not isinstance(axes, Mapping) or not 1 <= len(axes) <= 2:
        raise ValueError(f"axes must map one or two names to their values, got {axes!r:.80}")
    parameters = tuple(row["name"] for row in w.parameters)
    names = tuple(axes)
    for name in names:
        if name not in w.inputs and name not in parameters:
            raise ValueError(f"axis {name!r} is neither an input {w.inputs} nor a parameter {parameters} of "
                             f"the walker {w.name!r}")
        if name in inputs:
            raise ValueError(f"{name!r} is an axis and a keyword input: give it once")
    values = tuple(real_array(f"axis {name}", axes[name]) for name in names)
    for name, v in zip(names, values):
        if v.ndim != 1 or v.size == 0:
            raise ValueError(f"axis {name!r} must be a non-empty 1-D array, got shape {v.shape}")
    shape = tuple(v.size for v in values)
    if math.prod(shape) > MAX_POINTS:
        raise ValueError(f"the map has {math.prod(shape)} points, more than MAX_POINTS = {MAX_POINTS}")
    progress = flag("progress", progress)
    # The inputs off the axes, checked now (a missing or unknown one is the caller's, not a point's).
    w._input_values(w._route(model)[1], {**inputs, **{n: float(v[0]) for n, v in zip(names, values)
                                                      if n in w.inputs}})
    base = {name: float(getattr(params, name)) for name in parameters}
    columns: Sequence[float] = values[1].tolist() if len(values) == 2 else [math.nan]
    tasks = [(w.name, gait, model, base, dict(inputs),
              [{names[0]: float(x), **({names[1]: float(y)} if len(names) == 2 else {})} for y in columns])
             for x in values[0].tolist()]
    rows = run(executor_of(executor), _row, tasks, f"gait map ({w.name})", progress)
    n = max((len(e) for row in rows for _, _, e in row), default=0)
    nan_c = complex(math.nan, math.nan)
    eigenvalues = np.full((*shape, n), nan_c, dtype=complex)
    period = np.full(shape, math.nan)
    reason = np.empty(shape, dtype=object)
    for index, (r, p, e) in zip(np.ndindex(*shape), (point for row in rows for point in row)):
        reason[index], period[index] = r, p
        if e:
            eigenvalues[index][:len(e)] = e
    multiplier = eigenvalues[..., 0] if n else np.full(shape, nan_c)
    return GaitMap(w.name, gait if gait is not None else w.gait_names[0], model if model is not None else w.variants[0],
                   names, values, multiplier, period, eigenvalues, reason.astype(str))


@dataclasses.dataclass(frozen=True)
class ProtocolAtlas:
    """The atlas of a walker with inputs that declares no atlas of its own: `gait_map` over its
    protocol, a Newton solve per point (``rimless.walker(name).atlas`` for such a walker).

    Attributes
    ----------
    walker : rimless.walker object
        The walker it maps.
    """

    walker: Any

    def multiplier_map(self, x: Any, y: Any, params: Any = None, model: str | None = None, *,
                       axes: Sequence[str] | None = None, gait: str | None = None, executor: Any = None,
                       progress: bool = False, **inputs: float) -> GaitMap:
        """The multiplier λ (and the period, every eigenvalue, the reason) over two axes: by
        default the walker's first two inputs, in its order (u0, t_set), as rimless.atlas's
        multiplier_map takes them.

        Parameters
        ----------
        x, y : array_like
            The two axes' 1-D values.
        params, model
            As `Walker.gait`.
        axes : (str, str), optional
            The axes' names, each an input or a parameter (default: the first two inputs).
        gait, executor, progress, **inputs
            As `gait_map` (the inputs off the axes by keyword).

        Returns
        -------
        GaitMap

        Raises
        ------
        ValueError
            Where the axes are not two, or the walker has fewer than two inputs and no axes are named.

        Examples
        --------
        >>> from rimless._gait_map import ProtocolAtlas
        >>> import rimless
        >>> m = ProtocolAtlas(rimless.walker("compass_posture")).multiplier_map([2.0], [0.1])
        >>> m.names, round(float(m.multiplier[0, 0].real), 8)
        (('u0', 't_set'), 0.77794154)
        """
        names = tuple(self.walker.inputs[:2]) if axes is None else tuple(axes)
        if len(names) != 2:
            raise ValueError(f"a multiplier map has two axes; the walker {self.walker.name!r} has the inputs "
                             f"{self.walker.inputs}, name two axes (axes=...), got {names}")
        return gait_map(self.walker, {names[0]: x, names[1]: y}, params, gait=gait, model=model,
                        executor=executor, progress=progress, **inputs)

    def gait_map(self, axes: Mapping[str, Any], params: Any = None, **options: Any) -> GaitMap:
        """`gait_map` of this walker: any one or two of its inputs or parameters."""
        return gait_map(self.walker, axes, params, **options)
