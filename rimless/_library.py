"""Where the run-time files of rimless are, and the compiled library loaded from there.

CMakeLists.txt installs them into the package as rimless/_data/ (a wheel and an editable install
alike): the shared library (by the platform's name, `library_file`), one folder per walker with
its manifest.json and its serialised CasADi Functions in casadi/ (<walker>/), the C headers of
every walker in include/ and the paper's parameters, paper.toml. They are found through
importlib.resources, never through the layout of a checkout, and nothing is compiled here: the
build belongs to CMake (`pip install .`, or `make lib` in a checkout).
"""
from __future__ import annotations

import ctypes
import functools
import importlib.resources
import json
from pathlib import Path


@functools.cache
def data_dir() -> Path:
    """The installed rimless/_data/ directory.

    Raises ImportError, with what to do, when the package was not built (a bare checkout on
    sys.path rather than an install).
    """
    try:
        root = importlib.resources.files("rimless._data")
    except ModuleNotFoundError:
        raise ImportError(
            "rimless's compiled part (rimless/_data/) is missing: this is a source tree, not an "
            "installed package. Install it with `pip install .` (or `make lib` in a checkout)."
        ) from None
    path = Path(str(root))
    library = path / library_file()
    if not library.is_file():
        raise ImportError(f"rimless is installed without its library: {library} is missing; reinstall the package")
    return path


@functools.cache
def library_file() -> str:
    """The shared library's file name on this platform (librimless.so; librimless.dylib on macOS),
    as CMake named it when it built the package (rimless/_data/__init__.py)."""
    data = importlib.import_module("rimless._data")
    return str(data.LIBRARY_FILE)


def library_path() -> Path:
    """The shared library: opened by rimless.analytic (ctypes) and rimless.hybrid (casadi.external).

    See Also
    --------
    include_dir : The C headers of the same build.
    rimless.analytic : Which calls it with ctypes.

    Examples
    --------
    >>> import rimless
    >>> rimless.library_path().is_file()
    True
    """
    return data_dir() / library_file()


# The walker that rimless.Params, rimless.analytic, rimless.hybrid and the rest are, and that every
# function below means when it is given no walker: the rimless wheel of the paper.
DEFAULT_WALKER = "rimless_wheel"


@functools.cache
def walkers() -> tuple[str, ...]:
    """The walkers the installed library holds: each folder of rimless/_data/ with a manifest."""
    return tuple(sorted(p.parent.name for p in data_dir().glob("*/manifest.json")))


def walker_dir(walker: str = DEFAULT_WALKER) -> Path:
    """A walker's run-time files: its manifest.json and its casadi/ folder."""
    if walker not in walkers():
        raise ValueError(f"no walker {walker!r}: the library holds {', '.join(walkers())}")
    return data_dir() / walker


def casadi_dir(walker: str = DEFAULT_WALKER) -> Path:
    """The serialised CasADi Functions of a walker's derivation (its analytic quantities and dynamics)."""
    return walker_dir(walker) / "casadi"


def include_dir() -> Path:
    """The C headers, for compiling against the library the package ships.

    See Also
    --------
    library_path : The shared library the headers declare.
    rimless.analytic : The Python interface to the same functions.

    Examples
    --------
    >>> import rimless
    >>> [(rimless.include_dir() / h).is_file() for h in ("rimless.h", "rimless_hybrid.h")]
    [True, True]
    """
    return data_dir() / "include"


def paper_params_file() -> Path:
    """The paper's parameter file, params/paper.toml as installed."""
    return data_dir() / "paper.toml"


@functools.cache
def manifest(walker: str = DEFAULT_WALKER) -> dict:
    """What the code generator recorded about a walker's part of the library: the walker's table,
    its parameters, statuses and functions."""
    return json.loads((walker_dir(walker) / "manifest.json").read_text(encoding="utf-8"))


@functools.cache
def load() -> ctypes.CDLL:
    """The library, loaded with ctypes (rimless.analytic)."""
    return ctypes.CDLL(str(library_path()))


@functools.cache
def casadi_manifest() -> dict:
    """What codegen recorded about the serialised CasADi Functions (generated/rimless_wheel/casadi/MANIFEST.json):
    each Function's inputs and outputs by name, with their sizes, and the parameters' order.

    Returns
    -------
    dict
        Groups ("analytic", "dynamics", "hybrid", "margins") of {name: {"inputs", "outputs",
        "input_sizes", "output_sizes", ...}} (sizes as [rows, columns]), and "parameter_order",
        the names of the walker's parameters in the order every Function takes them.

    See Also
    --------
    casadi_function : Load one of them.

    Examples
    --------
    >>> import rimless
    >>> rimless.casadi_manifest()["parameter_order"]
    ['M', 'l', 'g', 'alpha', 'phi', 'd']
    """
    return json.loads((casadi_dir() / "MANIFEST.json").read_text(encoding="utf-8"))


def casadi_function(name: str):  # -> casadi.Function (casadi is imported only here)
    """A serialised CasADi Function the package ships, by name, for your own graphs (nlpsol, AD).

    Parameters
    ----------
    name : str
        Its name, as `casadi_manifest` lists it (e.g. "rimless_cg_qbar", "rimless_cg_margins_linear",
        "hybrid_gait_nonlinear", "stance_acceleration_nonlinear").

    Returns
    -------
    casadi.Function
        Loaded with ``casadi.Function.load``; a fresh object at each call (a Function keeps per-call
        memory: give each thread its own).

    Raises
    ------
    TypeError
        If name is not a string.
    ValueError
        If no shipped Function has that name (the message lists them).

    See Also
    --------
    casadi_manifest : Every Function's inputs and outputs.

    Examples
    --------
    >>> import rimless
    >>> f = rimless.casadi_function("rimless_cg_qbar")
    >>> p = rimless.Params()
    >>> walker = [getattr(p, name) for name in rimless.casadi_manifest()["parameter_order"]]
    >>> value, status = f(*walker, 1.0, 0.1)
    >>> round(float(value), 9), int(status)
    (0.760760954, 0)
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    known = sorted(n for group in ("analytic", "dynamics", "hybrid", "margins")
                   for n in casadi_manifest().get(group, {}))
    if name not in known:
        raise ValueError(f"no shipped CasADi Function is named {name!r}; they are: {', '.join(known)}")
    import casadi

    return casadi.Function.load(str(casadi_dir() / f"{name}.casadi"))
