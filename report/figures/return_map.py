"""The return map P(θ̇⁺) of both models at the experiment's point, drawn against the identity, with
the fixed point marked and the basin of attraction shaded (data: report/build/step_map.json)."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import rimless
from report import paths
from report.cli import run, style

# Short names for the condition at each end of a basin.
END_LABELS = {"STEP_BARRIER_AFTER_TORQUE": "barrier", "STEP_NO_REVERSAL_TORQUE_PHASE": "falls back",
              "FORWARD_POST_IMPACT": r"$\dot\theta^+ = 0$", "BELOW_UNSTABLE_GAIT": "unstable gait",
              "STEP_SETTLING_TIME": r"impact before $T_\mathrm{set}$", "FLIGHT": "flight"}


def end_label(reason: str, step: int) -> str:
    text = END_LABELS.get(reason, reason.lower())
    return text if step == 1 else f"{text} (step {step})"


def main(out: Path, experiment: rimless.Experiment) -> None:
    style()
    data = json.loads(paths.STEP_MAP.read_text())["return_map"]
    v = np.array(data["thd_plus"])
    fig, axes = plt.subplots(1, 2, figsize=(7.0, 3.4), sharey=True)
    for ax, model, colour in zip(axes, ("linear", "nonlinear"), ("C0", "C1")):
        d = data[model]
        b = d["basin"]
        P = np.array(d["P"], dtype=float)
        ax.axvspan(b["low"], min(b["high"], v[-1]), color=colour, alpha=0.12, lw=0, label="basin")
        ax.plot(v, v, color="0.4", lw=0.8, ls="--", label=r"identity $P = \dot\theta^+$")
        ax.plot(v, P, color=colour, lw=1.6, label=r"$P(\dot\theta^+)$")
        ax.plot([d["fixed_point"]], [d["fixed_point"]], "o", color="k", ms=4, label="gait")
        top = np.nanmax(P) * 1.05
        for x, reason, step, ha in ((b["low"], b["low_reason"], b["low_step"], "right"),
                                    (b["high"], b["high_reason"], b["high_step"], "left")):
            if x <= v[-1]:
                ax.axvline(x, color=colour, lw=0.8)
                ax.text(x, 0.04 * top, " " + end_label(reason, step) + " ", rotation=90, ha=ha, va="bottom",
                        fontsize=7, color=colour)
            else:  # beyond the plotted range: say where, at the right edge
                ax.annotate(f"{end_label(reason, step)} at {x:.3g} rad/s", xy=(v[-1], 0.04 * top),
                            xytext=(-4, 0), textcoords="offset points", ha="right", va="bottom", fontsize=7,
                            color=colour, arrowprops=None)
        ax.set_xlim(0, v[-1])
        ax.set_ylim(0, top)
        ax.set_xlabel(r"$\dot\theta^+_i$ [rad/s]")
        ax.set_title({"linear": "linearised (closed form)", "nonlinear": "nonlinear (energy, torque phase integrated)"}[model],
                     fontsize=8)
    axes[0].set_ylabel(r"$\dot\theta^+_{i+1} = P(\dot\theta^+_i)$ [rad/s]")
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    fig.suptitle(fr"$u_0 = {experiment.u0:g}$ N m, $T_\mathrm{{set}} = {experiment.t_set:g}$ s", fontsize=9)
    fig.savefig(out)
    plt.close(fig)


if __name__ == "__main__":
    run(main, __doc__)
