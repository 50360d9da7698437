"""The rimless wheel's symbols: those of the paper, spelled the same way from SymPy through the C struct to the report.

Every derivation builds its expressions from these objects only, so a result's input list is
always a subset of the names below, in the order given by `ordered_inputs`.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sp

# Model parameters (run-time inputs of every generated function), from the walker's table
# (walkers/rimless_wheel/walker.toml), the one place a parameter is defined.
WALKER = tomllib.loads((Path(__file__).resolve().parent.parent / "walker.toml").read_text(encoding="utf-8"))
_SIGNS = {"positive": {"positive": True}, "nonnegative": {"nonnegative": True}, "real": {"real": True}}
PARAMETER_SYMBOLS = {row["name"]: sp.Symbol(row["name"], **_SIGNS[row["sign"]]) for row in WALKER["parameters"]}
M = PARAMETER_SYMBOLS["M"]          # total mass M = m_b + 2m [kg]
l = PARAMETER_SYMBOLS["l"]          # leg length [m]
g = PARAMETER_SYMBOLS["g"]          # gravity [m/s^2]
alpha = PARAMETER_SYMBOLS["alpha"]  # inter-leg angle [rad]
phi = PARAMETER_SYMBOLS["phi"]      # slope [rad]
# The spacing of the combined wheel's two contacts along the slope, which the paper does not give:
# optional, 0 for "not given" (the flight check then tests the total reaction, as the paper's model).
d = PARAMETER_SYMBOLS["d"]          # contact spacing [m]

# Control inputs of Eq. (16).
u0 = sp.Symbol("u0", real=True)            # feed-forward torque [N m]
t_set = sp.Symbol("t_set", nonnegative=True)  # settling time [s]

# Gait quantities used as intermediate symbols (bound to other results in derived.json).
thd_minus = sp.Symbol("thd_minus", positive=True)  # steady pre-impact velocity  θ̇⁻_eq
T_star = sp.Symbol("T_star", positive=True)        # steady step period T*
w_torque_end = sp.Symbol("w_torque_end", real=True)  # hyperbolic coordinate w x*(T_set)
# The nonlinear closed form (walkers/rimless_wheel/derivation/nonlinear.py): the linear torque-phase solution
# θ₀(t) = lin_offset + lin_cosh cosh(ωt) + (θ̇⁺/ω) sinh(ωt), and the perturbed state at T_set.
lin_cosh = sp.Symbol("lin_cosh", real=True)
lin_offset = sp.Symbol("lin_offset", real=True)
theta_torque_end = sp.Symbol("theta_torque_end", real=True)
thd_torque_end = sp.Symbol("thd_torque_end", real=True)

# Inputs of the step map and of the estimate of (51): any post-impact velocity θ̇⁺_i, the initial
# error Δθ̇⁺_0 and the number of steps averaged.
thd_plus = sp.Symbol("thd_plus", real=True)        # post-impact velocity θ̇⁺_i [rad/s]
d0 = sp.Symbol("d0", real=True)                    # initial velocity error Δθ̇⁺_0 [rad/s]
n_steps = sp.Symbol("n_steps", positive=True)      # steps averaged in (51)

# Stance state and torque, for the dynamics exported to the hybrid simulator.
theta = sp.Symbol("theta", real=True)
thd = sp.Symbol("thd", real=True)
u = sp.Symbol("u", real=True)
t = sp.Symbol("t", nonnegative=True)
s = sp.Symbol("s", nonnegative=True)

# ω := sqrt(g/l). Derivations work with ω and substitute it out before writing derived.json,
# so the generated functions take g and l, not ω.
omega = sp.Symbol("omega", positive=True)
OMEGA_VALUE = sp.sqrt(g / l)

# (symbol, unit, meaning, default or None where a parameter file must give it), in the table's order.
PARAMETER_TABLE = tuple((PARAMETER_SYMBOLS[row["name"]], row["unit"], row["meaning"], row.get("default"))
                        for row in WALKER["parameters"])
PARAMETERS = tuple(row[0] for row in PARAMETER_TABLE)
INPUT_ORDER = (*PARAMETERS, thd_plus, u0, t_set, d0, n_steps, thd_minus, T_star, w_torque_end, lin_cosh,
               lin_offset, theta_torque_end, thd_torque_end, theta, thd, u, t)


def ordered_inputs(expr: sp.Basic) -> list[sp.Symbol]:
    """The free symbols of `expr` in the fixed project order (never set order)."""
    free = expr.free_symbols
    unknown = sorted(str(x) for x in free if x not in INPUT_ORDER)
    if unknown:
        raise ValueError(f"expression has symbols outside the project's alphabet: {unknown}")
    return [x for x in INPUT_ORDER if x in free]


def eliminate_omega(expr: sp.Basic) -> sp.Basic:
    """Replace ω by sqrt(g/l) so that a result depends on the physical parameters only."""
    return expr.subs(omega, OMEGA_VALUE)
