"""This walker's independent check: verify/two_legged_scipy.py's CompassGait with its hip spring k,
the compass gait typed by hand (its Lagrangian, the spring's G term and the angular-momentum
impact derived on paper) and integrated by SciPy's DOP853 with the variational equations. It
reads nothing of this walker's derivation or of generated/.

Not read by derive or codegen: a walker folder's `reference.py` is the test suite's
(tests/test_walker_references.py).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from verify import two_legged_scipy as scipy_model

#: The variant the reference models.
MODEL = "passive"

_PARAMETERS = ("m", "m_h", "a", "b", "g", "phi", "k")


def sample(rng: np.random.Generator, n: int) -> list[tuple[dict[str, float], dict[str, float]]]:
    """n walkers near Goswami's (masses and leg split within 10 %, slopes 2.5-3.5 degrees) with a
    hip spring of 0 to 10 N m/rad, where the walker's seeded gait continues."""
    points = []
    for _ in range(n):
        a = float(rng.uniform(0.45, 0.55))
        points.append(({"m": float(rng.uniform(4.5, 5.5)), "m_h": float(rng.uniform(9, 11)), "a": a,
                        "b": 1.0 - a, "g": 9.81, "phi": float(np.radians(rng.uniform(2.5, 3.5))),
                        "k": float(rng.uniform(0.0, 10.0))}, {}))
    return points


def gait(params: Mapping[str, float], inputs: Mapping[str, float], guess: Sequence[float]) -> dict:
    """The reference's gait by Newton on its own step map from near `guess` (the walker's state order)."""
    walker = scipy_model.CompassGait(**{name: params[name] for name in _PARAMETERS})
    found = scipy_model.fixed_point(walker, guess)
    return {"state": tuple(found.state), "period": found.period, "eigenvalues": tuple(found.eigenvalues)}
