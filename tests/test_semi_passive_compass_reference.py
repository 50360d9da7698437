"""The semi-passive compass gait against its independent model on level ground (issue #28, item 6):
with no slope the passive walker has no gait, and Asano's short pushes give it one. The gaits and
multipliers of `rimless.walker("semi_passive_compass")` (CVODES through the two-phase stance) agree
with verify/semi_passive_compass_scipy.py (DOP853 with the variational equations), and the two
refuse the same steps in kind. The slopes' sampled points are tests/test_walker_references.py's.
"""
from __future__ import annotations

import numpy as np
import pytest

import rimless
from verify import semi_passive_compass_scipy as scipy_model

NAME = "semi_passive_compass"
# A level-ground gait's post-heelstrike state at u0 = 2 N m, T_set = 0.1 s (rounded from the gait
# the simulator finds by continuation from compass_gait's at 3 degrees, the slope lowered in steps
# to 0 at that push; not a published number): Newton's start.
LEVEL_SEED = (-0.0933, 0.0933, 0.4668, 0.4402)
# As tests/test_walker_references.py: both sides reach about 1e-12 on these gaits.
TOLERANCE = 1e-9


def _reference(params, u0: float, t_set: float):
    return scipy_model.SemiPassiveCompass(**{p["name"]: getattr(params, p["name"])
                                             for p in rimless.walker(NAME).parameters}, u0=u0, t_set=t_set)


@pytest.mark.parametrize("u0,t_set", [(2.0, 0.1), (2.5, 0.08), (1.6, 0.12)])
def test_level_ground_gaits_agree_with_the_independent_model(u0, t_set):
    w = rimless.walker(NAME)
    params = w.Params(phi=0.0)
    ours = w.gait(params, guess=LEVEL_SEED, u0=u0, t_set=t_set)
    theirs = scipy_model.fixed_point(_reference(params, u0, t_set), ours.state)
    assert np.max(np.abs(np.subtract(ours.state, theirs.state))) <= TOLERANCE
    assert abs(ours.period - theirs.period) <= TOLERANCE
    assert max(min(abs(e - complex(f)) for e in ours.eigenvalues) for f in theirs.eigenvalues) <= TOLERANCE
    # A gait on level ground: the legs symmetric about the vertical at the impact, the push doing
    # the work gravity does on a slope, and (at these pushes) stable.
    assert abs(ours.state[0] + ours.state[1]) <= 1e-12
    assert ours.stable and max(abs(e) for e in ours.eigenvalues) < 0.9


@pytest.mark.parametrize("u0,t_set,reason,kind", [
    (2.0, 1.0, "STEP_SETTLING_TIME", scipy_model.ImpactBeforeTset),   # the step ends before T_set
    (-20.0, 0.3, "NO_HEELSTRIKE", scipy_model.GaitError),             # pushed back, the walker falls back
])
def test_refusals_agree_in_kind(u0, t_set, reason, kind):
    w = rimless.walker(NAME)
    params = w.Params(phi=0.0)
    with pytest.raises(rimless.GaitError) as ours:
        w.step_map(LEVEL_SEED, params, u0=u0, t_set=t_set)
    assert ours.value.reason == reason
    with pytest.raises(kind) as theirs:
        scipy_model.step(_reference(params, u0, t_set), LEVEL_SEED)
    if kind is scipy_model.GaitError:
        assert not isinstance(theirs.value, scipy_model.ImpactBeforeTset)
