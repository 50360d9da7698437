"""The walkers the library holds, as data: `rimless.walkers()` names them and `rimless.walker(name)`
gives one, with its table, its parameter class, its analytic functions bound from its manifest,
the walker protocol (`Walker.gait`, `Walker.gaits`, `Walker.step_map`, `Walker.simulate`, each
answering with one `rimless.Gait`) and the analyses its capabilities allow.

Each walker is a folder of walkers/ in the source tree (walker.toml, its derivation, its spec);
codegen writes its manifest (generated/<walker>/c/manifest.json), installed with the library as
rimless/_data/<walker>/manifest.json, and everything here is read from that manifest: which routes
run a walker's variants (rimless._routes) follows from its capabilities, never from its name.
``rimless.Params``, ``rimless.analytic``, ``rimless.hybrid``, ``rimless.atlas`` and
``rimless.design`` are the rimless wheel's, the default walker.

Layers: this module is the registry. It imports the routes and the simulators below it, and never
an analysis (rimless.atlas, rimless.design, rimless._slope_atlas), which import it; `Walker.analysis`
looks an analysis module up by its name when it is asked for (tests/test_import_graph.py).
"""
from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import json
import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType, ModuleType
from typing import Any

from rimless import _library
from rimless._inputs import count, real
from rimless._routes import NStateRoute, OneDofRoute, PostureRoute, Route, declared_seeds
from rimless.errors import GaitError
from rimless.gait import GUESSED_GAIT, Gait, InputValues

__all__ = ["Walker", "walker", "walkers"]

#: The walker rimless.Params, rimless.analytic and the rest are: the paper's rimless wheel.
DEFAULT_WALKER = _library.DEFAULT_WALKER

# The analyses a walker may offer, each with the capability of its table that it needs.
_ANALYSES = {"analytic": "closed_forms", "hybrid": "fast_route", "atlas": "atlas", "design": "design"}
# The analyses a walker proved to be the rimless wheel under a parameter map (capability
# ``reduces_to_rimless_wheel``) has at its equivalent wheel (rimless._through_wheel builds them).
_THROUGH_WHEEL = ("atlas", "design")
# Two gaits from different seeds whose states differ by less than this (max norm, in the state's
# units) are one gait: Newton converges to 1e-13, the continuation over the slope keeps that.
SAME_GAIT = 1e-9
# The protocol's own arguments, which no input of a walker may be named (the inputs are keywords beside them).
_PROTOCOL_KEYWORDS = ("params", "name", "guess", "model", "state", "steps")
# Steps `Walker.simulate` takes at most in one call (as the n-state simulator's `simulate`).
MAX_STEPS = 10_000


def walkers() -> tuple[str, ...]:
    """The names of the walkers the installed library holds.

    Returns
    -------
    tuple of str
        Sorted; each one is accepted by `walker`.

    See Also
    --------
    walker : One walker, by name.

    Examples
    --------
    >>> import rimless
    >>> 'rimless_wheel' in rimless.walkers(), rimless.walkers() == tuple(sorted(rimless.walkers()))
    (True, True)
    """
    return _library.walkers()


