"""Model parameters: validated on construction, loaded strictly from TOML."""
from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

from rimless import _library
from rimless._binding import check_params
from rimless._inputs import real
from rimless._limits import MAX_STEPS, MAX_TORQUE_ANGLE, MIN_RELATIVE_D0
from rimless.errors import GaitError

# The paper's numbers live in params/paper.toml only (installed with the package); Params()
# defaults are read from it.
DEFAULT_PARAMS_FILE = _library.paper_params_file()
_PAPER_MODEL = tomllib.loads(DEFAULT_PARAMS_FILE.read_text(encoding="utf-8"))["model"]


@dataclasses.dataclass(frozen=True)
class Params:
    """The rimless wheel: mass M [kg], leg length l [m], gravity g [m/s²], inter-leg angle
    alpha [rad] and slope phi [rad]. Defaults are the paper's (params/paper.toml).

    Construction checks every condition the analytic solution assumes (finite values,
    M, l, g > 0, alpha in (0, pi/2], phi inside Eq. (12)) and raises GaitError otherwise.
    """

    M: float = float(_PAPER_MODEL["M"])
    l: float = float(_PAPER_MODEL["l"])
    g: float = float(_PAPER_MODEL["g"])
    alpha: float = 2 * math.pi / _PAPER_MODEL["legs"]
    phi: float = float(_PAPER_MODEL["phi"])

    def __post_init__(self) -> None:
        for name in ("M", "l", "g", "alpha", "phi"):
            object.__setattr__(self, name, real(f"Params.{name}", getattr(self, name)))
        # The conditions live in the generated library (derived, never typed here).
        check_params(self)

    @property
    def omega(self) -> float:
        """ω = sqrt(g/l) [rad/s]."""
        return math.sqrt(self.g / self.l)


def default_params() -> Params:
    """The paper's parameters, built once: Params() validates through the C library each time."""
    global _DEFAULT_PARAMS
    if _DEFAULT_PARAMS is None:
        _DEFAULT_PARAMS = Params()
    return _DEFAULT_PARAMS


_DEFAULT_PARAMS: Params | None = None


def resolve_params(params: object) -> Params:
    """The `params` argument of every public function: a Params, or None for the paper's."""
    if params is None:
        return default_params()
    if not isinstance(params, Params):
        raise TypeError(f"params must be a rimless.Params or None, got {type(params).__name__} {params!r:.60}")
    return params


@dataclasses.dataclass(frozen=True)
class Experiment:
    """Everything a params TOML file holds: the model, the control and the Eq. (51) experiment."""

    params: Params
    u0: float
    t_set: float
    initial_error: float
    steps: int
    source: Path = DEFAULT_PARAMS_FILE   # the file it was read from


_SCHEMA: dict[str, dict[str, type]] = {
    "model": {"M": float, "l": float, "g": float, "legs": int, "phi": float},
    "control": {"u0": float, "t_set": float},
    "experiment": {"initial_error": float, "steps": int},
}


def _read_sections(path: Path, required: tuple[str, ...]) -> dict:
    """The file's values by key, checked against _SCHEMA: every section in `required` must be
    complete; any other known section may be absent, but is checked where present."""
    try:
        data = tomllib.loads(Path(path).read_bytes().decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise GaitError("PARAMS_FILE", f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise GaitError("PARAMS_FILE", f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise GaitError("PARAMS_FILE", f"{path}: cannot be read ({exc.strerror})") from None
    for section, given in data.items():
        if section not in _SCHEMA:
            raise GaitError("PARAMS_FILE", f"{path}: unknown section [{section}]")
        if not isinstance(given, dict):
            raise GaitError("PARAMS_FILE", f"{path}: {section} must be a table [{section}], got {type(given).__name__}")
    values = {}
    for section, keys in _SCHEMA.items():
        if section not in data and section not in required:
            continue
        given = data.get(section, {})
        for key in given:
            if key not in keys:
                raise GaitError("PARAMS_FILE", f"{path}: unknown key {section}.{key}")
        for key, kind in keys.items():
            if key not in given:
                raise GaitError("PARAMS_FILE", f"{path}: missing key {section}.{key}")
            value = given[key]
            ok = isinstance(value, int) and not isinstance(value, bool) if kind is int else (
                isinstance(value, (int, float)) and not isinstance(value, bool))
            if not ok:
                raise GaitError("PARAMS_FILE", f"{path}: {section}.{key} must be {kind.__name__}, got {value!r}")
            if not math.isfinite(value):
                raise GaitError("PARAMS_FILE", f"{path}: {section}.{key} must be finite, got {value!r}")
            values[key] = value
    return values


def _walker(values: dict, path: Path) -> Params:
    if values["legs"] < 4:
        raise GaitError("PARAMS_FILE", f"{path}: model.legs must be >= 4 (alpha = 2 pi/legs <= pi/2), got {values['legs']}")
    try:
        return Params(M=values["M"], l=values["l"], g=values["g"], alpha=2 * math.pi / values["legs"],
                      phi=values["phi"])
    except GaitError as exc:
        raise GaitError(exc.reason, f"{path}: {exc}") from None


def load_params(path: Path) -> Params:
    """The walker of a params TOML file: its [model] section, checked like `load_experiment`.

    Parameters
    ----------
    path : path-like
        A file like params/paper.toml; [control] and [experiment] may be absent.

    Returns
    -------
    Params
        The validated walker (M [kg], l [m], g [m/s²], alpha = 2π/legs [rad], phi [rad]).

    Raises
    ------
    GaitError
        PARAMS_FILE for a malformed file, or the reason of the violated model condition.
    """
    return _walker(_read_sections(Path(path), ("model",)), Path(path))


def load_experiment(path: Path = DEFAULT_PARAMS_FILE) -> Experiment:
    """Read a params TOML file: the walker, the control and the Eq. (51) experiment.

    Parameters
    ----------
    path : path-like
        The file (default: the paper's, params/paper.toml).

    Returns
    -------
    Experiment
        params, u0 [N·m], t_set [s], initial_error [rad/s], steps and the file's path.

    Raises
    ------
    GaitError
        Naming an unknown key, a wrong type, a bad value, or a limit of the simulator.
    """
    values = _read_sections(Path(path), tuple(_SCHEMA))
    if not 1 <= values["steps"] <= MAX_STEPS:
        raise GaitError("PARAMS_FILE", f"{path}: experiment.steps must be between 1 and {MAX_STEPS}, "
                                       f"got {values['steps']}")
    params = _walker(values, Path(path))
    if values["t_set"] < 0:
        raise GaitError("T_SET_NONNEGATIVE", f"{path}: control.t_set must be >= 0, got {values['t_set']}")
    # The simulator's own limits (rimless._limits), so that what this check admits can be run.
    if params.omega * values["t_set"] > MAX_TORQUE_ANGLE:
        raise GaitError("SETTLING_TIME", f"{path}: control.t_set = {values['t_set']} s is {MAX_TORQUE_ANGLE:g} or more "
                                         f"time constants 1/omega: no gait is resolvable")
    if abs(values["initial_error"]) < MIN_RELATIVE_D0 * params.omega:
        raise GaitError("INITIAL_ERROR_UNRESOLVED",
                        f"{path}: experiment.initial_error = {values['initial_error']} rad/s is below what the "
                        f"simulator resolves: |d0| >= {MIN_RELATIVE_D0:g} omega = {MIN_RELATIVE_D0 * params.omega:.3g} rad/s")
    return Experiment(params, float(values["u0"]), float(values["t_set"]),
                      float(values["initial_error"]), int(values["steps"]), Path(path))
