"""The C library's entry points against hostile arguments (issue #30 item 6).

- rimless_hybrid_gait (and _gait_guess, _gait_batch) skipped the parameter-scope checks every
  other entry point makes: with M = -1 the nonlinear model answered FLIGHT, with d = -1 a gait.
  Every entry point of the wheel (each closed form, scalar and batch, and the fast route) now
  checks the parameters through the one function rimless_internal_check_params (NULL, finite,
  then the derived parameter conditions); each two-legged route through its own check_params
  (finite, then the sign of the walker's table: PARAMETER_SIGN, where a negative mass ran the
  search before). The entry points called are listed from the manifests and checked against the
  headers' declarations.
- Every pointer argument NULL gives RIMLESS_ERR_NULL_POINTER (its own code; batches its
  negative), never a crash; a batch's status array is optional by the API (NULL: not written).
  The fast route's entry points in CasADi's calling convention (rimless_hybrid_gait_<model>,
  for casadi.external) dereferenced a NULL arg, res or work array (a segfault); they now return
  RIMLESS_ERR_NULL_POINTER, which CasADi reads as a failed call.
- rimless_set_num_threads while batches run on other threads: no data race under TSan (the
  count is read under a lock when a batch starts), the same bits whatever the count.
"""
from __future__ import annotations

import ctypes
import math
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import rimless
from rimless import _library
from rimless._binding import _STATUS_NAMES

CODES = {name: code for code, name in _STATUS_NAMES.items()}
ROOT = Path(__file__).resolve().parent.parent
PAPER = (1.0, 1.0, 9.81, 0.7853981633974483, 0.1, 0.0)
NAN, INF = float("nan"), float("inf")
# The wheel's parameters (M, l, g, alpha, phi, d), one at a time outside its condition, with the
# reason each must give (the order of rimless.h: a non-finite parameter first, then the derived
# conditions in the derivation's order).
WHEEL_BAD_PARAMS = {
    "M < 0": ((-1.0, 1, 9.81, 0.785398, 0.1, 0), "MASS_POSITIVE"),
    "M = 0": ((0.0, 1, 9.81, 0.785398, 0.1, 0), "MASS_POSITIVE"),
    "l = 0": ((1, 0.0, 9.81, 0.785398, 0.1, 0), "LENGTH_POSITIVE"),
    "l < 0": ((1, -1.0, 9.81, 0.785398, 0.1, 0), "LENGTH_POSITIVE"),
    "g = 0": ((1, 1, 0.0, 0.785398, 0.1, 0), "GRAVITY_POSITIVE"),
    "alpha < 0": ((1, 1, 9.81, -0.5, 0.1, 0), "ALPHA_POSITIVE"),
    "alpha > pi/2": ((1, 1, 9.81, 2.0, 0.1, 0), "ALPHA_AT_MOST_RIGHT_ANGLE"),
    "phi >= alpha/2": ((1, 1, 9.81, 0.785398, 0.5, 0), "SLOPE_BELOW_HALF_ALPHA"),
    "phi below Eq. (12)": ((1, 1, 9.81, 0.785398, 0.0, 0), "SLOPE_ABOVE_BARRIER_BOUND"),
    "d < 0": ((1, 1, 9.81, 0.785398, 0.1, -1.0), "SPACING_NONNEGATIVE"),
    **{f"{name} NaN": (tuple(NAN if j == i else v for j, v in enumerate(PAPER)), "NONFINITE_INPUT")
       for i, name in enumerate(("M", "l", "g", "alpha", "phi", "d"))},
    "M inf": ((INF, 1, 9.81, 0.785398, 0.1, 0), "NONFINITE_INPUT"),
    "phi -inf": ((1, 1, 9.81, 0.785398, -INF, 0), "NONFINITE_INPUT"),
}


def _lib():
    return ctypes.CDLL(str(_library.library_path()))