@dataclasses.dataclass(frozen=True)
class Walker:
    """One walker of the library, read from its manifest.

    Attributes
    ----------
    name, title, source : str
        Its name (as `walkers` lists it), what it is, and where it is from.
    c_prefix : str
        The prefix of its C API (``rimless`` for the rimless wheel: ``rimless_qbar``, ...).
    variants : tuple of str
        The stance models it declares, the default first (the ``model`` argument of its analyses).
    state : tuple of str
        Its stance state: the coordinates, then their velocities.
    capabilities : mapping of str to bool
        What exists for it: ``closed_forms``, ``step_map``, ``fast_route``, ``contact_check``,
        ``deadbeat``, ``atlas``, ``design``.
    parameters : tuple of dict
        Its parameter table: ``name``, ``unit``, ``meaning`` and ``default`` (None: required).
    aliases : tuple of dict
        Other names a parameter may be given by (``legs`` sets ``alpha = 2 pi / legs``).
    Params : type
        Its validated parameter class.
    functions : mapping of str to callable
        Its generated analytic functions by name, bound from the manifest: each takes the
        manifest's inputs, then ``params`` (an instance of `Params`, or None for the default). A
        walker whose derivation proves it is the rimless wheel under a parameter map (capability
        ``reduces_to_rimless_wheel``: the compass biped that holds its impact posture) has the
        wheel's functions, evaluated at its equivalent wheel.
    inputs : tuple of str
        The names of its control inputs, in order, as its routes read them from its manifest:
        ``("u0", "t_set")`` for the rimless wheel and the walkers reduced to it, ``()`` for a
        passive walker. The protocol's methods take them as keywords.
    gait_names : tuple of str
        The gaits `gaits` looks for, the main one first: the names of its table's ``[[gaits]]``
        seeds, or ``("period_one",)`` for a walker whose route finds its one gait itself.
    nominal_inputs : mapping of str to float
        Its inputs at the paper's point (the ``[control]`` section of params/paper.toml, u0 = 1 N m
        and t_set = 0.1 s: the rimless wheel's, which the walkers reduced to it share, the map
        keeping u0 and T_set); empty for a passive walker. Not a default: the protocol's methods
        take the inputs explicitly, e.g. ``w.gait(**w.nominal_inputs)``.

    The protocol: `gait`, `gaits`, `step_map` and `simulate`, the same calls on every walker, each
    gait a `rimless.Gait`. A Walker pickles by its name.
    """

    name: str
    title: str
    source: str
    c_prefix: str
    variants: tuple[str, ...]
    state: tuple[str, ...]
    capabilities: Mapping[str, bool]
    parameters: tuple[dict, ...]
    aliases: tuple[dict, ...]
    Params: type
    functions: Mapping[str, Callable[..., Any]]
    inputs: tuple[str, ...] = ()
    gait_names: tuple[str, ...] = ()
    nominal_inputs: Mapping[str, float] = dataclasses.field(default_factory=dict)
    _hybrid: Any = dataclasses.field(default=None, repr=False, compare=False)
    # A walker proved to be the rimless wheel under a map: its analytic module through that map, and
    # the map (params → the wheel's Params) that its atlas and design run through.
    _through_wheel: Mapping[str, ModuleType] = dataclasses.field(default_factory=dict, repr=False, compare=False)
    _to_wheel: Any = dataclasses.field(default=None, repr=False, compare=False)
    # Each variant's route (rimless._routes), by model.
    _routes: Mapping[str, Route] = dataclasses.field(default_factory=dict, repr=False, compare=False)

    def __reduce__(self) -> tuple[Any, ...]:
        # By name: its Params class, functions and routes are rebuilt from the manifest.
        return (walker, (self.name,))

    def analysis(self, kind: str) -> ModuleType:
        """The module of one of its analyses: "analytic", "hybrid", "atlas" or "design".

        A walker with capability ``reduces_to_rimless_wheel`` has the wheel's ``analytic``,
        ``design`` (optimize, margins) and ``atlas`` (multiplier_map) at its equivalent wheel:
        modules of the same functions taking its own params.
        Raises ValueError for another name, or where its capabilities do not allow it.
        """
        if kind not in _ANALYSES:
            raise ValueError(f"analysis must be one of {tuple(_ANALYSES)}, got {kind!r}")
        if kind in self._through_wheel:
            return self._through_wheel[kind]
        if kind in _THROUGH_WHEEL and self._to_wheel is not None:
            # An analysis imports the registry, not the other way round: looked up by name here.
            return importlib.import_module("rimless._through_wheel").analysis(self.name, kind, self._to_wheel)
        if not self.capabilities.get(_ANALYSES[kind], False):
            raise ValueError(f"the walker {self.name!r} has no {kind} analysis (capability {_ANALYSES[kind]!r})")
        return importlib.import_module(f"rimless.{kind}")

    @property
    def analytic(self) -> ModuleType:
        """Its closed forms (rimless.analytic for the rimless wheel)."""
        return self.analysis("analytic")

    @property
    def hybrid(self) -> Any:
        """Its hybrid simulator: rimless.hybrid for the rimless wheel; for a walker of n stance
        coordinates (capability ``hybrid_n``) its `rimless._nstate.NStateHybrid`; for a walker
        whose `full` variant holds its posture by computed hip torque (capability
        ``posture_full``, the compass biped) its `rimless._posture.PostureHybrid`."""
        if self._hybrid is not None:
            return self._hybrid
        return self.analysis("hybrid")

    @property
    def atlas(self) -> ModuleType:
        """Its atlas (rimless.atlas for the rimless wheel)."""
        return self.analysis("atlas")

    @property
    def design(self) -> ModuleType:
        """Its design tool (rimless.design for the rimless wheel)."""
        return self.analysis("design")

    # ---- the protocol ------------------------------------------------------------------------
    def _route(self, model: Any) -> tuple[str, Route]:
        """(the model, its route): the default variant for None."""
        if model is None:
            model = self.variants[0]
        if not isinstance(model, str):
            raise TypeError(f"model must be a string, one of {self.variants}, got {type(model).__name__}")
        if model not in self.variants:
            raise ValueError(f"the walker {self.name!r} has no variant {model!r}; its variants are {self.variants}")
        if model not in self._routes:
            raise ValueError(f"the walker {self.name!r} declares no route for its variant {model!r} "
                             f"(capabilities {sorted(k for k, v in self.capabilities.items() if v)})")
        return model, self._routes[model]

    def state_of(self, model: str | None = None) -> tuple[str, ...]:
        """The names of a variant's state just after impact, in the order of its gaits' `state`:
        the walker's `state`, or the variant's own (compass_posture's four-state ``full``).

        Examples
        --------
        >>> import rimless
        >>> w = rimless.walker("compass_posture")
        >>> w.state_of(), w.state_of("full")
        (('theta', 'thd'), ('theta_st', 'theta_sw', 'thd_st', 'thd_sw'))
        """
        _, route = self._route(model)
        return self.state if route.state is None else route.state

    def _params(self, params: Any) -> Any:
        if params is None:
            return self.Params()
        if not isinstance(params, self.Params):
            raise TypeError(f"params must be a {self.Params.__name__} (rimless.walker({self.name!r}).Params) "
                            f"or None, got {type(params).__name__}")
        return params

    def _input_values(self, route: Route, given: Mapping[str, Any]) -> InputValues:
        """The inputs as keywords, checked: each of the route's, and no other, finite reals."""
        unknown = [k for k in given if k not in route.inputs]
        if unknown:
            takes = f"its inputs are {', '.join(route.inputs)}" if route.inputs else "it is passive: it takes no inputs"
            raise TypeError(f"the walker {self.name!r} takes no input {', '.join(map(repr, unknown))}; {takes}")
        missing = [k for k in route.inputs if k not in given]
        if missing:
            raise TypeError(f"the walker {self.name!r} needs the inputs {', '.join(route.inputs)} as keywords; "
                            f"missing {', '.join(missing)}")
        values = {k: real(k, given[k]) for k in route.inputs}
        bad = {k: v for k, v in values.items() if not math.isfinite(v)}
        if bad:
            raise GaitError("NONFINITE_INPUT", f"inputs must be finite, got {bad}")
        return InputValues(values)

    def _gait(self, name: str, model: str, params: Any, inputs: InputValues, solution: Any) -> Gait:
        state, period, eigenvalues, qbar = solution
        return Gait(walker=self.name, name=name, params=params, inputs=inputs, model=model, state=state,
                    period=period, eigenvalues=eigenvalues, qbar=qbar)

    def gait(self, params: Any = None, *, name: str | None = None, guess: Sequence[float] | None = None,
             model: str | None = None, **inputs: float) -> Gait:
        """One gait: the walker's main one by default.

        Parameters
        ----------
        params : its Params, optional
            Default: its table's defaults.
        name : str, optional
            One of `gait_names` (default: the first, its main gait); with `guess`, the name the
            gait is given (default ``"guess"``).
        guess : sequence of float, optional
            A state just after impact, in the variant's state order, to start Newton from.
        model : str, optional
            One of `variants` (default: the first).
        **inputs : float
            Its control inputs (`inputs`), each by name: ``u0=1.0, t_set=0.1``; none for a
            passive walker.

        Returns
        -------
        rimless.Gait

        Raises
        ------
        GaitError
            Where there is no gait (its reason names the condition).
        TypeError
            For a missing or unknown input, or params of another walker.
        ValueError
            For an unknown gait name or model, or a guess of the wrong size.

        See Also
        --------
        gaits : Every gait the walker names.
        step_map : One step from a state.

        Examples
        --------
        >>> import rimless
        >>> g = rimless.walker("compass_gait").gait()
        >>> g.name, round(g.period, 10), g.stable
        ('period_one', 0.7343463912, True)
        """
        model, route = self._route(model)
        params, values = self._params(params), self._input_values(route, inputs)
        if guess is not None:
            label = GUESSED_GAIT if name is None else name
            if not isinstance(label, str):
                raise TypeError(f"name must be a string, got {type(label).__name__}")
            return self._gait(label, model, params, values, route.near(guess, params, values))
        seeds = dict(route.seeds(params))
        if name is None:
            name = next(iter(seeds))
        if not isinstance(name, str):
            raise TypeError(f"name must be a string, one of {tuple(seeds)}, got {type(name).__name__}")
        if name not in seeds:
            raise ValueError(f"the walker {self.name!r} names no gait {name!r}; its gaits are {tuple(seeds)}")
        return self._gait(name, model, params, values, route.gait(seeds[name], params, values))

    def gaits(self, params: Any = None, *, model: str | None = None, **inputs: float) -> list[Gait]:
        """Every gait the walker names at these parameters and inputs, the stable ones first.

        The gaits are found from the walker's declared seeds (its table's ``[[gaits]]``, or its
        route's own start); a seed that leads to no gait (GaitError) is left out, and two seeds
        that lead to one gait give it once (the first name). Within the stable and the unstable
        ones the walker's order is kept.

        Parameters
        ----------
        params, model, **inputs
            As `gait`.

        Returns
        -------
        list of rimless.Gait
            Empty where no seed leads to a gait (`gait` then raises with the reason).

        See Also
        --------
        gait : One gait, with the reason where there is none.

        Examples
        --------
        >>> import rimless
        >>> [(g.name, g.stable) for g in rimless.walker("simplest_walker").gaits()]
        [('long', True), ('short', False)]
        """
        model, route = self._route(model)
        params, values = self._params(params), self._input_values(route, inputs)
        found: list[Gait] = []
        for name, seed in route.seeds(params):
            try:
                g = self._gait(name, model, params, values, route.gait(seed, params, values))
            except GaitError:
                continue
            if not any(max(abs(a - b) for a, b in zip(g.state, h.state)) < SAME_GAIT for h in found):
                found.append(g)
        return sorted(found, key=lambda g: not g.stable)

    def step_map(self, state: Sequence[float], params: Any = None, *, model: str | None = None,
                 **inputs: float) -> tuple[tuple[float, ...], float]:
        """One step from a state just after impact: (the next state just after impact, the step's
        duration [the walker's time unit]).

        Parameters
        ----------
        state : sequence of float
            In the variant's state order (`state`); for a one-degree-of-freedom walker the stance
            angle must be its impact posture.
        params, model, **inputs
            As `gait`.

        Returns
        -------
        (tuple of float, float)

        Raises
        ------
        GaitError
            Where the step fails: its reason says how (the walker falls back, reaches no
            heelstrike, the impact comes before T_set, ...).

        Examples
        --------
        >>> import rimless
        >>> w = rimless.walker("simplest_walker")
        >>> g = w.gait()
        >>> after, T = w.step_map(g.state)
        >>> max(abs(a - b) for a, b in zip(after, g.state)) < 1e-8, abs(T - g.period) < 1e-8
        (True, True)
        """
        _, route = self._route(model)
        params, values = self._params(params), self._input_values(route, inputs)
        after, period = route.step(state, params, values)
        return tuple(float(v) for v in after), float(period)

    def simulate(self, state: Sequence[float], steps: int, params: Any = None, *, model: str | None = None,
                 **inputs: float) -> list[tuple[float, ...]]:
        """`steps` steps from a state just after impact: the state just after each impact.

        Parameters
        ----------
        state : sequence of float
            The start, as `step_map`'s.
        steps : int
            1 to 10000.
        params, model, **inputs
            As `gait`.

        Returns
        -------
        list of tuple of float
            ``steps`` states, the k-th just after the k-th impact (the start not included).

        Raises
        ------
        GaitError
            Where the walker falls: the reason of the step that fails (falls back, no
            heelstrike, ...), its message saying which step.

        Examples
        --------
        >>> import rimless
        >>> w = rimless.walker("rimless_wheel")
        >>> g = w.gait(u0=1.0, t_set=0.1)
        >>> walk = w.simulate((g.state[0], 1.2), 40, u0=1.0, t_set=0.1)
        >>> abs(walk[-1][1] - g.state[1]) < 1e-6     # towards the gait by lambda = 0.54 a step
        True
        """
        steps = count("steps", steps, 1, MAX_STEPS)
        _, route = self._route(model)
        params, values = self._params(params), self._input_values(route, inputs)
        out: list[tuple[float, ...]] = []
        for k in range(steps):
            try:
                state, _ = route.step(state, params, values)
            except GaitError as exc:
                where = "" if str(exc).startswith(self.name) else f"{self.name}: "
                raise GaitError(exc.reason, f"{where}step {k + 1} of {steps} fails: {exc}") from None
            out.append(tuple(float(v) for v in state))
        return out


