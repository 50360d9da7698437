"""The design table → report/build/design.json: for the experiment's slope and two others, both
models, the deadbeat design and the min-|Q̄| design under |u0| <= 1 N·m (rimless.design, each
confirmed by the CVODES simulator, with its exact multiplier).

The two other slopes sit at fixed fractions of Eq. (12)'s range (analytic.barrier_bounds): one
near its lower end, where the walker barely passes the potential barrier and the deadbeat window
is narrow, and one well inside it, where the walker gains more energy per step and its deadbeat
gait needs a braking torque beyond the 1 N·m of the min-|Q̄| design (on the paper's wheel), so
that the min-|Q̄| design is bound by the torque limit. Fractions rather than numbers keep them
inside (12) for any parameter file.
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import rimless
from report.cli import run
from rimless import analytic, design

# Where the other two slopes sit across Eq. (12)'s range (0: its lower bound, 1: its upper).
SLOPE_FRACTIONS = (0.04, 0.6)
MIN_QBAR_U0_LIMIT = 1.0        # |u0| <= 1 N·m for the min-|Q̄| design (issue #13)
DEADBEAT_U0_LIMIT = 5.0        # a wide torque range [N·m], so that the deadbeat design is not bound by it
# T_set up to twice the passive walker's step period: beyond, the torque outlasts two steps.
T_SET_SPAN = 2.0


def _design(params: rimless.Params, model: str, goal: str, u0_limit: float, t_max: float) -> dict:
    bounds = {"u0_bounds": [-u0_limit, u0_limit], "t_set_bounds": [0.0, t_max]}
    try:
        d = design.optimize(params, goal=goal, model=model, u0_bounds=tuple(bounds["u0_bounds"]),
                            t_set_bounds=tuple(bounds["t_set_bounds"]))
    except rimless.GaitError as exc:
        return {"found": False, "reason": exc.reason, "message": str(exc), **bounds}
    out = d.to_dict()
    out.update(found=True, **bounds)
    out["basin"] = [v if math.isfinite(v) else None for v in out["basin"]] if out["basin"] else None
    return out


def table(experiment: rimless.Experiment) -> dict:
    base = experiment.params
    lo, hi = analytic.barrier_bounds(base)
    slopes = [("experiment", base.phi)] + [(f"{f:g} of Eq. (12)", lo + f * (hi - lo)) for f in SLOPE_FRACTIONS]
    rows = []
    for label, phi in slopes:
        p = dataclasses.replace(base, phi=float(phi))
        t_max = T_SET_SPAN * analytic.linear_period(0.0, 0.0, p)
        for model in design.MODELS:
            rows.append({
                "slope": label, "phi": float(phi), "model": model,
                "deadbeat": _design(p, model, "deadbeat", DEADBEAT_U0_LIMIT, t_max),
                "min_qbar": _design(p, model, "min_qbar", MIN_QBAR_U0_LIMIT, t_max),
            })
    return {"rows": rows, "slope_fractions": list(SLOPE_FRACTIONS), "phi_range": [lo, hi],
            "min_qbar_u0_limit": MIN_QBAR_U0_LIMIT, "deadbeat_u0_limit": DEADBEAT_U0_LIMIT,
            "t_set_span": T_SET_SPAN, "margin_floor": design.MARGIN_FLOOR, "stable": design.STABLE,
            "deadbeat_tolerance": design.DEADBEAT_TOLERANCE}


def main(out: Path, experiment: rimless.Experiment) -> None:
    out.write_text(json.dumps(table(experiment), indent=1, allow_nan=False) + "\n")


if __name__ == "__main__":
    run(main, __doc__)