def _wheel_calls(manifest: dict) -> list[tuple[str, object]]:
    """Every entry point of the wheel that takes its parameters, from the manifest: each closed
    form's scalar and batch, and the fast route's gait, gait from a guess and batch, for every
    model. Each is (name, call(p, first_input, refused) -> the statuses it reports), the other
    inputs finite (0.5, u0 = 1, T_set = 0.1); a batch's are its points' (two). Where `refused`,
    the call also asserts that its outputs are NaN and that a batch's return counts every point."""
    lib = _lib()
    calls: list[tuple[str, object]] = []
    n = 2

    def scalar(name, n_in, n_value):
        def call(p, first, refused=True):
            out = (ctypes.c_double * 64)(*([7.0] * 64))
            inputs = [ctypes.c_double(first)] + [ctypes.c_double(0.5)] * (n_in - 1)
            status = getattr(lib, name)(ctypes.byref(p), *inputs, out)
            assert not refused or all(math.isnan(v) for v in out[:n_value]), (name, list(out[:n_value]))
            return [status]
        return call

    def batch(name, n_in, n_value):
        def call(p, first, refused=True):
            out = (ctypes.c_double * (n * 64))(*([7.0] * (n * 64)))
            inputs = [(ctypes.c_double * n)(first, first)] + [(ctypes.c_double * n)(0.5, 0.5)] * (n_in - 1)
            status = (ctypes.c_int * n)(-7, -7)
            failed = getattr(lib, name)(ctypes.byref(p), *inputs, ctypes.c_size_t(n), out, status)
            assert not refused or (failed == n and all(math.isnan(v) for v in out[:n * n_value])), name
            return list(status)
        return call

    for f in manifest["functions"]:
        k = len(f["inputs"])
        if k == 0:
            def call(p, first, refused=True, name=f"rimless_{f['name']}", n_value=f["n_value"]):
                out = (ctypes.c_double * 64)(*([7.0] * 64))
                status = getattr(lib, name)(ctypes.byref(p), out)
                assert not refused or all(math.isnan(v) for v in out[:n_value]), name
                return [status]
            calls.append((f"rimless_{f['name']}", call))
        else:
            calls.append((f"rimless_{f['name']}", scalar(f"rimless_{f['name']}", k, f["n_value"])))
            calls.append((f"rimless_{f['name']}_batch", batch(f"rimless_{f['name']}_batch", k, f["n_value"])))
    n_gait = len(manifest["hybrid"]["gait_fields"])
    for model_index, model in enumerate(manifest["hybrid"]["models"]):
        def gait(p, first, refused=True, m=model_index):
            out = (ctypes.c_double * n_gait)()
            return [lib.rimless_hybrid_gait(ctypes.byref(p), m, ctypes.c_double(first), ctypes.c_double(0.1), out)]

        def guess(p, first, refused=True, m=model_index):
            out = (ctypes.c_double * n_gait)()
            return [lib.rimless_hybrid_gait_guess(ctypes.byref(p), m, ctypes.c_double(first), ctypes.c_double(0.1),
                                                  ctypes.c_double(3.0), out)]

        def gait_batch(p, first, refused=True, m=model_index):
            out, status = (ctypes.c_double * (n * n_gait))(), (ctypes.c_int * n)(-7, -7)
            u0, t_set = (ctypes.c_double * n)(first, first), (ctypes.c_double * n)(0.1, 0.2)
            failed = lib.rimless_hybrid_gait_batch(ctypes.byref(p), m, u0, t_set, ctypes.c_size_t(n), out, status)
            assert not refused or (failed == n and all(math.isnan(v) for v in out)), m
            return list(status)
        calls += [(f"rimless_hybrid_gait[{model}]", gait), (f"rimless_hybrid_gait_guess[{model}]", guess),
                  (f"rimless_hybrid_gait_batch[{model}]", gait_batch)]
    return calls


def _routes() -> list[tuple[str, dict, dict]]:
    """Every two-legged walker's generated route and its variants' (name, the route's record, the
    walker's manifest), from the walkers' manifests."""
    routes = []
    for walker in rimless.walkers():
        manifest = _library.manifest(walker)
        record = manifest.get("generated_route") or {}
        for r in [record, *record.get("variants", {}).values()] if record else []:
            routes.append((r["fixed_point"], r, manifest))
    return routes


def _step_maps() -> list[tuple[str, dict, dict]]:
    """Every two-legged walker's generated step map (codegen/step_map_route.py): (its single
    step's entry point, its record, the walker's manifest), from the walkers' manifests."""
    return [(r["step_map"], r, m) for m in map(_library.manifest, rimless.walkers())
            for r in [m.get("step_map_route") or {}] if r]


