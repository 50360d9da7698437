"""Which CasADi Functions codegen builds for the compass gait from generated/compass_gait/derived.json: wiring only,
no formulas. The walker has no closed forms, so no analytic Function and no margin: its hybrid
model (flow, guard, heelstrike condition, reset, energy) goes to the generic n-state simulator.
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
    # The linearised walker (derivation/linear.py; walker.toml's variant "linear"): its flow A x and
    # its closed-form flow (x0, t) -> e^{At} x0, which the n-state simulator runs in place of CVODES.
    ("linear_flow", STATE),
    ("linear_flow_closed_form", (*STATE, "t")),
)

INPUT_UNITS: dict[str, str] = {}
VALUE_UNITS: dict[str, tuple[str, ...]] = {}

# The generated step map (codegen/step_map_route.py): the stance leg's angle and its sign when the
# walker falls forward (theta_st, from the vertical, grows as it walks downhill).
# The search's DOP853 steps are `stride` samples long (0.05 s: at 0.1 s the step map missed CVODES by
# 2.5e-9, at 0.05 s by 5e-12).
STEP_MAP = {"stance": "theta_st", "forward_sign": 1, "stride": 2}