def _bound_function(spec: dict, call: Callable[..., Any]) -> Callable[..., Any]:
    """The manifest's function `spec` as a Python function of its inputs and params."""
    inputs = list(spec["inputs"])

    def function(*args: Any, **keywords: Any) -> Any:
        # params by position after the inputs, or by keyword, as rimless.analytic takes it.
        unknown = set(keywords) - {"params"}
        if unknown:
            raise TypeError(f"{spec['name']}() got an unexpected keyword argument {min(unknown)!r}")
        if len(args) == len(inputs) + 1 and "params" not in keywords:
            args, keywords = args[:-1], {"params": args[-1]}
        if len(args) != len(inputs):
            raise TypeError(f"{spec['name']}() takes {len(inputs)} inputs ({', '.join(inputs) or 'none'}) "
                            f"and params, got {len(args)}{' and params' if 'params' in keywords else ''}")
        return call(spec["name"], args, keywords.get("params"))

    function.__name__ = function.__qualname__ = spec["name"]
    function.__doc__ = (f"{spec['doc'][:1].upper()}{spec['doc'][1:]}.\n\nInputs: {', '.join(inputs) or 'none'}, "
                        f"then params. Returns {', '.join(spec['value_names'])}; bound from the walker's manifest.")
    function.__signature__ = inspect.Signature(  # type: ignore[attr-defined]
        [inspect.Parameter(n, inspect.Parameter.POSITIONAL_ONLY) for n in inputs]
        + [inspect.Parameter("params", inspect.Parameter.POSITIONAL_OR_KEYWORD, default=None)])
    return function


