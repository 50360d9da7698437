"""The stability atlas (rimless.atlas) → report/build/atlas.json, with its grids in atlas.npz.

  * the nonlinear exact Q̄ and the closed form (47) over (u0, T_set) on the experiment's
    slope, every failure by its status code;
  * the deadbeat torque of both models over (φ, T_set);
  * both computed on the dimensionless axes u0/(M g l) and ω T_set, so that the grids serve
    every M, l and g: the SI axes of the experiment's walker are stored beside them, and the
    invariance is checked by recomputing a coarse atlas for a rescaled walker;
  * the sweeps' speed in points per second, timed on the full grid, and what 10⁸ points would take.

Grid sizes: ATLAS_POINTS (default 400, per axis of the multiplier maps) and ATLAS_DEADBEAT_POINTS
(default 200) in the environment, for a quicker draft (`make report ATLAS_POINTS=60`).
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import statistics
import time
from pathlib import Path

import numpy as np

import rimless
from report.cli import run
from rimless import analytic, atlas

MULTIPLIER_POINTS = int(os.environ.get("ATLAS_POINTS") or 400)
DEADBEAT_POINTS = int(os.environ.get("ATLAS_DEADBEAT_POINTS") or 200)
U0_SPAN = 0.4            # |u0| up to this many M g l
T_SET_SPAN = 1.1         # T_set up to this many passive step periods T*(0, 0) (multiplier maps)
DEADBEAT_T_SET_SPAN = 2.0  # and for the deadbeat maps, as the earlier 10 × 14 map
# A walker of other units for the invariance check: M, l and g multiplied by these.
RESCALED = (1e-2, 1e3, 1e-2)
RESCALE_POINTS = 12      # per axis of the check's coarse grids
TARGET_POINTS = 1e8      # the question: 10⁸ points


def axes(p: rimless.Params) -> dict[str, np.ndarray]:
    """The grids, in SI for the experiment's walker."""
    lo, hi = analytic.barrier_bounds(p)
    period = analytic.linear_period(0.0, 0.0, p)
    t_max = DEADBEAT_T_SET_SPAN * period
    return {"u0": np.linspace(-U0_SPAN, U0_SPAN, MULTIPLIER_POINTS) * atlas.torque_unit(p),
            "t_set": np.linspace(0.0, T_SET_SPAN * period, MULTIPLIER_POINTS),
            "phi": np.linspace(lo + 0.06 * (hi - lo), hi - 0.04 * (hi - lo), DEADBEAT_POINTS),
            "deadbeat_t_set": np.linspace(t_max / DEADBEAT_POINTS, t_max, DEADBEAT_POINTS)}


def dimensionless(grid: dict[str, np.ndarray], p: rimless.Params) -> dict[str, np.ndarray]:
    """The SI grid of walker p on the dimensionless axes: u0/(M g l), ω T_set (φ is an angle)."""
    return {"u0": grid["u0"] / atlas.torque_unit(p), "t_set": grid["t_set"] * p.omega, "phi": grid["phi"],
            "deadbeat_t_set": grid["deadbeat_t_set"] * p.omega}


def _maps(p: rimless.Params, grid: dict[str, np.ndarray], progress: bool,
          seconds: dict[str, float] | None = None) -> dict[str, atlas.Atlas]:
    """Every map of the atlas of walker p over a dimensionless grid (each map's wall time into
    `seconds`, where given)."""
    out = {}
    for model in atlas.MODELS:
        start = time.perf_counter()
        out[f"multiplier_{model}"] = atlas.multiplier_map(grid["u0"], grid["t_set"], p, model, dimensionless=True,
                                                          progress=progress)
        if seconds is not None:
            seconds[f"multiplier_{model}"] = time.perf_counter() - start
    for model in atlas.MODELS:
        start = time.perf_counter()
        out[f"deadbeat_{model}"] = atlas.deadbeat_map(grid["phi"], grid["deadbeat_t_set"], p, model,
                                                      dimensionless=True, progress=progress)
        if seconds is not None:
            seconds[f"deadbeat_{model}"] = time.perf_counter() - start
    return out


def _counts(a: atlas.Atlas) -> dict[str, int]:
    names = {0: "OK", **a.reasons()}
    codes, counts = np.unique(a.status, return_counts=True)
    return {names[int(c)]: int(n) for c, n in zip(codes, counts)}


