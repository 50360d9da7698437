"""The hip torque and the friction ratio along one step of the compass biped that holds its impact
posture, with the impulsive hip torque at the impact and with a passive hip plus output-following
control (data: report/build/posture.json)."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt

import rimless
from report import paths
from report.cli import run, style


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    data = json.loads(paths.POSTURE.read_text())
    ideal, passive = data["profile"], data["passive"]
    fig, axes = plt.subplots(1, 3, figsize=(7.2, 2.6))
    omega = passive["omega"]
    for d, colour, label in ((ideal, "C0", "impulsive hip (constraint kept)"),
                             (passive, "C3", rf"passive hip, output following $\omega = {omega:g}$ rad/s")):
        axes[0].plot(d["time"], d["hip_torque"], color=colour, lw=1.2, label=label)
        axes[1].plot(d["time"], d["friction_ratio"], color=colour, lw=1.2)
    axes[2].plot(passive["time"], [1e3 * v for v in passive["swing_height"]], color="C3", lw=1.2)
    axes[2].axhline(0.0, color="C0", lw=1.2)
    axes[0].set_ylabel(r"$\tau_\mathrm{hip}$ [N m]")
    axes[1].set_ylabel(r"$|F_t / F_n|$")
    axes[2].set_ylabel("swing foot height [mm]")
    for ax in axes:
        ax.set_xlabel("time from impact [s]")
    axes[0].legend(loc="best", fontsize=6)
    fig.tight_layout()
    fig.savefig(out)


if __name__ == "__main__":
    run(main, __doc__)
