"""This walker's independent check: verify/semi_passive_compass_scipy.py, the compass gait of
verify/two_legged_scipy.py (typed by hand from its Lagrangian and angular-momentum impact) with the
ankle torque's generalised force (u, 0) for T_set after each heelstrike, integrated by SciPy's DOP853
with the variational equations through the switch at T_set. It reads nothing of this walker's
derivation or of generated/ (tests/test_walker_references.py).

Not read by derive or codegen: a walker folder's `reference.py` is the test suite's.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from verify import semi_passive_compass_scipy as scipy_model

#: The variant the reference models.
MODEL = "nonlinear"

_PARAMETERS = ("m", "m_h", "a", "b", "g", "phi")


def sample(rng: np.random.Generator, n: int) -> list[tuple[dict[str, float], dict[str, float]]]:
    """n walkers near Goswami's (masses and leg split within 10 %, slopes 2.5-3.5 degrees) with
    torques of 0-2 N m held for 0.05-0.15 s, where the walker's seeded gait continues; the level
    ground's gaits are tests/test_semi_passive_compass_reference.py's."""
    points = []
    for _ in range(n):
        a = float(rng.uniform(0.45, 0.55))
        points.append(({"m": float(rng.uniform(4.5, 5.5)), "m_h": float(rng.uniform(9, 11)), "a": a,
                        "b": 1.0 - a, "g": 9.81, "phi": float(np.radians(rng.uniform(2.5, 3.5)))},
                       {"u0": float(rng.uniform(0.0, 2.0)), "t_set": float(rng.uniform(0.05, 0.15))}))
    return points


def gait(params: Mapping[str, float], inputs: Mapping[str, float], guess: Sequence[float]) -> dict:
    """The reference's gait by Newton on its own step map from near `guess` (the walker's state order)."""
    walker = scipy_model.SemiPassiveCompass(**{k: params[k] for k in _PARAMETERS}, u0=inputs["u0"],
                                            t_set=inputs["t_set"])
    found = scipy_model.fixed_point(walker, guess)
    return {"state": tuple(found.state), "period": found.period, "eigenvalues": tuple(found.eigenvalues)}
