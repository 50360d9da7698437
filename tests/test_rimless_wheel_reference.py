"""The rimless wheel against a model that does not read its derivation (issue #18, item 5).

verify/rimless_wheel_scipy.py types the stance dynamics and the impact by hand and integrates them
with SciPy (DOP853 and the variational equation). rimless's routes all evaluate the derived model;
an error in the derivation's equations of motion or impact would make them disagree with it.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import rimless
from verify.rimless_wheel_scipy import RimlessWheel

# DOP853 at rtol 1e-13 and the generated route both reach about 1e-12 relative on these gaits
# (measured: 1.7e-12 at most over the cases below, either route); 1e-9 leaves room for neither to mask an error of
# the model, which changes the gait at the percent level (a wrong impact ratio, a lost sin).
TOLERANCE = 1e-9


def _cases() -> list[tuple[dict, float, float]]:
    rng = np.random.default_rng(18)
    cases = [({}, 1.0, 0.1), ({}, 0.0, 0.0), ({}, -0.5, 0.2), ({"phi": 0.15}, 0.3, 0.4)]
    while len(cases) < 12:
        legs = int(rng.integers(5, 12))
        p = rimless.params.walker_at_slope_fraction(2 * math.pi / legs, rng.uniform(0.2, 0.8),
                                                    M=rng.uniform(0.5, 5), l=rng.uniform(0.3, 2), g=rng.uniform(3, 15))
        u0 = p.M * p.g * p.l * rng.uniform(-0.05, 0.05)
        t_set = rng.uniform(0.0, 1.0) / p.omega
        try:
            if abs(rimless.hybrid.multiplier(u0, t_set, p)) < 0.95:
                cases.append(({n: getattr(p, n) for n in ("M", "l", "g", "alpha", "phi")}, u0, t_set))
        except rimless.GaitError:
            continue
    return cases


CASES = _cases()


@pytest.mark.parametrize("integrator", ["generated", "cvodes"])
@pytest.mark.parametrize("model, u0, t_set", CASES, ids=[f"case{i}" for i in range(len(CASES))])
def test_gait_agrees_with_the_hand_typed_model(model, u0, t_set, integrator):
    params = rimless.Params(**model)
    reference = RimlessWheel(params.M, params.l, params.g, params.alpha, params.phi).fixed_point(u0, t_set)
    gait = rimless.hybrid.fixed_point(u0, t_set, params, integrator=integrator)
    for field in ("thd_plus", "thd_minus", "period", "qbar", "multiplier"):
        assert getattr(gait, field) == pytest.approx(reference[field], rel=TOLERANCE, abs=TOLERANCE), field


def test_the_reference_sees_an_error_of_the_model():
    """The reference is not blind: a walker with a 1 % heavier slope, fed to it as if it were the
    same walker, misses rimless's gait by far more than the tolerance."""
    p = rimless.Params()
    gait = rimless.hybrid.fixed_point(1.0, 0.1, p)
    wrong = RimlessWheel(p.M, p.l, p.g, p.alpha, p.phi * 1.01).fixed_point(1.0, 0.1)
    assert abs(wrong["qbar"] / gait.qbar - 1) > 1000 * TOLERANCE
