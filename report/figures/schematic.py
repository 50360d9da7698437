"""Fig. 1/2 analogue: the rimless wheel on its slope, drawn from the parameters."""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import rimless
from report.cli import run, style


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    p = experiment.params
    legs = int(round(2 * math.pi / p.alpha))
    theta = p.phi - p.alpha / 2 + 0.6 * p.alpha            # a stance angle mid-step
    fig, ax = plt.subplots(figsize=(4.2, 2.8))
    # Slope through the contact point (origin), descending at φ to the right.
    xs = np.array([-1.6, 1.8])
    ax.plot(xs, -np.tan(p.phi) * xs, color="0.3", lw=1.5)
    ax.fill_between(xs, -np.tan(p.phi) * xs, -1.2, color="0.9")
    hub = p.l * np.array([math.sin(theta), math.cos(theta)])
    for k in range(legs):
        ang = theta + math.pi + k * p.alpha                    # legs point from the hub outwards
        tip = hub + p.l * np.array([math.sin(ang), math.cos(ang)])
        ax.plot([hub[0], tip[0]], [hub[1], tip[1]], color="C0" if k == 0 else "0.5", lw=2 if k == 0 else 1)
    ax.plot(*hub, "o", color="k", ms=9)
    ax.plot([0, 0], [0, 1.1 * p.l], ls=":", color="k", lw=0.8)
    arc = np.linspace(0, theta, 30)
    ax.plot(0.35 * np.sin(arc), 0.35 * np.cos(arc), color="C3", lw=1)
    ax.annotate(r"$\theta$", (0.42 * math.sin(theta / 2), 0.42 * math.cos(theta / 2)), color="C3")
    a1, a2 = theta + math.pi, theta + math.pi + p.alpha
    arc = np.linspace(a1, a2, 30)
    ax.plot(hub[0] + 0.3 * np.sin(arc), hub[1] + 0.3 * np.cos(arc), color="C2", lw=1)
    mid = (a1 + a2) / 2
    ax.annotate(r"$\alpha$", (hub[0] + 0.38 * math.sin(mid), hub[1] + 0.38 * math.cos(mid)), color="C2")
    ax.annotate(r"$\phi$", (1.2, -np.tan(p.phi) * 1.2 + 0.06))
    ax.annotate(r"$u$ (ankle torque)", (0.05, -0.25), fontsize=8)
    ax.annotate(r"$M$", (hub[0] + 0.08, hub[1] + 0.06))
    ax.set_aspect("equal")
    ax.set_xlim(-1.6, 1.8)
    ax.set_ylim(-0.6, 2.2)
    ax.axis("off")
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
