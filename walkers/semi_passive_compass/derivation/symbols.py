"""The semi-passive compass gait's symbols: compass_gait's parameters (m, m_h, a, b, g, phi) and
state (Drake's names), the ankle torque u, and the symbols of the linearised walker's closed forms.

The parameter and state symbols equal walkers/compass_gait's (same names, same assumptions), so
that the compass gait's Lagrangian, equations of motion, guard and impact are reused, not retyped;
an import-time check says so. Coordinates are compass_gait's (derivation/symbols.py there): each
leg's foot-to-hip direction from the vertical, positive towards +x, the walking direction downhill.

The ankle torque u [N m] is the torque of the ground on the stance leg, positive in the sense of
increasing theta_st: u > 0 pushes the stance leg forward (downhill). Its generalised force in
(theta_st, theta_sw) is (u, 0) (model.generalised_force). The inputs of a step are Asano's: u = u0
for 0 <= t < T_set after each heelstrike, u = 0 after (walker.toml [schedule]).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sp

from walkers.compass_gait.derivation import symbols as compass

WALKER = tomllib.loads((Path(__file__).resolve().parent.parent / "walker.toml").read_text(encoding="utf-8"))
_SIGNS = {"positive": {"positive": True}, "nonnegative": {"nonnegative": True}, "real": {"real": True}}
PARAMETER_SYMBOLS = {row["name"]: sp.Symbol(row["name"], **_SIGNS[row["sign"]]) for row in WALKER["parameters"]}
m = PARAMETER_SYMBOLS["m"]        # each leg's point mass [kg]
m_h = PARAMETER_SYMBOLS["m_h"]    # hip mass [kg]
a = PARAMETER_SYMBOLS["a"]        # foot to leg mass [m]
b = PARAMETER_SYMBOLS["b"]        # leg mass to hip [m]
g = PARAMETER_SYMBOLS["g"]        # gravity [m/s^2]
phi = PARAMETER_SYMBOLS["phi"]    # slope [rad]
l = a + b                         # Goswami's leg length (not a parameter)

theta_st, theta_sw, thd_st, thd_sw = (sp.Symbol(name, real=True) for name in WALKER["state"])
STATE = (theta_st, theta_sw, thd_st, thd_sw)
if PARAMETER_SYMBOLS != compass.PARAMETER_SYMBOLS or STATE != compass.STATE:
    raise RuntimeError("the parameters or the state differ from walkers/compass_gait's: its Lagrangian, guard "
                       "and impact cannot be reused")

# The ankle torque [N m]: the flow's input, between its state and its parameters.
u = sp.Symbol("u", real=True)
# The time since the start of a phase of constant input [s]: the closed-form flow's argument.
t = compass.t
# The linearised step's inputs (linear.py): the torque u0 [N m] held for t_set [s], then the free
# flow's duration tau [s] from T_set to the heelstrike.
u0 = sp.Symbol("u0", real=True)
t_set = sp.Symbol("t_set", nonnegative=True)
tau = sp.Symbol("tau", nonnegative=True)
# The linearised walker's intermediates, as compass_gait's (K = M0^-1 G's entries, its eigenvalues
# and frequencies), each bound in generated code to the result of the same name prefixed "linear_",
# and B = M0^-1 (1, 0)'s entries (the torque's acceleration per N m).
K_11, K_12, K_21, K_22, mu_p, mu_m, omega_1, omega_2 = compass.LINEAR_INTERMEDIATES
beta_st, beta_sw = (sp.Symbol(f"beta_{leg}", real=True) for leg in ("st", "sw"))
LINEAR_INTERMEDIATES = (*compass.LINEAR_INTERMEDIATES, beta_st, beta_sw)
# The linear step's pre-heelstrike state x- (linear.py: the closed-form flow over T_set with u0,
# then over tau with 0), bound in generated code to the results linear_pre_impact_<state>.
PRE_IMPACT = tuple(sp.Symbol(f"{s}_minus", real=True) for s in WALKER["state"])

PARAMETER_TABLE = tuple((PARAMETER_SYMBOLS[row["name"]], row["unit"], row["meaning"], row.get("default"))
                        for row in WALKER["parameters"])
PARAMETERS = tuple(row[0] for row in PARAMETER_TABLE)
INPUT_ORDER = (*PARAMETERS, *STATE, t, u, u0, t_set, tau, *LINEAR_INTERMEDIATES, *PRE_IMPACT)


def ordered_inputs(expr: sp.Basic) -> list[sp.Symbol]:
    """The free symbols of `expr` in the fixed project order (never set order)."""
    free = expr.free_symbols
    unknown = sorted(str(x) for x in free if x not in INPUT_ORDER)
    if unknown:
        raise ValueError(f"expression has symbols outside the project's alphabet: {unknown}")
    return [x for x in INPUT_ORDER if x in free]
