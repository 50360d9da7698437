"""Every public function is safe to call from many threads at once and gives the serial bits."""
from __future__ import annotations

import concurrent.futures

import numpy as np

import rimless
from rimless import analytic, hybrid


def _same(a, b) -> bool:
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b, equal_nan=True)
    return a == b or (a != a and b != b)  # noqa: PLR0124 - NaN, the one value unequal to itself


def _analytic_calls():
    """Mixed scalar and array calls of every analytic function, valid and invalid points."""
    rng = np.random.default_rng(7)
    p6 = rimless.Params(alpha=2 * np.pi / 6, phi=0.2)
    calls = []
    for k in range(10_000):
        u0, t_set = float(rng.uniform(-3, 3)), float(rng.uniform(-0.05, 0.8))
        params = p6 if k % 3 == 0 else None
        if k % 50 == 0:
            u0 = rng.uniform(-3, 3, 40)
        name = ("qbar", "eta", "theta_star_tset", "steady_velocity", "F", "qbar_gradient", "linear_period",
                "F_coefficients", "F_min", "G", "dG_dtset", "deadbeat_u0", "deadbeat_u0_candidate", "check",
                "status", "barrier_bounds")[k % 16]
        fn = getattr(analytic, name)
        if name in ("F_coefficients", "F_min", "G", "dG_dtset", "deadbeat_u0", "deadbeat_u0_candidate"):
            args = (t_set,)
        elif name == "barrier_bounds":
            args = ()
        else:
            args = (u0, t_set)
        calls.append((fn, args, params))
    return calls


def _outcome(fn, args, params):
    try:
        return fn(*args, params)
    except rimless.GaitError as exc:
        return ("GaitError", exc.reason, str(exc))


def test_analytic_from_8_threads_gives_the_serial_bits():
    calls = _analytic_calls()
    serial = [_outcome(*c) for c in calls]
    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        threaded = list(pool.map(lambda c: _outcome(*c), calls))
    mismatches = [k for k, (a, b) in enumerate(zip(serial, threaded)) if not _same(a, b)]
    assert mismatches == [], f"{len(mismatches)} of {len(calls)} calls differ, first at {mismatches[:5]}"
    assert sum(isinstance(s, tuple) and s[:1] == ("GaitError",) for s in serial) > 500   # invalid points too


def test_hybrid_from_4_threads_gives_the_serial_results():
    p = rimless.Params()
    jobs = [
        lambda: hybrid.fixed_point(1.0, 0.1),
        lambda: hybrid.fixed_point(0.5, 0.05, model="linear"),
        lambda: hybrid.fixed_point(1.0, 0.1, integrator="cvodes"),
        lambda: hybrid.qbar(-0.3, 0.1),
        lambda: hybrid.paper_qbar(1.0, 0.1),
        lambda: hybrid.simulate(1.4, 1.0, 0.1, 3, p).thd_minus,
        lambda: hybrid.deadbeat_u0(0.9, model="linear"),
        lambda: _outcome(lambda *a: hybrid.fixed_point(*a), (-2.0, 0.15), p),
        lambda: hybrid.step_map(1.2, 1.0, 0.1),
        lambda: tuple(hybrid.basin(1.0, 0.1, model="linear")),
        lambda: hybrid.deadbeat_u0(0.9, rimless.Params(d=5.0), model="nonlinear"),
    ] * 3
    serial = [job() for job in jobs]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda job: job(), jobs))
    for a, b in zip(serial, threaded):
        if isinstance(a, hybrid.WheelGait):
            assert a == b
        else:
            assert _same(a, b), (a, b)
