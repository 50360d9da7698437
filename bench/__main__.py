"""`python -m bench [OUT_DIR]`: side-by-side benchmarks → bench.json and a printed table.

Every comparison is measured in one process, alternating the contenders run by run so that
machine noise hits them alike, and reports medians. Nothing here asserts a speed: these are
measurements, the targets are printed beside them.
"""
from __future__ import annotations

import ctypes
import dataclasses
import json
import math
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
import sympy as sp

import rimless
from bench import chaos, scipy_peer, semi_passive_compass
from bench.timing import REPEATS, interleaved
from pipeline import atomic
from rimless import analytic, hybrid

ROOT = Path(__file__).resolve().parent.parent
N_POINTS = 1_000_000


def _compile(src: str, out: Path, extra: list[str], libs: tuple[str, ...] = ()) -> Path:
    subprocess.run(["gcc", "-std=c99", "-O3", "-Wall", "-Wextra", "-Werror", "-pedantic", *extra,
                    "-o", str(out), str(ROOT / "bench" / src), *libs, "-lm"], check=True)
    return out


def qbar_million(scratch: Path) -> dict:
    rng = np.random.default_rng(1)
    u = rng.uniform(-0.5, 2.0, N_POINTS)
    t = rng.uniform(0.0, 0.2, N_POINTS)
    p = rimless.Params()
    # Every parameter of the walker, in the C struct's order (rimless.Params's fields): the CasADi
    # Function takes them all; lambdify and the hand-written loop read the five (47) uses.
    par = np.array([getattr(p, f.name) for f in dataclasses.fields(rimless.Params)])

    derived = {r["name"]: r for r in json.loads((ROOT / "generated/rimless_wheel/derived.json").read_text())["results"]}
    from walkers.rimless_wheel.derivation import symbols as S
    qbar_expr = sp.sympify(derived["qbar"]["srepr"][0])
    lambdified = sp.lambdify((S.M, S.l, S.g, S.alpha, S.phi, S.u0, S.t_set), qbar_expr, "numpy")

    cg = ca.Function.load(str(ROOT / "generated/rimless_wheel/casadi/rimless_cg_qbar.casadi"))
    mapped = cg.map(N_POINTS, "serial")

    hand = ctypes.CDLL(str(_compile("qbar_handwritten.c", scratch / "hand.so", ["-fPIC", "-shared"])))
    dp = ctypes.POINTER(ctypes.c_double)
    hand.qbar_handwritten.argtypes = [dp, dp, dp, ctypes.c_size_t, dp]
    out = np.empty(N_POINTS)

    def run_hand():
        hand.qbar_handwritten(par.ctypes.data_as(dp), u.ctypes.data_as(dp), t.ctypes.data_as(dp), N_POINTS,
                              out.ctypes.data_as(dp))

    ref = analytic.qbar(u, t)
    run_hand()
    agree = float(np.nanmax(np.abs(out - ref)))
    cores = analytic.num_threads()

    def ours(threads):
        def run():
            analytic.set_num_threads(threads)
            analytic.qbar(u, t)
        return run

    all_cores, one_core = f"rimless.analytic, {cores} threads", "rimless.analytic, 1 thread"
    contenders = {
        all_cores: ours(cores),
        one_core: ours(1),
        "sympy.lambdify + NumPy": lambda: lambdified(*par[:5], u, t),
        "CasADi SX Function map": lambda: mapped(*par, u[None, :], t[None, :]),
        "hand-written C loop, -O3": run_hand,
    }
    try:
        medians = interleaved(contenders, repeats=REPEATS)
    finally:
        analytic.set_num_threads(None)
    lam, hand = medians["sympy.lambdify + NumPy"], medians["hand-written C loop, -O3"]
    return {"points": N_POINTS, "threads": cores, "median_seconds": medians, "reference": all_cores,
            # The targets are read on the default path (all cores); the one-thread figures
            # compare like with like, the peers being single-threaded.
            "speedup_vs_lambdify": lam / medians[all_cores],
            "speedup_vs_lambdify_one_thread": lam / medians[one_core],
            "ratio_to_handwritten": medians[all_cores] / hand,
            "ratio_to_handwritten_one_thread": medians[one_core] / hand,
            "handwritten_max_abs_difference": agree,
            "targets": {"speedup_vs_lambdify": ">= 3", "ratio_to_handwritten": "<= 1.3"}}


