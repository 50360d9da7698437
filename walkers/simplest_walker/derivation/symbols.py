"""The simplest walker's symbols: the slope gamma and Garcia's state, nondimensional (g = l = 1).

Every derivation builds its expressions from these objects only, so a result's input list is
always a subset of the names below, in the order given by `ordered_inputs`.

Garcia's coordinates: x along the slope in the walking direction (downhill), y along the slope
normal, gravity (sin gamma, -cos gamma). theta is the stance leg's angle from the slope normal,
positive when the hip is behind (uphill of) the stance foot, and phi the angle from the stance leg
to the swing leg (the swing leg's angle from the normal is theta - phi):

    hip = stance foot + (-sin theta, cos theta)
    swing foot = hip + (sin(theta - phi), -cos(theta - phi))

so theta decreases through a step (from about +0.2 to -0.2) and heelstrike is at phi = 2 theta.
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import sympy as sp

# Model parameter, from the walker's table (walkers/simplest_walker/walker.toml), the one place a
# parameter is defined.
WALKER = tomllib.loads((Path(__file__).resolve().parent.parent / "walker.toml").read_text(encoding="utf-8"))
_SIGNS = {"positive": {"positive": True}, "nonnegative": {"nonnegative": True}, "real": {"real": True}}
PARAMETER_SYMBOLS = {row["name"]: sp.Symbol(row["name"], **_SIGNS[row["sign"]]) for row in WALKER["parameters"]}
gamma = PARAMETER_SYMBOLS["gamma"]   # slope [rad]

# The state, in walker.toml's order (Garcia's theta, theta', phi, phi').
theta, thd, phi, phid = (sp.Symbol(name, real=True) for name in WALKER["state"])
STATE = (theta, thd, phi, phid)

# The ratio foot mass / hip mass of the model the derivation starts from; no result keeps it
# (each is its limit beta -> 0).
beta = sp.Symbol("beta", positive=True)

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