def summary(maps: dict[str, atlas.Atlas], p: rimless.Params) -> dict:
    """What the text quotes about the maps."""
    out: dict = {}
    for key, a in maps.items():
        ok = a.status == 0
        entry = {"shape": list(a.value.shape), "points": int(a.value.size), "counts": _counts(a),
                 "gait_fraction": float(ok.mean()),
                 "min": float(np.nanmin(a.value)) if ok.any() else None,
                 "max": float(np.nanmax(a.value)) if ok.any() else None}
        if key.startswith("multiplier"):
            # Stable: |λ| < 1, λ = R̄ Q̄ the return map's multiplier (not |Q̄| < 1).
            entry["stable_fraction"] = float((np.abs(a.multiplier()[ok]) < 1).sum() / a.value.size)
        out[key] = entry
    lin, nl = maps["multiplier_linear"], maps["multiplier_nonlinear"]
    both = (lin.status == 0) & (nl.status == 0)
    diff = lin.value[both] - nl.value[both]
    out["difference"] = {"points": int(both.sum()), "max_abs": float(np.max(np.abs(diff))),
                         "median_abs": float(np.median(np.abs(diff))), "min": float(diff.min()),
                         "max": float(diff.max()),
                         "only_linear": int(((lin.status == 0) & (nl.status != 0)).sum()),
                         "only_nonlinear": int(((lin.status != 0) & (nl.status == 0)).sum())}
    dl, dn = maps["deadbeat_linear"], maps["deadbeat_nonlinear"]
    both = (dl.status == 0) & (dn.status == 0)
    shift = (dn.value[both] - dl.value[both]) * atlas.torque_unit(p)
    out["deadbeat_shift"] = {"points": int(both.sum()), "max_abs_nm": float(np.max(np.abs(shift))) if both.any() else None,
                             "only_linear": int(((dl.status == 0) & (dn.status != 0)).sum()),
                             "only_nonlinear": int(((dl.status != 0) & (dn.status == 0)).sum())}
    return out


def rescaling_check(p: rimless.Params, grid: dict[str, np.ndarray]) -> dict:
    """The coarse atlas of the experiment's walker against one with M, l and g rescaled, on the
    same dimensionless grid."""
    other = dataclasses.replace(p, M=p.M * RESCALED[0], l=p.l * RESCALED[1], g=p.g * RESCALED[2])
    coarse = {k: v[np.linspace(0, v.size - 1, RESCALE_POINTS).round().astype(int)]
              for k, v in dimensionless(grid, p).items()}
    ref, new = _maps(p, coarse, False), _maps(other, coarse, False)
    out = {"factors": {"M": RESCALED[0], "l": RESCALED[1], "g": RESCALED[2]}, "points_per_axis": RESCALE_POINTS}
    for key in ref:
        a, b = ref[key], new[key]
        differ = np.argwhere(a.status != b.status)
        both = (a.status == 0) & (b.status == 0)
        out[key] = {"statuses_equal": not differ.size, "gaits": int(both.sum()),
                    "max_abs_difference": float(np.max(np.abs(a.value[both] - b.value[both]))) if both.any() else None,
                    # Where the two walkers disagree: (x, y) on the dimensionless axes and both codes.
                    "differing": [{"x": float(a.x[i]), "y": float(a.y[j]),
                                   "reference": a.reasons().get(int(a.status[i, j]), "OK"),
                                   "rescaled": b.reasons().get(int(b.status[i, j]), "OK")} for i, j in differ]}
    return out


# Runs of the nonlinear map beside the paper's point (after one warm-up run of each): medians.
SPEED_REPEATS = 5


