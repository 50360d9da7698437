"""The hybrid simulator against the closed forms (issue: hybrid-system verification)."""
from __future__ import annotations

import pytest

from verify import hybrid_checks as hc

CHECKS = {
    "linear": hc.check_linear_model,
    "passive": hc.check_passive_nonlinear,
    "routes": hc.check_three_routes,
    "integrators": hc.check_integrators_agree,
}


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_check_passes(name):
    for rec in CHECKS[name]():
        assert rec["passed"], rec


def test_paper_claims_hold_on_the_data():
    import numpy as np
    t = np.linspace(0.0, 0.3, 7)
    u = np.linspace(-1.0, 2.0, 7)
    fig5, fig6 = hc.sweep(t, "t_set", 1.0), hc.sweep(u, "u0", 0.1)
    for rec in hc.check_paper_claims(fig5, fig6):
        assert rec["passed"], rec


@pytest.mark.slow
def test_analytic_check_agrees_with_linear_simulation_on_500_cases():
    recs, cases = hc.check_consistency(500)
    for rec in recs:
        assert rec["passed"], (rec, cases)
    assert all(c.get("explained") for c in cases)
