"""Issue #22 part 3: one verdict per point, whichever route decides it.

The generated route and integrator="cvodes" give the same gait (to the routes' agreement, 1e-8
here, `make verify` holds them to 1e-10 at the paper's gaits) or refuse with the same reason; and
the CVODES route's searches print nothing (CasADi printed a nested integrator's inputs to stdout
where a passive phase started at θ̇ near zero)."""
from __future__ import annotations

import numpy as np
import pytest

import rimless
from rimless import hybrid

P = rimless.Params()

# Points where the two routes named different reasons before (from 200 seeded random points): the
# one check at the generated route's fixed point names the first failing condition in its order,
# the CVODES search from trial velocities the failure its trials met.
DISAGREED = [
    (7.36823231550245, 0.25311363201101067, "SETTLING_TIME"),      # CVODES's search said FLIGHT
    (13.586571209525243, 0.2298828980681022, "SETTLING_TIME"),     # FLIGHT
    (-9.987011381748017, 0.07341288404905659, "NO_REVERSAL_TORQUE_PHASE"),   # BARRIER_AFTER_TORQUE
    (-5.470039452424246, 0.12761838862982594, "NO_REVERSAL_TORQUE_PHASE"),   # BARRIER_AFTER_TORQUE
]


def _verdict(u0, t_set, integrator):
    try:
        g = hybrid.fixed_point(u0, t_set, P, "nonlinear", integrator=integrator)
    except rimless.GaitError as e:
        return e.reason, None
    return "OK", g


@pytest.mark.parametrize("u0, t_set, reason", DISAGREED)
def test_both_routes_name_the_same_first_failing_condition(u0, t_set, reason):
    generated, cvodes = _verdict(u0, t_set, "generated"), _verdict(u0, t_set, "cvodes")
    assert generated[0] == cvodes[0] == reason
    with pytest.raises(rimless.GaitError) as refused:
        hybrid.fixed_point(u0, t_set, P, "nonlinear", integrator="cvodes")
    # The message keeps what CVODES's own search met, and says whose check names the reason.
    assert "no gait by CVODES" in str(refused.value) and "the one check" in str(refused.value)


def test_the_routes_agree_over_random_points_and_print_nothing(capfd):
    rng = np.random.default_rng(20261217)
    unit = P.M * P.g * P.l
    outcomes = []
    # Two boxes of (u0/(M g l), ω T_set): where the gaits are, and wide around it.
    u0s = np.concatenate([rng.uniform(-0.4, 0.4, 40), rng.uniform(-1.5, 1.5, 20)]) * unit
    t_sets = np.concatenate([rng.uniform(0, 4.0, 40), rng.uniform(0, 5.0, 20)]) / P.omega
    for u0, t_set in zip(u0s, t_sets):
        generated, cvodes = _verdict(float(u0), float(t_set), "generated"), _verdict(float(u0), float(t_set), "cvodes")
        assert generated[0] == cvodes[0], (u0, t_set, generated, cvodes)
        if generated[0] == "OK":
            assert abs(generated[1].thd_plus - cvodes[1].thd_plus) < 1e-8
            assert abs(generated[1].qbar - cvodes[1].qbar) < 1e-8
        outcomes.append(generated[0])
    # The sample crosses gaits and several kinds of refusal, so that agreement says something.
    assert outcomes.count("OK") >= 10 and len(set(outcomes) - {"OK"}) >= 3, sorted(set(outcomes))
    out, err = capfd.readouterr()
    assert out == "" and err == ""
