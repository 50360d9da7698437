"""The chaos benchmarks (issue #29): the generated C batch step map beside a Python loop over
`w.simulate` (the CVODES route) and the hand-typed SciPy model (verify/two_legged_scipy.py), in one
run, alternating the contenders (bench.__main__.interleaved); and the wall and CPU times of the
issue's two sized targets, the simplest walker's 1000 x 1000 basin on Schwab & Wisse's slice and
its 2000-slope bifurcation diagram.

    python -m bench.chaos [OUT_DIR] [--quick]     → OUT_DIR/bench_chaos.json and a printed table

Nothing here asserts a speed: these are measurements, the targets printed beside them.
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import numpy as np

import rimless
from bench.timing import interleaved
from pipeline import atomic
from rimless import _batch, _library, chaos

# States a contender steps once, per measurement: the C batch's many, the loops' few (a CVODES or
# SciPy step takes tens of milliseconds), each reported per step.
BATCH_STATES = 4000
LOOP_STATES = 4
REPEATS = 5
SW_GAMMA = 0.004
SW_BOX = ((0.05, 0.35), (-0.45, -0.05))


def _slice(theta: np.ndarray, thd: np.ndarray) -> np.ndarray:
    """Schwab & Wisse's slice of the simplest walker: phi = 2 theta, phid = (1 - cos 2 theta) thd."""
    return np.stack([theta, thd, 2 * theta, (1 - np.cos(2 * theta)) * thd], axis=-1)


def _near_gait(name: str, count: int) -> np.ndarray:
    w = rimless.walker(name)
    g = np.array(w.gait().state)
    rng = np.random.default_rng(7)
    if name == "simplest_walker":
        return _slice(g[0] + 1e-3 * rng.standard_normal(count), g[1] + 1e-3 * rng.standard_normal(count))
    return g + 1e-2 * rng.standard_normal((count, g.size))


def step_maps() -> dict:
    """Seconds a step, median over REPEATS: the C batch (library threads and one), the Python loop
    over w.simulate (one step each) and the SciPy model's step, from states near each walker's gait."""
    from verify import two_legged_scipy as peer
    models = {"simplest_walker": peer.SimplestWalker(), "compass_gait": peer.CompassGait()}
    lib = _library.load()
    out: dict = {}
    for name, model in models.items():
        w = rimless.walker(name)
        many, few = _near_gait(name, BATCH_STATES), _near_gait(name, LOOP_STATES)
        threads = lib.rimless_get_num_threads()

        def batch_one_thread(x=many, w=w) -> None:
            previous = lib.rimless_set_num_threads(1)
            try:
                _batch.step_map_batch(w, x)
            finally:
                lib.rimless_set_num_threads(previous)

        medians = interleaved({
            "C batch": lambda x=many, w=w: _batch.step_map_batch(w, x),
            "C batch, one thread": batch_one_thread,
            "Python loop over w.simulate": lambda x=few, w=w: [w.simulate(tuple(s), 1) for s in x],
            "SciPy model": lambda x=few, m=model: [peer.step(m, s, jacobian=False) for s in x],
        }, repeats=REPEATS)
        per_step = {k: v / (BATCH_STATES if k.startswith("C batch") else LOOP_STATES) for k, v in medians.items()}
        out[name] = {"seconds_per_step": per_step, "threads": threads,
                     "ratio_simulate_to_batch": per_step["Python loop over w.simulate"] / per_step["C batch"],
                     "ratio_scipy_to_batch": per_step["SciPy model"] / per_step["C batch"],
                     "ratio_scipy_to_batch_one_thread": per_step["SciPy model"] / per_step["C batch, one thread"]}
    return out


def _timed(fn) -> tuple[object, float, float]:
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def sized_targets(cells: int = 1000, slopes: int = 2000) -> dict:
    """The issue's targets, each run once: the basin (cells x cells, 200 steps) and the diagram
    (slopes x (1000 transient + 200 kept)), wall and CPU seconds (CPU: every thread's)."""
    w = rimless.walker("simplest_walker")
    theta, thd = np.meshgrid(np.linspace(*SW_BOX[0], cells), np.linspace(*SW_BOX[1], cells), indexing="ij")
    grid = _slice(theta, thd)
    basin, b_wall, b_cpu = _timed(lambda: chaos.basin(w, w.Params(gamma=SW_GAMMA), grid, steps=200))
    gammas = np.linspace(0.009, 0.0191, slopes)
    diagram, d_wall, d_cpu = _timed(lambda: chaos.bifurcation(w, w.Params(), gammas, transient=1000, keep=200))
    assert isinstance(basin, chaos.Basin) and isinstance(diagram, chaos.Bifurcation)
    return {"basin": {"cells": cells * cells, "wall_seconds": b_wall, "cpu_seconds": b_cpu, "target_wall_seconds": 60,
                      "fraction": basin.fraction, "fraction_error": basin.fraction_error,
                      "box": SW_BOX, "gamma": SW_GAMMA},
            "bifurcation": {"slopes": slopes, "steps": slopes * 1200, "wall_seconds": d_wall, "cpu_seconds": d_cpu,
                            "target_wall_seconds": 60, "fell": int(np.count_nonzero(diagram.status))},
            "load_average": os.getloadavg(), "threads": _library.load().rimless_get_num_threads()}


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    quick = "--quick" in args
    paths = [a for a in args if not a.startswith("--")]
    out = Path(paths[0] if paths else "report/build")
    out.mkdir(parents=True, exist_ok=True)
    results = {"step_maps": step_maps(),
               "sized_targets": sized_targets(*((100, 200) if quick else ()))}
    atomic.write_text(out / "bench_chaos.json", json.dumps(results, indent=1) + "\n")
    for name, r in results["step_maps"].items():
        times = ", ".join(f"{k} {v * 1e6:.1f} us" for k, v in r["seconds_per_step"].items())
        print(f"{name} a step: {times}; w.simulate/batch {r['ratio_simulate_to_batch']:.0f}x, "
              f"SciPy/batch {r['ratio_scipy_to_batch']:.0f}x ({r['ratio_scipy_to_batch_one_thread']:.0f}x one thread)")
    s = results["sized_targets"]
    print(f"basin {s['basin']['cells']:,} cells: {s['basin']['wall_seconds']:.1f} s wall, {s['basin']['cpu_seconds']:.1f} s CPU "
          f"(target <= 60 s wall); fraction {s['basin']['fraction']:.5f} +- {s['basin']['fraction_error']:.5f}")
    print(f"bifurcation {s['bifurcation']['steps']:,} steps: {s['bifurcation']['wall_seconds']:.1f} s wall, "
          f"{s['bifurcation']['cpu_seconds']:.1f} s CPU (target <= 60 s wall); load average {s['load_average']}, "
          f"{s['threads']} threads")
    print(f"wrote {out / 'bench_chaos.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