def walker(name: str = DEFAULT_WALKER) -> Walker:
    """One walker of the library, by name.

    Parameters
    ----------
    name : str
        One of `walkers` (default: the rimless wheel).

    Returns
    -------
    Walker
        Its table, parameter class, functions, protocol and analyses.

    Raises
    ------
    TypeError
        If name is not a string.
    ValueError
        If the library holds no walker of that name (the message lists them).

    See Also
    --------
    walkers : The names.
    rimless.Params : The rimless wheel's parameter class.

    Examples
    --------
    >>> import rimless
    >>> w = rimless.walker("rimless_wheel")
    >>> w.variants, [p["name"] for p in w.parameters], w.inputs
    (('nonlinear', 'linear'), ['M', 'l', 'g', 'alpha', 'phi', 'd'], ('u0', 't_set'))
    >>> w.functions["qbar"](1.0, 0.1) == rimless.analytic.qbar(1.0, 0.1)
    True
    """
    if not isinstance(name, str):
        raise TypeError(f"walker name must be a string, got {type(name).__name__}")
    if name not in walkers():
        raise ValueError(f"no walker {name!r:.60}: the library holds {', '.join(walkers())}")
    return _walker(name)


def _control_inputs(manifest: dict, model: str) -> tuple[str, ...]:
    """The control inputs of a one-degree-of-freedom walker's variant: those of its Q̄ function
    (walker.toml ``[variant.<model>] qbar``) in its manifest, in order."""
    qbar = manifest["walker"]["variant"][model]["qbar"]
    return tuple(next(spec["inputs"] for spec in manifest["functions"] if spec["name"] == qbar))