def _declared_with_params() -> set[str]:
    """Every function the public headers declare that takes a walker's parameters (the wheel's
    rimless_params, or a route's parameter vector p), CasADi's calling convention aside (its
    functions take arg and res arrays: casadi.external's, whose verdict rimless_hybrid_check_gait
    gives)."""
    names = set()
    for header in sorted(ROOT.glob("generated/*/c/*.h")):
        if header.name.endswith("_casadi.h"):
            continue
        text = re.sub(r"/\*.*?\*/", " ", header.read_text(), flags=re.DOTALL)
        for name, args in re.findall(r"^RIMLESS_API [\w \*]*?\b(rimless_\w+)\(([^)]*)\)", text, re.MULTILINE):
            if re.search(r"_params \*p\b|const double \*p\b", args):
                names.add(name)
    return names


def test_the_entry_points_checked_are_every_declared_one_that_takes_parameters():
    """The lists the tests below call, made from the manifests, are every entry point the headers
    declare with parameters: none is left unchecked."""
    called = {name.split("[")[0] for name, _ in _wheel_calls(_library.manifest())}
    called |= {name for name, _, _ in _routes()}
    called |= {name + suffix for name, _, _ in _step_maps() for suffix in ("", "_batch")}
    assert called == _declared_with_params()
    assert len(called) > 40 and "rimless_compass_linear_fixed_point" in called


@pytest.mark.parametrize("case", list(WHEEL_BAD_PARAMS))
def test_every_wheel_entry_point_refuses_bad_parameters_with_the_same_status(case):
    """Each closed form (scalar and batch) and the fast route (gait, guess, batch; each model)
    returns the one status of its parameters (rimless_internal_check_params's), named here."""
    values, reason = WHEEL_BAD_PARAMS[case]
    p = (ctypes.c_double * 6)(*values)
    calls = _wheel_calls(_library.manifest())
    got = {name: call(p, 1.0) for name, call in calls}
    wrong = {name: statuses for name, statuses in got.items() if set(statuses) != {CODES[reason]}}
    assert wrong == {}, (reason, wrong)
    assert len(got) == len(calls) > 40


@pytest.mark.parametrize("case", ["M < 0", "alpha > pi/2", "d < 0", "phi NaN"])
def test_a_nonfinite_input_comes_before_the_parameters_everywhere(case):
    """The documented order, the same at every entry point with inputs: a non-finite input is
    NONFINITE_INPUT whatever the parameters (here each also invalid)."""
    p = (ctypes.c_double * 6)(*WHEEL_BAD_PARAMS[case][0])
    calls = [(name, call) for name, call in _wheel_calls(_library.manifest()) if name != "rimless_barrier_bounds"]
    got = {name: call(p, NAN) for name, call in calls}
    wrong = {name: statuses for name, statuses in got.items() if set(statuses) != {CODES["NONFINITE_INPUT"]}}
    assert wrong == {}, wrong


def test_the_wheel_entry_points_accept_the_papers_parameters():
    """The control: at the paper's parameters no entry point reports a parameter's status."""
    p = (ctypes.c_double * 6)(*PAPER)
    parameter_codes = {CODES[reason] for _, reason in WHEEL_BAD_PARAMS.values()}
    lib = _lib()
    assert lib.rimless_barrier_bounds(ctypes.byref(p), (ctypes.c_double * 2)()) == 0
    out = (ctypes.c_double * 14)()
    assert lib.rimless_hybrid_gait(ctypes.byref(p), 0, ctypes.c_double(1.0), ctypes.c_double(0.1), out) == 0
    statuses = {name: call(p, 1.0, refused=False) for name, call in _wheel_calls(_library.manifest())}
    assert {name: s for name, s in statuses.items() if set(s) & parameter_codes} == {}
    assert statuses["rimless_F"] == [0] and statuses["rimless_F_batch"] == [0, 0]


