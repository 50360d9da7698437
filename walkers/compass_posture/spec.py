"""Which CasADi Functions codegen would build for the constrained compass biped: wiring only, no formulas.

No closed form is wired (the wheel's reach it through the proved map), so no analytic Function
and no margin. The dynamics are the zero dynamics (state (theta, thd), ankle torque u), the full
two-degree-of-freedom model (its four states, u and the hip torque), and the `full` variant's
closed loop that rimless's n-state simulator runs (rimless/_posture.py).
"""
from __future__ import annotations

STATE = ("theta", "thd")
FULL_STATE = ("theta_st", "theta_sw", "thd_st", "thd_sw")

ANALYTIC = ()
MARGINS = ()

DYNAMICS = (
    ("zero_dynamics", (*STATE, "u")),
    ("zero_dynamics_linear", (*STATE, "u")),
    ("hip_torque", (*STATE, "u")),
    ("guard", STATE),
    ("reset", STATE),
    ("full_flow", (*FULL_STATE, "u", "tau_hip")),
    ("full_guard", FULL_STATE),
    ("full_reset", FULL_STATE),
    # The `full` variant (derivation/full.py): the closed loop with the computed hip torque (gains
    # Kp, Kd), its heelstrike condition, the passive-hip reset, and what the reduction does not see.
    ("closed_loop_flow", (*FULL_STATE, "u", "Kp", "Kd")),
    ("closed_loop_hip_torque", (*FULL_STATE, "u", "Kp", "Kd")),
    ("full_heelstrike_condition", FULL_STATE),
    ("full_reset_passive", FULL_STATE),
    ("full_hip_impulse", FULL_STATE),
    ("ground_reaction", (*FULL_STATE, "thdd_st", "thdd_sw")),
    ("swing_foot_height", FULL_STATE),
    # The equivalent rimless wheel (M, l, g, alpha, phi, omega, theta0), a function of the
    # parameters alone: rimless binds the wheel's closed forms to this walker through it.
    ("rimless_wheel_map", ()),
)

INPUT_UNITS: dict[str, str] = {"u": "N m", "tau_hip": "N m", "Kp": "1/s^2", "Kd": "1/s",
                               "thdd_st": "rad/s^2", "thdd_sw": "rad/s^2"}
VALUE_UNITS: dict[str, tuple[str, ...]] = {}
