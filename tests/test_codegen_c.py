"""The generated C library: strict compilation, the C example, sanitizers, status codes, edges."""
from __future__ import annotations

import ctypes
import json
import math
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rimless
from rimless import analytic

ROOT = Path(__file__).resolve().parent.parent

def test_library_compiles_strictly_at_O3(c_build):
    """The generated C, every file, under the strict flags at -O3 (CMake builds it at -O2): the
    session's strict build (conftest's c_build) compiled, and holds every source's object."""
    build = c_build("strict")
    assert build.archive.stat().st_size > 0
    assert set(build.objects) == {s.stem for s in ROOT.glob("generated/*/c/*.c")}


@pytest.mark.pipeline   # the second tier: builds the library anew with CMake
def test_serial_build_without_threads(root, tmp_path, c_build):
    """CMake's RIMLESS_THREADS=OFF compiles the sources that hold the threads with
    -DRIMLESS_NO_THREADS and links no thread library; built so, the library reports one thread,
    whatever is asked. Only those two sources are recompiled (with CMake's own command lines);
    CasADi's generated files, which use no threads, come from the session's strict build."""
    build = tmp_path / "build"
    cmake = shutil.which("cmake") or str(Path(sys.executable).parent / "cmake")
    subprocess.run([cmake, "-S", str(root), "-B", str(build), "-DRIMLESS_THREADS=OFF", "-DRIMLESS_STATIC=OFF",
                    "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON"], check=True, capture_output=True)
    commands = {Path(c["file"]).stem: c for c in json.loads((build / "compile_commands.json").read_text())}
    assert set(commands) == {s.stem for s in ROOT.glob("generated/*/c/*.c")}
    assert all("-DRIMLESS_NO_THREADS" in c["command"] for c in commands.values())
    link = (build / "CMakeFiles" / "rimless.dir" / "link.txt").read_text()
    assert "pthread" not in link
    objects = dict(c_build("strict").objects)
    for stem in ("rimless", "rimless_hybrid"):
        command = shlex.split(commands[stem]["command"])
        out = command.index("-o")
        command[out + 1] = objects[stem] = str(tmp_path / f"{stem}.o")
        subprocess.run(command, cwd=commands[stem]["directory"], check=True)
    library = tmp_path / "librimless_serial.so"
    subprocess.run(["gcc", "-shared", "-o", str(library), *map(str, objects.values()), "-lm"], check=True)
    lib = ctypes.CDLL(str(library))
    lib.rimless_set_num_threads.argtypes = [ctypes.c_int]
    lib.rimless_set_num_threads(4)
    assert lib.rimless_get_num_threads() == 1


def test_c_example_prints_paper_qbar(root, paper_params):
    """examples/c/qbar.c, built by make against the library the installed package ships."""
    subprocess.run(["make", "-s", "build/qbar"], cwd=root, check=True, capture_output=True)
    m, c = paper_params["model"], paper_params["control"]
    args = [m["M"], m["l"], m["g"], 2 * math.pi / m["legs"], m["phi"], c["u0"], c["t_set"]]
    proc = subprocess.run([str(root / "build" / "qbar"), *map(repr, args)], capture_output=True, text=True, check=True)
    values = dict(line.split() for line in proc.stdout.splitlines())
    assert float(values["qbar"]) == analytic.qbar(c["u0"], c["t_set"])
    assert float(values["linear_period"]) == analytic.linear_period(c["u0"], c["t_set"])
    bad = subprocess.run([str(root / "build" / "qbar"), "1", "1", "9.81", "0.785", "0.1", "-2", "0.15"],
                         capture_output=True, text=True, check=False)
    assert bad.returncode == 1 and "potential barrier" in bad.stderr


def _run_driver(root, tmp_path, c_build, flavour: str) -> subprocess.CompletedProcess:
    exe = c_build(flavour).link(root / "tests" / "c" / "sanitize_driver.c", tmp_path / "driver")
    return subprocess.run([str(exe)], capture_output=True, text=True, check=False)


