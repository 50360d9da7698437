"""The period-doubling diagrams of the two-legged walkers: the stance angle after heelstrike of
the period-one gait over the slope (solid where stable, dashed where not) and of both steps of
the period-two gait past the doubling."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import rimless
from report.cli import run, style
from report.figures import two_legged_plot


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    data = two_legged_plot.load()
    fig, axes = plt.subplots(1, 2, figsize=(7.4, 3.0), layout="constrained")
    for ax, (key, title, label) in zip(axes, two_legged_plot.PANELS):
        m = data[key]["map"]
        slopes = np.array(m["slopes"])
        angle = np.array([row[0] if row[0] is not None else np.nan for row in m["state"]])
        stable = np.array(m["stable"])
        ax.plot(slopes, np.where(stable, angle, np.nan), "-", color="C0", label="period one, stable")
        ax.plot(slopes, angle, "--", color="C0", lw=0.8, label="period one, unstable")
        two = np.array([[step[0] if step[0] is not None else np.nan for step in row] for row in m["period_two_state"]])
        ok = np.array(m["period_two_reason"]) == "OK"
        for k in range(2):
            ax.plot(slopes[ok], two[ok, k], "o", ms=3, color="C1", label="period two" if k == 0 else None)
        ax.axvline(data[key]["doubling_slope"], color="C3", ls="--", lw=0.8)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(label)
        ax.set_ylabel(fr"{data[key]['state_names'][0].replace('_', ' ')} after heelstrike [rad]")
    axes[0].legend(loc="upper left")
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
