"""What the two-legged walkers' figures share: their data, report/build/two_legged.json."""
from __future__ import annotations

import json

import numpy as np

from report.two_legged_data import OUT

# Each walker's panel: its key in the data, its title and its slope's symbol.
PANELS = (("simplest_walker", "simplest walker, long gait", r"$\gamma$ [rad]"),
          ("compass_gait", "compass gait", r"$\phi$ [rad]"))


def load() -> dict:
    return json.loads(OUT.read_text())


def eigenvalues(walker: dict) -> np.ndarray:
    """The map's eigenvalues as a complex array (slopes x n), NaN where there is no gait."""
    return np.array([[complex(re, im) if re is not None else np.nan for re, im in row]
                     for row in walker["map"]["eigenvalues"]])
