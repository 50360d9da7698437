"""The constrained compass biped's symbols: Goswami's parameters with the impact posture alpha, the
zero dynamics' state (theta, thd), the full state of walkers/compass_gait and the two torques.

Coordinates are walkers/compass_gait's (Drake's CompassGaitContinuousState): x horizontal downhill,
y vertical up, each leg's foot-to-hip direction at an angle from the vertical, positive towards +x.
The slope normal is at angle +phi. The mirror constraint (model.constraint) reads, in these
coordinates, theta_sw - phi = -(theta_st - phi), i.e. theta_st + theta_sw - 2 phi = 0, and the zero
dynamics' coordinate is the stance angle theta = theta_st (so theta_sw = 2 phi - theta).

Torques, each positive in the sense of increasing angle (clockwise in x-y, the walking direction):
u the ankle torque of the ground on the stance leg (the wheel's u of Eq. (13)), tau_hip the torque
of the stance leg on the swing leg (its reaction acts on the stance leg). Positive tau_hip turns the
swing leg's foot-to-hip direction forward, which moves the swing foot backwards.

The parameter symbols equal walkers/compass_gait's (same names, same assumptions), so that the
compass gait's Lagrangian, equations of motion and impact are reused, not retyped; an import-time
check says so.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sp

from walkers.compass_gait.derivation import symbols as compass

WALKER = tomllib.loads((Path(__file__).resolve().parent.parent / "walker.toml").read_text(encoding="utf-8"))
_SIGNS = {"positive": {"positive": True}, "nonnegative": {"nonnegative": True}, "real": {"real": True}}
PARAMETER_SYMBOLS = {row["name"]: sp.Symbol(row["name"], **_SIGNS[row["sign"]]) for row in WALKER["parameters"]}
m = PARAMETER_SYMBOLS["m"]          # each leg's point mass [kg]
m_h = PARAMETER_SYMBOLS["m_h"]      # hip mass [kg]
a = PARAMETER_SYMBOLS["a"]          # foot to leg mass [m]
b = PARAMETER_SYMBOLS["b"]          # leg mass to hip [m]
g = PARAMETER_SYMBOLS["g"]          # gravity [m/s^2]
alpha = PARAMETER_SYMBOLS["alpha"]  # inter-leg angle at impact [rad]
phi = PARAMETER_SYMBOLS["phi"]      # slope [rad]
l = a + b                           # leg length, Goswami's l = a + b (not a parameter)

# The zero dynamics' state (walker.toml's `state`): the stance angle and its velocity.
theta, thd = (sp.Symbol(name, real=True) for name in WALKER["state"])
STATE = (theta, thd)
# The full two-degree-of-freedom state, the compass gait's own symbols.
theta_st, theta_sw, thd_st, thd_sw = compass.STATE
FULL_STATE = compass.STATE
# The ankle torque [N m] and the hip torque [N m].
u = sp.Symbol("u", real=True)
tau_hip = sp.Symbol("tau_hip", real=True)
# The gains of the hip's output-following law y'' = -Kp y - Kd y' [1/s^2, 1/s] (derivation/full.py):
# inputs of the closed-loop flow, not walker parameters.
Kp = sp.Symbol("Kp", real=True)
Kd = sp.Symbol("Kd", real=True)
# The stance accelerations, inputs of the ground reaction (derivation/full.py), which rimless
# evaluates at the closed-loop flow's accelerations.
thdd_st = sp.Symbol("thdd_st", real=True)
thdd_sw = sp.Symbol("thdd_sw", real=True)
# The pre-impact stance velocity, for impact ratios and momenta (never an input of a result).
thd_minus = sp.Symbol("thd_minus", real=True)

for _name in ("m", "m_h", "a", "b", "g", "phi"):
    if PARAMETER_SYMBOLS[_name] != compass.PARAMETER_SYMBOLS[_name]:
        raise RuntimeError(f"parameter {_name} differs from walkers/compass_gait's: its Lagrangian cannot be reused")

PARAMETER_TABLE = tuple((PARAMETER_SYMBOLS[row["name"]], row["unit"], row["meaning"], row.get("default"))
                        for row in WALKER["parameters"])
PARAMETERS = tuple(row[0] for row in PARAMETER_TABLE)
INPUT_ORDER = (*PARAMETERS, *STATE, *FULL_STATE, u, tau_hip, Kp, Kd, thdd_st, thdd_sw)


def ordered_inputs(expr: sp.Basic) -> list[sp.Symbol]:
    """The free symbols of `expr` in the fixed project order (never set order)."""
    free = expr.free_symbols
    unknown = sorted(str(x) for x in free if x not in INPUT_ORDER)
    if unknown:
        raise ValueError(f"expression has symbols outside the project's alphabet: {unknown}")
    return [x for x in INPUT_ORDER if x in free]
