"""What the atlas figures share: the data (report/build/atlas.json and its .npz), one colour per
failure reason across every figure, and a map drawn with its failure regions."""
from __future__ import annotations

import json

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from report import paths

# Muted colours for the failure regions, so that the maps' own colour scales stand out; taken in
# the order of the status codes present anywhere in the atlas, so a reason has one colour throughout.
FAILURE_COLOURS = plt.get_cmap("Pastel1").colors + plt.get_cmap("Pastel2").colors
LABELS = {"SETTLING_TIME": "impact before $T_\\mathrm{set}$", "NO_REVERSAL_TORQUE_PHASE": "falls back in the torque phase",
          "BARRIER_AFTER_TORQUE": "falls back after the torque phase", "FLIGHT": "flight (normal force < 0)",
          "ROOT_UNRESOLVED": "no root of the multiplier found", "NO_FIXED_POINT": "no fixed point"}


def load() -> tuple[dict, dict[str, np.ndarray]]:
    """atlas.json and the grids it names."""
    data = json.loads(paths.ATLAS.read_text())
    with np.load(paths.ATLAS.parent / data["grids"]) as grids:
        return data, {k: grids[k] for k in grids.files}


def colours(data: dict) -> dict[int, tuple]:
    return {int(code): FAILURE_COLOURS[k % len(FAILURE_COLOURS)] for k, code in enumerate(data["reasons"])}


def draw(ax, x: np.ndarray, y: np.ndarray, value: np.ndarray, status: np.ndarray, palette: dict[int, tuple],
         **mesh):
    """value[i, j] at (x[i], y[j]) with the colour scale `mesh`, each failure in its reason's colour.

    Returns the mesh of the values (for a colour bar) and the codes drawn."""
    codes = sorted(int(c) for c in np.unique(status) if c != 0)
    if codes:
        index = np.full(status.shape, np.nan)
        for k, c in enumerate(codes):
            index[status == c] = k
        ax.pcolormesh(x, y, index.T, shading="nearest", cmap=ListedColormap([palette[c] for c in codes]),
                      vmin=-0.5, vmax=len(codes) - 0.5, rasterized=True)
    shown = np.where(status == 0, value, np.nan)
    return ax.pcolormesh(x, y, shown.T, shading="nearest", rasterized=True, **mesh), codes


def failure_legend(fig, data: dict, codes: set[int], palette: dict[int, tuple], **kw) -> None:
    names = data["reasons"]
    handles = [Patch(facecolor=palette[c], edgecolor="0.5", lw=0.4,
                     label=f"{LABELS.get(names[str(c)], names[str(c)].lower())} ({names[str(c)]})")
               for c in sorted(codes)]
    fig.legend(handles=handles, fontsize=7, frameon=False, **kw)
