"""The paper's method on two degrees of freedom, timed (issue #28): the semi-passive compass gait's
multipliers from the closed-form transition of the linear walker against the exact multipliers of
the nonlinear one, side by side in one run.

- closed form: the linear walker's state-error transition over a step
  (generated/semi_passive_compass/casadi/linear_transition.casadi, no integration), given its gait
  and the free flow's duration tau, then its eigenvalues; and the same with tau found anew by the
  scalar Newton on the guard over the closed-form pre-impact state (linear_pre_impact.casadi);
- exact: the nonlinear walker's return-map Jacobian at its gait by CVODES with forward
  sensitivities through the torque phase, the switch at T_set and the guard
  (rimless.walker(...).hybrid.jacobians), then its eigenvalues.

`python -m bench.semi_passive_compass` prints the ratio; `python -m bench` records it in bench.json.
"""
from __future__ import annotations

import json
import sys
import time

import casadi as ca
import numpy as np

import rimless
from bench.timing import interleaved
from rimless import _library

NAME = "semi_passive_compass"
INPUTS = {"u0": 1.0, "t_set": 0.1}
# Each closed-form measurement is a batch of calls lasting about this long (one call takes
# microseconds), so that it averages over the scheduler's time slices as a CVODES call does.
BATCH_SECONDS = 0.1
REPEATS = 5


def transition_vs_exact_multipliers() -> dict:
    """Median seconds per multiplier set, each route at its own gait, and their ratio."""
    w = rimless.walker(NAME)
    params = w.Params()
    p = [getattr(params, row["name"]) for row in w.parameters]
    u0, t_set = INPUTS["u0"], INPUTS["t_set"]
    phases = [(t_set, [u0]), (None, [0.0])]
    folder = _library.casadi_dir(NAME)
    transition = ca.Function.load(str(folder / "linear_transition.casadi"))
    pre_impact = ca.Function.load(str(folder / "linear_pre_impact.casadi"))
    linear, nonlinear = w.gait(model="linear", **INPUTS), w.gait(**INPUTS)
    x_lin, tau = list(linear.state), linear.period - t_set
    exact = w.hybrid.variant("nonlinear")

    def closed_form() -> np.ndarray:
        return np.linalg.eigvals(np.asarray(transition(*x_lin, u0, t_set, tau, *p)).reshape(4, 4))

    def closed_form_with_root() -> np.ndarray:
        # The scalar root: Newton on h(x-(tau)) = theta_st + theta_sw - 2 phi, dh/dtau = thd_st + thd_sw
        # (the linear flow's velocities), from the gait's tau shifted by 1 %.
        s = tau * 1.01
        for _ in range(8):
            x = np.asarray(pre_impact(*x_lin, u0, t_set, s, *p)).ravel()
            s -= (x[0] + x[1] - 2 * params.phi) / (x[2] + x[3])
        return np.linalg.eigvals(np.asarray(transition(*x_lin, u0, t_set, s, *p)).reshape(4, 4))

    def exact_multipliers() -> np.ndarray:
        return np.linalg.eigvals(exact.jacobians(nonlinear.state, params, phases=phases)[1])

    # The same at the gait's known impact time (no search for the heelstrike, as the closed form
    # above is given tau): the simulator's AD Jacobian Function alone (rimless._nstate's chain).
    durations, values = exact._phases(phases)
    chain, q = exact._chain(len(values)), exact._q(durations, values, p)
    T_free = nonlinear.period - t_set

    def exact_multipliers_known_time() -> np.ndarray:
        return np.linalg.eigvals(np.asarray(chain["jacobian"](nonlinear.state, T_free, q)[0]))

    closed_form()   # warm-up: loading, CasADi's caches
    t0 = time.perf_counter()
    closed_form()
    calls = max(1, round(BATCH_SECONDS / max(time.perf_counter() - t0, 1e-7)))

    def batch(fn):
        return lambda: [fn() for _ in range(calls)]

    # Side by side in one run (bench.timing.interleaved: each repeat runs all four in turn).
    names = {"closed-form transition (linear)": (batch(closed_form), calls),
             "closed-form transition with its scalar root (linear)": (batch(closed_form_with_root), calls),
             "exact multipliers, CVODES sensitivities (nonlinear)": (exact_multipliers, 1),
             "exact multipliers at the known impact time (nonlinear)": (exact_multipliers_known_time, 1)}
    per_run = interleaved({name: fn for name, (fn, _) in names.items()}, repeats=REPEATS)
    medians = {name: per_run[name] / n for name, (_, n) in names.items()}
    exact_s = medians["exact multipliers, CVODES sensitivities (nonlinear)"]
    known_s = medians["exact multipliers at the known impact time (nonlinear)"]
    return {"median_seconds": medians, "inputs": INPUTS, "closed_form_calls_per_measurement": calls,
            "repeats": REPEATS,
            "ratio_exact_to_closed_form": exact_s / medians["closed-form transition (linear)"],
            "ratio_exact_to_closed_form_with_root": exact_s / medians["closed-form transition with its scalar root (linear)"],
            "ratio_exact_known_time_to_closed_form": known_s / medians["closed-form transition (linear)"],
            "spectral_radius": {"linear": max(abs(e) for e in linear.eigenvalues),
                                "nonlinear": max(abs(e) for e in nonlinear.eigenvalues)},
            "target": "ratio >= 100"}


def main() -> int:
    r = transition_vs_exact_multipliers()
    print(json.dumps(r, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
