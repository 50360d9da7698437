"""The compass biped that holds its impact posture (issue #20) → report/build/posture.json.

Everything at the walker's defaults (its walker.toml), computed here:
  * the equivalent rimless wheel of the proved map (rimless_wheel_map);
  * Q̄ at a few (u0, T_set): the four-state `full` simulation, the zero dynamics' exact Q̄ (the
    wheel's simulator at the equivalent wheel), the nonlinear and the linear closed form;
  * Figs. 5 and 6 redrawn: Q̄ over T_set and over u0, the closed forms on a fine grid, the zero
    dynamics and the full simulation at fewer points;
  * the gait at the section's point with its four eigenvalues; the passive-hip impact's
    eigenvalues over the output-following gains;
  * the hip torque and the ground reaction along that gait, the swing foot's height after a
    passive-hip impact;
  * the deadbeat torque of the closed form over T_set, with the full gait's peak hip torque where one exists.
"""
from __future__ import annotations

import json
from pathlib import Path

import casadi as ca
import numpy as np

import rimless
from report.cli import run
from rimless import _library

WALKER = "compass_posture"
POINT = (2.0, 0.1)                        # the section's (u0 [N m], T_set [s])
TABLE_POINTS = ((0.0, 0.0), (2.0, 0.1), (-1.0, 0.2), (1.0, 0.05))
FIG5_T_SET = np.linspace(0.0, 0.42, 43)
FIG5_FULL = (0.0, 0.1, 0.2, 0.3)
FIG6_U0 = np.linspace(-20.0, 40.0, 61)
FIG6_FULL = (-20.0, -5.0, 0.0, 10.0, 25.0, 40.0)
OMEGAS = (40.0, 80.0, 160.0, 320.0)       # critically damped output following, Kp = w^2, Kd = 2 w
PASSIVE_OMEGA = 20.0
DEADBEAT_T_SET = (0.05, 0.1, 0.2, 0.3)


def _wheel(walker, params) -> tuple[rimless.Params, dict]:
    names = [row["name"] for row in walker.parameters]
    f = ca.Function.load(str(_library.casadi_dir(WALKER) / "rimless_wheel_map.casadi"))
    M, l, g, alpha, phi, omega, theta0 = (float(v) for v in ca.vertsplit(f(*(getattr(params, n) for n in names))))
    return rimless.Params(M=M, l=l, g=g, alpha=alpha, phi=phi), {
        "M": M, "l": l, "g": g, "alpha": alpha, "phi": phi, "omega": omega, "theta0": theta0}


def _or_nan(fn, *args) -> float:
    try:
        return float(fn(*args))
    except rimless.GaitError:
        return float("nan")


def _zero_qbar(u0: float, t_set: float, wheel: rimless.Params) -> float:
    try:
        return float(rimless.hybrid.fixed_point(u0, t_set, wheel).qbar)
    except rimless.GaitError:
        return float("nan")


def _eig(values) -> list[list[float]]:
    return [[float(complex(e).real), float(complex(e).imag)] for e in values]


