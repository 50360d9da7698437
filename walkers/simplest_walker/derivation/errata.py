"""The simplest walker's errata: Garcia, Chatterjee, Ruina & Coleman's (1998) Table 1 against the
derivation's small-slope law of the period-one gaits, theta* = Theta0 gamma^(1/3) + Theta1 gamma + ...

theta* is the stance angle at heelstrike (the post-heelstrike state's theta). The table's values are
transcribed here, the one place of the derivation that holds them (as paper.py holds the printed
equations; verify/two_legged_scipy.GARCIA_TABLE1 is the independent SciPy model's own copy, which
reads nothing of the derivation). What is derived from the walker's results (outputs.results:
flow, guard, heelstrike condition, reset, energy), and how:

- tau0, the leading-order step time, by SymPy: the flow and the reset linearised at the upright
  state (gamma -> 0) leave a period-one gait of free amplitude only where the linear step map on
  the guard has a fixed direction, a transcendental condition on tau solved to 30 digits (nsolve
  from the table's tau0; the short gait's is pi). Its null vector gives r = theta-dot- / theta-.
- Theta0, by SymPy series: the derived energy is conserved over the stance phase, so a period-one
  gait has E(reset(x-)) = E(x-); with theta- = -eps Theta, theta-dot- = r theta-, gamma = eps^3, the
  first non-vanishing order of that balance (eps^4) fixes Theta.
- Theta1 is the next order of the same expansion, which this module does not carry out in closed
  form. It is computed numerically from the derived equations: their period-one gaits at
  gamma = 10^-4 ... 10^-6 (Newton on the step map, DOP853 at rtol 1e-13 over the lambdified derived
  flow, guard and reset), and the intercept of (theta*/gamma^(1/3) - Theta0) / gamma^(2/3) =
  Theta1 + Theta2 gamma^(2/3) + Theta3 gamma^(4/3) + ... (the series has only these powers: the
  model is odd in (theta, phi, gamma)) by a polynomial fit; its uncertainty is the change of the
  intercept from degree 2 to degree 3. So Theta1's counterexample comes from that numeric
  extrapolation, not from a closed form.

A printed value that differs from the derived one by more than the table's printed resolution plus
the derived value's uncertainty is an erratum.
"""
from __future__ import annotations

import functools
import math

import numpy as np
import sympy as sp

from derivations.comparison import DIGITS
from walkers.simplest_walker.derivation.symbols import STATE, gamma, phi, phid, thd, theta

# Garcia et al. (1998), Appendix A.2, Table 1, as printed (to six decimals): the asymptotic
# period-one gaits. Source as read: the table as reproduced with its caption in a public
# reimplementation of the paper.
PRINTED_TABLE1 = {
    "short": {"tau0": "pi", "Theta0": "0.943976", "Theta1": "-0.264561"},
    "long": {"tau0": "3.812092", "Theta0": "0.970956", "Theta1": "-0.270837"},
}
PRINTED_RESOLUTION = 5e-7      # half a unit of the sixth decimal
# The slopes of the extrapolation of Theta1 (small enough that the series converges fast, large
# enough that theta*, resolved to about 1e-15, leaves (theta*/eps - Theta0)/eps^2 good to 1e-10).
SLOPES = tuple(10.0 ** -(4 + k / 2) for k in range(5))
RTOL, ATOL = 1e-13, 1e-16      # DOP853's tolerances on the step (theta* ~ 1e-2 .. 5e-2 here)
NEWTON_TOL = 1e-10             # |dx| / |x| where Newton has converged to the step's rounding
RESCUE_STEPS = 3
# Digits written to errata.json: a derived value and the miss to 7 (their uncertainty is 1e-7 to
# 2e-6), the gait and the law to 9 (theta* is resolved to about 1e-13).
SIGNIFICANT = 7

eps, Theta = sp.symbols("epsilon Theta", positive=True)


@functools.cache
def _results() -> dict[str, sp.Expr]:
    from walkers.simplest_walker.derivation.outputs import results
    return {r.name: r.exact for r in results()}


def _on_guard(expr):
    """`expr` at a pre-heelstrike state on the guard (phi = 2 theta, the guard's root in phi)."""
    (root,) = sp.solve(_results()["guard"], phi)
    return expr.subs(phi, root)


