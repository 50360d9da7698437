"""The two-legged walkers' fixed point with every eigenvalue, side by side: the generated C route
(rimless.walker(name).hybrid.fixed_point, the default), CVODES (route="cvodes") and the SciPy
peer (verify/two_legged_scipy.py: DOP853 at rtol 1e-13 with the variational equations, typed by
hand), each from the same guess, on one thread. Issue #19's target: >= 100x SciPy for the compass
gait, agreeing to 1e-10.

`python -m bench.two_legged_c [OUT_DIR]` writes OUT_DIR/two_legged_c.json and prints a table;
`bench.__main__` takes `two_legged_vs_scipy()` as one entry of bench.json.
"""
from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import rimless
from verify import two_legged_scipy as ref

REPEATS = 7
TARGET_SPEEDUP = 100.0
TARGET_AGREEMENT = 1e-10


# Each measurement lasts at least this long [s]: a C fixed point (about a millisecond) is timed as
# the mean of as many calls, so that on a shared machine it averages over the scheduler's time
# slices as the SciPy peer's single call (hundreds of milliseconds) does.
MIN_MEASUREMENT = 0.1


def _interleaved(contenders: dict, repeats: int) -> dict[str, float]:
    """Median wall time per call of each contender, run in turn within each repeat (noise hits
    them alike); a fast contender's measurement is a batch of calls lasting MIN_MEASUREMENT."""
    times: dict[str, list[float]] = {k: [] for k in contenders}
    batch = {}
    for name, fn in contenders.items():
        t0 = time.perf_counter()
        fn()   # warm-up: library loading, CasADi's Functions built
        fn()
        batch[name] = max(1, int(MIN_MEASUREMENT / max(time.perf_counter() - t0, 1e-9) * 2))
    for _ in range(repeats):
        for name, fn in contenders.items():
            t0 = time.perf_counter()
            for _ in range(batch[name]):
                fn()
            times[name].append((time.perf_counter() - t0) / batch[name])
    return {k: statistics.median(v) for k, v in times.items()}


def _difference(gait, reference) -> float:
    """The largest difference in state, period and eigenvalues (each reference one to the closest)."""
    eigs = [complex(e) for e in reference.eigenvalues]
    return max(float(np.max(np.abs(np.array(gait.state) - np.asarray(reference.state, dtype=float)))),
               abs(gait.period - float(reference.period)),
               max(min(abs(e - g) for g in gait.eigenvalues) for e in eigs))


def _cases():
    """(label, walker, params, guess, the SciPy peer's call) for each benchmark gait."""
    simplest = rimless.walker("simplest_walker")
    yield ("simplest_walker long (stable)", simplest, None, ref.BHOUNSULE_STABLE_STATE,
           lambda: ref.fixed_point(ref.SimplestWalker(ref.BHOUNSULE_GAMMA), ref.BHOUNSULE_STABLE_STATE))
    yield ("simplest_walker short (unstable)", simplest, None, ref.BHOUNSULE_UNSTABLE_STATE,
           lambda: ref.fixed_point(ref.SimplestWalker(ref.BHOUNSULE_GAMMA), ref.BHOUNSULE_UNSTABLE_STATE))
    yield ("compass_gait 3 degrees", rimless.walker("compass_gait"), None, ref.COMPASS_DEFAULT_GUESS,
           lambda: ref.compass_fixed_point(guess=ref.COMPASS_DEFAULT_GUESS))


def two_legged_vs_scipy(repeats: int = REPEATS) -> dict:
    """Median seconds per fixed point with eigenvalues for each route and gait, the speed-ups and
    the agreement with SciPy and CVODES."""
    out = {}
    for label, walker, params, guess, peer in _cases():
        hybrid = walker.hybrid
        contenders = {"C route": lambda h=hybrid, g=guess, p=params: h.fixed_point(g, p),
                      "SciPy peer": peer,
                      "CVODES route": lambda h=hybrid, g=guess, p=params: h.fixed_point(g, p, route="cvodes")}
        times = _interleaved(contenders, repeats)
        c_gait, cvodes_gait, scipy_gait = (contenders[k]() for k in ("C route", "CVODES route", "SciPy peer"))
        out[label] = {"median_seconds": times,
                      "speedup_vs_scipy": times["SciPy peer"] / times["C route"],
                      "speedup_vs_cvodes": times["CVODES route"] / times["C route"],
                      "max_abs_difference_vs_scipy": _difference(c_gait, scipy_gait),
                      "max_abs_difference_vs_cvodes": _difference(c_gait, cvodes_gait)}
    return {"cases": out, "repeats": repeats, "threads": 1, "target_speedup_compass_gait": TARGET_SPEEDUP,
            "target_agreement": TARGET_AGREEMENT}


def print_table(result: dict) -> None:
    print("two-legged fixed point with eigenvalues (median s, one thread):")
    for label, r in result["cases"].items():
        m = r["median_seconds"]
        print(f"  {label:<34} C {m['C route'] * 1e3:7.2f} ms  SciPy {m['SciPy peer'] * 1e3:7.1f} ms  "
              f"CVODES {m['CVODES route'] * 1e3:7.1f} ms  {r['speedup_vs_scipy']:6.0f}x SciPy  "
              f"{r['speedup_vs_cvodes']:6.0f}x CVODES  agreement {r['max_abs_difference_vs_scipy']:.1e} (SciPy), "
              f"{r['max_abs_difference_vs_cvodes']:.1e} (CVODES)")
    print(f"  target: >= {result['target_speedup_compass_gait']:.0f}x SciPy for the compass gait, agreeing to "
          f"{result['target_agreement']:.0e}")


def main(argv=None) -> int:
    out = Path((argv or sys.argv[1:] or ["report/build"])[0])
    out.mkdir(parents=True, exist_ok=True)
    result = two_legged_vs_scipy()
    (out / "two_legged_c.json").write_text(json.dumps(result, indent=1) + "\n")
    print_table(result)
    print(f"wrote {out / 'two_legged_c.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
