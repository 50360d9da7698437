"""Shared fixtures: seeded random points and the paper's parameters."""
from __future__ import annotations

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


@pytest.fixture(scope="session")
def walker():
    """walker(alpha, slope, M=1, l=1, g=1, d=0): a valid walker (rimless.params.walker, the one sampler)."""
    from rimless.params import walker
    return walker