def test_sanitizers_find_nothing(root, tmp_path, c_build):
    proc = _run_driver(root, tmp_path, c_build, "asan-ubsan")
    assert proc.returncode == 0, proc.stderr
    assert "runtime error" not in proc.stderr and "AddressSanitizer" not in proc.stderr
    assert "calls with a non-zero status" in proc.stdout
    assert "threaded batches match serial: 1" in proc.stdout


def test_thread_sanitizer_finds_no_race(root, tmp_path, c_build):
    """Three threads share one batch: ThreadSanitizer sees no data race, and the bits match a serial run."""
    proc = _run_driver(root, tmp_path, c_build, "tsan")
    assert proc.returncode == 0, proc.stderr
    assert "ThreadSanitizer" not in proc.stderr, proc.stderr
    assert "threaded batches match serial: 1" in proc.stdout


@pytest.mark.parametrize("u0, t_set, reason", [
    (math.nan, 0.1, "NONFINITE_INPUT"), (1.0, math.inf, "NONFINITE_INPUT"),
    (1.0, -0.1, "T_SET_NONNEGATIVE"), (-2.0, 0.15, "BARRIER_AFTER_TORQUE"),
    (1.0, 0.7, "SETTLING_TIME"), (-30.0, 0.1, "NO_REVERSAL_TORQUE_PHASE"),
])
def test_invalid_gaits_raise_named_conditions(u0, t_set, reason):
    with pytest.raises(rimless.GaitError) as err:
        analytic.qbar(u0, t_set)
    assert err.value.reason == reason
    assert analytic.check(u0, t_set) == reason
    assert math.isnan(analytic.qbar(np.array([u0]), t_set)[0])


def _F_coefficients_mp(t_set, p):
    """C2, C1, C0 of Eq. (42), typed from the paper and evaluated in mpmath at 30 digits."""
    import mpmath
    M, l, g, a, phi = (mpmath.mpf(x) for x in (p.M, p.l, p.g, p.alpha, p.phi))
    x = mpmath.sqrt(g / l) * mpmath.mpf(t_set)
    C2 = 2 * (mpmath.cosh(x) - 1) * mpmath.sin(a) ** 2 + mpmath.cos(a) ** 2 * mpmath.sinh(x) ** 2
    C1 = -2 * M * g * l * (a - 2 * phi) * mpmath.sin(a) ** 2 * mpmath.sinh(x / 2) ** 2
    C0 = 2 * M**2 * g**2 * l**2 * a * phi * mpmath.sin(a) ** 2
    return C2, C1, C0


def test_F_negative_is_reported():
    """F < 0 needs a slope where G < 0 (outside (46)), but the domain (12) lies inside (46),
    so on valid parameters F_min > 0: the F_NONNEGATIVE check can only fire through overflow.
    References: F_min as the vertex C0 - C1²/(4 C2) of the parabola (42), in mpmath; and at
    T_set = 400 s (ω T_set = 1253) mpmath's F, beyond the largest double, so that the double F is
    inf - inf = NaN, not >= 0: the check F >= 0 fails, and every form names it F_NONNEGATIVE."""
    import mpmath
    p = rimless.Params()
    with mpmath.workdps(30):
        for t in (1e-6, 0.1, 0.5, 2.0):
            C2, C1, C0 = _F_coefficients_mp(t, p)
            vertex = C0 - C1**2 / (4 * C2)
            assert vertex > 0
            assert abs(analytic.F_min(t) - vertex) <= 1e-14 * vertex   # measured: 3.5e-16
        C2, C1, C0 = _F_coefficients_mp(400.0, p)
        assert C2 + C1 + C0 > sys.float_info.max
    with pytest.raises(OverflowError):
        math.cosh(p.omega * 400.0)
    with pytest.raises(rimless.GaitError) as err:
        analytic.qbar(1.0, 400.0)
    assert err.value.reason == "F_NONNEGATIVE"
    assert analytic.check(1.0, 400.0) == "F_NONNEGATIVE"
    assert int(analytic.status(1.0, 400.0)) == int(analytic.status(np.array([1.0]), 400.0)[0]) == 10
    assert math.isnan(analytic.qbar(np.array([1.0]), 400.0)[0])


