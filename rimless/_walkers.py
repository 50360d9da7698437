"""The walkers the library holds, as data: the registry, the core of the walker runtime.

`walker(name)` here gives one walker with its table, its parameter class, its analytic functions
bound from its manifest, its simulator and the walker protocol (`Walker.gait`, `Walker.gaits`,
`Walker.step_map`, `Walker.simulate`, each answering with one `rimless.Gait`), over the routes
(rimless._routes) its capabilities declare, never chosen by its name.

Each walker is a folder of walkers/ in the source tree (walker.toml, its derivation, its spec);
codegen writes its manifest (generated/<walker>/c/manifest.json), installed with the library as
rimless/_data/<walker>/manifest.json, and everything here is read from that manifest.
``rimless.Params``, ``rimless.analytic``, ``rimless.hybrid``, ``rimless.atlas`` and
``rimless.design`` are the rimless wheel's, the default walker.

Layers: this module is the registry. It imports the types, the closed forms and the routes below
it, and no analysis: the analyses (rimless.atlas, rimless.design, rimless._gait_map, ...) import
it, and the walker the user gets, `rimless.walker(name)`, is the facade's (rimless._facade), which
binds them to the walker (tests/test_import_graph.py keeps every arrow pointing down).
"""
from __future__ import annotations

import dataclasses
import functools
import inspect
import json
import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType, ModuleType
from typing import Any

from rimless import _library
from rimless._inputs import count, real
from rimless._routes import NStateRoute, OneDofRoute, ParameterMap, PostureRoute, Route, declared_seeds
from rimless.errors import GaitError
from rimless.gait import GUESSED_GAIT, Gait, InputValues

__all__ = ["Walker", "walker", "walkers"]

#: The walker rimless.Params, rimless.analytic and the rest are: the paper's rimless wheel.
DEFAULT_WALKER = _library.DEFAULT_WALKER

