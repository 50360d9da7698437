"""rimless: stability of the semi-passive rimless wheel, analytic and simulated.

    import rimless
    rimless.analytic.qbar(1.0, 0.1)        # Eq. (47) at the paper's point
    rimless.Params(phi=0.12)               # validated parameters

`rimless.walkers()` names the walkers the library holds and `rimless.walker(name)` gives one; every
walker answers the same protocol (``w.gait(**inputs)``, ``w.gaits``, ``w.step_map``, ``w.simulate``)
with one `rimless.Gait`. The names above are the rimless wheel's, the default walker. `rimless.include_dir()` and
`rimless.library_path()` locate the C headers and the shared library
that the package ships, for compiling C against the same build.
"""
from rimless import _interrupt

_interrupt.cli_startup()        # first: Ctrl-C while the `rimless` command loads is its one line, 130

from typing import TYPE_CHECKING

from rimless import analytic
from rimless._facade import Walker, walker, walkers
from rimless._library import casadi_function, casadi_manifest, include_dir, library_path
from rimless._version import __version__
from rimless.errors import GaitError
from rimless.gait import Gait
from rimless.params import Experiment, Params, load_experiment, load_params

__all__ = ["Experiment", "Gait", "GaitError", "Params", "Walker", "__version__", "analytic", "atlas", "casadi_function",
           "casadi_manifest", "design", "hybrid", "include_dir", "library_path", "load_experiment", "load_params",
           "walker", "walkers"]

if TYPE_CHECKING:   # for type checkers the submodules are attributes; at run time they load on first use
    from rimless import atlas, design, hybrid


def __getattr__(name: str) -> object:
    # rimless.hybrid, rimless.atlas and rimless.design load CasADi (about 0.3 s): imported on first
    # use, not by `import rimless` (each import written out, so that the import graph sees it).
    if name == "hybrid":
        import rimless.hybrid  # not `from rimless import hybrid`: that would ask this function again
        return rimless.hybrid
    if name == "atlas":
        import rimless.atlas  # not `from rimless import atlas`: that would ask this function again
        return rimless.atlas
    if name == "design":
        import rimless.design  # not `from rimless import design`: that would ask this function again
        return rimless.design
    raise AttributeError(f"module 'rimless' has no attribute {name!r}")
