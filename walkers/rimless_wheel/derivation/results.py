"""The rimless wheel's derived results (derivations.registry.Result): what `make derive` writes
for it, in a fixed order."""
from __future__ import annotations

import functools

import sympy as sp

from derivations.registry import Result
from walkers.rimless_wheel.derivation import analytic, beyond, model, nonlinear, passive, stance, step_map
from walkers.rimless_wheel.derivation.algebra import stable_form
from walkers.rimless_wheel.derivation.symbols import omega, u0


def _stable(x):
    if isinstance(x, tuple):
        return tuple(_stable(e) for e in x)
    if isinstance(x, sp.MatrixBase):
        return x.applyfunc(stable_form)
    return stable_form(x)


THD = (("thd_minus", "steady_velocity"),)
F_SYMBOL = sp.Symbol("F", nonnegative=True)


@functools.cache
def results() -> tuple[Result, ...]:
    A, B = model.linearised_state_space()
    theta_T, thd_T = analytic.torque_phase_state()
    C2, C1, C0 = analytic.F_coefficients()
    growth_pre, growth_post = beyond.period_growth_factor()
    stable_period = sp.log(stable_form(growth_pre) / stable_form(growth_post)) / omega
    return (
        Result("stance_acceleration_nonlinear", "13", "stance dynamics with ankle torque",
               r"\ddot\theta", model.stance_acceleration_nonlinear(), paper_key="13"),
        Result("stance_acceleration_linear", "14", "linearised stance dynamics",
               r"\ddot\theta", model.stance_acceleration_linear(), paper_key="14 row 2"),
        Result("state_space", "14", "A and B of the linearised dynamics",
               r"(\boldsymbol{A}, \boldsymbol{B})", (A, B), paper_key="14"),
        Result("impact_posture", "III.B", "pre-/post-impact stance angles (theta+, theta-)",
               r"(\theta^+, \theta^-)", model.impact_posture(), paper_key="III.B posture"),
        Result("impact_velocity_ratio", "III.B", "post/pre-impact angular velocity ratio",
               r"\dot\theta^+/\dot\theta^-", model.impact_velocity_ratio(), paper_key="III.B impact"),
        Result("step_length", "", "distance along the slope between successive contact points [m]",
               r"s", model.step_length()),
        Result("normal_reaction", "", "smallest slope-normal contact reaction (of two contacts d apart, or the total)",
               r"N_{\min}", model.normal_reaction()),
        Result("contact_reactions", "", "slope-normal reactions at the rear and fore contacts, d apart",
               r"(N_{\mathrm{rear}}, N_{\mathrm{fore}})", model.contact_reactions()),
        Result("energy_loss_coefficient", "2", "kinetic energy ratio at impact",
               r"\varepsilon", passive.energy_loss_coefficient(), paper_key="2"),
        Result("restored_energy_nonlinear", "4", "energy restored by gravity per step, nonlinear",
               r"\Delta E", passive.restored_energy_nonlinear(), paper_key="4"),
        Result("potential_linear", "5", "linearised potential", r"P",
               passive.potential_linear(), paper_key="5"),
        Result("restored_energy_linear", "7", "energy restored by gravity per step, linearised",
               r"\Delta E", passive.restored_energy_linear(), paper_key="7"),
        Result("steady_kinetic_energy_linear", "8", "passive steady pre-impact kinetic energy",
               r"K^-_{\mathrm{eq}}", passive.steady_kinetic_energy_linear(), paper_key="8"),
        Result("barrier_margin", "10", "energy above the potential barrier, passive",
               r"E_{\mathrm{eq}} - P_{\max}", passive.barrier_margin(), paper_key="10"),
        Result("barrier_bounds", "11", "slopes between which (10) is positive",
               r"(\phi_{\min}, \phi_{\max})", passive.barrier_bounds(), paper_key="11"),
        Result("slope_domain", "12", "slopes of a passive gait over the barrier",
               r"(\phi_{\min}, \phi_{\max})", passive.slope_domain(), paper_key="12"),
        Result("state_transition", "15", "matrix exponential of the linearised dynamics",
               r"e^{\boldsymbol{A}t}", stance.state_transition()),
        Result("eta", "17", "torque impulse vector", r"\boldsymbol{\eta}",
               stance.eta(), numeric=_stable(stance.eta()), paper_key="17"),
        Result("error_transition_matrix", "29", "first-order state-error map of the stance phase",
               r"\boldsymbol{Q}", stance.error_transition_matrix(), paper_key="29"),
        Result("qbar_period_form", "31", "scalar transition function via T*", r"\bar Q",
               stance.qbar_period_form(), bindings=THD + (("T_star", "linear_period"),), paper_key="31"),
        Result("qbar_velocity_ratio", "33", "scalar transition function as a velocity ratio",
               r"\dot\theta'_{\mathrm{eq}}/\dot\theta^-_{\mathrm{eq}}", stance.qbar_velocity_ratio(),
               bindings=THD + (("T_star", "linear_period"),), paper_key="33"),
        Result("qbar_eta_form", "34", "scalar transition function via eta", r"\bar Q",
               stance.qbar_eta_form(), numeric=stable_form(stance.qbar_eta_form()), bindings=THD,
               paper_key="34"),
        Result("theta_star_tset", "36", "stance angle at the end of the torque phase",
               r"\theta^*(T_{\mathrm{set}})", theta_T, numeric=stable_form(theta_T), bindings=THD,
               paper_key="36"),
        Result("thd_star_tset", "35", "stance velocity at the end of the torque phase",
               r"\dot\theta^*(T_{\mathrm{set}})", thd_T, numeric=stable_form(thd_T), bindings=THD),
        Result("torque_end_coordinate", "", "hyperbolic coordinate when the torque ends",
               r"\omega\theta^*(T_{\mathrm{set}}) + \dot\theta^*(T_{\mathrm{set}})", beyond.torque_end_coordinate(),
               numeric=stable_form(beyond.torque_end_coordinate()), bindings=THD),
        Result("restored_energy_steady", "39", "energy restored per steady step",
               r"\Delta E^*", analytic.restored_energy_steady(), bindings=THD, paper_key="39"),
        Result("steady_velocity", "41", "steady pre-impact angular velocity",
               r"\dot\theta^-_{\mathrm{eq}}", analytic.steady_velocity(),
               numeric=beyond.steady_velocity_stable(), paper_key="41",
               display=analytic.steady_velocity().subs(analytic.F(), F_SYMBOL)),
        Result("F", "42", "discriminant of the energy balance", r"F(u_0, T_{\mathrm{set}})",
               analytic.F(), numeric=stable_form(analytic.F()), paper_key="42",
               display=sp.Symbol("C_2") * u0**2 + sp.Symbol("C_1") * u0 + sp.Symbol("C_0")),
        Result("F_C2", "42", "quadratic coefficient of F", r"C_2", C2, numeric=stable_form(C2),
               paper_key="42 C2"),
        Result("F_C1", "42", "linear coefficient of F", r"C_1", C1, numeric=stable_form(C1),
               paper_key="42 C1"),
        Result("F_C0", "42", "constant coefficient of F", r"C_0", C0, paper_key="42 C0"),
        Result("F_min", "43", "minimum of F over u0", r"F_{\min}(T_{\mathrm{set}})",
               analytic.F_min(), numeric=stable_form(analytic.F_min()), paper_key="43",
               display=analytic.F_min_in_G()),
        Result("G", "44", "sign-determining factor of F_min", r"G(T_{\mathrm{set}})",
               analytic.G(), numeric=stable_form(analytic.G()), paper_key="44"),
        Result("dG_dtset", "45", "derivative of G", r"\partial G/\partial T_{\mathrm{set}}",
               analytic.dG_dtset(), paper_key="45"),
        Result("dG_positive_bounds", "46", "slopes between which (45) is positive",
               r"(\phi_{\min}, \phi_{\max})", analytic.dG_positive_bounds(), paper_key="46"),
        Result("qbar", "47", "analytic transition function of the velocity error",
               r"\bar Q(u_0, T_{\mathrm{set}})", analytic.qbar(), paper_key="47",
               display=analytic.qbar_in_F()),
        Result("qbar_limits", "47", "Q-bar at u0 = 0 and at T_set = 0",
               r"(\bar Q(0, T_{\mathrm{set}}), \bar Q(u_0, 0))", analytic.qbar_limits(),
               paper_key="47 limits"),
        Result("qbar_slope_tset_at_zero", "48", "dQbar/dT_set at T_set = 0",
               r"\nabla\bar Q_{T_{\mathrm{set}}}(u_0, 0)", analytic.qbar_slope_tset_at_zero(), paper_key="48"),
        Result("qbar_slope_u0_at_zero", "49", "dQbar/du0 at u0 = 0",
               r"\nabla\bar Q_{u_0}(0, T_{\mathrm{set}})", analytic.qbar_slope_u0_at_zero(), paper_key="49"),
        Result("linear_period", "", "steady step period of the linearised model",
               r"T^*", beyond.linear_period(), numeric=stable_period, bindings=THD),
        Result("passive_fixed_point_nonlinear", "", "nonlinear passive gait (pre, post)",
               r"(\dot\theta^{-*}, \dot\theta^{+*})", passive.passive_fixed_point_nonlinear()),
        Result("passive_multipliers_nonlinear", "", "nonlinear passive stance and return-map multipliers",
               r"(\bar Q, \bar Q \bar R)", passive.passive_multipliers_nonlinear()),
        Result("passive_barrier_margin_linear", "", "energy margin over the barrier ahead, linear",
               r"E - V_{\max}", beyond.passive_barrier_margin("linear")),
        Result("passive_barrier_margin_nonlinear", "", "energy margin over the barrier ahead, nonlinear",
               r"E - V_{\max}", beyond.passive_barrier_margin("nonlinear")),
        Result("deadbeat_quadratic", "", "coefficients (a, b, c) of the squared deadbeat condition",
               r"(a, b, c)", beyond.deadbeat_quadratic()),
        Result("passive_energy_linear", "", "first integral of the passive linearised stance",
               r"E", step_map.passive_energy_linear()),
        Result("stance_energy_linear", "", "stance energy per unit M l^2, linearised potential",
               r"E/(Ml^2)", step_map.stance_energy("linear")),
        Result("stance_energy_nonlinear", "", "stance energy per unit M l^2, nonlinear potential",
               r"E/(Ml^2)", step_map.stance_energy("nonlinear")),
        Result("steady_post_impact_velocity", "", "steady post-impact velocity, the step map's fixed point",
               r"\dot\theta^+_{\mathrm{eq}}", step_map.steady_post_impact_velocity(), bindings=THD),
        Result("pre_impact_velocity", "", "pre-impact velocity of the next impact from any post-impact velocity",
               r"\dot\theta^-_{i+1}(\dot\theta^+_i)", step_map.pre_impact_velocity(),
               numeric=sp.sqrt(stable_form(step_map.pre_impact_velocity_squared())),
               display=step_map.step_map_display()[0]),
        Result("step_map", "", "step map of the linearised walker: the next post-impact velocity",
               r"P(\dot\theta^+_i)", step_map.step_map(),
               numeric=model.impact_velocity_ratio() * sp.sqrt(stable_form(step_map.pre_impact_velocity_squared())),
               display=step_map.step_map_display()[1]),
        Result("step_multiplier", "", "derivative of the pre-impact velocity by the post-impact velocity, any step",
               r"\mathrm{d}\dot\theta^-_{i+1}/\mathrm{d}\dot\theta^+_i", step_map.step_multiplier(),
               numeric=stable_form(step_map.step_multiplier()), display=step_map.step_map_display()[2]),
        Result("return_map_multiplier", "", "the return map's multiplier: impact ratio times Qbar, decides stability",
               r"\lambda = \bar R \bar Q", step_map.return_map_multiplier(),
               numeric=stable_form(step_map.return_map_multiplier()), bindings=THD),
        Result("qbar_second_order", "", "second-order coefficient R of the stance error map",
               r"R", step_map.second_order_coefficient(),
               numeric=stable_form(step_map.second_order_coefficient_short()), bindings=THD,
               display=step_map.second_order_coefficient_short()),
        Result("paper_qbar_second_order", "51", "second-order estimate of Eq. (51) from Qbar and R",
               r"\bar Q_{(51)}", step_map.paper_qbar_second_order(),
               numeric=stable_form(step_map.paper_qbar_second_order()), bindings=THD,
               display=step_map.paper_qbar_second_order_in_symbols()),
        Result("basin", "", "basin of attraction of the linearised gait: (low, high, condition codes)",
               r"(\dot\theta^+_{\mathrm{low}}, \dot\theta^+_{\mathrm{high}})", step_map.basin(beyond.condition_code),
               numeric=step_map.basin_numeric(beyond.condition_code), bindings=THD, display=step_map.basin_display()),
        Result("deadbeat_u0", "", "torque with Qbar = 0 (deadbeat gait)",
               r"u_0^*(T_{\mathrm{set}})", beyond.deadbeat_u0(), display=beyond.deadbeat_u0_in_abc()),
    ) + nonlinear_results()


