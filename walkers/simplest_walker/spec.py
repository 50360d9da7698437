"""Which CasADi Functions codegen builds for the simplest walker from generated/simplest_walker/derived.json: wiring only,
no formulas. The walker has no closed forms, so no analytic Function and no margin: its hybrid
model (flow, guard, heelstrike condition, reset, energy) goes to the generic n-state simulator.
"""
from __future__ import annotations

# The state, in walker.toml's order: every dynamics Function takes (parameters, state).
STATE = ("theta", "thd", "phi", "phid")

ANALYTIC = ()
MARGINS = ()

# Dynamics handed to the hybrid simulator as serialised CasADi Functions of the state.
DYNAMICS = (
    ("flow", STATE),
    ("guard", STATE),
    ("heelstrike_condition", STATE),
    ("reset", STATE),
    ("energy", STATE),
)

INPUT_UNITS: dict[str, str] = {}
VALUE_UNITS: dict[str, tuple[str, ...]] = {}

# The generated step map (codegen/step_map_route.py): the stance leg's angle and its sign when the
# walker falls forward (theta, from the slope normal, decreases as it walks).
# The search's DOP853 steps are `stride` samples long (0.2 time units: the route's table gives an end-state
# error of 2.5e-12 at 0.24 and 9e-14 at 0.16; measured, the step map agrees with CVODES to 6e-12).
STEP_MAP = {"stance": "theta", "forward_sign": -1, "stride": 8}