def scalar_calls(scratch: Path) -> dict:
    # Python: median over runs of 100 000 calls.
    runs = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(100_000):
            analytic.qbar(1.0, 0.1)
        runs.append((time.perf_counter() - t0) / 100_000)
    lib_dir = str(rimless.library_path().parent)
    exe = _compile("scalar_c.c", scratch / "scalar_c", ["-I", str(rimless.include_dir())],
                   ("-L", lib_dir, "-lrimless", f"-Wl,-rpath,{lib_dir}"))
    ns = float(subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()[0])
    return {"python_scalar_us": statistics.median(runs) * 1e6, "c_scalar_ns": ns,
            "targets": {"python_scalar_us": "<= 3", "c_scalar_ns": "<= 100"}}


EXACT_QBAR_POINTS = ((1.0, 0.1), (0.5, 0.05), (-0.3, 0.1), (1.5, 0.15), (0.2, 0.02))
# Long torque phases, as (u0 [N·m], ω T_set): gaits of both models on the paper's walker, in 19 and
# 32 Taylor pieces (the route served ω T_set ≤ 1.28 before, and these took CVODES).
LONG_POINTS = ((-0.3, 3.0), (-0.4, 5.0))
CVODES_ROUTE = "rimless.hybrid, integrator='cvodes'"
FLOQUET_BATCH = 1_000_000


def exact_qbar_vs_scipy(scratch: Path) -> dict:
    """The nonlinear multiplier: the generated route (scalar Python call, one thread) beside the
    CVODES route and the SciPy peer, per point; then 10⁶ points in one array call on every core."""
    p = rimless.Params()
    args = (p.M, p.l, p.g, p.alpha, p.phi)
    guesses = {pt: math.cos(p.alpha) * analytic.steady_velocity(*pt) for pt in EXACT_QBAR_POINTS}
    ours = {pt: hybrid.qbar(*pt) for pt in EXACT_QBAR_POINTS}
    reference = {pt: hybrid.qbar(*pt, integrator="cvodes") for pt in EXACT_QBAR_POINTS}
    peer = {pt: scipy_peer.exact_qbar(*pt, *args, guesses[pt]) for pt in EXACT_QBAR_POINTS}
    fast, cvodes = "rimless.hybrid, generated route (scalar call)", "rimless.hybrid, integrator='cvodes'"
    peer_name = "SciPy solve_ivp DOP853 + variational eq."
    # The fast route is run 200 times per repeat (and divided back): one pass is below the clock's grain.
    contenders = {
        fast: lambda: [hybrid.qbar(*pt) for _ in range(200) for pt in EXACT_QBAR_POINTS],
        cvodes: lambda: [hybrid.qbar(*pt, integrator="cvodes") for pt in EXACT_QBAR_POINTS],
        peer_name: lambda: [scipy_peer.exact_qbar(*pt, *args, guesses[pt]) for pt in EXACT_QBAR_POINTS],
    }
    medians = {k: v / len(EXACT_QBAR_POINTS) for k, v in interleaved(contenders, repeats=REPEATS).items()}
    medians[fast] /= 200

    # The C call alone, the route's own cost (bench/hybrid_c.c), both models.
    lib_dir = str(rimless.library_path().parent)
    exe = _compile("hybrid_c.c", scratch / "hybrid_c", ["-I", str(rimless.include_dir())],
                   ("-L", lib_dir, "-lrimless", f"-Wl,-rpath,{lib_dir}"))
    c_nonlinear, c_linear = (float(x) for x in subprocess.run([str(exe)], capture_output=True, text=True,
                                                                 check=True).stdout.split()[0:3:2])
    long_points = long_torque_phases(exe, p)

    # 10⁶ points in one array call: on one thread and on every core.
    rng = np.random.default_rng(2)
    u = rng.uniform(0.0, 2.0, FLOQUET_BATCH)
    t = rng.uniform(0.02, 0.2, FLOQUET_BATCH)
    cores = analytic.num_threads()
    batch_seconds = {}
    try:
        for threads in (cores, 1):
            analytic.set_num_threads(threads)
            hybrid.qbar(u[:1000], t[:1000])   # warm-up
            t0 = time.perf_counter()
            q = hybrid.qbar(u, t)
            batch_seconds[threads] = time.perf_counter() - t0
    finally:
        analytic.set_num_threads(None)
    gaits = int(np.count_nonzero(np.isfinite(q)))
    # The array call's values are the scalar call's, to the bit, at a sample of its points.
    sample = rng.choice(FLOQUET_BATCH, 200, replace=False)
    bits = all(np.isnan(q[k]) or hybrid.qbar(float(u[k]), float(t[k])) == q[k] for k in sample)

    from verify.hybrid_checks import sweep
    experiment = rimless.load_experiment()
    t_values = np.linspace(0.0, 1.05 * analytic.linear_period(experiment.u0, 0.0), 43)
    t0 = time.perf_counter()
    sweep(t_values, "t_set", experiment.u0, d0=experiment.initial_error, steps=experiment.steps)
    fig5 = time.perf_counter() - t0
    return {"median_seconds_per_point": medians, "reference": fast,
            "c_call_us": {"nonlinear": c_nonlinear, "linear": c_linear},
            "speedup_vs_scipy": medians[peer_name] / medians[fast],
            "speedup_vs_scipy_c_call": medians[peer_name] / (c_nonlinear * 1e-6),
            "speedup_vs_scipy_cvodes_route": medians[peer_name] / medians[cvodes],
            "max_abs_difference_between_the_two": max(abs(ours[pt] - peer[pt]) for pt in EXACT_QBAR_POINTS),
            "max_abs_difference_vs_cvodes_route": max(abs(ours[pt] - reference[pt]) for pt in EXACT_QBAR_POINTS),
            "max_abs_difference_cvodes_route_vs_scipy": max(abs(reference[pt] - peer[pt]) for pt in EXACT_QBAR_POINTS),
            "points": len(EXACT_QBAR_POINTS),
            "batch": {"points": FLOQUET_BATCH, "gaits": gaits, "threads": cores,
                      "seconds": batch_seconds[cores], "seconds_one_thread": batch_seconds[1],
                      "array_equals_scalar_at_200_points": bits},
            "fig5_sweep_seconds": fig5, "fig5_sweep_points": len(t_values),
            "long_torque_phases": long_points,
            "targets": {"speedup_vs_scipy": ">= 1000", "max_abs_difference_between_the_two": "<= 1e-11",
                        "batch_seconds": "<= 10"}}


