"""Which CasADi Functions codegen builds for the semi-passive compass gait from
generated/semi_passive_compass/derived.json: wiring only, no formulas. No closed forms of the
wheel's kind, so no analytic Function and no margin: its hybrid model goes to the generic n-state
simulator, and the linear walker's closed-form step and transition to rimless and to C users.
"""
from __future__ import annotations

# The state, in walker.toml's order: every dynamics Function takes (state, inputs, parameters).
STATE = ("theta_st", "theta_sw", "thd_st", "thd_sw")

ANALYTIC = ()
MARGINS = ()

# Dynamics handed to the hybrid simulator as serialised CasADi Functions: the flows take the ankle
# torque u after the state (the n-state simulator's flow inputs).
DYNAMICS = (
    ("flow", (*STATE, "u")),
    ("guard", STATE),
    ("heelstrike_condition", STATE),
    ("reset", STATE),
    ("energy", STATE),
    # The linearised walker (derivation/linear.py; walker.toml's variant "linear"): its flow A x + B u
    # and its closed-form flow (x0, t, u) -> e^{At} x0 + Gamma(t) u, which the n-state simulator runs
    # in place of CVODES.
    ("linear_flow", (*STATE, "u")),
    ("linear_flow_closed_form", (*STATE, "t", "u")),
    # The paper's method on two degrees of freedom: the linear step's pre-heelstrike state and the
    # transition of the state error over the step (16 entries, row by row), in closed form, as
    # functions of the post-heelstrike state, the torque u0, its duration t_set and the free flow's
    # duration tau to the heelstrike.
    ("linear_pre_impact", (*STATE, "u0", "t_set", "tau")),
    ("linear_transition", (*STATE, "u0", "t_set", "tau")),
)

INPUT_UNITS: dict[str, str] = {"u": "N m", "u0": "N m", "t_set": "s", "tau": "s", "t": "s"}
VALUE_UNITS: dict[str, tuple[str, ...]] = {}
