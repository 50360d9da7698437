"""Figs. 5 and 6 redrawn for the compass biped that holds its impact posture: Q̄ over T_set and over
u0, the closed forms through the proved map, the zero dynamics' exact Q̄ and the four-state `full`
simulation (data: report/build/posture.json)."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import rimless
from report import paths
from report.cli import run, style


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    data = json.loads(paths.POSTURE.read_text())
    fig, axes = plt.subplots(1, 2, figsize=(7.0, 3.0))
    for ax, key, x, xfull, label, fixed in (
            (axes[0], "fig5", "t_set", "full_t_set", r"$T_\mathrm{set}$ [s]", rf"$u_0 = {data['fig5']['u0']:g}$ N m"),
            (axes[1], "fig6", "u0", "full_u0", r"$u_0$ [N m]", rf"$T_\mathrm{{set}} = {data['fig6']['t_set']:g}$ s")):
        d = data[key]
        ax.plot(d[x], np.array(d["closed_linear"], dtype=float), color="C0", lw=1.0, ls="--",
                label="closed form, linearised")
        ax.plot(d[x], np.array(d["closed_nonlinear"], dtype=float), color="C1", lw=1.4, label="closed form, nonlinear")
        ax.plot(d[xfull], d["zero"], "s", mfc="none", color="k", ms=6, label="zero dynamics (simulated)")
        ax.plot(d[xfull], d["full"], "x", color="C3", ms=6, label="full four-state simulation")
        ax.set_xlabel(label)
        ax.set_title(fixed, fontsize=9)
    axes[0].set_ylabel(r"$\bar Q$")
    axes[0].legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    fig.savefig(out)


if __name__ == "__main__":
    run(main, __doc__)
