"""|Δθ̇⁻_i| per step from one initial error: passive, accelerating, decelerating and deadbeat gaits."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import rimless
from report import paths
from report.cli import run, style

GAITS = ("passive", "accelerating", "decelerating", "deadbeat")


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    conv = json.loads(paths.DEADBEAT.read_text())["convergence"]
    fig, axes = plt.subplots(1, 2, figsize=(7.2, 2.9), sharey=True)
    for ax, model in zip(axes, ("linear", "nonlinear")):
        for k, gait in enumerate(GAITS):
            run_ = conv.get(f"{model}/{gait}")
            if run_ is None:
                continue
            err = np.maximum(np.array(run_["error"]), 1e-17)   # exact zeros drawn at the axis floor
            steps = np.arange(1, err.size + 1)
            ax.semilogy(steps, err, "o-", ms=3, color=f"C{k}",
                        label=fr"{gait} ($u_0={run_['u0']:.3g}$, $T_\mathrm{{set}}={run_['t_set']:.3g}$)")
        ax.set_title(f"{model} model", fontsize=9)
        ax.set_xlabel("step $i$")
    axes[0].set_ylabel(r"$|\Delta\dot\theta^-_i|$ [rad/s]")
    axes[0].legend(fontsize=6)
    fig.suptitle(fr"initial error $\Delta\dot\theta^+_0 = {conv['d0']:.3g}$ rad/s", fontsize=9)
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
