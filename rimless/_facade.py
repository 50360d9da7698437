"""The walker the user gets: `rimless.walker(name)`, the registry's walker (rimless._walkers: its
table, its protocol) with the analyses bound to it. The top of the runtime: it imports the
registry and the analyses, and nothing below imports it (tests/test_import_graph.py).

An analysis of a walker (``w.atlas``, ``w.design``) is found in this order:

1. its own fast path, a capability of its table: the rimless wheel's closed-form atlas and design
   (rimless.atlas, rimless.design), capabilities ``atlas`` and ``design``;
2. through its declared parameter map (`rimless._routes.ParameterMap`, ``w.reduction``), the
   analysis of the walker it is proved to be (compass_posture: the wheel's at its equivalent
   wheel, rimless._through_map);
3. for a walker with inputs, the one written once over the protocol: rimless._gait_map's
   `ProtocolAtlas` and rimless._input_design's `ProtocolDesign`.

The analyses written once over the protocol are bound as methods of `Walker`, one line each in
its body (``gait_map = _gait_map.gait_map``: ``w.gait_map(axes)`` is ``gait_map(w, axes)``).
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from types import ModuleType
from typing import Any

from rimless import _batch, _gait_map, _input_design, _through_map, _walkers
from rimless._walkers import DEFAULT_WALKER, walkers

__all__ = ["ANALYSES", "Walker", "walker", "walkers"]


def _atlas() -> ModuleType:
    from rimless import atlas  # CasADi: loaded on first use, not by `import rimless`
    return atlas


def _design() -> ModuleType:
    from rimless import design
    return design


#: The analyses `Walker.analysis` finds by the order above: kind → (its fast path's module, the
#: one over the protocol for a walker with inputs). The capability of a fast path is its kind.
ANALYSES: dict[str, tuple[Callable[[], ModuleType], Callable[[Any], Any]]] = {
    "atlas": (_atlas, _gait_map.ProtocolAtlas),
    "design": (_design, _input_design.ProtocolDesign),
}


class Walker(_walkers.Walker):
    """One walker of the library (`rimless._walkers.Walker`: its table, its protocol) with its
    analyses: ``atlas``, ``design``, `analysis`, and the analyses over the protocol as methods.
    It pickles by its name, as `walker` gives it back."""

    # ---- the analyses written once over the protocol, each bound by one line -------------------
    gait_map = _gait_map.gait_map
    step_map_batch = _batch.step_map_batch

    # rimless.chaos loads CasADi: imported on first use, not by `import rimless`.
    def period_doublings(self, params: Any = None, *, gait: str | None = None, levels: int = 4) -> Any:
        """The period-doubling cascade over its slope: `rimless.chaos.period_doublings` (its docstring)."""
        from rimless import chaos
        return chaos.period_doublings(self, params, gait=gait, levels=levels)

    def bifurcation(self, params: Any, slopes: Any, **options: Any) -> Any:
        """The bifurcation diagram over slopes: `rimless.chaos.bifurcation` (its docstring)."""
        from rimless import chaos
        return chaos.bifurcation(self, params, slopes, **options)

    def basin(self, params: Any, grid: Any, **options: Any) -> Any:
        """The basin of attraction on a grid of post-impact states: `rimless.chaos.basin` (its docstring)."""
        from rimless import chaos
        return chaos.basin(self, params, grid, **options)

    def walking_limit(self, params: Any, slopes: Any, **options: Any) -> Any:
        """The slope above which no walking attractor survives: `rimless.chaos.walking_limit`."""
        from rimless import chaos
        return chaos.walking_limit(self, params, slopes, **options)

    def __reduce__(self) -> tuple[Any, ...]:
        return (walker, (self.name,))

    def analysis(self, kind: str) -> Any:
        """One of its analyses: "analytic", "hybrid", "atlas" or "design".

        ``analytic`` and ``hybrid`` are its closed forms and its simulator (the registry's);
        ``atlas`` and ``design`` are found as the module's docstring says: its own fast path, its
        declared map's target's, or the one over the protocol for a walker with inputs.
        Raises ValueError for another name, or for a walker with none of the three.

        Examples
        --------
        >>> import rimless
        >>> rimless.walker("rimless_wheel").analysis("atlas") is rimless.atlas
        True
        >>> rimless.walker("compass_posture").analysis("design").__name__
        "rimless.walker('compass_posture').design"
        """
        if kind == "analytic":
            return self.analytic
        if kind == "hybrid":
            return self.hybrid
        if kind not in ANALYSES:
            raise ValueError(f"analysis must be one of {('analytic', 'hybrid', *ANALYSES)}, got {kind!r}")
        return _analysis(self, kind)

    @property
    def atlas(self) -> Any:
        """Its atlas (rimless.atlas for the rimless wheel; see `analysis`)."""
        return self.analysis("atlas")

    @property
    def design(self) -> Any:
        """Its design tool (rimless.design for the rimless wheel; see `analysis`)."""
        return self.analysis("design")


def _analysis(w: Walker, kind: str) -> Any:
    """The analysis `kind` of the walker `w`: its own, its map's target's, or the one over the
    protocol; made once for the library's walkers (a walker made otherwise, e.g. by
    dataclasses.replace, gets its own each time)."""
    if w.name in walkers() and w is walker(w.name):
        return _library_analysis(w.name, kind)
    return _find(w, kind)


@functools.cache
def _library_analysis(name: str, kind: str) -> Any:
    return _find(walker(name), kind)


def _find(w: Walker, kind: str) -> Any:
    name = w.name
    fast_path, over_the_protocol = ANALYSES[kind]
    if w.capabilities.get(kind, False):
        return fast_path()
    if w.reduction is not None:
        try:
            target = walker(w.reduction.target).analysis(kind)
        except ValueError:   # the target has none: the walker's own inputs may still have one
            pass
        else:
            return _through_map.analysis(name, kind, target, w.reduction)
    if w.inputs:
        return over_the_protocol(w)
    raise ValueError(f"the walker {name!r} has no {kind} analysis: no capability {kind!r}, no parameter map to a "
                     f"walker with one, and no inputs to map or design over")


def walker(name: str = DEFAULT_WALKER) -> Walker:
    """One walker of the library, by name.

    Parameters
    ----------
    name : str
        One of `walkers` (default: the rimless wheel).

    Returns
    -------
    Walker
        Its table, parameter class, functions, protocol and analyses.

    Raises
    ------
    TypeError
        If name is not a string.
    ValueError
        If the library holds no walker of that name (the message lists them).

    See Also
    --------
    walkers : The names.
    rimless.Params : The rimless wheel's parameter class.

    Examples
    --------
    >>> import rimless
    >>> w = rimless.walker("rimless_wheel")
    >>> w.variants, [p["name"] for p in w.parameters], w.inputs
    (('nonlinear', 'linear'), ['M', 'l', 'g', 'alpha', 'phi', 'd'], ('u0', 't_set'))
    >>> w.functions["qbar"](1.0, 0.1) == rimless.analytic.qbar(1.0, 0.1)
    True
    """
    return _bound(_walkers.walker(name).name)


@functools.cache
def _bound(name: str) -> Walker:
    """The registry's walker of a name it checked, with its analyses bound: the same fields, built once."""
    core = _walkers.walker(name)
    return Walker(**{f: getattr(core, f) for f in core.__dataclass_fields__})
