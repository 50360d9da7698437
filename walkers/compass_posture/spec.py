"""Which CasADi Functions codegen would build for the constrained compass biped: wiring only, no formulas.

No closed form is wired yet (the wheel's reach it through the proved map, a later item), so no
analytic Function and no margin. The dynamics are the zero dynamics (state (theta, thd), ankle
torque u) and the full two-degree-of-freedom model (its four states, u and the hip torque).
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
    # The equivalent rimless wheel (M, l, g, alpha, phi, omega, theta0), a function of the
    # parameters alone: rimless binds the wheel's closed forms to this walker through it.
    ("rimless_wheel_map", ()),
)

INPUT_UNITS: dict[str, str] = {"u": "N m", "tau_hip": "N m"}
VALUE_UNITS: dict[str, tuple[str, ...]] = {}