def _nominal_inputs(names: Sequence[str]) -> Mapping[str, float]:
    """The inputs `names` at the paper's point (params/paper.toml [control]); empty where the
    paper gives not all of them."""
    if not names:
        return InputValues()
    control = tomllib.loads(_library.paper_params_file().read_text(encoding="utf-8")).get("control", {})
    return InputValues({n: float(control[n]) for n in names}) if all(n in control for n in names) else InputValues()


def _flow_inputs(name: str, state: Sequence[str], parameters: Sequence[str], flow: str) -> tuple[str, ...]:
    """The inputs of a walker's serialised flow between its state and its parameters (its CasADi
    manifest): the n-state simulator's inputs, held over the stance."""
    layout = json.loads((_library.casadi_dir(name) / "MANIFEST.json").read_text())["dynamics"]
    return tuple(n for n in layout[flow]["inputs"] if n not in state and n not in parameters)


@functools.cache
def _walker(name: str) -> Walker:
    """The Walker of a name `walker` checked, built once: its parameter class, functions and the
    route of each variant, each from a capability of its manifest."""
    manifest = _library.manifest(name)
    about = manifest["walker"]
    capabilities = MappingProxyType(dict(about["capabilities"]))
    variants = tuple(about["variants"])
    hybrid: Any = None
    params_class: type
    through: dict[str, ModuleType] = {}
    routes: dict[str, Route] = {}
    to_wheel: Any = None
    if capabilities.get("closed_forms"):
        # A walker with closed forms of its own in the C library: rimless.analytic binds them, and
        # rimless.Params is its parameter class, both written for one table, which must be this one.
        from rimless import analytic
        from rimless.params import Params
        if manifest["parameter_table"] != _library.manifest()["parameter_table"]:
            raise ValueError(f"the walker {name!r} has closed forms, but rimless.analytic and rimless.Params are "
                             f"written for another parameter table")
        params_class = Params
        functions = {spec["name"]: _bound_function(spec, analytic._call) for spec in manifest["functions"]}
        if capabilities.get("fast_route"):
            routes.update({model: OneDofRoute(model, _control_inputs(manifest, model), lambda p: (p, 0.0))
                           for model in variants})
    else:
        # A walker without generated closed forms (the two-legged walkers): no analytic functions
        # of its own, and the n-state simulator over its serialised dynamics.
        if manifest["functions"]:
            raise ValueError(f"the walker {name!r} has generated C functions but no capability 'closed_forms'")
        params_class = params_class_of(name, manifest["parameter_table"])
        functions = {}
        wheel = None
        if capabilities.get("reduces_to_rimless_wheel"):
            wheel, to_wheel = _equivalent_wheel(name, manifest["parameters"], params_class)
            functions = _through_the_wheel(wheel)
            through = {"analytic": _analytic_through_the_wheel(name, functions)}
            # The wheel's variants that the walker declares too run as the wheel's at its
            # equivalent wheel (the zero dynamics, derivation/reduction.py).
            wheel_manifest = _library.manifest()
            routes.update({model: OneDofRoute(model, _control_inputs(wheel_manifest, model), to_wheel)
                           for model in variants if model in wheel_manifest["walker"]["variants"]})
        if capabilities.get("posture_full"):
            # The `full` variant of a walker that holds its posture by computed hip torque: the
            # n-state simulator over its closed loop, as a two-phase stance (rimless._posture).
            from rimless._posture import PostureHybrid
            own = [model for model in variants if model not in routes]   # the variants the wheel's routes leave
            if len(own) != 1:
                raise ValueError(f"the walker {name!r} holds its posture in one variant of its own, not {own}")
            hybrid = PostureHybrid(name, manifest["parameters"], params_class, float(about.get("search_horizon", 10.0)),
                                   equivalent_wheel=wheel, model=own[0])
            routes[own[0]] = PostureRoute(hybrid, next(iter(routes.values())).inputs if routes else ())
        if capabilities.get("hybrid_n"):
            from rimless._nstate import NStateHybrid
            # Its variants' role-to-Function maps (walker.toml [variant.<model>] functions).
            roles = {model: about.get("variant", {}).get(model, {}).get("functions", {}) for model in variants}
            hybrid = NStateHybrid(name, about["state"], manifest["parameters"], params_class,
                                  float(about.get("search_horizon", 10.0)), about.get("slope_parameter"),
                                  inputs=_flow_inputs(name, about["state"], manifest["parameters"], "flow"),
                                  variants=roles)
            seeds = declared_seeds(about)
            if not seeds:
                raise ValueError(f"the walker {name!r} runs on the n-state simulator but its table declares "
                                 f"no [[gaits]] seed")
            routes.update({model: NStateRoute(hybrid.variant(model), seeds, about.get("schedule"))
                           for model in variants})
    kinds = {route.inputs for route in routes.values()}
    if len(kinds) > 1:
        raise ValueError(f"the routes of the walker {name!r} take different inputs: {sorted(kinds)}")
    clash = {i for route in routes.values() for i in route.inputs} & set(_PROTOCOL_KEYWORDS)
    if clash:
        raise ValueError(f"the walker {name!r} names an input {sorted(clash)} as the protocol names an argument")
    default = routes.get(variants[0])
    return Walker(name=about["name"], title=about["title"], source=about["source"], c_prefix=about["c_prefix"],
                  variants=variants, state=tuple(about["state"]), capabilities=capabilities,
                  parameters=tuple(manifest["parameter_table"]), aliases=tuple(about["aliases"]),
                  Params=params_class, functions=MappingProxyType(functions),
                  inputs=default.inputs if default else (),
                  nominal_inputs=_nominal_inputs(default.inputs if default else ()),
                  gait_names=tuple(n for n, _ in default.seeds(None)) if default else (),
                  _hybrid=hybrid, _through_wheel=MappingProxyType(through), _to_wheel=to_wheel,
                  _routes=MappingProxyType(routes))