@functools.cache
def leading_order(gait: str) -> dict[str, sp.Float]:
    """tau0, r = theta-dot-/theta- and Theta0 of `gait` ("short" or "long"), from the linearised
    step map and the energy balance (module docstring)."""
    x = sp.Matrix(STATE)
    upright = {gamma: 0, **{s: 0 for s in STATE}}
    a = sp.Matrix(_results()["flow"]).jacobian(x).subs(upright)
    # The reset at a state on the guard, linearised; a pre-heelstrike state on the guard is
    # q = (theta, thd, 2 theta, phid): x- = Q q.
    pre = sp.Matrix([theta, thd, _on_guard(phi), phid])
    q = sp.Matrix([theta, thd, phid])
    reset_on_guard = sp.Matrix(_results()["reset"]).subs(phi, pre[2])
    r0 = reset_on_guard.jacobian(q).subs(upright)
    big_q = pre.jacobian(q)
    tau = sp.Symbol("tau", positive=True)
    # One step from x- = Q q: reset, then the linear flow for tau; a period-one gait returns to Q q.
    k = (a * tau).exp().applyfunc(sp.expand_complex) * r0 - big_q      # real: tau is
    minors = [k.extract([i for i in range(4) if i != skip], [0, 1, 2]).det(method="berkowitz") for skip in range(4)]
    # The first minor that is not identically zero (at a generic tau), as the condition on tau.
    condition = next(m for m in minors if abs(m.subs(tau, sp.Rational(5, 4)).evalf(DIGITS)) > 1e-10)
    start = sp.Float(sp.pi.evalf(DIGITS) if PRINTED_TABLE1[gait]["tau0"] == "pi" else PRINTED_TABLE1[gait]["tau0"], DIGITS)
    tau0 = sp.nsolve(condition, tau, start, prec=DIGITS)
    if abs(tau0 - start) > 0.1:
        raise RuntimeError(f"{gait}: tau0 = {tau0} is not the gait near the table's {start}")
    at_root = k.subs(tau, tau0).evalf(DIGITS)
    if max(abs(m.subs(tau, tau0).evalf(DIGITS)) for m in minors) > 1e-20:
        raise RuntimeError(f"{gait}: the linear step map has no fixed direction at tau0 = {tau0}")
    # Its null vector (theta, thd, phid) with theta = 1.
    null = sp.Matrix(at_root[:, 1:]).solve_least_squares(-at_root[:, 0])
    r = null[0]
    # The energy balance of a period-one gait at theta- = -eps Theta, thd- = r theta-, gamma = eps^3.
    energy = _results()["energy"]
    after = reset_on_guard.subs({theta: -eps * Theta, thd: -r * eps * Theta, phid: 0})
    before = {theta: -eps * Theta, thd: -r * eps * Theta}
    balance = (energy.subs({theta: after[0], thd: after[1]}) - energy.subs(before)).subs(gamma, eps**3)
    series = sp.expand(sp.series(balance, eps, 0, 6).removeO())
    first = next(n for n in range(6) if sp.simplify(series.coeff(eps, n)) != 0)
    roots = [s for s in sp.solve(series.coeff(eps, first), Theta) if s.is_positive]
    if len(roots) != 1:
        raise RuntimeError(f"{gait}: the energy balance at order eps^{first} has positive roots {roots}")
    return {"tau0": tau0, "r": r, "Theta0": sp.N(roots[0], DIGITS), "order": first}


@functools.cache
def _numeric():
    """The derived flow, guard, heelstrike condition and reset as NumPy functions of (gamma, x)."""
    args = (gamma, *STATE)
    f = sp.lambdify(args, list(_results()["flow"]), "math")
    h = sp.lambdify(args, _results()["guard"], "math")
    c = sp.lambdify(args, _results()["heelstrike_condition"], "math")
    reset = sp.lambdify(args, list(_results()["reset"]), "math")
    return f, h, c, reset


def _step(slope: float, x_plus: np.ndarray, horizon: float) -> np.ndarray:
    """The post-heelstrike state after one step from x_plus: the flow to the first zero of the guard
    where the heelstrike condition holds (not the swing foot's scuff at mid-stance), then the reset."""
    from scipy.integrate import solve_ivp
    f, h, c, reset = _numeric()

    def guard(t, x):
        return h(slope, *x)
    sol = solve_ivp(lambda t, x: f(slope, *x), (0.0, horizon), x_plus, method="DOP853", rtol=RTOL, atol=ATOL,
                    events=guard, dense_output=True)
    for t_event, x_event in zip(sol.t_events[0], sol.y_events[0]):
        if t_event > 1e-6 and c(slope, *x_event) > 0:
            return np.array(reset(slope, *x_event), dtype=float)
    raise RuntimeError(f"no heelstrike within {horizon} from {x_plus} at gamma = {slope}")


