"""The return map's eigenvalues over the slope up to the period doubling, for each two-legged
walker: the real parts and the moduli of the two that are not the reset's null directions."""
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
        walker = data[key]
        slopes = np.array(walker["map"]["slopes"])
        eig = two_legged_plot.eigenvalues(walker)[:, :2]       # largest modulus first: not the null ones
        # Up to the first slope of the map past the doubling, so that the crossing of -1 shows.
        past = np.flatnonzero(slopes > walker["doubling_slope"])
        upto = slopes <= (slopes[past[0]] if past.size else slopes[-1])
        for k, style_ in enumerate(("-", "--")):
            ax.plot(slopes[upto], eig[upto, k].real, "o" + style_, ms=3, color=f"C{k}",
                    label=fr"Re $\lambda_{k + 1}$")
        ax.plot(slopes[upto], np.abs(eig[upto]).max(axis=1), "k:", lw=1, label=r"max $|\lambda|$")
        ax.axhline(-1, color="0.5", lw=0.8)
        ax.axvline(walker["doubling_slope"], color="C3", ls="--", lw=0.8, label="period doubling")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(label)
    axes[0].set_ylabel("eigenvalue of the return map")
    axes[0].legend(loc="lower left")
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