# The rimless wheel's functions whose value is an absolute stance angle or slope, which the map's
# shift θ0 would change: not offered through the map (every other value is a velocity, a ratio, a
# time, a torque or an angle difference, which the shift leaves as they are).
_ABSOLUTE_ANGLES = ("theta_star_tset", "barrier_bounds")


def _equivalent_wheel(name: str, parameters: Sequence[str], params_class: type
                      ) -> tuple[Callable[[Any], Any], Callable[[Any], tuple[Any, float]]]:
    """(params → the rimless.Params of the walker's equivalent wheel, params → (that wheel, the
    stance-angle shift θ0 [rad]: the walker's angle is the wheel's + θ0)), by its serialised
    Function `rimless_wheel_map` (parameters → the wheel's (M, l, g, alpha, phi), ω and θ0), which
    its derivation proves; the walker's defaults for None."""
    import casadi as ca

    from rimless.params import Params

    wheel_map = ca.Function.load(str(_library.casadi_dir(name) / "rimless_wheel_map.casadi"))

    def mapped(params: Any) -> tuple[Params, float]:
        if params is None:
            params = params_class()
        if not isinstance(params, params_class):
            raise TypeError(f"params must be a {params_class.__name__} or None, got {type(params).__name__}")
        M, l, g, alpha, phi, _omega, theta0 = (float(v) for v in ca.vertsplit(
            wheel_map(*(getattr(params, p) for p in parameters))))
        return Params(M=M, l=l, g=g, alpha=alpha, phi=phi), theta0

    def wheel(params: Any) -> Params:
        return mapped(params)[0]

    return wheel, mapped


