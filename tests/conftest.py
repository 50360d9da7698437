"""Shared fixtures: seeded random points and the paper's parameters."""
from __future__ import annotations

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