def long_torque_phases(exe: Path, p: rimless.Params) -> list[dict]:
    """The cost of a gait with a long torque phase (LONG_POINTS), both models: the C call alone,
    the scalar Python call and the CVODES route it replaces, with their difference."""
    points = [(u0, angle / p.omega) for u0, angle in LONG_POINTS]
    words = subprocess.run([str(exe), *(f"{x:.17g}" for pt in points for x in pt)], capture_output=True, text=True,
                           check=True).stdout.split()
    out = []
    for k, ((u0, angle), (_, t_set)) in enumerate(zip(LONG_POINTS, points)):
        for m, model in enumerate(("nonlinear", "linear")):
            c_us, c_status = float(words[4 * k + 2 * m]), int(words[4 * k + 2 * m + 1])
            fast = "rimless.hybrid, generated route (scalar call)"
            cvodes = CVODES_ROUTE
            medians = interleaved({
                fast: lambda u0=u0, t_set=t_set, model=model: [hybrid.qbar(u0, t_set, model=model)
                                                               for _ in range(20)],
                cvodes: lambda u0=u0, t_set=t_set, model=model: hybrid.qbar(u0, t_set, model=model,
                                                                                     integrator="cvodes"),
            }, repeats=3)
            medians[fast] /= 20
            difference = abs(hybrid.qbar(u0, t_set, model=model)
                             - hybrid.qbar(u0, t_set, model=model, integrator="cvodes"))
            out.append({"u0": u0, "torque_angle": angle, "model": model, "c_call_us": c_us, "c_status": c_status,
                        "median_seconds_per_point": medians, "speedup_vs_cvodes_route": medians[cvodes] / medians[fast],
                        "abs_difference_vs_cvodes_route": difference})
    return out


