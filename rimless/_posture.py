"""The `full` variant of the compass biped that holds its impact posture (walker ``compass_posture``,
issue #20): its four-state hybrid simulation, ``rimless.walker("compass_posture").hybrid``.

The stance flow is the two-degree-of-freedom walker with the hip torque by computed torque on the
output y = theta_st + theta_sw - 2 phi (the mirror constraint), y'' = -Kp y - Kd y', and the ankle
torque u = u0 for T_set after each impact, then 0 (walkers/compass_posture/derivation/full.py;
serialised Functions closed_loop_flow, full_guard, full_heelstrike_condition, full_reset,
full_reset_passive). The generic n-state simulator (rimless._nstate) runs it as a two-phase
schedule with inputs (u, Kp, Kd).

Two impacts:
- ``"constrained"``: the impulsive hip torque that keeps the constraint through the impact (the
  ideal constraint). On the constraint the closed loop is the zero dynamics, so the gait, its
  period and Q̄ are the zero dynamics' (the rimless wheel's at the equivalent wheel); the gains
  only make the constraint attractive. Of the four eigenvalues of the return map, λ = cos α Q̄ is
  the zero dynamics'; the constraint's directions give 0 (its velocity, reset by the hip impulse)
  and the decay of y over a step under the gains; the impact posture gives 0.
- ``"passive"``: a passive hip at impact (the compass gait's heelstrike), which breaks the
  constraint's velocity, and the same law re-establishing it during the stance (Asano's output
  following control). The reduction is not exact there; as the gains grow, the eigenvalues
  approach the constrained ones (the hip torque is internal, so the whole walker's angular
  momentum about the stance foot, which the constrained impact conserves, is what an instant
  re-establishment conserves too).

What the reduction does not see is reported along the gait (`hip_torque_profile`,
`ground_reaction`, `swing_foot_clearance`). The assumption the compass gait makes is kept: on the
constraint the swing foot is on the slope throughout the stance (its height is identically 0,
derivation model.swing_foot_height_on_constraint); its scuff is ignored (the foot is taken to be
retracted and placed at the impact posture), and the impact is where the stance leg reaches
phi + alpha/2, the inter-leg angle alpha.
"""
from __future__ import annotations

import dataclasses
import json
import math
import threading
import warnings
from collections.abc import Sequence
from typing import Any, cast

import casadi as ca
import numpy as np

from rimless import _library
from rimless._binding import Model
from rimless._inputs import finite, real
from rimless._inputs import state as real_state
from rimless._nstate import NStateHybrid
from rimless.errors import GaitError
from rimless.gait import GUESSED_GAIT, MAIN_GAIT, Gait
from rimless.hybrid._flow import casadi_errors

__all__ = ["DEFAULT_GAINS", "GaitProfile", "PostureGait", "PostureHybrid"]

#: (Kp [1/s^2], Kd [1/s]) of the output-following law by default: critically damped at 10 rad/s.
DEFAULT_GAINS = (100.0, 20.0)
IMPACTS = ("constrained", "passive")
# The serialised Functions of the n-state simulator's roles, per impact.
_ROLES = {"flow": "closed_loop_flow", "guard": "full_guard", "heelstrike_condition": "full_heelstrike_condition"}
_RESETS = {"constrained": "full_reset", "passive": "full_reset_passive"}
# The direction of the post-impact state along the constraint: (theta, thd) -> (theta, 2 phi - theta, thd, -thd).
_ALONG = np.array([0.0, 0.0, 1.0, -1.0])


# The zero dynamics' variants (the walker's variants besides its four-state one): the rimless
# wheel's models at the equivalent wheel, which reduction.py proves; read from the wheel's manifest.
ZERO_DYNAMICS_VARIANTS = tuple(_library.manifest()["walker"]["variants"])


