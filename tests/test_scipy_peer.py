"""The benchmark's SciPy peer (bench/scipy_peer.py), at the benchmark's points: the agreement
`make bench` prints beside its timings (bench.json's max_abs_difference_*, target 1e-11),
asserted here. The bench measures; this test decides.

The peer is written from the paper alone (DOP853 at rtol 1e-12 with the variational equation, a
terminal event at the impact, Newton on the fixed point); tests/gait_reference.py is a second one
(the passive phase by its energy integral instead of the event, brentq instead of Newton)."""
from __future__ import annotations

import math

import gait_reference
import pytest

import rimless
from bench import scipy_peer
from bench.__main__ import EXACT_QBAR_POINTS
from rimless import analytic, hybrid

# bench.json's target for max_abs_difference_between_the_two (the generated route against the
# peer). Measured at these points: generated route - peer up to 1.9e-12, CVODES route - peer
# 3.4e-12, peer - second reference 1.8e-12 (the peer's rtol 1e-12 dominates: the generated route
# is within 9e-14 of the second reference).
TARGET = 1e-11


@pytest.fixture(scope="module")
def peer():
    p = rimless.Params()
    args = (p.M, p.l, p.g, p.alpha, p.phi)
    # The bench's start: the linear closed-form gait (Newton converges from it; the value does not
    # depend on it).
    return {pt: scipy_peer.exact_qbar(*pt, *args, math.cos(p.alpha) * analytic.steady_velocity(*pt))
            for pt in EXACT_QBAR_POINTS}


def test_the_bench_compares_five_gaits(peer):
    assert len(EXACT_QBAR_POINTS) == 5 and all(hybrid.check(*pt) == "OK" for pt in EXACT_QBAR_POINTS)
    assert all(0 < q < 1 for q in peer.values())


@pytest.mark.parametrize("pt", EXACT_QBAR_POINTS)
def test_generated_route_agrees_with_the_scipy_peer(peer, pt):
    assert abs(hybrid.qbar(*pt) - peer[pt]) <= TARGET


@pytest.mark.parametrize("pt", EXACT_QBAR_POINTS)
def test_cvodes_route_agrees_with_the_scipy_peer(peer, pt):
    assert abs(hybrid.qbar(*pt, integrator="cvodes") - peer[pt]) <= TARGET


@pytest.mark.parametrize("pt", EXACT_QBAR_POINTS)
def test_the_peer_agrees_with_the_second_reference(peer, pt):
    """The peer is a reference: its Q̄ is the energy-integral reference's, found by its own scan."""
    _, qbar = gait_reference.gait(*pt, rimless.Params())
    assert abs(peer[pt] - qbar) <= TARGET
