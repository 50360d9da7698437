"""The hip-spring compass gait's symbols: the compass gait's parameters (m, m_h, a, b, g, phi), the
spring's stiffness k and the compass gait's state names.

The state x = (theta_st, theta_sw, thd_st, thd_sw) is walkers/compass_gait's: each angle that of a
leg's foot-to-hip direction from the vertical (up), positive towards +x (downhill, the walking
direction), so that hip = stance foot + l (sin theta_st, cos theta_st) and
swing foot = hip - l (sin theta_sw, cos theta_sw).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sp

# Model parameters, from the walker's table (walker.toml), the one place a parameter is defined;
# each row's sign is its symbol's assumption.
WALKER = tomllib.loads((Path(__file__).resolve().parent.parent / "walker.toml").read_text(encoding="utf-8"))
_SIGNS = {"positive": {"positive": True}, "nonnegative": {"nonnegative": True}, "real": {"real": True}}
PARAMETER_SYMBOLS = {row["name"]: sp.Symbol(row["name"], **_SIGNS[row["sign"]]) for row in WALKER["parameters"]}
m = PARAMETER_SYMBOLS["m"]        # each leg's point mass [kg]
m_h = PARAMETER_SYMBOLS["m_h"]    # hip mass [kg]
a = PARAMETER_SYMBOLS["a"]        # foot to leg mass [m]
b = PARAMETER_SYMBOLS["b"]        # leg mass to hip [m]
g = PARAMETER_SYMBOLS["g"]        # gravity [m/s^2]
phi = PARAMETER_SYMBOLS["phi"]    # slope [rad]
k = PARAMETER_SYMBOLS["k"]        # hip spring's stiffness [N m/rad]
# The leg length is not a parameter of its own: Goswami's l = a + b.
l = a + b

# The state, in walker.toml's order.
theta_st, theta_sw, thd_st, thd_sw = (sp.Symbol(name, real=True) for name in WALKER["state"])
STATE = (theta_st, theta_sw, thd_st, thd_sw)

# (symbol, unit, meaning, default or None where a parameter file must give it), in the table's order.
PARAMETER_TABLE = tuple((PARAMETER_SYMBOLS[row["name"]], row["unit"], row["meaning"], row.get("default"))
                        for row in WALKER["parameters"])
PARAMETERS = tuple(row[0] for row in PARAMETER_TABLE)
INPUT_ORDER = (*PARAMETERS, *STATE)


def ordered_inputs(expr: sp.Basic) -> list[sp.Symbol]:
    """The free symbols of `expr` in the fixed project order (never set order)."""
    free = expr.free_symbols
    unknown = sorted(str(x) for x in free if x not in INPUT_ORDER)
    if unknown:
        raise ValueError(f"expression has symbols outside the project's alphabet: {unknown}")
    return [x for x in INPUT_ORDER if x in free]