# The capability by which a walker declares that its derivation proves it is another walker (the
# target, named after the prefix) under a map of its parameters: rimless._routes.ParameterMap.
REDUCES_TO = "reduces_to_"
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
    reduction : rimless._routes.ParameterMap or None
        The walker it is proved to be under a map of its parameters (capability
        ``reduces_to_<target>``), and that map; None for the others.

    The protocol: `gait`, `gaits`, `step_map` and `simulate`, the same calls on every walker, each
    gait a `rimless.Gait`. A Walker pickles by its name. The analyses (``atlas``, ``design``, ...)
    are bound by the facade (rimless._facade), the walker `rimless.walker` gives.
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
    reduction: ParameterMap | None = dataclasses.field(default=None, repr=False, compare=False)
    _hybrid: Any = dataclasses.field(default=None, repr=False, compare=False)
    # A walker proved to be another under a map: the target's closed forms through that map, as a module.
    _analytic: ModuleType | None = dataclasses.field(default=None, repr=False, compare=False)
    # Each variant's route (rimless._routes), by model.
    _routes: Mapping[str, Route] = dataclasses.field(default_factory=dict, repr=False, compare=False)

    def __reduce__(self) -> tuple[Any, ...]:
        # By name: its Params class, functions and routes are rebuilt from the manifest.
        return (walker, (self.name,))

    @property
    def analytic(self) -> ModuleType:
        """Its closed forms: rimless.analytic for a walker with capability ``closed_forms`` (the
        rimless wheel); a walker with a `reduction` has its target's at the target's parameters
        (compass_posture: the wheel's at its equivalent wheel). Raises ValueError for the others."""
        if self._analytic is not None:
            return self._analytic
        if not self.capabilities.get("closed_forms", False):
            raise ValueError(f"the walker {self.name!r} has no analytic closed forms (capability 'closed_forms')")
        from rimless import analytic
        return analytic

    @property
    def hybrid(self) -> Any:
        """Its hybrid simulator: rimless.hybrid for the rimless wheel (capability ``fast_route``);
        for a walker of n stance coordinates (capability ``hybrid_n``) its
        `rimless._nstate.NStateHybrid`; for a walker whose `full` variant holds its posture by
        computed hip torque (capability ``posture_full``, the compass biped) its
        `rimless._posture.PostureHybrid`. Raises ValueError for a walker with none."""
        if self._hybrid is not None:
            return self._hybrid
        if not self.capabilities.get("fast_route", False):
            raise ValueError(f"the walker {self.name!r} has no hybrid simulator (capability 'fast_route')")
        from rimless import hybrid
        return hybrid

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
    """The registry's walker of a name (one of `walkers`; default the rimless wheel): its table, its
    parameter class, its functions and its protocol, built once. The analyses use it;
    `rimless.walker` (rimless._facade) gives it to the user with its analyses bound.

    Raises TypeError if name is not a string, ValueError if the library holds no walker of that
    name (the message lists them).

    Examples
    --------
    >>> from rimless import _walkers
    >>> w = _walkers.walker("compass_posture")
    >>> w.inputs, w.reduction.target
    (('u0', 't_set'), 'rimless_wheel')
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
    routes: dict[str, Route] = {}
    reduction: ParameterMap | None = None
    analytic_module: ModuleType | None = None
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
            routes.update({model: OneDofRoute(model, _control_inputs(manifest, model)) for model in variants})
    else:
        # A walker without generated closed forms (the two-legged walkers): no analytic functions
        # of its own, and the n-state simulator over its serialised dynamics.
        if manifest["functions"]:
            raise ValueError(f"the walker {name!r} has generated C functions but no capability 'closed_forms'")
        params_class = params_class_of(name, manifest["parameter_table"])
        functions = {}
        reduction = _reduction(name, capabilities, manifest["parameters"], params_class)
        if reduction is not None:
            target = _walker(reduction.target)
            functions = _through_the_map(reduction)
            analytic_module = _analytic_through_the_map(name, reduction.target, functions)
            # The target's variants that the walker declares too run as the target's routes through
            # the map (compass_posture's zero dynamics are the wheel's, derivation/reduction.py).
            routes.update({model: target._routes[model].through(reduction.to_target)
                           for model in variants if model in target._routes})
        if capabilities.get("posture_full"):
            # The `full` variant of a walker that holds its posture by computed hip torque: the
            # n-state simulator over its closed loop, as a two-phase stance (rimless._posture).
            from rimless._posture import PostureHybrid
            own = [model for model in variants if model not in routes]   # the variants the wheel's routes leave
            if len(own) != 1:
                raise ValueError(f"the walker {name!r} holds its posture in one variant of its own, not {own}")
            hybrid = PostureHybrid(name, manifest["parameters"], params_class, float(about.get("search_horizon", 10.0)),
                                   equivalent_wheel=None if reduction is None else reduction.params, model=own[0])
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
                  reduction=reduction, _hybrid=hybrid, _analytic=analytic_module, _routes=MappingProxyType(routes))


# The value of a walker's declared map to its target (the Function ``<target>_map`` of its
# derivation, walkers/compass_posture/derivation/outputs.py): the target's parameters by name, its
# ω (not a parameter: derived from them), and the stance-angle shift θ0 [rad].
_MAP_VALUE = ("M", "l", "g", "alpha", "phi", "omega", "theta0")


def _reduction(name: str, capabilities: Mapping[str, bool], parameters: Sequence[str],
               params_class: type) -> ParameterMap | None:
    """The walker's declared reduction (capability ``reduces_to_<target>``, the target one of the
    library's walkers), by its serialised Function ``<target>_map`` (its parameters → `_MAP_VALUE`),
    which its derivation proves; None where it declares none."""
    targets = [c[len(REDUCES_TO):] for c, on in capabilities.items() if on and c.startswith(REDUCES_TO)]
    if not targets:
        return None
    if len(targets) > 1 or targets[0] not in walkers() or targets[0] == name:
        raise ValueError(f"the walker {name!r} declares reductions to {targets}: one other walker of "
                         f"{walkers()} at most")
    import casadi as ca

    target = targets[0]
    target_map = ca.Function.load(str(_library.casadi_dir(name) / f"{target}_map.casadi"))
    if target_map.size1_out(0) != len(_MAP_VALUE):
        raise ValueError(f"the walker {name!r}'s {target}_map gives {target_map.size1_out(0)} values, "
                         f"not {len(_MAP_VALUE)} ({', '.join(_MAP_VALUE)})")

    def to_target(params: Any) -> tuple[Any, float]:
        if params is None:
            params = params_class()
        if not isinstance(params, params_class):
            raise TypeError(f"params must be a {params_class.__name__} or None, got {type(params).__name__}")
        value = dict(zip(_MAP_VALUE, (float(v) for v in ca.vertsplit(
            target_map(*(getattr(params, p) for p in parameters))))))
        target_params = _walker(target).Params
        names = {f.name for f in dataclasses.fields(target_params)}
        return target_params(**{k: v for k, v in value.items() if k in names}), value["theta0"]

    return ParameterMap(target, to_target)


# The target's functions whose value is an absolute stance angle or slope, which the map's shift θ0
# would change: not offered through the map (every other value is a velocity, a ratio, a time, a
# torque or an angle difference, which the shift leaves as they are).
_ABSOLUTE_ANGLES = ("theta_star_tset", "barrier_bounds")


def _through_the_map(reduction: ParameterMap) -> dict[str, Callable[..., Any]]:
    """The target's analytic functions for a walker proved to be it under a parameter map. Each
    takes the walker's own params."""
    target = _walker(reduction.target)

    def call(function: str, args: tuple, params: Any) -> Any:
        return target.functions[function](*args, reduction.params(params))

    return {spec["name"]: _bound_function(spec, call) for spec in _library.manifest(reduction.target)["functions"]
            if spec["name"] not in _ABSOLUTE_ANGLES}


def _analytic_through_the_map(name: str, target: str, functions: Mapping[str, Callable[..., Any]]) -> ModuleType:
    """The target's `analytic` for a walker proved to be it: its bound functions as a module."""
    analytic = ModuleType(f"rimless.walker({name!r}).analytic",
                          f"The closed forms of {target!r} at the walker {name!r}'s equivalent parameters.")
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