def main(out: Path, experiment: rimless.Experiment) -> None:
    walker = rimless.walker(WALKER)
    h = walker.hybrid
    params = walker.Params()
    wheel, mapped = _wheel(walker, params)
    qbar_nl, qbar_lin = walker.functions["qbar_nonlinear"], walker.functions["qbar"]
    table = []
    for u0, t_set in TABLE_POINTS:
        full = h.fixed_point(u0, t_set)
        zero = _zero_qbar(u0, t_set, wheel)
        table.append({"u0": u0, "t_set": t_set, "full": full.qbar, "zero": zero,
                      "closed_nonlinear": qbar_nl(u0, t_set), "closed_linear": qbar_lin(u0, t_set),
                      "full_vs_zero": abs(full.qbar - zero), "closed_vs_full": abs(qbar_nl(u0, t_set) - full.qbar),
                      "period": full.period, "thd_plus": full.state[2]})
    fig5 = {"t_set": FIG5_T_SET.tolist(), "u0": POINT[0],
            "closed_nonlinear": [_or_nan(qbar_nl, POINT[0], t) for t in FIG5_T_SET],
            "closed_linear": [_or_nan(qbar_lin, POINT[0], t) for t in FIG5_T_SET],
            "full_t_set": list(FIG5_FULL), "full": [h.qbar(POINT[0], t) for t in FIG5_FULL],
            "zero": [_zero_qbar(POINT[0], t, wheel) for t in FIG5_FULL]}
    fig6 = {"u0": FIG6_U0.tolist(), "t_set": POINT[1],
            "closed_nonlinear": [_or_nan(qbar_nl, u, POINT[1]) for u in FIG6_U0],
            "closed_linear": [_or_nan(qbar_lin, u, POINT[1]) for u in FIG6_U0],
            "full_u0": list(FIG6_FULL), "full": [h.qbar(u, POINT[1]) for u in FIG6_FULL],
            "zero": [_zero_qbar(u, POINT[1], wheel) for u in FIG6_FULL]}
    gait = h.fixed_point(*POINT)
    omega_default = float(np.sqrt(gait.gains[0]))
    eig_pd = h.eigenvalues_over_gains([(w * w, 2 * w) for w in OMEGAS], *POINT)
    prof = h.profile(*POINT, samples=150)
    passive = h.profile(*POINT, gains=(PASSIVE_OMEGA**2, 2 * PASSIVE_OMEGA), impact="passive", samples=150)
    deadbeat = []
    for t_set in DEADBEAT_T_SET:
        try:
            u_db = float(walker.functions["deadbeat_u0"](t_set))
        except rimless.GaitError as exc:
            deadbeat.append({"t_set": t_set, "u0": None, "reason": exc.reason})
            continue
        db = h.profile(u_db, t_set)
        deadbeat.append({"t_set": t_set, "u0": u_db, "reason": "OK", "qbar": h.qbar(u_db, t_set),
                         "peak_hip_torque": db.peak_hip_torque, "required_friction": db.required_friction})
    data = {
        "params": {row["name"]: getattr(params, row["name"]) for row in walker.parameters},
        "wheel": mapped, "point": list(POINT), "table": table,
        "worst_full_vs_zero": max(r["full_vs_zero"] for r in table),
        "worst_closed_vs_full": max(r["closed_vs_full"] for r in table),
        "fig5": fig5, "fig6": fig6,
        "gait": {"state": list(gait.state), "period": gait.period, "qbar": gait.qbar, "thd_minus": gait.thd_minus,
                 "eigenvalues": _eig(gait.eigenvalues), "gains": list(gait.gains), "omega": omega_default,
                 "constraint_decay": float(np.exp(-omega_default * gait.period) * (1 + omega_default * gait.period))},
        "pd": {"omega": list(OMEGAS), "eigenvalues": [_eig(e) for e in eig_pd],
               "gap": [abs(complex(e[0]) - complex(gait.eigenvalues[0])) for e in eig_pd]},
        "profile": {"time": prof.time.tolist(), "hip_torque": prof.hip_torque.tolist(),
                    "friction_ratio": prof.friction_ratio.tolist(), "normal_force": prof.normal_force.tolist(),
                    "tangential_force": prof.tangential_force.tolist(),
                    "peak_hip_torque": prof.peak_hip_torque, "hip_impulse": prof.hip_impulse,
                    "required_friction": prof.required_friction, "min_normal_force": prof.min_normal_force,
                    "max_abs_swing_height": float(np.max(np.abs(prof.swing_height)))},
        "passive": {"omega": PASSIVE_OMEGA, "time": passive.time.tolist(), "hip_torque": passive.hip_torque.tolist(),
                    "swing_height": passive.swing_height.tolist(), "friction_ratio": passive.friction_ratio.tolist(),
                    "peak_hip_torque": passive.peak_hip_torque, "min_swing_height": passive.min_swing_height,
                    "required_friction": passive.required_friction},
        "deadbeat": deadbeat,
    }
    out.write_text(json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    run(main, __doc__)
