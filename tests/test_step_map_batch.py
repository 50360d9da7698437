"""The generated C step map of the two-legged walkers (rimless._batch, codegen/step_map_route.py):
the batch gives the single step's bits on any thread count, agrees with the CVODES step map
(w.step_map) to 1e-9, and reports a fall where the CVODES step map finds no heelstrike."""
from __future__ import annotations

import math

import numpy as np
import pytest

import rimless
from rimless import _batch, _library

WALKERS = ("simplest_walker", "compass_gait")
# The C step map integrates by DOP853 at 0.1 (simplest walker) or 0.05 (compass gait) time units a
# step, to rounding; the CVODES step map at 3e-15 (rimless._nstate.TOLERANCE) misses its state by
# about 1e-12 a step. Measured: 3e-12 (simplest walker) and 5e-12 (compass gait) at worst over
# these samples; 1e-9 is the bound, the room for states far from the gait.
AGREEMENT = 1e-9
# A spread of states about each gait that mostly walks one step (the simplest walker's basin is thin).
SMALL = {"simplest_walker": 0.002, "compass_gait": 0.02}


def simplest_slice(theta: np.ndarray, thd: np.ndarray) -> np.ndarray:
    """Schwab & Wisse's slice of the simplest walker: (theta, thd) just after heelstrike, phi = 2 theta,
    phid = (1 - cos 2 theta) thd."""
    return np.column_stack([theta, thd, 2 * theta, (1 - np.cos(2 * theta)) * thd])


def near_gait(name: str, count: int, spread: float, seed: int) -> np.ndarray:
    """Post-heelstrike states around the walker's main gait (on the simplest walker's slice)."""
    w = rimless.walker(name)
    g = np.array(w.gait().state)
    rng = np.random.default_rng(seed)
    if name == "simplest_walker":
        return simplest_slice(g[0] + spread * rng.standard_normal(count), g[1] + spread * rng.standard_normal(count))
    return g + spread * rng.standard_normal((count, g.size))


@pytest.fixture
def one_thread():
    lib = _library.load()
    previous = lib.rimless_set_num_threads(1)
    yield
    lib.rimless_set_num_threads(previous)


@pytest.mark.parametrize("name", WALKERS)
def test_batch_is_the_single_step_bit_for_bit_on_any_thread_count(name):
    w = rimless.walker(name)
    states = np.vstack([near_gait(name, 40, SMALL[name], 1), near_gait(name, 40, 0.3, 2)])
    lib = _library.load()
    previous = lib.rimless_set_num_threads(2)
    try:
        two = _batch.step_map_batch(w, states)
        lib.rimless_set_num_threads(1)
        one = _batch.step_map_batch(w, states)
    finally:
        lib.rimless_set_num_threads(previous)
    for out in (one, two):
        assert out.states.shape == states.shape and out.status.shape == (len(states),)
    assert np.array_equal(one.states, two.states) and np.array_equal(one.times, two.times)
    assert np.array_equal(one.status, two.status) and np.array_equal(one.completed, two.completed)
    walked = fell = 0
    for i, x in enumerate(states):
        try:
            after, time = _batch.step_map(w, x)
        except rimless.GaitError as exc:
            fell += 1
            assert _batch.status_code(name, exc.reason) == one.status[i] != 0
            assert one.completed[i] == 0 and np.array_equal(one.states[i], x) and one.times[i] == 0
            continue
        walked += 1
        assert one.status[i] == 0 and one.completed[i] == 1
        assert np.array_equal(one.states[i], after) and one.times[i] == time
    assert walked >= 40 and fell >= 5      # both kinds are exercised


@pytest.mark.parametrize("name", WALKERS)
def test_steps_compose_single_steps(name, one_thread):
    w = rimless.walker(name)
    start = near_gait(name, 3, SMALL[name] / 2, 3)
    out = _batch.step_map_batch(w, start, steps=5)
    for i, x in enumerate(start):
        total = 0.0
        for _ in range(5):
            x, time = _batch.step_map(w, x)
            total += time
        assert out.status[i] == 0 and out.completed[i] == 5
        assert np.array_equal(out.states[i], x)
        assert out.times[i] == pytest.approx(total, rel=1e-15, abs=0)


@pytest.mark.parametrize("name", WALKERS)
def test_agrees_with_the_cvodes_step_map(name):
    w = rimless.walker(name)
    states = near_gait(name, 12, SMALL[name], 4)
    out = _batch.step_map_batch(w, states)
    compared = 0
    for i, x in enumerate(states):
        if out.status[i] != 0:
            with pytest.raises(rimless.GaitError):
                w.step_map(tuple(x))
            continue
        after, time = w.step_map(tuple(x))
        assert np.max(np.abs(out.states[i] - after)) <= AGREEMENT
        assert abs(out.times[i] - time) <= AGREEMENT
        compared += 1
    assert compared >= 10