@functools.cache
def nonlinear_results() -> tuple[Result, ...]:
    """The closed-form step map of the nonlinear walker (walkers/rimless_wheel/derivation/nonlinear.py)."""
    even, offset, _ = nonlinear.linear_amplitude_results()
    angle, velocity = nonlinear.torque_phase_end_series()
    amplitudes = nonlinear.AMPLITUDE_BINDINGS
    display = nonlinear.display_forms()
    return (
        Result("linear_amplitude_cosh", "35", "A + B: cosh(omega t) amplitude of the linear torque phase",
               r"A_{\mathrm{lin}} + B_{\mathrm{lin}}", even),
        Result("linear_amplitude_offset", "35", "C: constant of the linear torque phase",
               r"C_{\mathrm{lin}}", offset),
        Result("theta_star_tset_nonlinear", "", f"stance angle at T_set, nonlinear, to order eps^{nonlinear.ORDER}",
               r"\theta(T_{\mathrm{set}})", angle, bindings=amplitudes, display=display["angle"]),
        Result("thd_star_tset_nonlinear", "", f"stance velocity at T_set, nonlinear, to order eps^{nonlinear.ORDER}",
               r"\dot\theta(T_{\mathrm{set}})", velocity, bindings=amplitudes, display=display["velocity"]),
        Result("steady_velocity_nonlinear", "", "steady pre-impact velocity, nonlinear: root of the energy step map",
               r"R(\dot\theta^-_{\mathrm{eq}})", nonlinear.steady_velocity_residual_nonlinear(),
               bindings=nonlinear.GAIT_BINDINGS[1:], root=("thd_minus", "steady_velocity")),
        Result("qbar_nonlinear", "", "transition function Qbar of the nonlinear closed-form step map",
               r"\bar Q_{\mathrm{nl}}", nonlinear.qbar_nonlinear(),
               bindings=nonlinear.GAIT_BINDINGS + amplitudes, display=display["qbar"]),
    )


def by_name() -> dict[str, Result]:
    return {r.name: r for r in results()}
