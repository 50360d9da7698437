"""What a walker's spec (walkers/<name>/spec.py) says of one generated function: wiring only.

Each spec names the derived results a function outputs, its scalar inputs after the parameters,
the scope of validity conditions its status reports, and any input bound to another result.
"""
from __future__ import annotations

import dataclasses


@dataclasses.dataclass(frozen=True)
class FunctionSpec:
    name: str
    outputs: tuple[str, ...]            # derived results, concatenated into the value output
    inputs: tuple[str, ...]             # scalar inputs after the parameters
    scope: str                          # "parameters", "gait", "nonlinear_gait" or "step": which conditions set the status
    doc: str
    gradient_of: str = ""               # value = ∂(this result)/∂(inputs), by CasADi AD
    bind: tuple[tuple[str, str], ...] = ()  # extra input bindings (symbol -> result)
    value_names: tuple[str, ...] = ()   # names of the value components (defaults to outputs)
    root_of: str = ""                   # the value is a root of this result: verified to rounding
