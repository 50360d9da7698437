"""Fig. 6: Q̄ against u0 at the experiment's T_set (data: report/build/sweeps.json, verified)."""
from pathlib import Path

import rimless
from report.cli import run
from report.figures.sweep_plot import plot


def main(out: Path, experiment: rimless.Experiment) -> None:
    plot(out, "fig6", r"$u_0$ [N m]", fr"$T_\mathrm{{set}} = {experiment.t_set:g}$ s")


if __name__ == "__main__":
    run(main, __doc__)
