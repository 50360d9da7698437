"""Shared fixtures: seeded random points and the paper's parameters."""
from __future__ import annotations

import functools
import shutil
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def paper_params() -> dict:
    return tomllib.loads((ROOT / "params" / "paper.toml").read_text())


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20131)


@pytest.fixture(scope="session")
def copy_checkout():
    """copy(root, dest): what a fresh clone would hold (tracked files, new files git does not ignore)."""
    return _copy_checkout


def _copy_checkout(root: Path, dest: Path) -> Path:
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=root, capture_output=True,
                           text=True, check=True).stdout.splitlines()
    for f in files:
        if (root / f).is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(root / f, dest / f)
    return dest


@functools.cache
def _slope_range():
    """(φ_min, φ_max)(α) of Eq. (12), from the derivation's own expression (not retyped here)."""
    import sympy as sp
    from derivations.passive import slope_domain
    from derivations.symbols import alpha
    return sp.lambdify(alpha, slope_domain(), "math")


def _walker(alpha: float, slope: float, M: float = 1.0, l: float = 1.0, g: float = 1.0):
    """A walker whose slope lies the fraction `slope` of the way across Eq. (12)'s range for
    `alpha` (the tests' one sampler of valid parameter sets). Raises GaitError where the range is
    empty or the fraction lands on an edge."""
    import rimless
    low, high = _slope_range()(alpha)
    return rimless.Params(M=M, l=l, g=g, alpha=alpha, phi=low + slope * (high - low))


@pytest.fixture(scope="session")
def walker():
    """walker(alpha, slope, M=1, l=1, g=1): a valid walker (see _walker)."""
    return _walker
