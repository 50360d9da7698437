"""The global, guess-free search for every period-one gait of a two-legged walker (issue #27): what
`rimless.walker(name).gaits(params)` returns for a walker whose table declares a `[search]`.

The Poincaré section is the post-heelstrike state. It is sampled where it is small: a state
x⁻ just before a heelstrike, mapped by the reset R to x⁺ = R(x⁻), so that R's image (the simplest
walker's two dimensions of four, the compass gait's three) is all that is sampled. In x⁻

- the guard h(x⁻) = 0 fixes one coordinate (the table's `guard_fixes`, by Newton on h);
- the energy a period-one step keeps fixes another: E(R(x⁻)) = E(x⁻) (the stance flow keeps E,
  the heelstrike turns potential into the lost kinetic energy), and E is quadratic in the rates,
  so the rates' size follows from their direction in closed form;
- what is left, the stance angle (log-uniformly over its range: small steps as densely as large
  ones) and the rates' direction (as multiples of the angle, in the walker's scaled units), is
  covered by a scrambled Sobol sequence (`sobol`: Joe and Kuo's direction numbers with a seeded
  digital shift; deterministic, SciPy's unscrambled points, tests/test_search.py).

Each sample, x⁺ with a step time T (log-uniform over the table's `step_time`, in time units of
the walker), starts Newton on a coarse step (fixed Runge-Kutta steps, `_coarse`), deflated from
the zero step (every state with the legs together is a fixed point of a step of no time), which
carries it into the reach of Newton on (x⁺, T) with the exact Jacobian (the generated C route's,
AD through its fixed-step DOP853, in the walker's own units; CVODES's where the variant has
none): the polish. The search takes a bounded number of steps whatever the parameters: `points`
samples, each at most COARSE_ITERATIONS coarse and the route's 40 exact Newton steps, the
deflation's starts as many. The converged points are deduplicated in the scaled state, each accepted by the one rule
(`NStateHybrid.accept`: a residual small against the gait's own scale, a real step, the first
heelstrike), and where fewer gaits are found than the walker names, deflated Newton from the found
ones looks for the others (`_deflate`). The gaits are named by the table's `gait_order`
("step_length": the [[gaits]]' names in order, by the impact's change of the leg angles, longest
first) and returned stable first.

Layers: below the routes (rimless._routes); it uses the n-state simulator (rimless._nstate).
"""
from __future__ import annotations

import dataclasses
import functools
import math
import threading
from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

from rimless import _library
from rimless.errors import GaitError

__all__ = ["Found", "search", "searchable", "sobol"]

# The scrambling's seed: a search is deterministic (the same samples, hence the same gaits, on every run).
SOBOL_SEED = 27
# Joe and Kuo's direction numbers (new-joe-kuo-6.21201) for dimensions 2 to 6, (s, a, m_1..m_s);
# dimension 1 is van der Corput's. The section has at most 1 + (rates) dimensions.
_JOE_KUO = ((1, 0, (1,)), (2, 1, (1, 3)), (3, 1, (1, 3, 1)), (3, 2, (1, 1, 1)), (4, 1, (1, 1, 3, 3)))
_BITS = 32
# Two converged points are one gait where their scaled states differ by less than this times the
# gait's scale: Newton converges to 1e-13 and distinct gaits lie 1e-3 and more apart.
SAME_GAIT = 1e-7
# Newton iterations on the guard for the fixed coordinate (the walkers' guards are linear in it:
# one is exact, the rest confirm).
GUARD_ITERATIONS = 3
# The coarse step (`_coarse`): its fixed steps over a step (classical Runge-Kutta; from its roots
# the exact Newton converges), its Newton's iterations and the residual it stops at (relative to
# the gait's scale; the coarse step's own error is about 1e-4 of the simplest walker's state).
COARSE_STEPS = 32
COARSE_ITERATIONS = 15
COARSE_TOLERANCE = 1e-5
# Deflated Newton's starts per found gait (`_deflation_starts`): offsets along each eigenvector of
# its return map, as fractions of the gait's scale, and factors of its step time (the simplest
# walker's long and short gaits lie 3 % apart, their periods 25 %).
DEFLATION_OFFSETS = (0.02, 0.05, 0.1)
DEFLATION_PERIODS = (0.8, 1.0, 1.25)


