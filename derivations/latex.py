"""The report's LaTeX for SymPy expressions, in the paper's symbols (used by generate and errata)."""
from __future__ import annotations

import sympy as sp

LATEX_NAMES = {
    "M": "M", "l": "l", "g": "g", "alpha": r"\alpha", "phi": r"\phi", "u0": "u_0",
    "t_set": r"T_{\mathrm{set}}", "thd_minus": r"\dot\theta^-_{\mathrm{eq}}", "T_star": "T^*",
    "w_torque_end": r"w\,x^*(T_{\mathrm{set}})",
    "lin_cosh": r"A_{\mathrm{lin}} + B_{\mathrm{lin}}", "lin_offset": r"C_{\mathrm{lin}}",
    "theta_torque_end": r"\theta(T_{\mathrm{set}})", "thd_torque_end": r"\dot\theta(T_{\mathrm{set}})",
    "thd_plus": r"\dot\theta^+_i", "d0": "d_0", "n_steps": "N",
    "theta": r"\theta", "thd": r"\dot\theta", "u": "u", "t": "t", "omega": r"\omega", "s": "s",
}


def to_latex(x) -> str:
    names = {sp.Symbol(k, **a): v for k, v in LATEX_NAMES.items()
             for a in ({}, {"positive": True}, {"real": True}, {"nonnegative": True})}
    if isinstance(x, tuple):
        return r"\left(" + ",\\; ".join(to_latex(e) for e in x) + r"\right)"
    return sp.latex(x, symbol_names=names, ln_notation=False)