def atlas_vs_paper_point() -> dict:
    """The report's 400 × 400 nonlinear atlas beside as many gaits at the paper's point: the
    report's own measurement (report.atlas_data.speed_beside_paper_point, which its atlas table
    reads), and the atlas's time by status (one batch call of the generated route per status
    class, one run)."""
    from report.atlas_data import axes, dimensionless, speed_beside_paper_point
    from rimless import atlas
    from rimless.hybrid._fixed_point import _gait_batch
    experiment = rimless.load_experiment()
    p = experiment.params
    speed = speed_beside_paper_point(experiment)
    grid = dimensionless(axes(p), p)
    x, y = grid["u0"], grid["t_set"]
    a = atlas.multiplier_map(x, y, p, dimensionless=True)
    reasons = {0: "OK", **a.reasons()}
    u_grid, t_grid = np.meshgrid(x * atlas.torque_unit(p), y / p.omega, indexing="ij")
    by_status = {}
    for code in np.unique(a.status):
        mask = a.status == code
        t0 = time.process_time()
        _gait_batch(u_grid[mask], t_grid[mask], p, "nonlinear")
        seconds = time.process_time() - t0
        by_status[reasons[int(code)]] = {"points": int(mask.sum()), "cpu_seconds": seconds,
                                         "cpu_microseconds_per_point": 1e6 * seconds / mask.sum()}
    names = {"map": f"atlas.multiplier_map, {x.size} x {y.size} (nonlinear)",
             "paper_point": f"hybrid.qbar, {speed['points']:,} gaits at the paper's point"}
    return {**speed, "median_seconds": {names[k]: v for k, v in speed["median_seconds"].items()},
            "median_cpu_seconds": {names[k]: v for k, v in speed["median_cpu_seconds"].items()},
            "by_status": by_status, "targets": {"ratio_to_paper_point": "<= 3"}}


# Repeats of the two-legged fixed points: each takes 0.3 to 3 s, so fewer than the others'.
TWO_LEGGED_REPEATS = 3
C_ROUTE_BATCH_SECONDS = 0.1