def speed_beside_paper_point(experiment: rimless.Experiment, repeats: int = SPEED_REPEATS) -> dict:
    """The nonlinear multiplier map on the report's grid beside as many gaits at the paper's point
    (hybrid.qbar, one array call), alternated run by run so that the machine's noise hits both
    alike: the median seconds of each, in wall time and in the process's CPU time (every thread's),
    their ratio (issue #23's target: at most 3), and the hours TARGET_POINTS map points would take
    at the map's rate. The cost ratio is the CPU time's, the work done: the wall time of a
    threaded batch also counts a thread's wait for the other and, on a shared machine, the time
    other tenants held a core. Either is noisy on the 2-core VM: eight measurements of the route
    (each the median of 3 alternated runs) gave CPU-time ratios from 2.3 to 3.1 and wall-time
    ratios from 2.1 to 3.2, hence the median of SPEED_REPEATS runs. The one measurement of the atlas's speed: the report's table
    and text read it, and `make bench` prints it."""
    from rimless import hybrid
    p = experiment.params
    grid = dimensionless(axes(p), p)
    x, y = grid["u0"], grid["t_set"]
    n = x.size * y.size
    u_paper, t_paper = np.full(n, experiment.u0), np.full(n, experiment.t_set)
    wall: dict[str, list[float]] = {"map": [], "paper_point": []}
    cpu: dict[str, list[float]] = {"map": [], "paper_point": []}
    contenders = {"map": lambda: atlas.multiplier_map(x, y, p, dimensionless=True),
                  "paper_point": lambda: hybrid.qbar(u_paper, t_paper, p)}
    for fn in contenders.values():
        fn()
    for _ in range(repeats):
        for name, fn in contenders.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            fn()
            wall[name].append(time.perf_counter() - start)
            cpu[name].append(time.process_time() - start_cpu)
    seconds = {name: statistics.median(v) for name, v in wall.items()}
    cpu_seconds = {name: statistics.median(v) for name, v in cpu.items()}
    return {"points": n, "runs": repeats, "threads": rimless.analytic.num_threads(),
            "median_seconds": seconds, "median_cpu_seconds": cpu_seconds,
            "ratio_to_paper_point": cpu_seconds["map"] / cpu_seconds["paper_point"],
            "wall_ratio_to_paper_point": seconds["map"] / seconds["paper_point"],
            "microseconds_per_point": 1e6 * seconds["map"] / n,
            "cpu_microseconds_per_point": 1e6 * cpu_seconds["map"] / n,
            "paper_point_cpu_microseconds_per_gait": 1e6 * cpu_seconds["paper_point"] / n,
            "target_points": TARGET_POINTS, "target_hours": TARGET_POINTS * seconds["map"] / n / 3600}


def timings(maps: dict[str, atlas.Atlas], seconds: dict[str, float], speed: dict) -> dict:
    """Points per second of each sweep and the hours TARGET_POINTS would take at that rate on
    this machine: the nonlinear multiplier map's from speed_beside_paper_point (the median of
    its runs, beside the paper's point), the other maps' from their one run on their full grid
    above."""
    out: dict = {"target_points": TARGET_POINTS, "target_exponent": round(math.log10(TARGET_POINTS)),
                 "threads": rimless.analytic.num_threads(), "speed": speed}
    for key in ("multiplier_nonlinear", "multiplier_linear", "deadbeat_nonlinear", "deadbeat_linear"):
        points = maps[key].value.size
        elapsed = speed["median_seconds"]["map"] if key == "multiplier_nonlinear" else seconds[key]
        rate = points / elapsed
        out[key] = {"points": points, "seconds": elapsed, "points_per_second": rate,
                    "microseconds_per_point": 1e6 / rate, "target_hours": TARGET_POINTS / rate / 3600}
    return out


def main(out: Path, experiment: rimless.Experiment) -> None:
    p = experiment.params
    grid = axes(p)
    start = time.perf_counter()
    seconds: dict[str, float] = {}
    maps = _maps(p, dimensionless(grid, p), progress=True, seconds=seconds)
    wall = time.perf_counter() - start
    arrays: dict[str, np.ndarray] = {f"axis_{k}": v for k, v in grid.items()}
    for key, a in maps.items():
        arrays[f"{key}_x"], arrays[f"{key}_y"] = a.x, a.y
        arrays[f"{key}_value"], arrays[f"{key}_status"] = a.value, a.status.astype(np.int16)
    grids = out.with_suffix(".npz")
    np.savez_compressed(grids, **arrays)
    reasons: dict[int, str] = {}
    for a in maps.values():
        reasons.update(a.reasons())
    data = {"grids": grids.name, "phi": p.phi, "torque_unit": atlas.torque_unit(p), "omega": p.omega,
            "nominal": {"u0": experiment.u0, "t_set": experiment.t_set},
            "deadbeat_tolerance": atlas.DEADBEAT_TOL,
            "multiplier_points": MULTIPLIER_POINTS, "deadbeat_points": DEADBEAT_POINTS,
            "sweep_seconds": wall, "total_points": int(sum(a.value.size for a in maps.values())),
            "reasons": {str(c): reasons[c] for c in sorted(reasons)},
            "maps": {k: {"quantity": a.quantity, "model": a.model, "x_name": a.x_name, "y_name": a.y_name}
                     for k, a in maps.items()},
            "summary": summary(maps, p), "rescaling": rescaling_check(p, grid),
            "timing": timings(maps, seconds, speed_beside_paper_point(experiment))}
    out.write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    run(main, __doc__)
