"""Figs. 5 and 6 share one plot: five Q̄ curves along a sweep, invalid ranges shaded and labelled."""
from __future__ import annotations

import json

import matplotlib.pyplot as plt
import numpy as np

from report import paths
from report.cli import style

CURVES = (("analytic", "analytic (47)", dict(color="k", lw=1.6)),
          ("eq51_linear", "Eq. (51), linearised", dict(color="C0", ls="--", marker="o", ms=2.5)),
          ("eq51_nonlinear", "Eq. (51), nonlinear", dict(color="C1", ls="--", marker="s", ms=2.5)),
          ("floquet_linear", "Floquet, linearised", dict(color="C0", lw=1)),
          ("floquet_nonlinear", "Floquet, nonlinear", dict(color="C1", lw=1)))
LABELS = {"SETTLING_TIME": "settling time violated", "FALLS_BACK": "falls back",
          "BARRIER_AFTER_TORQUE": "falls back", "NO_REVERSAL_TORQUE_PHASE": "falls back",
          "FORWARD_VELOCITY": "no forward gait", "FLIGHT": "flight", "F_NONNEGATIVE": "F < 0"}


def plot(out, key: str, xlabel: str, title: str) -> None:
    style()
    data = json.loads(paths.SWEEPS.read_text())[key]
    x = np.array(data["x"])
    fig, ax = plt.subplots(figsize=(5.2, 3.3))
    for series, label, kw in CURVES:
        ax.plot(x, np.array(data[series], dtype=float), label=label, **kw)
    # Shade where the analytic solution is invalid (grey), and hatch where only a simulated model
    # has no gait, each labelled with the first violated condition.
    dx = (x[1] - x[0]) / 2
    shaded = set()
    for xi, r in zip(x, data["reason_analytic"]):
        if r != "OK":
            lab = f"invalid (all): {LABELS.get(r, r.lower())}"
            ax.axvspan(xi - dx, xi + dx, color="0.85", lw=0, label=lab if lab not in shaded else None)
            shaded.add(lab)
    for model, colour in (("linear", "C0"), ("nonlinear", "C1")):
        for xi, ra, r in zip(x, data["reason_analytic"], data[f"reason_{model}"]):
            if r != "OK" and ra == "OK":
                lab = f"no {model} gait: {LABELS.get(r, r.lower())}"
                ax.axvspan(xi - dx, xi + dx, facecolor="none", edgecolor=colour, hatch="///", lw=0,
                           label=lab if lab not in shaded else None)
                shaded.add(lab)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"$\bar Q$")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="best")
    fig.savefig(out)
    plt.close(fig)
