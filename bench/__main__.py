"""`python -m bench [OUT_DIR]`: side-by-side benchmarks → bench.json and a printed table.

Every comparison is measured in one process, alternating the contenders run by run so that
machine noise hits them alike, and reports medians. Nothing here asserts a speed: these are
measurements, the targets are printed beside them.
"""
from __future__ import annotations

import ctypes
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
from bench import scipy_peer
from rimless import analytic, hybrid

ROOT = Path(__file__).resolve().parent.parent
N_POINTS = 1_000_000
REPEATS = 7


def interleaved(contenders: dict, repeats: int = REPEATS) -> dict[str, float]:
    """Median wall time per contender, running them in turn within each repeat."""
    times = {k: [] for k in contenders}
    for fn in contenders.values():
        fn()  # warm-up (library loading, JIT-free caches)
    for _ in range(repeats):
        for name, fn in contenders.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}


def _compile(src: str, out: Path, extra: list[str], libs: tuple[str, ...] = ()) -> Path:
    subprocess.run(["gcc", "-std=c99", "-O3", "-Wall", "-Wextra", "-Werror", "-pedantic", *extra,
                    "-o", str(out), str(ROOT / "bench" / src), *libs, "-lm"], check=True)
    return out


def qbar_million(scratch: Path) -> dict:
    rng = np.random.default_rng(1)
    u = rng.uniform(-0.5, 2.0, N_POINTS)
    t = rng.uniform(0.0, 0.2, N_POINTS)
    p = rimless.Params()
    par = np.array([p.M, p.l, p.g, p.alpha, p.phi])

    derived = {r["name"]: r for r in json.loads((ROOT / "generated/derived.json").read_text())["results"]}
    from derivations import symbols as S
    qbar_expr = sp.sympify(derived["qbar"]["srepr"][0])
    lambdified = sp.lambdify((S.M, S.l, S.g, S.alpha, S.phi, S.u0, S.t_set), qbar_expr, "numpy")

    cg = ca.Function.load(str(ROOT / "generated/casadi/rimless_cg_qbar.casadi"))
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
        "sympy.lambdify + NumPy": lambda: lambdified(*par, u, t),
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


FLOQUET_POINTS = ((1.0, 0.1), (0.5, 0.05), (-0.3, 0.1), (1.5, 0.15), (0.2, 0.02))


def floquet_vs_scipy() -> dict:
    p = rimless.Params()
    args = (p.M, p.l, p.g, p.alpha, p.phi)
    guesses = {pt: math.cos(p.alpha) * analytic.steady_velocity(*pt) for pt in FLOQUET_POINTS}
    ours = {pt: hybrid.floquet_qbar(*pt) for pt in FLOQUET_POINTS}
    reference = {pt: hybrid.floquet_qbar(*pt, integrator="cvodes") for pt in FLOQUET_POINTS}
    peer = {pt: scipy_peer.floquet_qbar(*pt, *args, guesses[pt]) for pt in FLOQUET_POINTS}
    agreement = max(abs(ours[pt] - peer[pt]) for pt in FLOQUET_POINTS)
    fast, cvodes = "rimless.hybrid (generated RK + fast_newton)", "rimless.hybrid, integrator='cvodes'"
    peer_name = "SciPy solve_ivp DOP853 + variational eq."
    contenders = {
        fast: lambda: [hybrid.floquet_qbar(*pt) for pt in FLOQUET_POINTS],
        cvodes: lambda: [hybrid.floquet_qbar(*pt, integrator="cvodes") for pt in FLOQUET_POINTS],
        peer_name: lambda: [scipy_peer.floquet_qbar(*pt, *args, guesses[pt]) for pt in FLOQUET_POINTS],
    }
    medians = {k: v / len(FLOQUET_POINTS) for k, v in interleaved(contenders, repeats=REPEATS).items()}
    from verify.hybrid_checks import sweep
    experiment = rimless.load_experiment()
    t_values = np.linspace(0.0, 1.05 * analytic.linear_period(experiment.u0, 0.0), 43)
    t0 = time.perf_counter()
    sweep(t_values, "t_set", experiment.u0, d0=experiment.initial_error, steps=experiment.steps)
    fig5 = time.perf_counter() - t0
    return {"median_seconds_per_point": medians, "reference": fast,
            "speedup_vs_scipy": medians[peer_name] / medians[fast],
            "speedup_vs_scipy_cvodes_route": medians[peer_name] / medians[cvodes],
            "max_abs_difference_between_the_two": agreement,
            "max_abs_difference_cvodes_route_vs_scipy": max(abs(reference[pt] - peer[pt]) for pt in FLOQUET_POINTS),
            "points": len(FLOQUET_POINTS), "fig5_sweep_seconds": fig5, "fig5_sweep_points": len(t_values),
            "targets": {"speedup_vs_scipy": ">= 20", "max_abs_difference_between_the_two": "<= 1e-9"}}


def main(argv=None) -> int:
    out = Path((argv or sys.argv[1:] or ["report/build"])[0])
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as scratch:
        results = {"qbar_million_points": qbar_million(Path(scratch)),
                   "scalar_calls": scalar_calls(Path(scratch)),
                   "floquet_nonlinear": floquet_vs_scipy()}
    import platform
    results["machine"] = {"python": platform.python_version(), "processor": platform.processor() or platform.machine(),
                          "cores": __import__("os").cpu_count()}
    (out / "bench.json").write_text(json.dumps(results, indent=1) + "\n")
    q, s, f = results["qbar_million_points"], results["scalar_calls"], results["floquet_nonlinear"]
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
    print(f"  speed-up vs SciPy {f['speedup_vs_scipy']:.1f}x (target >= 20; CVODES route "
          f"{f['speedup_vs_scipy_cvodes_route']:.2f}x); the two agree to {f['max_abs_difference_between_the_two']:.1e}")
    print(f"Fig. 5 sweep ({f['fig5_sweep_points']} T_set values, 5 curves): {f['fig5_sweep_seconds']:.1f} s")
    print(f"wrote {out / 'bench.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