@pytest.mark.parametrize("kwargs, reason", [
    ({"M": 0.0}, "MASS_POSITIVE"), ({"l": -1.0}, "LENGTH_POSITIVE"), ({"g": 0.0}, "GRAVITY_POSITIVE"),
    ({"alpha": 2.0}, "ALPHA_AT_MOST_RIGHT_ANGLE"), ({"alpha": -0.1}, "ALPHA_POSITIVE"),
    ({"phi": 0.5}, "SLOPE_BELOW_HALF_ALPHA"), ({"phi": 0.01}, "SLOPE_ABOVE_BARRIER_BOUND"),
    ({"M": math.nan}, "NONFINITE_INPUT"), ({"phi": math.inf}, "NONFINITE_INPUT"),
])
def test_invalid_parameters_are_rejected_on_construction(kwargs, reason):
    with pytest.raises(rimless.GaitError) as err:
        rimless.Params(**kwargs)
    assert err.value.reason == reason
    assert isinstance(err.value, ValueError)


def test_limits_u0_and_tset_to_zero_are_passive():
    cos_a = math.cos(rimless.Params().alpha)
    for t in (0.0, 1e-8, 0.1):
        assert analytic.qbar(0.0, t) == pytest.approx(cos_a, abs=1e-15)
    for u in (-1.0, 1e-12, 1.0, 3.0):
        assert analytic.qbar(u, 0.0) == pytest.approx(cos_a, abs=1e-15)
    # The slopes (48) and (49) from the C gradient at the limits.
    d_du0, d_dt = analytic.qbar_gradient(1.0, 0.0)
    p = rimless.Params()
    assert d_dt == pytest.approx(p.omega * math.sin(p.alpha) / (math.sqrt(2 * p.alpha * p.phi) * p.M * p.g * p.l), rel=1e-13)
    assert d_du0 == pytest.approx(0.0, abs=1e-15)


def test_batch_equals_scalar_and_broadcasts(rng):
    """The batch path evaluates the hoisted pre/pt pair, the scalar path the whole function: the
    same expression in a different operation order, so they may differ in the last bits (both are
    checked against mpmath separately). Here: within 2 ulps, and NaN exactly where scalar raises."""
    u = rng.uniform(-1, 2, size=(7, 3))
    t = rng.uniform(0, 0.3, size=(1, 3))
    batch = analytic.qbar(u, t)
    assert batch.shape == (7, 3)
    for i in range(7):
        for j in range(3):
            try:
                scalar = analytic.qbar(float(u[i, j]), float(t[0, j]))
                assert abs(batch[i, j] - scalar) <= 2 * np.spacing(abs(scalar))
            except rimless.GaitError:
                assert math.isnan(batch[i, j])
    g0, g1 = analytic.qbar_gradient(u, t)
    assert g0.shape == g1.shape == (7, 3)
    reasons = analytic.check(u, t)
    assert reasons.shape == (7, 3) and set(reasons.ravel()) <= set(analytic._STATUS_NAMES.values())


def test_qbar_is_monotone_in_u0_and_tset_at_the_paper_point():
    u = np.linspace(-0.5, 2.0, 201)
    q = analytic.qbar(u, 0.1)
    assert np.all(np.diff(q) > 0)
    t = np.linspace(0.0, 0.25, 201)
    assert np.all(np.diff(analytic.qbar(1.0, t)) > 0)


def test_array_results_do_not_depend_on_threads():
    """10⁵ points, a third of them invalid for various reasons: 1 and 2 threads give the same bits."""
    rng = np.random.default_rng(3)
    u0, t_set = rng.uniform(-3, 3, 100_000), rng.uniform(-0.1, 1.2, 100_000)
    u0[::1000] = np.nan
    previous = analytic.set_num_threads(1)
    try:
        serial, serial_reasons = analytic.qbar_gradient(u0, t_set), analytic.check(u0, t_set)
        analytic.set_num_threads(2)
        assert analytic.num_threads() == 2
        threaded, threaded_reasons = analytic.qbar_gradient(u0, t_set), analytic.check(u0, t_set)
    finally:
        analytic.set_num_threads(previous)
    invalid = np.mean(serial_reasons != "OK")
    assert 0.2 < invalid < 0.8, invalid
    for a, b in zip(serial, threaded):
        assert np.array_equal(a, b, equal_nan=True)
    assert np.array_equal(serial_reasons, threaded_reasons)