def _through_the_wheel(wheel: Callable[[Any], Any]) -> dict[str, Callable[..., Any]]:
    """The rimless wheel's analytic functions for a walker whose derivation proves it is the wheel
    under a parameter map (`wheel`: its params → the equivalent wheel's). Each takes the walker's
    own params."""
    from rimless import analytic

    def call(function: str, args: tuple, params: Any) -> Any:
        return analytic._call(function, args, wheel(params))

    return {spec["name"]: _bound_function(spec, call) for spec in _library.manifest()["functions"]
            if spec["name"] not in _ABSOLUTE_ANGLES}


def _analytic_through_the_wheel(name: str, functions: Mapping[str, Callable[..., Any]]) -> ModuleType:
    """The wheel's `analytic` for a walker proved to be the wheel: its bound functions as a module
    (its atlas and design: rimless._through_wheel)."""
    analytic = ModuleType(f"rimless.walker({name!r}).analytic",
                          f"The rimless wheel's closed forms at the equivalent wheel of {name!r}.")
    for function_name, function in functions.items():
        setattr(analytic, function_name, function)
    return analytic


_SIGNS = {"positive": (lambda v: v > 0, "positive"), "nonnegative": (lambda v: v >= 0, "non-negative"),
          "real": (lambda v: True, "real")}