def _route_cases(manifest: dict) -> dict[str, tuple[list[float], str]]:
    """The route's walker's defaults, one parameter at a time outside the sign its table gives
    (positive: 0 and -1; non-negative: -1), or NaN, or infinite; with the reason each must give."""
    table = manifest["parameter_table"]
    defaults = [row["default"] for row in table]
    cases = {}
    for i, row in enumerate(table):
        bad = {"positive": [0.0, -1.0], "nonnegative": [-1.0]}.get(row.get("sign", "real"), [])
        for v in bad:
            cases[f"{row['name']} = {v}"] = ([v if j == i else d for j, d in enumerate(defaults)], "PARAMETER_SIGN")
        for v in (NAN, INF):
            cases[f"{row['name']} = {v}"] = ([v if j == i else d for j, d in enumerate(defaults)], "NONFINITE_INPUT")
    return cases


@pytest.mark.parametrize("route", [name for name, _, _ in _routes()])
def test_every_two_legged_route_refuses_bad_parameters_with_its_status(route):
    """Each generated route checks its parameter vector through its one function: finite, then the
    sign of the walker's table (before: a negative mass ran the search, and Newton answered)."""
    lib = _lib()
    (_, record, manifest), = [r for r in _routes() if r[0] == route]
    codes = {s["name"]: s["code"] for s in record["statuses"]}
    function = getattr(lib, route)
    n = len(manifest["walker"]["state"])
    guess = (ctypes.c_double * n)(*([0.2, -0.2, -1.0, -0.3] * n)[:n])
    cases = _route_cases(manifest)
    assert len(cases) >= 2 * len(manifest["parameter_table"])
    results = {}
    for case, (values, reason) in cases.items():
        p = (ctypes.c_double * len(values))(*values)
        state, period, jacobian = (ctypes.c_double * n)(), ctypes.c_double(), (ctypes.c_double * (n * n))()
        results[case] = (function(guess, p, state, ctypes.byref(period), jacobian), codes[reason])
        # A non-finite guess comes first, whatever the parameters.
        nan_guess = (ctypes.c_double * n)(*([NAN] * n))
        assert function(nan_guess, p, state, ctypes.byref(period), jacobian) == codes["NONFINITE_INPUT"], case
    wrong = {case: got for case, got in results.items() if got[0] != got[1]}
    assert wrong == {}, wrong


# Each call with one pointer argument NULL, run in a subprocess (a crash is a failure, not the
# end of the session): prints the function, the argument and the status.
NULL_CALLS = textwrap.dedent("""
    import ctypes, sys
    from rimless import _library
    lib = ctypes.CDLL(str(_library.library_path()))
    manifest = _library.manifest()
    P = (ctypes.c_double * 6)(1.0, 1.0, 9.81, 0.7853981633974483, 0.1, 0.0)
    def buf(n=64):
        return ctypes.cast((ctypes.c_double * n)(*([0.5] * n)), ctypes.c_void_p)
    def call(name, kinds, expected):
        for i, kind in enumerate(kinds):
            if kind not in ("params", "ptr"):
                continue
            args = []
            for j, k in enumerate(kinds):
                if j == i:
                    args.append(None)
                elif k == "params":
                    args.append(ctypes.cast(P, ctypes.c_void_p))
                elif k == "ptr":
                    args.append(buf())
                elif k == "int":
                    args.append(ctypes.c_int(0))
                elif k == "size":
                    args.append(ctypes.c_size_t(2))
                else:
                    args.append(ctypes.c_double(0.5))
            print(name, i, getattr(lib, name)(*args), expected, flush=True)
    for f in manifest["functions"]:
        n = len(f["inputs"])
        call(f"rimless_{f['name']}", ["params", *["double"] * n, "ptr"], 102)
        if n:   # the batch: inputs, n, out; its status array is optional (NULL: not written)
            call(f"rimless_{f['name']}_batch", ["params", *["ptr"] * n, "size", "ptr", "status"], -102)
    call("rimless_hybrid_gait", ["params", "int", "double", "double", "ptr"], 102)
    call("rimless_hybrid_gait_guess", ["params", "int", "double", "double", "double", "ptr"], 102)
    call("rimless_hybrid_gait_batch", ["params", "int", "ptr", "ptr", "size", "ptr", "status"], -102)
    call("rimless_hybrid_accept_gait", ["int", "ptr"], 102)
    call("rimless_hybrid_check_gait", ["int", "ptr"], 102)
    # The entry points in CasADi's calling convention (casadi.external): arg, res and the work
    # arrays, each NULL in turn, the others of the sizes _work gives, the inputs valid.
    for model in manifest["hybrid"]["models"]:
        name = f"rimless_hybrid_gait_{model}"
        sizes = [ctypes.c_longlong() for _ in range(4)]
        getattr(lib, name + "_work")(*(ctypes.byref(v) for v in sizes))
        n_arg, n_res, n_iw, n_w = (max(1, v.value) for v in sizes)
        inputs = [(ctypes.c_double * 1)(3.0), (ctypes.c_double * 1)(1.0), (ctypes.c_double * 1)(0.1), P]
        arg = (ctypes.c_void_p * n_arg)(*[ctypes.cast(x, ctypes.c_void_p) for x in inputs])
        gait = (ctypes.c_double * 64)()
        res = (ctypes.c_void_p * n_res)(ctypes.cast(gait, ctypes.c_void_p))
        iw, w = (ctypes.c_longlong * n_iw)(), (ctypes.c_double * n_w)()
        full = [arg, res, iw, w]
        print(name, "all", getattr(lib, name)(*full, 0), 0, flush=True)
        for i in (0, 1, 3) if sizes[2].value == 0 else (0, 1, 2, 3):
            args = [None if j == i else a for j, a in enumerate(full)]
            print(name, i, getattr(lib, name)(*args, 0), 102, flush=True)
""")


