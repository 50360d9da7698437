"""The routes behind the walker protocol (issue #26): for each variant of a walker, the object that
finds its gait and takes its step. `rimless._walkers` builds them from what a walker declares
(its capabilities and manifest) and writes the protocol (`gait`, `gaits`, `step_map`,
`simulate`) once over this interface; no route is chosen by a walker's name.

A route answers
    inputs                       the names of its control inputs, in order;
    seeds(params)                the gaits it can name, in order, the main one first: (name, seed);
    gait(seed, params, inputs)   (state, period, eigenvalues, qbar) of the gait a seed names;
    near(guess, params, inputs)  the same from a post-impact state given by hand (Newton);
    step(state, params, inputs)  (the next post-impact state, the step's duration);
    through(to_target)           the same route for a walker proved to be this one under a
                                 parameter map (ValueError where the route cannot be mapped).

The routes:
- `OneDofRoute`: the one-degree-of-freedom walker of rimless.hybrid (the rimless wheel's
  generated C route and CVODES), for a walker with capability ``fast_route``, or, through the
  parameter map its derivation proves, for a walker with capability ``reduces_to_rimless_wheel``;
- `NStateRoute`: the n-state simulator (rimless._nstate), capability ``hybrid_n``, its gaits those
  of the global search (rimless._search) where the walker declares one, else the walker's
  ``[[gaits]]`` seeds continued over its slope;
- `PostureRoute`: the four-state walker that holds its posture (rimless._posture), capability
  ``posture_full``.

Beside the routes of its variants, a walker may declare a `ParameterMap`: its derivation proves it
is another walker (the target) under a map of its parameters (capability ``reduces_to_<target>``:
compass_posture is the rimless wheel). Its one-degree-of-freedom variants run the target's route
through that map, and the analyses the target declares (its atlas, its design) are the walker's
through the same map (rimless._through_map); no route is chosen by a walker's name.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from rimless.errors import GaitError
from rimless.gait import MAIN_GAIT, InputValues

__all__ = ["NStateRoute", "OneDofRoute", "ParameterMap", "PostureRoute", "Route", "declared_seeds"]

# How far a given post-impact stance angle of a one-degree-of-freedom walker may lie from its impact
# posture θ⁺ [rad]: its post-impact state is (θ⁺, θ̇⁺), θ⁺ fixed by its parameters, so a state off
# the posture is not one the step map starts from; 1e-9 rad is far above the rounding of θ⁺ (1e-16)
# and far below any posture a user would mean.
POSTURE_TOLERANCE = 1e-9

Solution = tuple[tuple[float, ...], float, tuple[complex, ...], "float | None"]


def declared_seeds(about: Mapping[str, Any]) -> tuple[tuple[str, float, tuple[float, ...]], ...]:
    """The named gaits a walker's table declares (walker.toml ``[[gaits]]``, its manifest's
    ``walker`` section `about`): (name, slope [rad], a post-heelstrike state near it there), in
    order, the main one first; empty where it declares none."""
    return tuple((str(g["name"]), float(g["slope"]), tuple(float(v) for v in g["state"]))
                 for g in about.get("gaits", ()))


@dataclasses.dataclass(frozen=True)
class ParameterMap:
    """A walker's declared reduction to another walker of the library.

    Attributes
    ----------
    target : str
        The walker it is under the map (``rimless_wheel`` for compass_posture), from its capability
        ``reduces_to_<target>``.
    to_target : callable
        Its params (or None: its defaults) → (the target's Params, the stance-angle shift θ0
        [rad]: the walker's stance angle is the target's + θ0), by the serialised Function its
        derivation proves.
    """

    target: str
    to_target: Callable[[Any], tuple[Any, float]] = dataclasses.field(repr=False)

    def params(self, params: Any) -> Any:
        """The target's Params at the walker's `params` (None: the walker's defaults)."""
        return self.to_target(params)[0]


class Route:
    """The interface (see the module's docstring); each method raises GaitError where there is no gait."""

    inputs: tuple[str, ...] = ()
    #: The names of the state it takes and gives, just after impact (None: the walker's `state`).
    state: tuple[str, ...] | None = None

    def seeds(self, params: Any) -> tuple[tuple[str, Any], ...]:
        raise NotImplementedError

    def gait(self, seed: Any, params: Any, inputs: InputValues) -> Solution:
        raise NotImplementedError

    def near(self, guess: Sequence[float], params: Any, inputs: InputValues) -> Solution:
        raise NotImplementedError

    def step(self, state: Sequence[float], params: Any, inputs: InputValues) -> tuple[tuple[float, ...], float]:
        raise NotImplementedError

    def through(self, to_target: Callable[[Any], tuple[Any, float]]) -> Route:
        """This route for a walker proved to be this route's walker under a parameter map
        (`ParameterMap.to_target`: its params → (this walker's params, the stance-angle shift))."""
        raise ValueError(f"the route {type(self).__name__} cannot run through a parameter map")


def _identity(params: Any) -> tuple[Any, float]:
    return params, 0.0


class OneDofRoute(Route):
    """A one-degree-of-freedom walker of rimless.hybrid (the rimless wheel), optionally through a
    proved parameter map.

    Parameters
    ----------
    model : str
        The wheel's variant ("nonlinear", "linear": rimless.hybrid's `model`).
    inputs : tuple of str
        The names of rimless.hybrid's control inputs, in its order (the manifest's, read by the
        caller): u0, t_set.
    to_wheel : callable, optional
        The walker's params → (the wheel's rimless.Params, the stance-angle shift θ0 [rad]): the
        identity and 0 for the wheel itself (the default); the proved map for a walker reduced to
        it (`through`).

    The state is (θ, θ̇) just after impact: θ is the impact posture θ⁺ (+ θ0), fixed by the
    parameters, θ̇ the post-impact velocity; the return map on it has the eigenvalues λ = R̄ Q̄ and
    0 (the impact resets θ whatever the state, so its Jacobian is lower triangular with diagonal
    (0, λ)).
    """

    def __init__(self, model: str, inputs: Sequence[str], to_wheel: Callable[[Any], tuple[Any, float]] = _identity):
        self.model, self.inputs, self._to_wheel = model, tuple(inputs), to_wheel

    def through(self, to_target: Callable[[Any], tuple[Any, float]]) -> OneDofRoute:
        def to_wheel(params: Any) -> tuple[Any, float]:
            mine, shift = to_target(params)
            wheel, own_shift = self._to_wheel(mine)
            return wheel, shift + own_shift
        return OneDofRoute(self.model, self.inputs, to_wheel)

    def seeds(self, params: Any) -> tuple[tuple[str, Any], ...]:
        return ((MAIN_GAIT, None),)

    def _posture(self, params: Any) -> tuple[Any, float]:
        from rimless.hybrid._flow import impact
        wheel, shift = self._to_wheel(params)
        return wheel, impact(wheel)[0] + shift

    def _solve(self, params: Any, inputs: InputValues, guess: float | None) -> Solution:
        from rimless import hybrid
        wheel, theta_plus = self._posture(params)
        controls: dict[str, Any] = dict(inputs)
        fp = hybrid.fixed_point(**controls, params=wheel, model=self.model, guess=guess)
        return (theta_plus, float(fp.thd_plus)), float(fp.period), (complex(fp.multiplier), 0j), float(fp.qbar)

    def gait(self, seed: Any, params: Any, inputs: InputValues) -> Solution:
        return self._solve(params, inputs, None)

    def _velocity(self, state: Sequence[float], params: Any) -> tuple[Any, float, float]:
        wheel, theta_plus = self._posture(params)
        if len(state) != 2:
            raise ValueError(f"state must hold 2 numbers (theta, thd) just after impact, got {len(state)}")
        theta, thd = (float(v) for v in state)
        if not (math.isfinite(theta) and math.isfinite(thd)):
            raise GaitError("NONFINITE_INPUT", f"state must be finite, got {(theta, thd)}")
        if abs(theta - theta_plus) > POSTURE_TOLERANCE:
            raise ValueError(f"state's theta must be the impact posture theta+ = {theta_plus!r} rad "
                             f"(to {POSTURE_TOLERANCE:g} rad), got {theta!r}")
        return wheel, theta_plus, thd

    def near(self, guess: Sequence[float], params: Any, inputs: InputValues) -> Solution:
        _, _, thd = self._velocity(guess, params)
        return self._solve(params, inputs, thd)

    def step(self, state: Sequence[float], params: Any, inputs: InputValues) -> tuple[tuple[float, ...], float]:
        from rimless import hybrid
        wheel, theta_plus, thd = self._velocity(state, params)
        controls: dict[str, Any] = dict(inputs)
        s = hybrid.step(thd, **controls, params=wheel, model=self.model)
        return (theta_plus, float(s.thd_plus)), float(s.period)


class NStateRoute(Route):
    """A variant of a walker run by the n-state simulator (`rimless._nstate.NStateHybrid`).

    Parameters
    ----------
    hybrid : NStateHybrid
        The variant's simulator; without a schedule its flow's inputs (``input_names``) are the
        route's inputs, held constant over the stance (one phase).
    seeds : sequence of (name, slope, state)
        The walker's named gaits (walker.toml ``[[gaits]]``): a post-heelstrike state near each at
        one slope, continued to the params' slope (`rimless._nstate.Branch`).
    schedule : mapping, optional
        The walker's stance schedule (walker.toml ``[schedule]``): the route's inputs are its
        ``inputs``, and each of its phases gives the simulator a phase whose duration is one of
        them (the last: to the heelstrike) and whose flow inputs are inputs or numbers (the
        semi-passive compass gait: u = u0 for T_set, then u = 0).
    """

    def __init__(self, hybrid: Any, seeds: Sequence[tuple[str, float, tuple[float, ...]]],
                 schedule: Mapping[str, Any] | None = None):
        self.hybrid, self._seeds = hybrid, tuple(seeds)
        self.state = tuple(hybrid.state_names)
        self._schedule = None if schedule is None else _read_schedule(schedule, tuple(hybrid.input_names))
        self.inputs = tuple(hybrid.input_names) if self._schedule is None else self._schedule[0]

    def seeds(self, params: Any) -> tuple[tuple[str, Any], ...]:
        # The declared names, then any further gait the global search finds (rimless._search).
        from rimless import _search
        declared = tuple((name, (name, slope, state)) for name, slope, state in self._seeds)
        if params is None or not _search.searchable(self.hybrid):
            return declared
        extra = [f.name for f in _search.search(self.hybrid, params) if f.name not in dict(declared)]
        return declared + tuple((name, (name, None, None)) for name in extra)

    def _phases(self, inputs: InputValues) -> Any:
        if self._schedule is None:
            return [(None, list(inputs.values()))] if self.inputs else None
        _, phases = self._schedule

        def duration(name: str | None) -> float | None:
            if name is None:    # the last phase: to the heelstrike
                return None
            value = float(inputs[name])
            if value < 0:       # an input that is a duration: a time, so not negative
                raise ValueError(f"{name} must be >= 0 (the duration of a phase of the stance), got {value!r}")
            return value

        def flow_input(v: str | float) -> float:
            return float(inputs[v]) if isinstance(v, str) else float(v)

        return [(duration(d), [flow_input(v) for v in values]) for d, values in phases]

    @staticmethod
    def _solution(g: Any) -> Solution:
        return tuple(g.state), float(g.period), tuple(g.eigenvalues), None

    def gait(self, seed: Any, params: Any, inputs: InputValues) -> Solution:
        from rimless import _search
        from rimless._nstate import Branch
        name, slope, state = seed
        h = self.hybrid
        if _search.searchable(h):       # the global search's gait of this name (rimless._search)
            for f in _search.search(h, params):
                if f.name == name:
                    return self._solution(f)
            raise GaitError("NO_FIXED_POINT", f"{h.walker}: the global search finds no {name!r} gait at {params}")
        if h.slope_parameter is None:
            return self._solution(h.fixed_point(state, params, phases=self._phases(inputs)))
        target = float(getattr(params, h.slope_parameter))
        return self._solution(Branch(h, params, slope, state, self._phases(inputs)).reach(target))

    def near(self, guess: Sequence[float], params: Any, inputs: InputValues) -> Solution:
        return self._solution(self.hybrid.fixed_point(guess, params, phases=self._phases(inputs)))

    def step(self, state: Sequence[float], params: Any, inputs: InputValues) -> tuple[tuple[float, ...], float]:
        return self.hybrid.step_map(state, params, phases=self._phases(inputs))


def _read_schedule(schedule: Mapping[str, Any], flow_inputs: tuple[str, ...]
                   ) -> tuple[tuple[str, ...], tuple[tuple[str | None, tuple[str | float, ...]], ...]]:
    """A walker's stance schedule (walker.toml ``[schedule]``), checked: (the protocol's inputs, the
    phases as (duration: an input's name, None for the last; the flow's inputs in the flow's order,
    each an input's name or a number))."""
    inputs = tuple(str(n) for n in schedule.get("inputs", ()))
    rows = list(schedule.get("phase", ()))
    if not inputs or not rows:
        raise ValueError(f"a [schedule] names its inputs and at least one [[schedule.phase]], got {dict(schedule)}")
    phases = []
    for j, row in enumerate(rows):
        last = j == len(rows) - 1
        duration = row.get("duration")
        if last != (duration is None) or (duration is not None and duration not in inputs):
            raise ValueError(f"schedule phase {j}: every phase but the last lasts an input's time (one of {inputs}), "
                             f"the last none; got duration {duration!r}")
        given = dict(row.get("flow_inputs", {}))
        if set(given) != set(flow_inputs):
            raise ValueError(f"schedule phase {j} must give the flow's inputs {flow_inputs}, got {sorted(given)}")
        values = tuple(given[n] for n in flow_inputs)
        if any(isinstance(v, str) and v not in inputs for v in values):
            raise ValueError(f"schedule phase {j}: a flow input names no input of {inputs}: {given}")
        phases.append((duration, values))
    return inputs, tuple(phases)


class PostureRoute(Route):
    """The four-state walker that holds its impact posture (`rimless._posture.PostureHybrid`),
    with its default gains and the constrained impact; its inputs (the walker's, u0 and t_set) are
    passed to it by name."""

    def __init__(self, hybrid: Any, inputs: Sequence[str]):
        self.hybrid, self.inputs, self.state = hybrid, tuple(inputs), tuple(hybrid.state_names)

    def seeds(self, params: Any) -> tuple[tuple[str, Any], ...]:
        return ((MAIN_GAIT, None),)

    def _solve(self, params: Any, inputs: Mapping[str, float], guess: Sequence[float] | None) -> Solution:
        g = self.hybrid.fixed_point(params=params, guess=None if guess is None else list(guess), **inputs)
        return tuple(g.state), float(g.period), tuple(g.eigenvalues), g.qbar

    def gait(self, seed: Any, params: Any, inputs: InputValues) -> Solution:
        return self._solve(params, inputs, None)

    def near(self, guess: Sequence[float], params: Any, inputs: InputValues) -> Solution:
        return self._solve(params, inputs, guess)

    def step(self, state: Sequence[float], params: Any, inputs: InputValues) -> tuple[tuple[float, ...], float]:
        return self.hybrid.step_map(state, params=params, **inputs)
