"""rimless: stability of the semi-passive rimless wheel, analytic and simulated.

    import rimless
    rimless.analytic.qbar(1.0, 0.1)        # Eq. (47) at the paper's point
    rimless.Params(phi=0.12)               # validated parameters
"""
from rimless.errors import GaitError
from rimless.params import Experiment, Params, load_experiment

from rimless import analytic  # noqa: E402  (after Params: analytic validates through it)

__all__ = ["Experiment", "GaitError", "Params", "analytic", "load_experiment"]
