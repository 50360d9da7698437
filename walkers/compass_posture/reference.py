"""This walker's independent check: verify/compass_posture_scipy.py, the compass biped with its
computed hip torque typed by hand from the mechanics and integrated by SciPy's DOP853 with the
variational equations. It reads nothing of this walker's derivation or of generated/
(tests/test_walker_references.py). It models the full four-state walk, whose gait the walker's
`full` variant finds.

Not read by derive or codegen: a walker folder's `reference.py` is the test suite's, and a folder
copied under a new name brings its reference with it.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from verify import compass_posture_scipy as scipy_model

#: The variant the reference models.
MODEL = "full"

_PARAMETERS = ("m", "m_h", "a", "b", "g", "alpha", "phi")


def sample(rng: np.random.Generator, n: int) -> list[tuple[dict[str, float], dict[str, float]]]:
    """n walkers near the default (masses within 10 %, slopes 2-4 degrees) with torques and settling
    times where the equivalent wheel walks."""
    points = []
    for _ in range(n):
        points.append(({"m": float(rng.uniform(4.5, 5.5)), "m_h": float(rng.uniform(9, 11)), "a": 0.5, "b": 0.5,
                        "g": 9.81, "alpha": 0.5, "phi": float(np.radians(rng.uniform(2.0, 4.0)))},
                       {"u0": float(rng.uniform(0.0, 2.0)), "t_set": float(rng.uniform(0.05, 0.15))}))
    return points


def gait(params: Mapping[str, float], inputs: Mapping[str, float], guess: Sequence[float]) -> dict:
    """The reference's gait by Newton on the post-impact stance velocity from near `guess`."""
    biped = scipy_model.Biped(**{k: params[k] for k in _PARAMETERS})
    found = scipy_model.fixed_point(inputs["u0"], inputs["t_set"], walker=biped, guess=float(guess[2]))
    return {"state": tuple(found.state), "period": found.period, "eigenvalues": tuple(found.eigenvalues),
            "qbar": found.qbar}
