"""Chaos and basins of the two-legged walkers (issue #29) → report/build/chaos.json: the numbers and
arrays of the figures report/figures/chaos_bifurcation.py and chaos_basins.py.

  * the period-doubling cascade of each walker (rimless.chaos.period_doublings): γ1..γ4, δ2, δ3;
  * the simplest walker's bifurcation diagram over γ (rimless.chaos.bifurcation), the stance angle
    just after heelstrike of the kept steps;
  * where walking ends (rimless.chaos.walking_limit) at two horizons;
  * the basins: the simplest walker on Schwab & Wisse's slice at their γ = 0.004, the compass gait on
    a slice through its gait (rimless.chaos.basin), with the area fractions;
  * the wall time of each part.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

import rimless
from report import paths
from report.cli import run
from rimless import chaos

OUT = paths.BUILD / "chaos.json"
# The diagram: Garcia's range, from below the first doubling to past the crisis.
DIAGRAM_SLOPES = np.linspace(0.009, 0.0191, 1000)
DIAGRAM_TRANSIENT, DIAGRAM_KEEP = 1000, 100
# Where walking ends: slopes about Garcia's 0.019, the horizons of the issue.
LIMIT_SLOPES = np.linspace(0.0188, 0.0196, 33)
LIMIT_HORIZONS = (1000, 5000)
LIMIT_STARTS = 4
# Schwab & Wisse's slope and a box of their slice about the basin; the compass gait's slice spans
# these offsets from its gait's stance angle [rad] and rate [rad/s].
SW_GAMMA = 0.004
SW_BOX = ((0.05, 0.35), (-0.45, -0.05))
COMPASS_OFFSETS = (0.15, 0.8)
BASIN_CELLS = 400
BASIN_STEPS = 200


def _timed(fn):
    t = time.perf_counter()
    return fn(), time.perf_counter() - t


def main(out: Path, experiment: rimless.Experiment) -> None:
    del experiment     # the two-legged walkers do not read the wheel's parameter file
    sw, cg = rimless.walker("simplest_walker"), rimless.walker("compass_gait")
    data: dict = {"seconds": {}}
    for w in (sw, cg):
        c, data["seconds"][f"cascade_{w.name}"] = _timed(lambda w=w: chaos.period_doublings(w, levels=4))
        data[f"cascade_{w.name}"] = {"slope_parameter": c.slope_parameter, "slopes": list(c.slopes),
                                     "ratios": list(c.ratios), "feigenbaum": c.feigenbaum}
    diagram, data["seconds"]["bifurcation"] = _timed(lambda: chaos.bifurcation(
        sw, sw.Params(), DIAGRAM_SLOPES, transient=DIAGRAM_TRANSIENT, keep=DIAGRAM_KEEP))
    data["bifurcation"] = {"slopes": DIAGRAM_SLOPES.tolist(), "transient": DIAGRAM_TRANSIENT,
                           "theta": np.round(diagram.kept[:, :, 0], 7).tolist(),
                           "fell": int(np.count_nonzero(diagram.status))}
    limit, data["seconds"]["walking_limit"] = _timed(lambda: chaos.walking_limit(
        sw, None, LIMIT_SLOPES, horizons=LIMIT_HORIZONS, starts=LIMIT_STARTS))
    data["convergence"] = chaos.CONVERGENCE
    data["walking_limit"] = {"horizons": list(limit.horizons), "limits": list(limit.limits), "starts": LIMIT_STARTS,
                             "spacing": float(LIMIT_SLOPES[1] - LIMIT_SLOPES[0])}
    theta, thd = np.meshgrid(np.linspace(*SW_BOX[0], BASIN_CELLS), np.linspace(*SW_BOX[1], BASIN_CELLS), indexing="ij")
    grid = np.stack([theta, thd, 2 * theta, (1 - np.cos(2 * theta)) * thd], axis=-1)
    p_cg = cg.Params()
    g = cg.gait(p_cg)
    a, b = np.meshgrid(np.linspace(g.state[0] - COMPASS_OFFSETS[0], g.state[0] + COMPASS_OFFSETS[0], BASIN_CELLS),
                       np.linspace(g.state[2] - COMPASS_OFFSETS[1], g.state[2] + COMPASS_OFFSETS[1], BASIN_CELLS),
                       indexing="ij")
    compass_grid = np.stack([a, 2 * p_cg.phi - a, b, np.full_like(a, g.state[3])], axis=-1)
    # Each slice's two varied coordinates, by their index in the walker's state.
    for w, params, cells, axes, varied in ((sw, sw.Params(gamma=SW_GAMMA), grid, (SW_BOX[0], SW_BOX[1]), (0, 1)),
                                           (cg, p_cg, compass_grid, ((float(a.min()), float(a.max())),
                                                                     (float(b.min()), float(b.max()))), (0, 2))):
        basin, data["seconds"][f"basin_{w.name}"] = _timed(lambda w=w, params=params, cells=cells: chaos.basin(
            w, params, cells, steps=BASIN_STEPS))
        data[f"basin_{w.name}"] = {"verdict": basin.verdict.tolist(), "names": chaos.verdict_names(w),
                                   "box": [list(axes[0]), list(axes[1])], "gait": list(basin.gait.state),
                                   "fraction": basin.fraction, "fraction_error": basin.fraction_error,
                                   "axes": [w.state[varied[0]], w.state[varied[1]]], "varied": list(varied)}
    out.write_text(json.dumps(data) + "\n")


def load() -> dict:
    return json.loads(OUT.read_text(encoding="utf-8"))


if __name__ == "__main__":
    run(main, __doc__)
