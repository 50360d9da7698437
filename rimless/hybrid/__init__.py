"""The impacting walker as a hybrid system, integrated by CasADi.

The package is split by job: `_flow` builds the CVODES machinery (a typed record per model) and
keeps them per thread; `_step` is one step with its failure checks, and walks; `_fixed_point` is the
steady gait and its two routes; `_analyses` are Eq. (51), the deadbeat torque and the basin.

Stance dynamics (13) or (14), torque (16), guard θ = φ + α/2 while moving forward, reset
θ̇⁺ = cos α θ̇⁻. The dynamics are the derivation's own, loaded from ``generated/rimless_wheel/casadi/*.casadi``;
this module writes no formula of the model.

Each stance phase is integrated in two pieces by CVODES:

  1. the torque phase, time-scaled to [0, 1] with duration T_set;
  2. the passive phase, time-scaled with the unknown duration τ, where τ solves
     θ(τ) = θ⁻ by CasADi's Newton rootfinder.

Derivatives through the rootfinder follow from the implicit-function theorem, so the AD
derivative of θ̇⁻ includes the event-time correction exactly. The Newton iteration is started
from a second CVODES integration with θ as the independent variable (valid while θ̇ > 0, which
the energy check guarantees before it runs); it gives τ to integrator accuracy, and its samples
of θ̇(θ) serve the flight check.

`fixed_point` gives a `rimless.Gait` (`WheelGait`, with θ̇⁻ and the route taken; `GaitArrays`
for array inputs). `fixed_point`, `qbar` and `multiplier` take a faster route by default, one call of generated C
(codegen/hybrid.py): Newton on θ̇⁺ alone, a Taylor-series flow of the torque phase, the passive
phase by the energy integral, Q̄ by AD, the period by quadrature; agreeing with this
module's CVODES route to about 1e-11, a few microseconds a gait. They take arrays too (one
threaded batch call; `status` and `check` say why a point has no gait). Where a scalar call's
generated route does not decide (UNDECIDED), the CVODES route decides.
"""
from __future__ import annotations

from rimless._binding import MODELS
from rimless.hybrid._analyses import (
                                      BASIN_EDGE,
                                      BASIN_GAIT_GAP,
                                      BASIN_SEARCH_FACTOR,
                                      BASIN_SEARCH_STEPS,
                                      BASIN_UNSTABLE_GRID,
                                      BASIN_XTOL,
                                      basin,
                                      deadbeat_u0,
                                      paper_qbar,
)
from rimless.hybrid._fixed_point import (
                                                                        GAIT_FIELDS,
                                      INTEGRATORS,
                                      SCAN_RANGE,
                                      SCAN_SETTLED,
                                      UNDECIDED,
                                      GaitArrays,
                                      WheelGait,
                                      check,
                                      fixed_point,
                                      floquet_qbar,
                                      generated_gait,
                                      multiplier,
                                      qbar,
                                      status,
)
from rimless.hybrid._flow import DENSE_SAMPLES, INTEGRATOR_OPTIONS, PASSIVE_SAMPLES, ROOTFINDER_OPTIONS, TORQUE_SAMPLES
from rimless.hybrid._step import GAIT_REASON, Simulation, Step, simulate, step, step_map

__all__ = [
    "BASIN_EDGE",
    "BASIN_GAIT_GAP",
    "BASIN_SEARCH_FACTOR",
    "BASIN_SEARCH_STEPS",
    "BASIN_UNSTABLE_GRID",
    "BASIN_XTOL",
    "DENSE_SAMPLES",
    "GAIT_FIELDS",
    "GAIT_REASON",
    "INTEGRATORS",
    "INTEGRATOR_OPTIONS",
    "MODELS",
    "PASSIVE_SAMPLES",
    "ROOTFINDER_OPTIONS",
    "SCAN_RANGE",
    "SCAN_SETTLED",
    "TORQUE_SAMPLES",
    "UNDECIDED",
    "GaitArrays",
    "Simulation",
    "Step",
    "WheelGait",
    "basin",
    "check",
    "deadbeat_u0",
    "fixed_point",
    "floquet_qbar",
    "generated_gait",
    "multiplier",
    "paper_qbar",
    "qbar",
    "simulate",
    "status",
    "step",
    "step_map",
]


def __getattr__(name: str) -> object:
    # FixedPoint, the gait's class until 0.4: now a rimless.Gait, WheelGait (one release).
    if name == "FixedPoint":
        import warnings
        warnings.warn("rimless.hybrid.FixedPoint is deprecated: fixed_point gives a rimless.Gait, "
                      "rimless.hybrid.WheelGait (GaitArrays for array inputs)", DeprecationWarning, stacklevel=2)
        return WheelGait
    raise AttributeError(f"module 'rimless.hybrid' has no attribute {name!r}")