def params_class_of(walker_name: str, table: Sequence[dict]) -> type:
    """A frozen dataclass of the walker's parameters, made from its table: each field with its
    default (required where the table has none), checked on construction (finite, and the sign
    the table gives) with GaitError naming the violated condition."""
    from rimless._inputs import real
    from rimless.errors import GaitError

    def post_init(self: Any) -> None:
        for row in table:
            value = real(f"{cls.__name__}.{row['name']}", getattr(self, row["name"]))
            if not math.isfinite(value):
                raise GaitError("NONFINITE_INPUT", f"{row['name']} must be finite, got {value}")
            holds, words = _SIGNS[row.get("sign", "real")]
            if not holds(value):
                raise GaitError("PARAMETER_SIGN", f"{row['meaning']} {row['name']} must be {words}, got {value}")
            object.__setattr__(self, row["name"], value)

    def reduce(self: Any) -> tuple[Any, ...]:
        # The class is made here, at run time, so pickle cannot find it by name: an instance is
        # rebuilt from its walker's name and its values (_walker_params below), in a
        # worker process too, where that walker's class is made (once) on first use.
        return (_walker_params, (walker_name, {row["name"]: getattr(self, row["name"]) for row in table}))

    fields = [(row["name"], float) if row["default"] is None else
              (row["name"], float, dataclasses.field(default=float(row["default"]))) for row in table]
    name = "".join(part.title() for part in walker_name.split("_")) + "Params"
    cls = dataclasses.make_dataclass(name, fields, frozen=True, namespace={
        "__post_init__": post_init, "__reduce__": reduce,
        "__doc__": f"The parameters of the walker {walker_name!r}: " + ", ".join(
            f"{row['name']} [{row['unit']}] ({row['meaning']})" for row in table) + "."})
    cls.__module__ = __name__
    return cls


def _walker_params(walker_name: str, values: dict[str, float]) -> Any:
    """An instance of the parameter class of the walker `walker_name`, from its values by name:
    how a walker's Params (a class `params_class_of` makes at run time) is unpickled."""
    return walker(walker_name).Params(**values)
