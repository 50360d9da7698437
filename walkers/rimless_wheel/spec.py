"""Which CasADi Functions codegen builds for the rimless wheel from generated/rimless_wheel/
derived.json: wiring only, no formulas (codegen.function_spec.FunctionSpec says what a spec holds).

The parameters are the walker's table (walker.toml, carried by derived.json); the stance models
are its `variants`, in the order of rimless_model in rimless_hybrid.h.
"""
from __future__ import annotations

from codegen.function_spec import FunctionSpec

# Units of the scalar inputs after the parameters.
INPUT_UNITS = {"u0": "N m", "t_set": "s", "thd_plus": "rad/s", "d0": "rad/s", "n_steps": "1"}


ANALYTIC = (
    FunctionSpec("eta", ("eta",), ("u0", "t_set"), "parameters", "torque impulse vector eta, Eq. (17)",
                 value_names=("eta1", "eta2")),
    FunctionSpec("theta_star_tset", ("theta_star_tset",), ("u0", "t_set"), "gait",
                 "stance angle at the end of the torque phase, Eq. (36) [rad]"),
    FunctionSpec("steady_velocity", ("steady_velocity",), ("u0", "t_set"), "gait",
                 "steady pre-impact angular velocity, Eq. (41) [rad/s]"),
    FunctionSpec("F_coefficients", ("F_C2", "F_C1", "F_C0"), ("t_set",), "parameters",
                 "coefficients (C2, C1, C0) of F, Eq. (42)", value_names=("C2", "C1", "C0")),
    FunctionSpec("F", ("F",), ("u0", "t_set"), "parameters", "discriminant F(u0, T_set), Eq. (42)"),
    FunctionSpec("F_min", ("F_min",), ("t_set",), "parameters", "minimum of F over u0, Eq. (43)"),
    FunctionSpec("G", ("G",), ("t_set",), "parameters", "sign-determining factor G(T_set), Eq. (44)"),
    FunctionSpec("dG_dtset", ("dG_dtset",), ("t_set",), "parameters", "dG/dT_set, Eq. (45)"),
    FunctionSpec("qbar", ("qbar_eta_form",), ("u0", "t_set"), "gait",
                 "analytic transition function Qbar(u0, T_set), Eq. (47)", value_names=("qbar",)),
    FunctionSpec("multiplier", ("return_map_multiplier",), ("u0", "t_set"), "gait",
                 "the return map's multiplier lambda = cos(alpha) Qbar at the gait (|lambda| < 1: stable)",
                 value_names=("multiplier",)),
    FunctionSpec("qbar_gradient", ("qbar_eta_form",), ("u0", "t_set"), "gait",
                 "(dQbar/du0, dQbar/dT_set) by CasADi AD of Eq. (47)", gradient_of="qbar_eta_form",
                 value_names=("dqbar_du0", "dqbar_dtset")),
    FunctionSpec("linear_period", ("linear_period",), ("u0", "t_set"), "gait",
                 "steady step period T* of the linearised model [s]"),
    FunctionSpec("barrier_bounds", ("slope_domain",), (), "parameters",
                 "slope range of Eq. (12): (alpha/2 tan^2(alpha/2), alpha/2) [rad]",
                 value_names=("phi_min", "phi_max")),
    FunctionSpec("validity", (), ("u0", "t_set"), "gait",
                 "status of every validity condition, as the return value (out[0] is 0 where they all hold, NaN otherwise)",
                 value_names=("status",)),
    FunctionSpec("deadbeat_u0", ("deadbeat_u0",), ("t_set",), "gait",
                 "torque u0* with Qbar(u0*, T_set) = 0 (deadbeat gait) [N m]",
                 bind=(("u0", "deadbeat_u0"),), root_of="qbar_eta_form"),
    # The whole step map of the linearised walker (walkers/rimless_wheel/derivation/step_map.py): a step from any
    # post-impact velocity thd_plus, checked by the per-step conditions (scope "step").
    FunctionSpec("steady_post_impact_velocity", ("steady_post_impact_velocity",), ("u0", "t_set"), "gait",
                 "steady post-impact velocity cos(alpha) thd_minus_eq, the step map's fixed point [rad/s]"),
    FunctionSpec("step_map", ("step_map",), ("thd_plus", "u0", "t_set"), "step",
                 "step map P(thd_plus): the next post-impact velocity of the linearised walker [rad/s]",
                 value_names=("thd_plus_next",)),
    FunctionSpec("pre_impact_velocity", ("pre_impact_velocity",), ("thd_plus", "u0", "t_set"), "step",
                 "pre-impact velocity at the end of the step from thd_plus, linearised walker [rad/s]",
                 value_names=("thd_minus_next",)),
    FunctionSpec("step_multiplier", ("step_multiplier",), ("thd_plus", "u0", "t_set"), "step",
                 "d thd_minus_next / d thd_plus of the step from thd_plus (the per-step Qbar)"),
    FunctionSpec("qbar_second_order", ("qbar_second_order",), ("u0", "t_set"), "gait",
                 "second-order coefficient R of the stance error map [s/rad]", value_names=("R",)),
    FunctionSpec("paper_qbar_second_order", ("paper_qbar_second_order",), ("u0", "t_set", "d0", "n_steps"), "gait",
                 "second-order estimate of Eq. (51) from Qbar and R, initial error d0 [rad/s], n_steps steps"),
    FunctionSpec("basin", ("basin",), ("u0", "t_set"), "gait",
                 "basin of attraction of the linearised gait in thd_plus [rad/s], and the status codes of the "
                 "conditions that bound it", value_names=("low", "high", "low_condition", "high_condition")),
    FunctionSpec("deadbeat_u0_candidate", ("deadbeat_u0",), ("t_set",), "parameters",
                 "the root u0* of the deadbeat quadratic, its gait not checked [N m]"),
    # The nonlinear walker's closed-form step map (walkers/rimless_wheel/derivation/nonlinear.py). Each one carries the
    # whole perturbation series and Newton iteration, so the status of the nonlinear conditions
    # comes with qbar_nonlinear's batch call rather than with a separate validity function.
    FunctionSpec("steady_velocity_nonlinear", ("steady_velocity_nonlinear",), ("u0", "t_set"), "nonlinear_gait",
                 "steady pre-impact angular velocity of the nonlinear walker, closed-form step map [rad/s]"),
    FunctionSpec("qbar_nonlinear", ("qbar_nonlinear",), ("u0", "t_set"), "nonlinear_gait",
                 "transition function Qbar of the nonlinear walker, closed-form step map"),
)