def test_falls_are_failures_of_the_cvodes_step_map_too():
    """States that fall forward (too fast) and backward (too slow) on the simplest walker's slice:
    the C step map says which, and the CVODES step map says the same (one fall test, two routes)."""
    name = "simplest_walker"
    w = rimless.walker(name)
    states = simplest_slice(np.array([0.2, 0.2, 0.2, 0.2]), np.array([-0.9, -1.2, -0.05, 0.1]))
    out = _batch.step_map_batch(w, states)
    names = [_batch.status_names(name)[int(s)] for s in out.status]
    assert names == ["FALLS_FORWARD", "FALLS_FORWARD", "FALLS_BACKWARD", "FALLS_BACKWARD"]
    for x, reason in zip(states, names):
        with pytest.raises(rimless.GaitError) as info:
            w.step_map(tuple(x))
        assert info.value.reason == reason
    with pytest.raises(rimless.GaitError) as info:
        _batch.step_map(w, states[0])
    assert info.value.reason == "FALLS_FORWARD" and "falls forward" in str(info.value)


def test_bad_input():
    w = rimless.walker("simplest_walker")
    g = w.gait().state
    out = _batch.step_map_batch(w, [g, (math.nan, *g[1:]), (math.inf, *g[1:])])
    assert [_batch.status_names(w.name)[int(s)] for s in out.status] == ["OK", "NONFINITE_INPUT", "NONFINITE_INPUT"]
    with pytest.raises(ValueError, match=r"shape \(count, 4\)"):
        _batch.step_map_batch(w, [g[:3]])
    with pytest.raises(ValueError, match="steps must be between 1"):
        _batch.step_map_batch(w, [g], steps=0)
    with pytest.raises(TypeError, match="steps must be an integer"):
        _batch.step_map_batch(w, [g], steps=1.5)
    with pytest.raises(TypeError, match="takes no input 'u0'"):
        _batch.step_map_batch(w, [g], u0=1.0)
    with pytest.raises(TypeError, match="params must be a SimplestWalkerParams"):
        _batch.step_map_batch(w, [g], rimless.walker("compass_gait").Params())
    with pytest.raises(TypeError, match="walker must be a rimless walker"):
        _batch.step_map_batch("simplest_walker", [g])
    with pytest.raises(ValueError, match="own flow"):
        _batch.step_map_batch(rimless.walker("compass_gait"), [rimless.walker("compass_gait").gait().state],
                              model="linear")
    with pytest.raises(ValueError, match="no generated step map"):
        _batch.step_map_batch(rimless.walker("rimless_wheel"), [(0.1, 1.0)])
    empty = _batch.step_map_batch(w, np.empty((0, 4)))
    assert empty.states.shape == (0, 4) and empty.status.size == 0


def test_params_are_per_batch():
    """The slope reaches the C step map: the gait of another slope is a fixed point there only."""
    w = rimless.walker("simplest_walker")
    p = w.Params(gamma=0.012)
    g = w.gait(p)
    here = _batch.step_map_batch(w, [g.state], p)
    default = _batch.step_map_batch(w, [g.state])
    assert np.max(np.abs(here.states[0] - g.state)) < 1e-10
    assert np.max(np.abs(default.states[0] - g.state)) > 1e-4
    assert here.times[0] == pytest.approx(g.period, abs=1e-10)


def test_concurrent_batches_give_the_serial_bits():
    """Public functions are thread-safe: two Python threads' batches (ctypes releases the GIL) at
    once give what each gives alone."""
    import concurrent.futures

    w = rimless.walker("compass_gait")
    states = [near_gait("compass_gait", 64, SMALL["compass_gait"], seed) for seed in (5, 6)]
    alone = [_batch.step_map_batch(w, x, steps=2) for x in states]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        together = list(pool.map(lambda x: _batch.step_map_batch(w, x, steps=2), states))
    for a, b in zip(alone, together):
        assert np.array_equal(a.states, b.states) and np.array_equal(a.times, b.times)
        assert np.array_equal(a.status, b.status) and np.array_equal(a.completed, b.completed)


def test_the_c_batch_refuses_overlapping_buffers_and_bad_counts():
    """The C API's own checks (rimless._batch always passes fresh buffers): an output that overlaps
    an input or another output, a NULL pointer and a step count below 1 are statuses."""
    import ctypes

    name = "simplest_walker"
    _, batch, n_state, m = _batch._entry(name)
    codes = {v: k for k, v in _batch.status_names(name).items()}
    states = np.ascontiguousarray(near_gait(name, 4, SMALL[name], 9))
    p = np.ascontiguousarray(_batch.param_vector(rimless.walker(name), None))
    out, times = np.empty((4, n_state)), np.empty(4)
    status, completed = np.empty(4, np.intc), np.empty(4, np.intc)
    dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)

    def call(states_=states, out_=out, times_=times, steps=1):
        return batch(states_.ctypes.data_as(dp), 4, p.ctypes.data_as(dp), 0, steps, out_.ctypes.data_as(dp),
                     times_.ctypes.data_as(dp), status.ctypes.data_as(ip), completed.ctypes.data_as(ip))

    assert call() == 0 and np.all(status == 0)
    assert call(out_=states) == codes["OVERLAPPING_BUFFERS"]
    assert call(times_=out[1]) == codes["OVERLAPPING_BUFFERS"]
    assert call(steps=0) == codes["BAD_STEP_COUNT"]
    null = batch(None, 4, p.ctypes.data_as(dp), 0, 1, out.ctypes.data_as(dp), times.ctypes.data_as(dp),
                 status.ctypes.data_as(ip), completed.ctypes.data_as(ip))
    assert null == codes["NULL_POINTER"]
