"""Fig. 5: Q̄ against T_set at the experiment's u0 (data: report/build/sweeps.json, verified)."""
from pathlib import Path

import rimless
from report.cli import run
from report.figures.sweep_plot import plot


def main(out: Path, experiment: rimless.Experiment) -> None:
    plot(out, "fig5", r"$T_\mathrm{set}$ [s]", fr"$u_0 = {experiment.u0:g}$ N m")


if __name__ == "__main__":
    run(main, __doc__)