# The exact closed forms' steady post-impact velocity (of the variant walker.toml marks
# exact_closed_forms): the generated fast route's Newton start for every variant, and the guess
# inside the exported CasADi route.
EXACT_GAIT = "steady_post_impact_velocity"

# Smooth validity margins for optimisers (rimless.design): for each model, one Function of
# (parameters, u0, t_set) with one output per condition of the scope, named by the condition and
# in the derivation's order (so output i has the status code listed beside it in
# generated/rimless_wheel/casadi/MANIFEST.json). Each output is the condition's expression divided by the
# walker's own unit of it (M^a l^b g^c, the exponents found by codegen from the expression
# itself), so it is dimensionless and >= 0 exactly where the condition holds.
MARGINS = (
    FunctionSpec("margins_linear", (), ("u0", "t_set"), "gait",
                 "dimensionless validity margins of the linearised gait (Eq. 47), >= 0 where each condition holds"),
    FunctionSpec("margins_nonlinear", (), ("u0", "t_set"), "nonlinear_gait",
                 "dimensionless validity margins of the nonlinear closed form, >= 0 where each condition holds"),
)

# Dynamics handed to rimless.hybrid as serialised CasADi Functions (state, torque, parameters).
DYNAMICS = (
    ("stance_acceleration_nonlinear", ("theta", "thd", "u")),
    ("stance_acceleration_linear", ("theta", "thd", "u")),
    ("normal_reaction", ("theta", "thd", "u")),
    ("passive_barrier_margin_nonlinear", ("theta", "thd")),
    ("passive_barrier_margin_linear", ("theta", "thd")),
    ("stance_energy_nonlinear", ("theta", "thd")),
    ("stance_energy_linear", ("theta", "thd")),
    ("impact_posture", ()),
    ("impact_velocity_ratio", ()),
    ("step_length", ()),
)

# Units of each function's value components, in the order of its value_names ("1": dimensionless).
VALUE_UNITS = {
    "eta": ("rad", "rad/s"),
    "theta_star_tset": ("rad",),
    "steady_velocity": ("rad/s",),
    "F_coefficients": ("1", "N m", "N^2 m^2"),
    "F": ("N^2 m^2",),
    "F_min": ("N^2 m^2",),
    "G": ("1",),
    "dG_dtset": ("1/s",),
    "qbar": ("1",),
    "multiplier": ("1",),
    "qbar_gradient": ("1/(N m)", "1/s"),
    "linear_period": ("s",),
    "barrier_bounds": ("rad", "rad"),
    "validity": ("1",),
    "deadbeat_u0": ("N m",),
    "deadbeat_u0_candidate": ("N m",),
    "steady_velocity_nonlinear": ("rad/s",),
    "qbar_nonlinear": ("1",),
    "steady_post_impact_velocity": ("rad/s",),
    "step_map": ("rad/s",),
    "pre_impact_velocity": ("rad/s",),
    "step_multiplier": ("1",),
    "qbar_second_order": ("s/rad",),
    "paper_qbar_second_order": ("1",),
    "basin": ("rad/s", "rad/s", "status code", "status code"),
    # One entry stands for every output of a margin Function: all are dimensionless.
    "margins_linear": ("1",),
    "margins_nonlinear": ("1",),
}