@dataclasses.dataclass(frozen=True)
class Found:
    """One gait the search found: its name by the walker's rule, post-heelstrike state, period [s],
    every eigenvalue of the return map (largest modulus first) and its step (the impact's change
    of the leg angles [rad], the naming rule's measure)."""

    name: str
    state: tuple[float, ...]
    period: float
    eigenvalues: tuple[complex, ...]
    step: float

    @property
    def stable(self) -> bool:
        return max(abs(e) for e in self.eigenvalues) < 1


def sobol(n: int, dimensions: int, seed: int | None = SOBOL_SEED) -> np.ndarray:
    """The first n points of the Sobol sequence in [0, 1)^dimensions (Gray-code order), each
    digitally shifted by one random 32-bit word per dimension of `seed` (None: unscrambled)."""
    if not 1 <= dimensions <= 1 + len(_JOE_KUO):
        raise ValueError(f"dimensions must be between 1 and {1 + len(_JOE_KUO)}, got {dimensions}")
    if not 1 <= n <= 2**20:
        raise ValueError(f"n must be between 1 and 2**20, got {n}")
    v = np.zeros((dimensions, _BITS), dtype=np.uint64)
    v[0] = [1 << (_BITS - 1 - k) for k in range(_BITS)]
    for d in range(1, dimensions):
        s, a, m0 = _JOE_KUO[d - 1]
        m = list(m0)
        for k in range(s, _BITS):
            new = m[k - s] ^ (m[k - s] << s)
            for j in range(1, s):
                if (a >> (s - 1 - j)) & 1:
                    new ^= m[k - j] << j
            m.append(new)
        v[d] = [m[k] << (_BITS - 1 - k) for k in range(_BITS)]
    out = np.zeros((n, dimensions), dtype=np.uint64)
    x = np.zeros(dimensions, dtype=np.uint64)
    for i in range(1, n):
        x ^= v[:, (i & -i).bit_length() - 1]       # the lowest zero bit of i - 1: the lowest set bit of i
        out[i] = x
    if seed is not None:
        out ^= np.random.default_rng(seed).integers(0, 2**_BITS, size=dimensions, dtype=np.uint64)
    return out.astype(float) / 2.0**_BITS


def searchable(hybrid: Any) -> bool:
    """Whether the walker's table declares a global search (walker.toml [search]) this simulator
    can run: a passive stance (no inputs) of the walker's own energy."""
    # The table's own [search] section (`_declaration` always holds the gait names and order).
    return bool(_library.manifest(hybrid.walker)["walker"].get("search")) and not hybrid.input_names


@functools.cache
def _declaration(walker: str) -> dict:
    about = _library.manifest(walker)["walker"]
    return dict(about.get("search", {}), names=tuple(g["name"] for g in about.get("gaits", ())),
                order=about.get("gait_order", "step_length"))


_local = threading.local()      # each thread its own CasADi energy Functions


def _energy(walker: str) -> Any:
    cache = getattr(_local, "energy", None)
    if cache is None:
        cache = _local.energy = {}
    if walker not in cache:
        cache[walker] = ca.Function.load(str(_library.casadi_dir(walker) / "energy.casadi"))
    return cache[walker]


def search(hybrid: Any, params: Any) -> list[Found]:
    """Every period-one gait of the simulator's walker at `params` (its Params), named and
    sorted, the stable ones first; empty where there is none (level ground: the zero steps
    Newton approaches are refused). Deterministic; cached per simulator and parameters."""
    p = tuple(float(v) for v in hybrid._params(params))
    return list(_search(hybrid, p))


