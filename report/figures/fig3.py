"""Fig. 3: F(u0, T_set), a parabola in u0 for each T_set, with its minimum F_min(T_set) (43)."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

import rimless
from rimless import analytic
from report.cli import run, style


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    p = experiment.params
    u0 = np.linspace(-0.6, 0.6, 241) * p.M * p.g * p.l   # torques up to 0.6 M g l
    t_sets = np.linspace(0.0, 0.4, 81)
    U, T = np.meshgrid(u0, t_sets)
    F = analytic.F(U, T, p)
    fig, (a, b) = plt.subplots(1, 2, figsize=(7.2, 2.9))
    cs = a.contourf(U, T, F, levels=np.geomspace(F.min(), F.max(), 21), norm=LogNorm(), cmap="viridis")
    fig.colorbar(cs, ax=a, label=r"$F$ (log scale)", format="%.3g")
    # The vertex of each parabola, located on the sampled F (no formula typed here).
    a.plot(u0[np.argmin(F, axis=1)], t_sets, color="w", lw=1.2, ls="--", label=r"$\arg\min_{u_0} F$")
    a.set_xlabel(r"$u_0$ [N m]")
    a.set_ylabel(r"$T_\mathrm{set}$ [s]")
    a.legend(loc="upper right")
    for t in (0.05, 0.1, 0.2, 0.3):
        b.plot(u0, analytic.F(u0, t, p), label=fr"$T_\mathrm{{set}}={t:g}$ s")
        b.plot(u0[np.argmin(analytic.F(u0, t, p))], analytic.F_min(t, p), "k.", ms=5)
    b.plot([], [], "k.", label=r"$F_{\min}$ (43)")
    b.set_xlabel(r"$u_0$ [N m]")
    b.set_ylabel(r"$F$")
    b.legend()
    fig.suptitle(fr"$M={p.M:g}$ kg, $l={p.l:g}$ m, $\phi={p.phi:g}$ rad", fontsize=9)
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
