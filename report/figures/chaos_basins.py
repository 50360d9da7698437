"""The basins of attraction (issue #29): the simplest walker on Schwab & Wisse's slice at their slope,
and the compass gait on a slice through its gait, each cell coloured by its verdict (converges,
falls forward, falls backward), the gait marked (report/build/chaos.json)."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

import rimless
from report import chaos_data
from report.cli import run, style

# The verdicts drawn, in this order of colours; any other verdict (undecided, no heelstrike) grey.
SHOWN = ("CONVERGES", "FALLS_FORWARD", "FALLS_BACKWARD")
COLOURS = ("#1b7837", "#d6604d", "#4393c3", "#bbbbbb")


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    data = chaos_data.load()
    fig, axes = plt.subplots(1, 2, figsize=(7.4, 3.2), layout="constrained")
    for ax, name in zip(axes, ("simplest_walker", "compass_gait")):
        b = data[f"basin_{name}"]
        names = {int(k): v for k, v in b["names"].items()}
        verdict = np.array(b["verdict"])
        index = np.full(verdict.shape, len(SHOWN))
        for i, shown in enumerate(SHOWN):
            index[np.vectorize(names.get)(verdict) == shown] = i
        (x0, x1), (y0, y1) = b["box"]
        ax.imshow(index.T, origin="lower", extent=(x0, x1, y0, y1), aspect="auto",
                  cmap=ListedColormap(COLOURS), vmin=-0.5, vmax=len(SHOWN) + 0.5, interpolation="nearest")
        i, j = b["varied"]
        ax.plot(b["gait"][i], b["gait"][j], "k+", ms=8)
        ax.set_title(f"{name.replace('_', ' ')}: basin {b['fraction']:.4f} ± {b['fraction_error']:.4f} of the box",
                     fontsize=8)
        ax.set_xlabel(f"{b['axes'][0].replace('_', ' ')} [rad]")
        ax.set_ylabel(f"{b['axes'][1].replace('_', ' ')} [rad per time unit]")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLOURS[:len(SHOWN)]]
    axes[1].legend(handles, [s.lower().replace("_", " ") for s in SHOWN], loc="upper right")
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