@functools.lru_cache(maxsize=256)
def _search(hybrid: Any, p: tuple[float, ...]) -> tuple[Found, ...]:
    decl = _declaration(hybrid.walker)
    names = hybrid.state_names
    w, pl = hybrid.state_scale(p), list(p)
    fns = hybrid._functions()
    energy = _energy(hybrid.walker)
    angle, fixed = names.index(decl["angle"]), names.index(decl["guard_fixes"])
    rates = [(names.index(n), float(lo), float(hi)) for n, (lo, hi) in decl["rates"].items()]
    varying = [r for r in rates if r[1] != r[2]]
    low, high = (float(v) for v in decl["angle_range"])
    sign, log_low, log_high = math.copysign(1.0, low), math.log(abs(low)), math.log(abs(high))
    h_x = _guard_gradient(hybrid)

    def E(x: np.ndarray) -> float:
        return float(energy(*x, *pl))

    t_low, t_high = (math.log(float(v) * hybrid.time_unit(p)) for v in decl["step_time"])
    starts = []
    for row in sobol(int(decl["points"]), 2 + len(varying)):
        size = math.exp(log_low + row[0] * (log_high - log_low))
        period = math.exp(t_low + row[-1] * (t_high - t_low))
        x = np.zeros(len(names))
        x[angle] = sign * size
        for i, lo, _ in rates:
            x[i] = size * lo
        for (i, lo, hi), u in zip(varying, row[1:-1]):
            x[i] = size * (lo + u * (hi - lo))
        x = x / w
        for _ in range(GUARD_ITERATIONS):       # on the guard: h(x) = 0 in the fixed coordinate
            h = float(fns["guard"](x, pl)[0])
            x[fixed] -= h / float(h_x(x, pl)[fixed])
        if not float(fns["guard"](x, pl)[1]) > 0:      # not a heelstrike (the walker's condition)
            continue
        # The energy a period-one step keeps: E(R(c, s v)) - E(c, s v) = A s^2 + B, B the potential's.
        still = x.copy()
        still[list(hybrid.rates)] = 0.0
        B = E(_reset(fns, still, pl)) - E(still)
        A = E(_reset(fns, x, pl)) - E(x) - B
        if not (A != 0 and -B / A > 0):
            continue
        x[list(hybrid.rates)] *= math.sqrt(-B / A)
        starts.append((_reset(fns, x, pl), period))
    found: list[tuple[np.ndarray, float, np.ndarray]] = []
    for x0, period in starts:
        near = _coarse_start(hybrid, x0, period, pl, math.exp(t_low))
        if near is not None:
            _add(hybrid, p, w, found, _polish(hybrid, near, pl))
    if len(found) < len(decl["names"]):
        for x0, period in _deflation_starts(found, w):
            _add(hybrid, p, w, found, _deflate(hybrid, x0, period, pl, math.exp(t_low), [f[0] for f in found]))
            if len(found) == len(decl["names"]):
                break
    return _named(hybrid, p, found, decl["names"])


def _reset(fns: dict[str, Any], x: np.ndarray, p: list[float]) -> np.ndarray:
    return np.asarray(fns["R"](x, p)).ravel()


def _guard_gradient(hybrid: Any) -> Any:
    cache = getattr(_local, "guard_gradient", None)
    if cache is None:
        cache = _local.guard_gradient = {}
    key = (hybrid.walker, hybrid.function_names["guard"])
    if key not in cache:
        n, m = len(hybrid.state_names), len(hybrid.parameter_names)
        x, p = ca.SX.sym("x", n), ca.SX.sym("p", m)
        h = hybrid._functions()["h"](x, p)
        cache[key] = ca.Function("h_x", [x, p], [ca.densify(ca.jacobian(h, x)).T])
    return lambda x, p: np.asarray(cache[key](x, p)).ravel()