@pytest.mark.parametrize("bad, error", [(-1, ValueError), (2**31, ValueError), (1.5, TypeError), (True, TypeError),
                                        ("2", TypeError)])
def test_set_num_threads_rejects_non_counts(bad, error):
    with pytest.raises(error, match="set_num_threads"):
        analytic.set_num_threads(bad)


def _qbar_batch():
    lib = rimless._library.load()
    fn = lib.rimless_qbar_batch
    dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
    fn.argtypes = [ctypes.c_void_p, dp, dp, ctypes.c_size_t, dp, ip]
    fn.restype = ctypes.c_int
    return fn, dp, ip


def test_batch_aliasing_rule():
    """rimless.h: inputs may overlap each other; an output overlapping an input or the other output is
    refused with -OVERLAPPING_BUFFERS and nothing is written."""
    fn, dp, ip = _qbar_batch()
    params = analytic._cparams(rimless.Params())
    overlapping = -next(c for c, n in analytic._STATUS_NAMES.items() if n == "OVERLAPPING_BUFFERS")
    x = np.linspace(0.01, 0.2, 64)
    same = np.empty(64)
    assert fn(params, x.ctypes.data_as(dp), x.ctypes.data_as(dp), 64, same.ctypes.data_as(dp), None) == 0
    assert np.array_equal(same, analytic.qbar(x, x))
    u0, t_set = np.linspace(0, 1, 64), np.full(64, 0.1)
    before = u0.copy()
    for out in (u0, u0[10:]):          # the input itself, and a shifted view into it
        assert fn(params, u0.ctypes.data_as(dp), t_set.ctypes.data_as(dp), out.size, out.ctypes.data_as(dp),
                  None) == overlapping
        assert np.array_equal(u0, before)
    out = np.empty(64)
    status = out.view(np.intc)[:64]    # status inside out
    assert fn(params, u0.ctypes.data_as(dp), t_set.ctypes.data_as(dp), 64, out.ctypes.data_as(dp),
              status.ctypes.data_as(ip)) == overlapping


def test_hybrid_c_route_gives_the_python_verdict():
    """rimless_hybrid_gait with its own guess (the analytic gait) accepts where rimless.hybrid's
    generated route does, with the same bits, and names each failed check."""
    from rimless import hybrid
    lib = rimless._library.load()
    fn = lib.rimless_hybrid_gait
    fields = rimless._library.manifest()["hybrid"]["gait_fields"]
    n = len(fields)
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_void_p]
    p = rimless.Params()
    names_of = analytic._STATUS_NAMES.__getitem__
    for model_index, model in enumerate(rimless._library.manifest()["hybrid"]["models"]):
        for u0, t_set in ((1.0, 0.1), (0.5, 0.05), (-0.3, 0.1), (1.5, 0.15), (0.2, 0.02)):
            gait = (ctypes.c_double * n)()
            status = fn(analytic._cparams(p), model_index, u0, t_set, gait)
            fp = hybrid.fixed_point(u0, t_set, p, model)
            assert status == 0 and fp.integrator == "generated", (model, u0, t_set, names_of(status))
            assert gait[fields.index("multiplier")] == fp.qbar
            assert gait[fields.index("thd_plus")] == fp.thd_plus
    gait = (ctypes.c_double * n)()
    names = analytic._STATUS_NAMES
    # Impact before T_set: the linear closed form's verdict; the nonlinear route (omega T_set = 2.2,
    # within its torque phase's bound 5.12) names the same condition, and so does CVODES.
    assert names[fn(analytic._cparams(p), 1, 1.0, 0.7, gait)] == "SETTLING_TIME"
    assert names[fn(analytic._cparams(p), 0, 1.0, 0.7, gait)] == "SETTLING_TIME"
    with pytest.raises(rimless.GaitError) as err:
        hybrid.fixed_point(1.0, 0.7, p, "nonlinear")
    assert err.value.reason == "SETTLING_TIME"