def test_every_pointer_argument_null_is_its_own_status():
    proc = subprocess.run([sys.executable, "-c", NULL_CALLS], capture_output=True, text=True, timeout=120,
                          check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = [line.split() for line in proc.stdout.splitlines()]
    assert len(lines) > 100
    wrong = [line for line in lines if line[2] != line[3]]
    assert wrong == [], wrong
    assert CODES["NULL_POINTER"] == 102


def test_set_num_threads_while_batches_run_is_race_free(root, tmp_path, c_build):
    """Before: rimless_set_num_threads wrote the count that running batches read, unguarded (a
    data race under TSan). Now each batch takes the count when it starts, under a lock."""
    exe = c_build("tsan").link(root / "tests" / "c" / "set_threads_driver.c", tmp_path / "set_threads_driver")
    proc = subprocess.run([str(exe)], capture_output=True, text=True, timeout=900, check=False)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "ThreadSanitizer" not in proc.stderr, proc.stderr[-3000:]
    assert proc.stdout.split() == ["batches", "3", "3", "mismatches", "0", "0"], proc.stdout


@pytest.mark.parametrize("step_map", [name for name, _, _ in _step_maps()])
def test_every_step_map_refuses_bad_parameters_with_its_status(step_map):
    """Each generated step map, single and batch, checks its parameter vector through its one
    function, as the routes do: finite, then the sign of the walker's table (before: only finite,
    and a negative mass took a step)."""
    lib = _lib()
    (_, record, manifest), = [r for r in _step_maps() if r[0] == step_map]
    codes = {s["name"]: s["code"] for s in record["statuses"]}
    single, batch = getattr(lib, step_map), getattr(lib, step_map + "_batch")
    n = len(manifest["walker"]["state"])
    cases = _route_cases(manifest)
    assert len(cases) >= 2 * len(manifest["parameter_table"])
    wrong = {}
    for case, (values, reason) in cases.items():
        p = (ctypes.c_double * len(values))(*values)
        start = (ctypes.c_double * n)(*([0.2, -0.2, -1.0, -0.3] * n)[:n])
        after, time = (ctypes.c_double * n)(), ctypes.c_double()
        got = single(start, p, after, ctypes.byref(time))
        out, times = (ctypes.c_double * (2 * n))(), (ctypes.c_double * 2)()
        status, completed = (ctypes.c_int * 2)(-7, -7), (ctypes.c_int * 2)(-7, -7)
        starts = (ctypes.c_double * (2 * n))(*(list(start) * 2))
        rc = batch(starts, ctypes.c_size_t(2), p, ctypes.c_size_t(0), 1, out, times, status, completed)
        if (got, rc, list(status), list(completed)) != (codes[reason], 0, [codes[reason]] * 2, [0, 0]):
            wrong[case] = (got, rc, list(status), list(completed), codes[reason])
        nan_start = (ctypes.c_double * n)(*([NAN] * n))
        assert single(nan_start, p, after, ctypes.byref(time)) == codes["NONFINITE_INPUT"], case
    assert wrong == {}, wrong
