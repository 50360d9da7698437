"""The width of the linearised gait's basin of attraction over (u0, T_set) on the experiment's
slope, by the closed form (data: report/build/step_map.json)."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

import rimless
from report import paths
from report.cli import run, style


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    d = json.loads(paths.STEP_MAP.read_text())["width"]
    u0, t_set = np.array(d["u0"]), np.array(d["t_set"])
    width = np.array([[np.nan if x is None else x for x in row] for row in d["width"]], dtype=float)
    fig, ax = plt.subplots(figsize=(5.2, 3.4))
    mesh = ax.pcolormesh(u0, t_set, width, shading="nearest", cmap="viridis",
                         norm=LogNorm(vmin=np.nanmin(width), vmax=np.nanmax(width)))
    fig.colorbar(mesh, ax=ax, label=r"basin width $\dot\theta^+_\mathrm{high} - \dot\theta^+_\mathrm{low}$ [rad/s]")
    ax.plot([experiment.u0], [experiment.t_set], "r+", ms=8, label="experiment")
    ax.set_facecolor("0.9")
    ax.set_xlabel(r"$u_0$ [N m]")
    ax.set_ylabel(r"$T_\mathrm{set}$ [s]")
    ax.set_title(fr"$\phi = {experiment.params.phi:g}$ rad; grey: no linearised gait", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.18), borderaxespad=0)
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