def _coarse(hybrid: Any) -> dict[str, Any]:
    """The walker's step by fixed classical Runge-Kutta steps, as a CasADi Function (per thread):
    `newton`, [R(Φ(x, T)) - x; h(Φ(x, T))] and its Jacobian in z = (x, T), Φ by COARSE_STEPS
    steps over T. A coarse model of the step, cheap enough for every sample: its damped Newton
    carries a sample into the exact Newton's reach."""
    cache = getattr(_local, "coarse", None)
    if cache is None:
        cache = _local.coarse = {}
    key = (hybrid.walker, tuple(sorted(hybrid.function_names.items())))
    if key not in cache:
        fns = hybrid._functions()
        n, m = len(hybrid.state_names), len(hybrid.parameter_names)
        p, z = ca.SX.sym("p", m), ca.SX.sym("z", n + 1)
        none = ca.SX(0, 1)

        def rk4(y: ca.SX, h: ca.SX) -> ca.SX:
            k1 = fns["f"](y, none, p)
            k2 = fns["f"](y + h / 2 * k1, none, p)
            k3 = fns["f"](y + h / 2 * k2, none, p)
            k4 = fns["f"](y + h * k3, none, p)
            return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

        y = z[:n]
        for _ in range(COARSE_STEPS):
            y = rk4(y, z[n] / COARSE_STEPS)
        f = ca.vertcat(fns["R"](y, p) - z[:n], fns["h"](y, p))
        cache[key] = {"newton": ca.Function("coarse", [z, p], [f, ca.jacobian(f, z)])}
    return cache[key]


def _coarse_newton(hybrid: Any, z: np.ndarray, p: list[float], t_low: float, roots: Sequence[np.ndarray] = ()
                   ) -> np.ndarray | None:
    """Newton on the coarse step (`_coarse`) from z = (x⁺, T), deflated (Farrell, Birkisson and
    Funke 2015: the residual times factors that grow near what is to be avoided, so that Newton is
    repelled from it) from the zero step, by 1 + (t_low/T)^2 (every state with its legs together
    is a fixed point of a step of no time), and from the gaits `roots` found, by
    prod_i (1 + 1/|x - x_i|^2): the state where its residual falls below COARSE_TOLERANCE of the
    gait's scale, None where it diverges or stalls within COARSE_ITERATIONS."""
    newton, w = _coarse(hybrid)["newton"], hybrid.state_scale(p)
    weight, n = np.r_[w, 1.0], len(w)
    for _ in range(COARSE_ITERATIONS):
        f, jac = (np.asarray(v) for v in newton(z, p))
        f = f.ravel()
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(jac))):
            return None
        scale = float(np.max(np.abs(z[:n] * w)))
        if float(np.max(np.abs(f * weight))) <= COARSE_TOLERANCE * scale:
            return z[:n]
        grad = np.zeros(n + 1)
        grad[n] = (-2 * t_low**2 / z[n]**3) / (1 + (t_low / z[n])**2)
        for r in roots:
            d = (z[:n] - r) * w
            d2 = float(d @ d)
            if d2 == 0:
                return None
            grad[:n] += (-2 * d * w / d2**2) / (1 + 1 / d2)
        try:
            dz = np.linalg.solve(jac + np.outer(f, grad), -f)
        except np.linalg.LinAlgError:
            return None
        z = z + dz
        if not z[-1] > 0:
            return None
    return None


def _coarse_start(hybrid: Any, x0: np.ndarray, period: float, p: list[float], t_low: float) -> np.ndarray | None:
    """A sample (x⁺, a step time) carried by Newton on the coarse step into the exact Newton's reach."""
    return _coarse_newton(hybrid, np.array([*x0, period]), p, t_low)


def _polish(hybrid: Any, x0: np.ndarray, p: list[float]) -> tuple[np.ndarray, float, np.ndarray | None] | None:
    """Newton from x0: the generated route's where the variant has one (with its Jacobian), else
    CVODES's (the Jacobian None: `_add` takes it by AD); None where it finds no fixed point."""
    try:
        if hybrid.has_c_route():
            state, period, jacobian = hybrid.c_fixed_point(x0, p)
            return np.asarray(state), period, jacobian
        T0, _ = hybrid._first_heelstrike(list(x0), p)
        x, T = hybrid._newton(hybrid._chain(1), list(x0), T0, hybrid._q([], [[]], p), p)
        return np.asarray(x), T, None
    except GaitError:
        return None


