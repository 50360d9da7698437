"""Where a feasible deadbeat gait exists over (φ, T_set): linear model analytically, nonlinear by simulation."""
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
    m = json.loads(paths.DEADBEAT.read_text())["map"]
    phi, t = np.array(m["phi"]), np.array(m["t_set"])
    lin, nl = np.array(m["linear_u0"], dtype=float), np.array(m["nonlinear_u0"], dtype=float)
    fig, ax = plt.subplots(figsize=(5.4, 3.4))
    T, P = np.meshgrid(t, phi)
    pc = ax.pcolormesh(T, P, lin, shading="nearest", cmap="magma")
    fig.colorbar(pc, ax=ax, label=r"closed-form $u_0^*$ [N m] (linearised model)")
    ok = np.isfinite(nl)
    ax.scatter(T[ok], P[ok], s=10, marker="o", facecolor="none", edgecolor="C2",
               label="nonlinear deadbeat gait found by simulation")
    ax.scatter(T[~ok & np.isfinite(lin)], P[~ok & np.isfinite(lin)], s=14, marker="x", color="C3",
               label="linear only")
    ax.axhline(experiment.params.phi, color="k", ls=":", lw=0.8, label=fr"experiment's slope $\phi={experiment.params.phi:g}$")
    ax.set_xlabel(r"$T_\mathrm{set}$ [s]")
    ax.set_ylabel(r"$\phi$ [rad]")
    ax.set_title("coloured: feasible linearised deadbeat gait", fontsize=8)
    ax.legend(fontsize=7, loc="upper right")
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