@dataclasses.dataclass(frozen=True, repr=False)
class PostureGait(Gait):
    """A period-one gait of the four-state walker: a `rimless.Gait` (its state the full
    post-impact state, its inputs u0 and t_set, its model the walker's four-state variant) with
    what the posture adds.

    Attributes
    ----------
    state : tuple of float
        The post-impact state (theta_st, theta_sw, thd_st, thd_sw) [rad, rad/s].
    period : float
        The step's duration [s], the torque phase included.
    eigenvalues : tuple of complex
        Every eigenvalue of the return map's Jacobian, largest modulus first.
    qbar : float or None
        Q̄ = d thd_st⁻_{i+1} / d thd_st⁺_i along the constraint (constrained impact); None for the
        passive impact, whose post-impact state is off the constraint.
    thd_minus : float
        The pre-impact stance velocity [rad/s].
    impact : str
        ``"constrained"`` or ``"passive"``.
    gains : tuple of float
        (Kp [1/s^2], Kd [1/s]).
    """

    thd_minus: float = math.nan
    impact: str = IMPACTS[0]
    gains: tuple[float, float] = DEFAULT_GAINS

    def __reduce__(self) -> tuple[Any, ...]:
        return (_posture_gait, (self.walker, self.name, self.params, self.inputs, self.model, self.state,
                                self.period, self.eigenvalues, self.qbar, self.thd_minus, self.impact, self.gains))


def _posture_gait(*fields: Any) -> PostureGait:
    """A PostureGait from its fields in order (unpickling; the derived ones are recomputed)."""
    names = [f.name for f in dataclasses.fields(PostureGait) if f.init]
    return PostureGait(**dict(zip(names, fields, strict=True)))


@dataclasses.dataclass(frozen=True)
class GaitProfile:
    """What the reduction does not see, sampled along one step of a gait (the torque phase, then the rest).

    Attributes
    ----------
    time : ndarray
        Sample times from the step's start [s] (the torque phase's end appears twice).
    state : ndarray
        The full state at each time, shape (4, len(time)).
    hip_torque : ndarray
        The computed hip torque [N m] (on the swing leg, positive in the sense of increasing angle).
    ankle_torque : ndarray
        The ankle torque u [N m] (u0 in the torque phase, then 0).
    tangential_force, normal_force : ndarray
        The ground's force on the stance foot along the slope (downhill) and along its normal [N].
    swing_height : ndarray
        The swing foot's height above the slope [m] (0 on the constraint).
    hip_impulse : float
        The hip's angular impulse on the trailing leg at the impact that ends the step [N m s]
        (0 for the passive impact).
    """

    time: np.ndarray
    state: np.ndarray
    hip_torque: np.ndarray
    ankle_torque: np.ndarray
    tangential_force: np.ndarray
    normal_force: np.ndarray
    swing_height: np.ndarray
    hip_impulse: float

    @property
    def peak_hip_torque(self) -> float:
        """max |tau_hip| over the stance [N m]."""
        return float(np.max(np.abs(self.hip_torque)))

    @property
    def friction_ratio(self) -> np.ndarray:
        """|F_t / F_n| at each sample: the friction coefficient the stance foot needs there."""
        return np.abs(self.tangential_force / self.normal_force)

    @property
    def required_friction(self) -> float:
        """max |F_t / F_n| over the stance: the least friction coefficient that avoids slipping."""
        return float(np.max(self.friction_ratio))

    @property
    def min_normal_force(self) -> float:
        """min F_n over the stance [N]: > 0 where the stance foot stays on the ground."""
        return float(np.min(self.normal_force))

    @property
    def min_swing_height(self) -> float:
        """min swing-foot height over the stance [m]: 0 on the constraint (the scuff ignored), < 0 a penetration."""
        return float(np.min(self.swing_height))


