"""The paper's equations as printed, transcribed symbol for symbol, misprints included.

This is the one file where a formula from the paper may appear. Nothing derives from it: the
tests and `derivations.errata` compare each derived result against its printed form, and every
disagreement becomes an erratum with a numeric counterexample. Do not correct anything here.

Section II writes the mass as m; it is the same point mass as Section III's M, so m = M here.
Symbols that the printed page uses but never defines (a misprint) are separate symbols below.
"""
from __future__ import annotations

import sympy as sp

from walkers.rimless_wheel.derivation.symbols import M, T_star, alpha, g, l, omega, phi, t_set, theta, thd_minus, u, u0

m = M
# Undefined symbols that appear on the printed page.
q_printed = sp.Symbol("q")   # Eq. (7) prints "mqlαφ"
a_printed = sp.Symbol("a")   # Eq. (49) prints "M a l" in the denominator
UNDEFINED = (q_printed, a_printed)
# Eq. (39) is printed in terms of θ*(T_set); it is compared with the derived θ*, so that the
# misprint in (36) is reported once, against (36).
theta_star_printed = sp.Symbol("theta_star_T")

_C = sp.cosh(omega * t_set)
_S = sp.sinh(omega * t_set)
_theta_minus_eq = phi + alpha / 2   # the printed (III.B) posture, used where the page writes θ⁻_eq


def _F_printed() -> sp.Expr:
    C2 = 2 * (_C - 1) * sp.sin(alpha) ** 2 + sp.cos(alpha) ** 2 * _S**2
    C1 = -2 * M * g * l * (alpha - 2 * phi) * sp.sin(alpha) ** 2 * sp.sinh(omega * t_set / 2) ** 2
    C0 = 2 * M**2 * g**2 * l**2 * alpha * phi * sp.sin(alpha) ** 2
    return C2 * u0**2 + C1 * u0 + C0


def _G_printed() -> sp.Expr:
    return (alpha**2 + 20 * alpha * phi + 4 * phi**2
            - (alpha**2 - 12 * alpha * phi + 4 * phi**2) * _C
            + 2 * (alpha + 2 * phi) ** 2 * sp.cos(2 * alpha) * sp.sinh(omega * t_set / 2) ** 2)


def _theta_star_printed() -> sp.Expr:
    return (1 / (M * g * l)) * ((u0 + M * g * l * (phi - alpha / 2)) * _C - u0
                                + thd_minus * M * omega * l**2 * u0 * sp.cos(alpha) * _S)


def _Q_printed() -> sp.Matrix:
    A = sp.Matrix([[0, 1], [omega**2, 0]])
    x_minus = sp.Matrix([_theta_minus_eq, thd_minus])
    p = sp.Matrix([[1, 0]])
    e_AT = sp.Matrix([[sp.cosh(omega * T_star), sp.sinh(omega * T_star) / omega],
                      [omega * sp.sinh(omega * T_star), sp.cosh(omega * T_star)]])
    return (sp.eye(2) - (A * x_minus * p) / (p * A * x_minus)[0]) * e_AT


# label -> printed right-hand side (a scalar, a tuple of scalars or a Matrix).
PRINTED: dict[str, object] = {
    "2": sp.cos(alpha) ** 2,                                                    # ε
    "4": 2 * m * g * l * sp.sin(alpha / 2) * sp.sin(phi),
    "5": m * g * l * (1 - theta**2 / 2),
    "7": m * q_printed * l * alpha * phi,
    "8": m * g * l * alpha * phi / sp.sin(alpha) ** 2,
    "10": m * g * l * alpha * phi / sp.sin(alpha) ** 2 - m * g * l / 2 * (phi + alpha / 2) ** 2,
    "11": (alpha / 2 * sp.tan(alpha / 2) ** 2, alpha / 2 * sp.cot(alpha / 2) ** 2),
    "12": (alpha / 2 * sp.tan(alpha / 2) ** 2, alpha / 2),
    "13": omega**2 * sp.sin(theta) + u / (M * l**2),
    "14": (sp.Matrix([[0, 1], [omega**2, 0]]), sp.Matrix([0, 1 / (M * l**2)])),
    "14 row 2": omega**2 * theta + u / (M * l**2),                               # second row of (14)
    "III.B impact": sp.cos(alpha),                                              # θ̇⁺ = cos α θ̇⁻
    "III.B posture": (phi - alpha / 2, phi + alpha / 2),                        # θ± = φ ∓ α/2
    "17": u0 / (M * omega**2 * l**2) * sp.Matrix([1 - _C, omega * _S]),
    "29": _Q_printed(),
    "31": sp.cosh(omega * T_star) - _theta_minus_eq * omega / thd_minus * sp.sinh(omega * T_star),
    "33": sp.cosh(omega * T_star) - _theta_minus_eq * omega / thd_minus * sp.sinh(omega * T_star),
    "34": sp.cos(alpha) + u0 * _S / (M * omega * l**2 * thd_minus),
    "36": _theta_star_printed(),
    "39": (theta_star_printed - (phi - alpha / 2)) * u0 + M * g * l * alpha * phi,
    "41": (u0 * sp.cos(alpha) * _S + sp.sqrt(_F_printed())) / (M * omega * l**2 * sp.sin(alpha) ** 2),
    "42": _F_printed(),
    "42 C2": 2 * (_C - 1) * sp.sin(alpha) ** 2 + sp.cos(alpha) ** 2 * _S**2,
    "42 C1": -2 * M * g * l * (alpha - 2 * phi) * sp.sin(alpha) ** 2 * sp.sinh(omega * t_set / 2) ** 2,
    "42 C0": 2 * M**2 * g**2 * l**2 * alpha * phi * sp.sin(alpha) ** 2,
    "43": M**2 * g**2 * l**2 * sp.sin(alpha) ** 2 * _G_printed() / (8 * (2 + sp.cos(alpha) ** 2 * (_C - 1))),
    "44": _G_printed(),
    "45": (-alpha**2 + 12 * alpha * phi - phi**2 + (alpha + 2 * phi) ** 2 * sp.cos(2 * alpha)) * omega * _S,
    "46": (alpha / 2 * sp.tan(alpha / 2) ** 2, alpha / 2 * sp.cot(alpha / 2) ** 2),
    "47": (u0 * _S + sp.cos(alpha) * sp.sqrt(_F_printed())) / (u0 * sp.cos(alpha) * _S + sp.sqrt(_F_printed())),
    "47 limits": (sp.cos(alpha), sp.cos(alpha)),
    "48": u0 * omega * sp.sin(alpha) / (sp.sqrt(2 * alpha * phi) * M * g * l),
    "49": sp.sin(alpha) * _S / (sp.sqrt(2 * alpha * phi) * M * a_printed * l),
}

# Claims in the running text, checked against the derivation by `derivations.errata`.
TEXT_CLAIMS: dict[str, str] = {
    "after 44": "G(T_set) monotonically increases from G(0) = 32 alpha phi",
    "after 46": "This [the range (46)] is included in Eq. (12)",
    "V.A, Fig. 4 text": "Fig. 4 shows ... where T_set = 0.1 [s], u0 = 1.0 [s] and phi = 0.1 [rad]",
}