def _gait(slope: float, guess: np.ndarray, horizon: float) -> np.ndarray:
    """The period-one post-heelstrike state near `guess`, by Newton on the step map (central
    differences, steps scaled to the state). Near gamma = 0 the gaits are nearly a family (the
    Jacobian's condition number reaches 1e5 at gamma = 1e-6), so the iterates settle into the
    step's rounding scatter: after |dx| < NEWTON_TOL |x|, RESCUE_STEPS more, and the iterate of the
    smallest residual."""
    x = np.array(guess, dtype=float)
    tail: list[tuple[float, np.ndarray]] = []
    for _ in range(40):
        residual = _step(slope, x, horizon) - x
        jacobian = np.empty((4, 4))
        for j in range(4):
            d = np.zeros(4)
            d[j] = 1e-6 * max(abs(x[j]), 1e-3)
            jacobian[:, j] = ((_step(slope, x + d, horizon) - (x + d)) - (_step(slope, x - d, horizon) - (x - d))) / (
                2 * d[j])
        dx = np.linalg.solve(jacobian, -residual)
        if tail or np.max(np.abs(dx)) < NEWTON_TOL * np.max(np.abs(x)):
            tail.append((float(np.max(np.abs(residual))), x))
            if len(tail) > RESCUE_STEPS:
                return min(tail, key=lambda pair: pair[0])[1]
        x = x + dx
    raise RuntimeError(f"Newton did not converge at gamma = {slope} from {guess}")


@functools.cache
def small_slope_law(gait: str) -> dict:
    """Theta0 (derived), and Theta1 with its uncertainty (extrapolated), of `gait`, with the gaits
    the extrapolation used."""
    lead = leading_order(gait)
    theta0, r, tau0 = float(lead["Theta0"]), float(lead["r"]), float(lead["tau0"])
    _, _, _, reset = _numeric()
    states, guess, previous = [], None, 1.0
    for slope in SLOPES:
        e = slope ** (1 / 3)
        if guess is None:      # the leading-order gait: theta- = -eps Theta0, thd- = r theta-, on the guard
            pre = (-e * theta0, -r * e * theta0, -2 * e * theta0, 0.0)
            guess = np.array(reset(slope, *pre), dtype=float)
        else:                  # the previous gait, scaled by eps
            guess = guess * e / previous
        x = _gait(slope, guess, 2 * tau0)
        states.append(x)
        guess, previous = x, e
    eps2 = np.array([s ** (2 / 3) for s in SLOPES])
    y = np.array([(x[0] / s ** (1 / 3) - theta0) / s ** (2 / 3) for x, s in zip(states, SLOPES)])
    # The intercept by polynomials of degree 1 to 3 in gamma^(2/3), over all the slopes and over all
    # but the largest or the smallest: the value of degree 2 over all, the spread of all as its
    # uncertainty (it covers both the truncated series and the gaits' rounding scatter).
    fits = [float(np.polynomial.polynomial.polyfit(eps2[part], y[part], deg)[0])
            for deg in (1, 2, 3) for part in (slice(None), slice(None, -1), slice(1, None))]
    return {"Theta0": theta0, "tau0": tau0, "Theta1": fits[3], "Theta1_uncertainty": max(fits) - min(fits),
            "slopes": SLOPES, "theta_star": [float(x[0]) for x in states]}


def _g(value: float, digits: int = SIGNIFICANT) -> str:
    return f"{value:.{digits}g}"


def _up(value: float) -> str:
    """An uncertainty to one significant digit, rounded up."""
    exponent = math.floor(math.log10(value))
    return f"{math.ceil(value / 10.0 ** exponent) * 10.0 ** exponent:.0e}"


def errata() -> list[dict]:
    """Each value of Table 1 that the derivation contradicts, with its counterexample: the gait at
    the smallest slope, where the printed law misses theta* by (miss / gamma, which tends to
    Theta1 - printed Theta1, not 0)."""
    out = []
    for gait, row in PRINTED_TABLE1.items():
        law = small_slope_law(gait)
        derived = {"tau0": (law["tau0"], 0.0), "Theta0": (law["Theta0"], 0.0),
                   "Theta1": (law["Theta1"], law["Theta1_uncertainty"])}
        for name, printed_text in row.items():
            printed = math.pi if printed_text == "pi" else float(printed_text)
            value, uncertainty = derived[name]
            if abs(printed - value) <= PRINTED_RESOLUTION + uncertainty:
                continue
            slope, theta_star = law["slopes"][-1], law["theta_star"][-1]
            printed_law = float(row["Theta0"]) * slope ** (1 / 3) + float(row["Theta1"]) * slope
            out.append({
                "equation": "Table 1 (Appendix A.2)",
                "result": f"{gait} gait {name}",
                "kind": "table value",
                "source": "Garcia, Chatterjee, Ruina & Coleman (1998), The simplest walking model",
                "printed": printed_text,
                "derived": _g(value),
                "uncertainty": _up(uncertainty) if uncertainty > 0 else "0",
                "method": ("SymPy: the linearised step map and the energy balance" if name != "Theta1" else
                           "extrapolated from the derived model's gaits (module walkers/simplest_walker/derivation/"
                           "errata.py), not a closed form"),
                **({"slopes": [_g(s) for s in law["slopes"]]} if name == "Theta1" else {}),
                "counterexample": {"gamma": _g(slope), "theta*": _g(theta_star, 9),
                                   "printed law": _g(printed_law, 9),
                                   "(theta* - printed law) / gamma": _g((theta_star - printed_law) / slope)},
            })
    return out
