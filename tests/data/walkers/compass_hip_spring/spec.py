"""Which CasADi Functions codegen builds for the hip-spring compass gait from
generated/compass_hip_spring/derived.json: wiring only, no formulas. No closed forms, so no
analytic Function and no margin: its hybrid model goes to the generic n-state simulator.
"""
from __future__ import annotations

# The state, in walker.toml's order: every dynamics Function takes (parameters, state).
STATE = ("theta_st", "theta_sw", "thd_st", "thd_sw")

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

# Its generated step map (codegen/step_map_route.py, for the chaos analyses), as compass_gait's:
# the stance angle whose passing +-pi/2 before a heelstrike is a fall, its sign when the walker
# falls forward, and the search's DOP853 step in samples.
STEP_MAP = {"stance": "theta_st", "forward_sign": 1, "stride": 2}
