"""The compass gait's symbols: Goswami's parameters (m, m_h, a, b, g, phi) and Drake's state names.

Every derivation builds its expressions from these objects only, so a result's input list is
always a subset of the names below, in the order given by `ordered_inputs`.

The state x = (theta_st, theta_sw, thd_st, thd_sw) is Drake's CompassGaitContinuousState
(stance, swing, stancedot, swingdot). The walker walks downhill in +x (x horizontal, y vertical
up); the ground descends at the slope phi > 0 in +x. Each angle is that of a leg's foot-to-hip
direction, measured from the vertical (up), positive towards +x (the walking direction):

    hip = stance foot + l (sin theta_st, cos theta_st)
    swing foot = hip - l (sin theta_sw, cos theta_sw)

so the stance leg's angle grows during a step, and at heelstrike the stance (trailing) leg has
theta_st = phi + alpha/2 and the swing (leading) leg theta_sw = phi - alpha/2, alpha the angle
between the legs (the slope normal is at angle +phi).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sp

# Model parameters, from the walker's table (walkers/compass_gait/walker.toml), the one place a
# parameter is defined.
WALKER = tomllib.loads((Path(__file__).resolve().parent.parent / "walker.toml").read_text(encoding="utf-8"))
_SIGNS = {"positive": {"positive": True}, "nonnegative": {"nonnegative": True}, "real": {"real": True}}
PARAMETER_SYMBOLS = {row["name"]: sp.Symbol(row["name"], **_SIGNS[row["sign"]]) for row in WALKER["parameters"]}
m = PARAMETER_SYMBOLS["m"]        # each leg's point mass [kg]
m_h = PARAMETER_SYMBOLS["m_h"]    # hip mass [kg]
a = PARAMETER_SYMBOLS["a"]        # foot to leg mass [m]
b = PARAMETER_SYMBOLS["b"]        # leg mass to hip [m]
g = PARAMETER_SYMBOLS["g"]        # gravity [m/s^2]
phi = PARAMETER_SYMBOLS["phi"]    # slope [rad]
# The leg length is not a parameter of its own: Goswami's l = a + b.
l = a + b

# The state, in walker.toml's order (Drake's stance, swing, stancedot, swingdot).
theta_st, theta_sw, thd_st, thd_sw = (sp.Symbol(name, real=True) for name in WALKER["state"])
STATE = (theta_st, theta_sw, thd_st, thd_sw)
# The time since a step's start [s]: the argument of the linearised walker's closed-form flow (linear.py).
t = sp.Symbol("t", real=True)
# The linearised walker's intermediate quantities (linear.py), each bound in generated code to the
# result of the same name prefixed "linear_": K = M0^-1 G's entries, its eigenvalues mu_p > 0 > mu_m
# and the frequencies omega_1 = sqrt(mu_p), omega_2 = sqrt(-mu_m).
K_11, K_12, K_21, K_22 = (sp.Symbol(f"K_{i}{j}", real=True) for i in (1, 2) for j in (1, 2))
mu_p = sp.Symbol("mu_p", positive=True)
mu_m = sp.Symbol("mu_m", negative=True)
omega_1, omega_2 = sp.Symbol("omega_1", positive=True), sp.Symbol("omega_2", positive=True)
LINEAR_INTERMEDIATES = (K_11, K_12, K_21, K_22, mu_p, mu_m, omega_1, omega_2)

# (symbol, unit, meaning, default or None where a parameter file must give it), in the table's order.
PARAMETER_TABLE = tuple((PARAMETER_SYMBOLS[row["name"]], row["unit"], row["meaning"], row.get("default"))
                        for row in WALKER["parameters"])
PARAMETERS = tuple(row[0] for row in PARAMETER_TABLE)
INPUT_ORDER = (*PARAMETERS, *STATE, t, *LINEAR_INTERMEDIATES)


def ordered_inputs(expr: sp.Basic) -> list[sp.Symbol]:
    """The free symbols of `expr` in the fixed project order (never set order)."""
    free = expr.free_symbols
    unknown = sorted(str(x) for x in free if x not in INPUT_ORDER)
    if unknown:
        raise ValueError(f"expression has symbols outside the project's alphabet: {unknown}")
    return [x for x in INPUT_ORDER if x in free]
