"""The simplest walker's bifurcation diagram (issue #29): the stance angle just after heelstrike of
the kept steps over the slope, the period-doubling slopes γ_k of rimless.chaos.period_doublings
marked, and where walking ends at each horizon (report/build/chaos.json)."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import rimless
from report import chaos_data
from report.cli import run, style


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    data = chaos_data.load()
    d = data["bifurcation"]
    slopes = np.array(d["slopes"])
    theta = np.array(d["theta"], dtype=float)
    fig, ax = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
    ax.plot(np.repeat(slopes, theta.shape[1]), theta.ravel(), ",", color="k", alpha=0.6)
    cascade = data["cascade_simplest_walker"]
    for k, gamma in enumerate(cascade["slopes"], start=1):
        ax.axvline(gamma, color="C3", ls="--", lw=0.7)
        ax.annotate(fr"$\gamma_{k}$", (gamma, 1.0), xycoords=("data", "axes fraction"), ha="right", va="top",
                    fontsize=7, color="C3")
    for horizon, limit in zip(data["walking_limit"]["horizons"], data["walking_limit"]["limits"]):
        ax.axvline(limit, color="C0", ls=":", lw=0.8, label=f"walking ends, {horizon} steps")
    ax.set_xlabel(r"slope $\gamma$ [rad]")
    ax.set_ylabel(r"$\theta$ after heelstrike [rad]")
    ax.set_xlim(slopes[0], slopes[-1] + 0.02 * (slopes[-1] - slopes[0]))
    ax.legend(loc="lower right")
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