class PostureHybrid:
    """The four-state hybrid simulation of a walker that holds its posture by computed hip torque
    (``rimless.walker("compass_posture").hybrid``): `fixed_point`, `qbar`, `step_map`,
    `simulate`, `eigenvalues_over_gains` and the profiles along a gait."""

    def __init__(self, walker: str, parameters: Sequence[str], params_class: type, search_horizon: float,
                 equivalent_wheel: Any = None, model: str | None = None):
        self.walker = walker
        # The walker's variant this simulation is (its gaits' `model`): by default its last declared
        # one, after the zero dynamics' (walker.toml variants).
        self.model = model if model is not None else _library.manifest(walker)["walker"]["variants"][-1]
        # params → the equivalent rimless wheel's Params (rimless._walkers._equivalent_wheel): the
        # zero dynamics' variants, nonlinear and linear, are the wheel's there.
        self._equivalent_wheel = equivalent_wheel
        self.parameter_names = tuple(parameters)
        self.params_class = params_class
        layout = json.loads((_library.casadi_dir(walker) / "MANIFEST.json").read_text())["dynamics"]
        self.state_names = tuple(n for n in layout["full_guard"]["inputs"] if n not in self.parameter_names)
        inputs = [n for n in layout["closed_loop_flow"]["inputs"]
                  if n not in self.parameter_names and n not in self.state_names]
        if inputs != ["u", "Kp", "Kd"] or len(self.state_names) != 4:
            raise RuntimeError(f"{walker}: closed_loop_flow takes {inputs}, not the expected (u, Kp, Kd)")
        self.input_names = tuple(inputs)
        self._simulators = {impact: NStateHybrid(walker, self.state_names, parameters, params_class, search_horizon,
                                                 functions={**_ROLES, "reset": _RESETS[impact]}, inputs=inputs)
                            for impact in IMPACTS}
        self._local = threading.local()

    # ---- inputs --------------------------------------------------------------------------------
    def _params(self, params: Any) -> Any:
        if params is None:
            return self.params_class()
        if not isinstance(params, self.params_class):
            raise TypeError(f"params must be a {self.params_class.__name__} or None, got {type(params).__name__}")
        return params

    @staticmethod
    def _control(u0: Any, t_set: Any) -> tuple[float, float]:
        u, t = real("u0", u0), real("t_set", t_set)
        if not (np.isfinite(u) and np.isfinite(t)):
            raise GaitError("NONFINITE_INPUT", f"u0 and t_set must be finite, got {u}, {t}")
        if t < 0:
            raise ValueError(f"t_set must be >= 0 s, got {t}")
        return u, t

    @staticmethod
    def _gains(gains: Any) -> tuple[float, float]:
        if isinstance(gains, (str, bytes)) or not isinstance(gains, Sequence) or len(gains) != 2:
            raise TypeError(f"gains must be a pair (Kp, Kd), got {gains!r:.60}")
        kp, kd = real("Kp", gains[0]), real("Kd", gains[1])
        if not (np.isfinite(kp) and np.isfinite(kd)):
            raise GaitError("NONFINITE_INPUT", f"gains must be finite, got {kp}, {kd}")
        if kp <= 0 or kd <= 0:
            raise ValueError(f"gains must be positive (Kp > 0, Kd > 0: the constraint attractive), got {kp}, {kd}")
        return kp, kd

    @staticmethod
    def _impact(impact: Any) -> str:
        if impact not in IMPACTS:
            raise ValueError(f"impact must be one of {IMPACTS}, got {impact!r:.60}")
        return str(impact)

    def _phases(self, u0: float, t_set: float, gains: tuple[float, float]) -> list:
        kp, kd = gains
        last: tuple[None, list[float]] = (None, [0.0, kp, kd])
        return [last] if t_set == 0 else [(t_set, [u0, kp, kd]), last]

    def _functions(self) -> dict[str, Any]:
        built = getattr(self._local, "functions", None)
        if built is None:
            folder = _library.casadi_dir(self.walker)
            built = {name: ca.Function.load(str(folder / f"{name}.casadi")) for name in
                     ("closed_loop_flow", "closed_loop_hip_torque", "ground_reaction", "swing_foot_height",
                      "full_hip_impulse")}
            self._local.functions = built
        return built

    def on_constraint(self, theta: float, thd: float, params: Any = None) -> tuple[float, float, float, float]:
        """The full state on the mirror constraint at stance angle `theta` [rad] and velocity `thd` [rad/s].

        Parameters
        ----------
        theta, thd : float
            The zero dynamics' state.
        params : the walker's Params, optional

        Returns
        -------
        tuple of float
            (theta, 2 phi - theta, thd, -thd).

        See Also
        --------
        fixed_point : Gaits whose post-impact state is on the constraint.

        Examples
        --------
        >>> import rimless
        >>> rimless.walker("compass_posture").hybrid.on_constraint(0.1, 1.0)
        (0.1, 0.00471975511965976, 1.0, -1.0)
        """
        p = self._params(params)
        th, w = finite("theta", theta), finite("thd", thd)
        return (th, 2 * p.phi - th, w, -w)

    def _guess(self, u0: float, t_set: float, p: Any) -> list[float]:
        """The zero dynamics' gait through the proved map (the wheel's simulator at the equivalent
        wheel), on the constraint; the wheel's linear closed form where that has no gait."""
        from rimless import hybrid
        wheel = self._wheel(p)
        try:
            thd_plus = hybrid.fixed_point(u0, t_set, wheel).thd_plus
        except GaitError:
            from rimless import analytic
            try:
                thd_plus = float(analytic.steady_post_impact_velocity(u0, t_set, wheel))
            except GaitError:
                thd_plus = wheel.omega
        return list(self.on_constraint(p.phi - p.alpha / 2, thd_plus, p))

    def _wheel(self, p: Any) -> Any:
        if self._equivalent_wheel is None:
            raise ValueError(f"the walker {self.walker!r} has no equivalent rimless wheel")
        return self._equivalent_wheel(p)

    # ---- the gait --------------------------------------------------------------------------------
    @casadi_errors
    def fixed_point(self, u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
                    gains: Sequence[float] = DEFAULT_GAINS, impact: str = "constrained",
                    guess: Sequence[float] | None = None) -> PostureGait:
        """The period-one gait of the four-state walker: Newton on (x⁺, T), every eigenvalue by AD.

        Parameters
        ----------
        u0 : float
            Ankle torque [N m] held for t_set after each impact.
        t_set : float
            Its duration [s], >= 0.
        params : the walker's Params, optional
            Default: its table's defaults.
        gains : (float, float)
            (Kp [1/s^2], Kd [1/s]) of y'' = -Kp y - Kd y', both > 0.
        impact : {"constrained", "passive"}
            The impulsive hip torque that keeps the constraint, or a passive hip.
        guess : sequence of 4 floats, optional
            A post-impact state to start Newton from (default: the zero dynamics' gait on the
            constraint, through the proved map).

        Returns
        -------
        PostureGait

        Raises
        ------
        GaitError
            NO_FIXED_POINT (Newton found none), NO_HEELSTRIKE, STEP_SETTLING_TIME (the impact
            before t_set), INTEGRATOR_FAILED.

        See Also
        --------
        qbar : Q̄ of the walk alone.
        eigenvalues_over_gains : The passive impact's eigenvalues along a list of gains.

        Examples
        --------
        >>> import rimless
        >>> gait = rimless.walker("compass_posture").hybrid.fixed_point(0.0, 0.0)
        >>> round(gait.qbar, 9), round(abs(gait.eigenvalues[0]), 9)   # cos(0.5), cos(0.5)**2
        (0.877582562, 0.770151153)
        """
        u, t = self._control(u0, t_set)
        kp, kd = self._gains(gains)
        kind = self._impact(impact)
        p = self._params(params)
        phases = self._phases(u, t, (kp, kd))
        start = self._guess(u, t, p) if guess is None else real_state("guess", guess, self._simulators[kind].state_names)
        sim = self._simulators[kind]
        gait = sim.fixed_point(start, p, phases=phases)
        pre, _ = sim.jacobians(gait.state, p, phases=phases)
        before = sim.trajectory(gait.state, p, phases=phases, samples=1)[-1][1]
        qbar = float(pre[2] @ _ALONG) if kind == "constrained" else None
        return PostureGait(walker=self.walker, name=GUESSED_GAIT if guess is not None else MAIN_GAIT, params=p,
                           inputs={"u0": u, "t_set": t}, model=self.model, state=gait.state, period=gait.period,
                           eigenvalues=gait.eigenvalues, qbar=qbar, thd_minus=float(before[2, -1]), impact=kind,
                           gains=(kp, kd))

    def qbar(self, u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
             gains: Sequence[float] = DEFAULT_GAINS, model: str | None = None) -> float:
        """Q̄ = d thd⁻_{i+1}/d thd⁺_i of one of the walker's variants.

        Parameters
        ----------
        u0, t_set, params, gains
            As `fixed_point` (gains: the full variant's only).
        model : {None, "full", "nonlinear", "linear"}
            None or "full" (this simulation's variant, `model`): the four-state walk under the
            ideal constraint, along the constraint;
            "nonlinear" and "linear": the zero dynamics and its linearisation, which the
            reduction proves are the rimless wheel's at the equivalent wheel
            (`rimless.hybrid.qbar` there).

        Returns
        -------
        float
            Q̄; the full walk's equals the zero dynamics' (the reduction is exact under the
            ideal constraint: tests/test_compass_posture_full.py, to 1e-12).

        Raises
        ------
        ValueError
            For another model.
        GaitError
            Where that variant has no gait.

        See Also
        --------
        fixed_point : The gait with every eigenvalue.

        Examples
        --------
        >>> import rimless
        >>> h = rimless.walker("compass_posture").hybrid
        >>> round(h.qbar(2.0, 0.1), 9), round(h.qbar(2.0, 0.1, model="nonlinear"), 9)
        (0.886459664, 0.886459664)
        """
        if model is not None and not isinstance(model, str):   # np.ma.masked == "full" is masked: False
            raise TypeError(f"model must be a string or None, got {type(model).__name__} {model!r:.60}")
        if model in ZERO_DYNAMICS_VARIANTS:
            from rimless import hybrid
            u, t = self._control(u0, t_set)
            return float(hybrid.qbar(u, t, self._wheel(self._params(params)), model=cast(Model, model)))
        if model is not None and model != self.model:   # this simulation's own variant (its `model`)
            raise ValueError(f"model must be one of {(self.model, *ZERO_DYNAMICS_VARIANTS)}, got {model!r:.60}")
        q = self.fixed_point(u0, t_set, params, gains=gains, impact="constrained").qbar
        assert q is not None
        return q

    def floquet_qbar(self, u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
                     gains: Sequence[float] = DEFAULT_GAINS, model: str | None = None) -> float:
        """Deprecated: `qbar`, under the name rimless.hybrid had until 0.3 (Q̄ is the stance
        phase's transition, not the return map's multiplier).

        Parameters
        ----------
        u0, t_set, params, gains, model
            As `qbar`.

        Returns
        -------
        float
            `qbar`'s value.

        See Also
        --------
        qbar : The same, under its name.

        Examples
        --------
        >>> import rimless, warnings
        >>> with warnings.catch_warnings():
        ...     warnings.simplefilter("ignore", DeprecationWarning)
        ...     round(rimless.walker("compass_posture").hybrid.floquet_qbar(0.0, 0.0, model="linear"), 9)
        0.877582562
        """
        warnings.warn("floquet_qbar is deprecated: use qbar (Q̄ is not the return map's multiplier)",
                      DeprecationWarning, stacklevel=2)
        return self.qbar(u0, t_set, params, gains=gains, model=model)

    def step_map(self, state: Sequence[float], u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
                 gains: Sequence[float] = DEFAULT_GAINS, impact: str = "constrained"
                 ) -> tuple[tuple[float, ...], float]:
        """One step from a post-impact state: the next post-impact state and the step's duration [s].

        Parameters
        ----------
        state : sequence of 4 floats
            (theta_st, theta_sw, thd_st, thd_sw) after an impact [rad, rad/s].
        u0, t_set, params, gains, impact
            As `fixed_point`.

        Returns
        -------
        (tuple of float, float)

        See Also
        --------
        simulate : Many steps.

        Examples
        --------
        >>> import rimless
        >>> h = rimless.walker("compass_posture").hybrid
        >>> after, T = h.step_map(h.on_constraint(-0.19764012244017, 1.2))
        >>> round(after[2] + after[3], 12), after[2] > 1.2
        (0.0, True)
        """
        u, t = self._control(u0, t_set)
        phases = self._phases(u, t, self._gains(gains))
        return self._simulators[self._impact(impact)].step_map(state, self._params(params), phases=phases)

    def simulate(self, state: Sequence[float], steps: int, u0: float = 0.0, t_set: float = 0.0, params: Any = None,
                 *, gains: Sequence[float] = DEFAULT_GAINS, impact: str = "constrained"
                 ) -> list[tuple[tuple[float, ...], float]]:
        """`steps` steps from a post-impact state: each one's (next post-impact state, duration [s]).

        Parameters
        ----------
        state : sequence of 4 floats
            The post-impact state to start from.
        steps : int
            1 to 10000.
        u0, t_set, params, gains, impact
            As `fixed_point`.

        Returns
        -------
        list of (tuple of float, float)

        See Also
        --------
        step_map : One step.

        Examples
        --------
        >>> import rimless
        >>> h = rimless.walker("compass_posture").hybrid
        >>> walk = h.simulate(h.on_constraint(-0.19764012244017, 1.2), 30)
        >>> round(walk[-1][0][2], 4)     # towards the gait's 1.304772, by λ = 0.77 a step
        1.3047
        """
        u, t = self._control(u0, t_set)
        phases = self._phases(u, t, self._gains(gains))
        return self._simulators[self._impact(impact)].simulate(state, steps, self._params(params), phases=phases)

    def eigenvalues_over_gains(self, gains: Sequence[Sequence[float]], u0: float = 0.0, t_set: float = 0.0,
                               params: Any = None, *, impact: str = "passive") -> list[tuple[complex, ...]]:
        """The return map's eigenvalues at each (Kp, Kd) of `gains`, the gait continued from one to the next.

        With the passive impact this is where the reduction stops being exact: the eigenvalues
        tend to the constrained impact's as the gains grow.

        Parameters
        ----------
        gains : sequence of (Kp, Kd)
            In order; each gait's Newton starts from the one before (the first from the
            constrained gait at the first gains).
        u0, t_set, params
            As `fixed_point`.
        impact : {"passive", "constrained"}

        Returns
        -------
        list of tuple of complex
            Each gait's eigenvalues, largest modulus first.

        Raises
        ------
        GaitError
            NO_FIXED_POINT where the branch is lost (too small gains: no gait near it).

        See Also
        --------
        fixed_point : One gait.

        Examples
        --------
        >>> import rimless
        >>> h = rimless.walker("compass_posture").hybrid
        >>> ideal = h.fixed_point(2.0, 0.1).eigenvalues[0]
        >>> [round(abs(e[0] - ideal), 6) for e in h.eigenvalues_over_gains([(320**2, 640)], 2.0, 0.1)]
        [3.3e-05]

        (At (80², 160) the gap is 4.4e-4: tests/test_compass_posture_full.py follows the trend.)
        """
        if isinstance(gains, (str, bytes)) or not isinstance(gains, Sequence) or len(gains) == 0:
            raise TypeError(f"gains must be a non-empty sequence of (Kp, Kd) pairs, got {gains!r:.60}")
        out, guess = [], None
        for pair in gains:
            gait = self.fixed_point(u0, t_set, params, gains=pair, impact=impact, guess=guess)
            out.append(gait.eigenvalues)
            guess = gait.state
        return out

    # ---- along the gait --------------------------------------------------------------------------
    @casadi_errors
    def profile(self, u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
                gains: Sequence[float] = DEFAULT_GAINS, impact: str = "constrained", samples: int = 200) -> GaitProfile:
        """The hip torque, the ground reaction and the swing foot's height along one step of the gait.

        Parameters
        ----------
        u0, t_set, params, gains, impact
            As `fixed_point`.
        samples : int
            Samples per phase (the torque phase and the rest).

        Returns
        -------
        GaitProfile

        See Also
        --------
        hip_torque_profile, ground_reaction, swing_foot_clearance : Its parts.

        Examples
        --------
        >>> import rimless
        >>> prof = rimless.walker("compass_posture").hybrid.profile(2.0, 0.1)
        >>> prof.min_normal_force > 0, abs(prof.min_swing_height) < 1e-12
        (True, True)
        """
        kind = self._impact(impact)
        p = self._params(params)
        gait = self.fixed_point(u0, t_set, p, gains=gains, impact=kind)
        kp, kd = gait.gains
        u, t = self._control(u0, t_set)
        phases = self._phases(u, t, (kp, kd))
        pieces = self._simulators[kind].trajectory(gait.state, p, phases=phases, samples=samples)
        fns = self._functions()
        pv = [getattr(p, n) for n in self.parameter_names]
        times, states, torque, ankle, ft, fn, height = [], [], [], [], [], [], []
        for j, (tt, xx) in enumerate(pieces):
            uj = phases[j][1][0]
            for k in range(xx.shape[1]):
                x = [float(v) for v in xx[:, k]]
                flow = [float(v) for v in ca.vertsplit(fns["closed_loop_flow"](*x, uj, kp, kd, *pv))]
                reaction = [float(v) for v in ca.vertsplit(fns["ground_reaction"](*x, flow[2], flow[3], *pv))]
                torque.append(float(fns["closed_loop_hip_torque"](*x, uj, kp, kd, *pv)))
                ft.append(reaction[0])
                fn.append(reaction[1])
                height.append(float(fns["swing_foot_height"](*x, *pv)))
                ankle.append(uj)
            times.append(tt)
            states.append(xx)
        before = [float(v) for v in pieces[-1][1][:, -1]]
        impulse = float(fns["full_hip_impulse"](*before, *pv)) if kind == "constrained" else 0.0
        return GaitProfile(np.concatenate(times), np.hstack(states), np.array(torque), np.array(ankle), np.array(ft),
                           np.array(fn), np.array(height), impulse)

    def hip_torque_profile(self, u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
                           gains: Sequence[float] = DEFAULT_GAINS, impact: str = "constrained",
                           samples: int = 200) -> tuple[np.ndarray, np.ndarray, float, float]:
        """The hip torque along the gait: (times [s], tau_hip [N m], peak |tau_hip| [N m], hip impulse at impact [N m s]).

        Parameters
        ----------
        u0, t_set, params, gains, impact, samples
            As `profile`.

        Returns
        -------
        (ndarray, ndarray, float, float)

        See Also
        --------
        profile : Every quantity at once.

        Examples
        --------
        >>> import rimless
        >>> t, tau, peak, impulse = rimless.walker("compass_posture").hybrid.hip_torque_profile()
        >>> peak > 0, impulse != 0
        (True, True)
        """
        prof = self.profile(u0, t_set, params, gains=gains, impact=impact, samples=samples)
        return prof.time, prof.hip_torque, prof.peak_hip_torque, prof.hip_impulse

    def ground_reaction(self, u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
                        gains: Sequence[float] = DEFAULT_GAINS, impact: str = "constrained",
                        samples: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
        """The ground reaction at the stance foot: (times [s], F_t [N], F_n [N], max |F_t/F_n|, min F_n [N]).

        The friction coefficient the gait needs is max |F_t/F_n|; the foot stays down where min F_n > 0.

        Parameters
        ----------
        u0, t_set, params, gains, impact, samples
            As `profile`.

        Returns
        -------
        (ndarray, ndarray, ndarray, float, float)

        See Also
        --------
        profile : Every quantity at once.

        Examples
        --------
        >>> import rimless
        >>> t, ft, fn, mu, fn_min = rimless.walker("compass_posture").hybrid.ground_reaction()
        >>> 0 < mu < 1, fn_min > 0
        (True, True)
        """
        prof = self.profile(u0, t_set, params, gains=gains, impact=impact, samples=samples)
        return prof.time, prof.tangential_force, prof.normal_force, prof.required_friction, prof.min_normal_force

    def swing_foot_clearance(self, u0: float = 0.0, t_set: float = 0.0, params: Any = None, *,
                             gains: Sequence[float] = DEFAULT_GAINS, impact: str = "constrained",
                             samples: int = 200) -> tuple[np.ndarray, np.ndarray, float]:
        """The swing foot's height above the slope along the gait: (times [s], height [m], its minimum [m]).

        On the mirror constraint the height is 0 throughout the stance: the swing foot scuffs,
        which this model ignores as the standard compass gait does (the foot taken to be
        retracted, and placed at the impact posture). After a passive-hip impact the constraint
        is broken and a negative height is the depth the foot would pass below the slope.

        Parameters
        ----------
        u0, t_set, params, gains, impact, samples
            As `profile`.

        Returns
        -------
        (ndarray, ndarray, float)

        See Also
        --------
        profile : Every quantity at once.

        Examples
        --------
        >>> import rimless
        >>> t, height, lowest = rimless.walker("compass_posture").hybrid.swing_foot_clearance()
        >>> abs(lowest) < 1e-12
        True
        """
        prof = self.profile(u0, t_set, params, gains=gains, impact=impact, samples=samples)
        return prof.time, prof.swing_height, prof.min_swing_height
