"""The analyses of a walker proved to be another under a map of its parameters (its declared
`rimless._routes.ParameterMap`, capability ``reduces_to_<target>``: compass_posture is the rimless
wheel): the target's own analyses, each function taking the walker's params in place of the
target's. Torques and times are the walker's own, since the map keeps the inputs u0 and T_set
(walkers/compass_posture/derivation/reduction.py).

An analysis layer: it is handed the target's analysis module by the facade (rimless._facade) and
imports none itself; it imports nothing of rimless but the route's type.
"""
from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from types import ModuleType
from typing import Any

from rimless._routes import ParameterMap

__all__ = ["THROUGH_THE_MAP", "analysis"]

#: The functions of each analysis that a walker has through its map: those whose arguments
#: besides ``params`` are its inputs, which the map keeps. (The atlas' deadbeat_map is not: its
#: axis phi is a parameter of the target, not of the walker.)
THROUGH_THE_MAP = {"atlas": ("multiplier_map",), "design": ("optimize", "margins")}


def analysis(name: str, kind: str, target: Any, reduction: ParameterMap) -> ModuleType:
    """The analysis `kind` ("atlas" or "design") of the walker `name`: the functions of
    `THROUGH_THE_MAP` that the target's analysis `target` (a module, or an object with those
    methods) has, each at the target's params that `reduction` maps the walker's to."""
    module = ModuleType(f"rimless.walker({name!r}).{kind}",
                        f"The {kind} of {reduction.target!r} at the equivalent parameters of {name!r}: "
                        f"{', '.join(THROUGH_THE_MAP[kind])}.")
    for function in THROUGH_THE_MAP[kind]:
        if hasattr(target, function):
            setattr(module, function, _through(getattr(target, function), reduction))
    return module


def _through(function: Callable[..., Any], reduction: ParameterMap) -> Callable[..., Any]:
    """`function` of the target, its ``params`` argument (by position or keyword, None: the
    walker's defaults) the walker's, mapped to the target's."""
    signature = inspect.signature(function)
    if "params" not in signature.parameters:
        raise ValueError(f"{function.__name__} takes no params: it cannot run through a parameter map")

    @functools.wraps(function)
    def through(*args: Any, **keywords: Any) -> Any:
        bound = signature.bind(*args, **keywords)
        bound.apply_defaults()
        bound.arguments["params"] = reduction.params(bound.arguments["params"])
        return function(*bound.args, **bound.kwargs)

    through.__doc__ = (f"{function.__name__} of the walker {reduction.target!r} at the equivalent parameters "
                       f"of this walker (its params mapped by its declared ParameterMap).\n\n{function.__doc__ or ''}")
    return through
