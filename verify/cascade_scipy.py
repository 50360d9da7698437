"""The independent side of the period-doubling cascade (issue #29): a period-N orbit of the
hand-typed SciPy models (verify/two_legged_scipy.py) by Newton on P^N(x) = x, and its
multipliers by central finite differences of P^N, so that a γ_k found by rimless.chaos is
checked by a route that shares neither its integrator, its equations nor its derivatives.
"""
from __future__ import annotations

import numpy as np

from verify import two_legged_scipy as models

# Central differences of P^N at this step: truncation h^2 |P'''| ~ 1e-12, rounding of P^N (its
# DOP853 at rtol 1e-13) over h ~ 1e-7 in the multipliers.
FD_STEP = 1e-6


def power(walker, x: np.ndarray, n: int, jacobian: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """P^n(x), with the product of the steps' variational Jacobians where asked."""
    m = np.eye(len(x)) if jacobian else None
    for _ in range(n):
        s = models.step(walker, x, jacobian=jacobian)
        x = s.x_plus
        if jacobian:
            m = s.jacobian @ m
    return x, m


def orbit(walker, x0, n: int, tol: float = 1e-12, max_iter: int = 20) -> np.ndarray:
    """A point of the period-n orbit near x0: Newton on P^n(x) - x with the variational Jacobian."""
    x = np.asarray(x0, dtype=float)
    for _ in range(max_iter):
        y, m = power(walker, x, n, True)
        r = y - x
        if np.max(np.abs(r)) < tol:
            return x
        x = x - np.linalg.lstsq(m - np.eye(len(x)), r, rcond=None)[0]
    raise models.GaitError(f"no period-{n} orbit near {np.asarray(x0).tolist()}")


def fd_multipliers(walker, x: np.ndarray, n: int, h: float = FD_STEP) -> np.ndarray:
    """Every eigenvalue of the central-difference Jacobian of P^n at x."""
    cols = []
    for j in range(len(x)):
        e = np.zeros(len(x))
        e[j] = h
        cols.append((power(walker, x + e, n, False)[0] - power(walker, x - e, n, False)[0]) / (2 * h))
    return np.linalg.eigvals(np.column_stack(cols))


def flip_margin(walker, x0, n: int) -> float:
    """(the real multiplier of the period-n orbit nearest -1) + 1, by finite differences."""
    x = orbit(walker, x0, n)
    values = fd_multipliers(walker, x, n)
    return float(np.real(values[np.argmin(np.abs(values + 1))]) + 1)