def _add(hybrid: Any, p: tuple[float, ...], w: np.ndarray, found: list,
         point: tuple[np.ndarray, float, np.ndarray | None] | None) -> None:
    """Adds a converged point to `found` (state, period, Jacobian) unless it is one found already
    or the acceptance rule refuses it (a zero step, a residual above the rule, a later heelstrike:
    the generated route checks that one itself)."""
    if point is None:
        return
    x, T, jac = point
    scale = float(np.max(np.abs(x * w)))
    if any(float(np.max(np.abs((x - f[0]) * w))) <= SAME_GAIT * scale for f in found):
        return
    pl = list(p)
    try:
        hybrid.accept(x, T, pl, first_heelstrike=jac is None)
    except GaitError as exc:
        if exc.reason != "NO_FIXED_POINT":
            return
        try:        # the route's residual above the rule: CVODES's Newton polishes it, or refuses
            T0, _ = hybrid._first_heelstrike(list(x), pl)
            xs, T = hybrid._newton(hybrid._chain(1), list(x), T0, hybrid._q([], [[]], pl), pl)
            x, jac = np.asarray(xs), None
            hybrid.accept(x, T, pl)
        except GaitError:
            return
        if any(float(np.max(np.abs((x - f[0]) * w))) <= SAME_GAIT * scale for f in found):
            return
    if jac is None:
        jac = np.asarray(hybrid._chain(1)["jacobian"](list(x), T, hybrid._q([], [[]], pl))[0])
    found.append((x, T, np.asarray(jac)))


def _deflation_starts(found: list, w: np.ndarray) -> list[tuple[np.ndarray, float]]:
    """Starts near each found gait: along each eigenvector of its return map, both ways, at each
    of DEFLATION_OFFSETS of its scale, each with its step time times each of DEFLATION_PERIODS."""
    starts = []
    for x, period, jac in found:
        scale = float(np.max(np.abs(x * w)))
        _, vectors = np.linalg.eig(jac)
        for v in vectors.T:
            v = np.real(v) / w
            norm = float(np.max(np.abs(v * w)))
            if norm == 0:
                continue
            starts += [(x + sign * offset * scale * v / norm, period * factor) for offset in DEFLATION_OFFSETS
                       for sign in (1, -1) for factor in DEFLATION_PERIODS]
    return starts


def _deflate(hybrid: Any, x0: np.ndarray, period: float, p: list[float], t_low: float,
             roots: Sequence[np.ndarray]) -> tuple[np.ndarray, float, np.ndarray | None] | None:
    """Deflated Newton on the coarse step from (x0, period), repelled from the gaits found
    (`_coarse_newton`), then the exact Newton from where it ends (None where there is none)."""
    near = _coarse_newton(hybrid, np.array([*x0, period]), p, t_low, roots)
    return None if near is None else _polish(hybrid, near, p)


def _named(hybrid: Any, p: tuple[float, ...], found: list, names: Sequence[str]) -> tuple[Found, ...]:
    """The gaits named by the walker's rule ("step_length": its names in order by the impact's
    change of the leg angles, longest first; a gait beyond its names is gait_<k>), stable first."""
    pl = list(p)
    chain, q = hybrid._chain(1), hybrid._q([], [[]], pl)
    angles = [i for i in range(len(hybrid.state_names)) if i not in hybrid.rates]
    measured = []
    for x, T, jac in found:
        after, before = (np.asarray(v).ravel() for v in chain["step"](list(x), T, q))
        step = float(np.max(np.abs(after[angles] - before[angles])))
        eig = tuple(complex(e) for e in sorted(np.linalg.eigvals(jac), key=lambda e: -abs(e)))
        measured.append((step, x, T, eig))
    measured.sort(key=lambda m: -m[0])
    out = [Found(name=names[k] if k < len(names) else f"gait_{k + 1}", state=tuple(float(v) for v in x),
                 period=T, eigenvalues=eig, step=step) for k, (step, x, T, eig) in enumerate(measured)]
    return tuple(sorted(out, key=lambda f: not f.stable))