def _seconds(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def two_legged_fixed_points() -> dict:
    """A fixed point with every eigenvalue of the return map, per two-legged walker (issue #19):
    rimless's generated C route (the default: fixed-step DOP853 with its Jacobian, Newton in C),
    its CVODES route (3e-15 with forward sensitivities, CasADi's rootfinder) and the hand-typed
    SciPy peer, verify/two_legged_scipy.py (DOP853 at rtol 1e-13 with the variational equations,
    Newton in NumPy), all from the same start (the gait's seed, rimless.atlas), on one thread. A
    C fixed point takes about a millisecond: each of its measurements is a batch of calls lasting
    C_ROUTE_BATCH_SECONDS, so that it averages over the scheduler's time slices as the others do."""
    from rimless._slope_atlas import GAIT_SEEDS
    from verify import two_legged_scipy as peer
    walkers = {
        "simplest_walker": (peer.SimplestWalker(), GAIT_SEEDS["simplest_walker"]["long"][1]),
        "compass_gait": (peer.CompassGait(), GAIT_SEEDS["compass_gait"]["period_one"][1]),
    }
    out = {}
    ours_name, cvodes_name, peer_name = "rimless C route", "rimless CVODES route", "SciPy DOP853 + variational eq."
    for name, (reference, start) in walkers.items():
        hybrid_n = rimless.walker(name).hybrid
        ours, theirs = hybrid_n.fixed_point(start), peer.fixed_point(reference, start)
        calls = max(1, round(C_ROUTE_BATCH_SECONDS / _seconds(lambda h=hybrid_n, x=start: h.fixed_point(x))))

        def c_route(h=hybrid_n, x=start, n=calls) -> None:
            for _ in range(n):
                h.fixed_point(x)

        medians = interleaved({ours_name: c_route,
                               cvodes_name: lambda h=hybrid_n, x=start: h.fixed_point(x, route="cvodes"),
                               peer_name: lambda r=reference, x=start: peer.fixed_point(r, x)},
                              repeats=TWO_LEGGED_REPEATS)
        medians[ours_name] /= calls
        eig_difference = max(min(abs(e - complex(f)) for e in ours.eigenvalues) for f in theirs.eigenvalues)
        out[name] = {"median_seconds": medians, "ratio_scipy_to_rimless": medians[peer_name] / medians[ours_name],
                     "ratio_cvodes_to_c_route": medians[cvodes_name] / medians[ours_name],
                     "max_abs_state_difference": float(np.max(np.abs(np.array(ours.state) - theirs.state))),
                     "abs_period_difference": abs(ours.period - theirs.period),
                     "max_abs_eigenvalue_difference": float(eig_difference), "repeats": TWO_LEGGED_REPEATS,
                     "c_route_calls_per_measurement": calls}
    out["targets"] = {"ratio_scipy_to_rimless": ">= 100 (compass gait, one thread)",
                      "max_abs_eigenvalue_difference": "<= 1e-10"}
    return out


def two_legged_gait_search() -> dict:
    """Every gait of a two-legged walker without a guess (issue #27): `w.gaits()` at its defaults
    (the global search, rimless._search, its cache cleared before each run) against the SciPy peer
    (verify/two_legged_scipy.py) finding the same gaits by Newton from the walker's declared seeds
    (walker.toml [[gaits]]: a guess given), in one run, alternating, on one thread."""
    from rimless import _search
    from rimless._slope_atlas import GAIT_SEEDS
    from verify import two_legged_scipy as peer
    models = {"simplest_walker": peer.SimplestWalker(), "compass_gait": peer.CompassGait()}
    ours_name, peer_name = "rimless w.gaits() (no guess)", "SciPy Newton from the seeds"
    out = {}
    for name, reference in models.items():
        w = rimless.walker(name)
        seeds = [seed for _, seed in GAIT_SEEDS[name].values()]

        def search(w=w) -> list:
            _search._search.cache_clear()
            return w.gaits()

        medians = interleaved({ours_name: search,
                               peer_name: lambda r=reference, s=seeds: [peer.fixed_point(r, x) for x in s]},
                              repeats=TWO_LEGGED_REPEATS)
        gaits = search()
        out[name] = {"median_seconds": medians, "ratio_rimless_search_to_scipy_seeded": medians[ours_name] / medians[peer_name],
                     "gaits": [(g.name, g.stable) for g in gaits], "repeats": TWO_LEGGED_REPEATS}
    out["targets"] = {"median_seconds": "the report's two-legged data in <= 30 s (issue #27)"}
    return out


def main(argv=None) -> int:
    out = Path((argv or sys.argv[1:] or ["report/build"])[0])
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        results = {"qbar_million_points": qbar_million(Path(scratch)),
                   "scalar_calls": scalar_calls(Path(scratch)),
                   "exact_qbar_nonlinear": exact_qbar_vs_scipy(Path(scratch)),
                   "atlas": atlas_vs_paper_point(),
                   "two_legged_fixed_points": two_legged_fixed_points(),
                   "semi_passive_compass_transition": semi_passive_compass.transition_vs_exact_multipliers(),
                   # Issue #29: the C batch step map beside w.simulate and SciPy (bench/chaos.py).
                   "chaos_step_maps": chaos.step_maps(),
                   # Issue #27: every gait without a guess against SciPy from the seeds.
                   "two_legged_gait_search": two_legged_gait_search()}
    import platform
    results["machine"] = {"python": platform.python_version(), "processor": platform.processor() or platform.machine(),
                          "cores": __import__("os").cpu_count()}
    atomic.write_text(out / "bench.json", json.dumps(results, indent=1) + "\n")   # whole or not at all
    q, s, f = results["qbar_million_points"], results["scalar_calls"], results["exact_qbar_nonlinear"]
    print(f"Q̄ over {q['points']:,} points (median s):")
    for k, v in q["median_seconds"].items():
        print(f"  {k:<42} {v:8.4f}")
    print(f"  speed-up vs lambdify {q['speedup_vs_lambdify']:.1f}x with {q['threads']} threads, "
          f"{q['speedup_vs_lambdify_one_thread']:.1f}x with 1 (target >= 3)")
    print(f"  ratio to hand-written C {q['ratio_to_handwritten']:.2f} with {q['threads']} threads, "
          f"{q['ratio_to_handwritten_one_thread']:.2f} with 1 (target <= 1.3)")
    print(f"scalar call: Python {s['python_scalar_us']:.2f} us (target <= 3), C {s['c_scalar_ns']:.1f} ns (target <= 100)")
    print("nonlinear Floquet multiplier per point (median s):")
    for k, v in f["median_seconds_per_point"].items():
        print(f"  {k:<42} {v:8.4f}")
    print(f"  C call alone: {f['c_call_us']['nonlinear']:.2f} us nonlinear, {f['c_call_us']['linear']:.2f} us linear")
    print(f"  speed-up vs SciPy {f['speedup_vs_scipy']:.0f}x from Python, {f['speedup_vs_scipy_c_call']:.0f}x the C call "
          f"(target >= 1000; CVODES route {f['speedup_vs_scipy_cvodes_route']:.2f}x); agreement with SciPy "
          f"{f['max_abs_difference_between_the_two']:.1e} (target <= 1e-11), with CVODES "
          f"{f['max_abs_difference_vs_cvodes_route']:.1e}")
    b = f["batch"]
    print(f"  {b['points']:,} multipliers in one array call: {b['seconds']:.2f} s on {b['threads']} threads "
          f"(target <= 10), {b['seconds_one_thread']:.2f} s on 1; {b['gaits']:,} gaits; "
          f"array equals scalar at 200 points: {b['array_equals_scalar_at_200_points']}")
    print(f"Fig. 5 sweep ({f['fig5_sweep_points']} T_set values, 5 curves): {f['fig5_sweep_seconds']:.1f} s")
    for r in f["long_torque_phases"]:
        m = r["median_seconds_per_point"]
        print(f"  omega T_set = {r['torque_angle']:g} (u0 = {r['u0']:g}, {r['model']}): C call {r['c_call_us']:.1f} us, "
              f"Python {m[f['reference']] * 1e6:.1f} us, CVODES route {m[CVODES_ROUTE] * 1e3:.1f} ms "
              f"({r['speedup_vs_cvodes_route']:.0f}x); difference {r['abs_difference_vs_cvodes_route']:.1e}")
    a = results["atlas"]
    print(f"the stability atlas, {a['points']:,} points (median s of {a['runs']} runs):")
    for k, v in a["median_seconds"].items():
        print(f"  {k:<52} {v:8.2f} wall, {a['median_cpu_seconds'][k]:8.2f} CPU")
    print(f"  ratio {a['ratio_to_paper_point']:.2f} in CPU time (target <= 3), {a['wall_ratio_to_paper_point']:.2f} in wall "
          f"time; {a['microseconds_per_point']:.1f} us a point on "
          f"{a['threads']} threads: {a['target_points']:.0e} points in {a['target_hours']:.2f} h")
    for k, v in a["by_status"].items():
        print(f"  {k:<28} {v['points']:7d} points {v['cpu_seconds']:7.2f} s {v['cpu_microseconds_per_point']:8.1f} us/point (CPU)")
    print("a two-legged walker's fixed point with its eigenvalues (median s, one thread):")
    for name, r in results["two_legged_fixed_points"].items():
        if name == "targets":
            continue
        times = ", ".join(f"{k} {t:.4g}" for k, t in r["median_seconds"].items())
        print(f"  {name:<16} {times}: SciPy/C route {r['ratio_scipy_to_rimless']:.1f} "
              f"(target >= 100 for the compass gait); state {r['max_abs_state_difference']:.1e}, eigenvalues "
              f"{r['max_abs_eigenvalue_difference']:.1e} apart")
    t = results["semi_passive_compass_transition"]
    print("the semi-passive compass gait's multipliers (median s):")
    for k, v in t["median_seconds"].items():
        print(f"  {k:<56} {v:10.6f}")
    print(f"  exact / closed form {t['ratio_exact_to_closed_form']:.0f}x, with its scalar root "
          f"{t['ratio_exact_to_closed_form_with_root']:.0f}x, at the known impact time "
          f"{t['ratio_exact_known_time_to_closed_form']:.0f}x (target >= 100)")
    for name, r in results["chaos_step_maps"].items():
        print(f"the batch step map, {name}: w.simulate/batch {r['ratio_simulate_to_batch']:.0f}x, "
              f"SciPy/batch {r['ratio_scipy_to_batch']:.0f}x (python -m bench.chaos: the basin and the diagram)")
    print("every gait of a two-legged walker without a guess (median s, one thread):")
    for name, r in results["two_legged_gait_search"].items():
        if name == "targets":
            continue
        times = ", ".join(f"{k} {t:.4g}" for k, t in r["median_seconds"].items())
        print(f"  {name:<16} {times}: search/SciPy-seeded {r['ratio_rimless_search_to_scipy_seeded']:.2f}; gaits {r['gaits']}")
    print(f"wrote {out / 'bench.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
