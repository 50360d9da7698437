"""The one optional run-time dependency of rimless, imported where it is needed."""
from __future__ import annotations

from typing import Any


def brentq() -> Any:
    """SciPy's brentq, which the basin searches use to find where a condition turns (the one
    optional run-time dependency: `pip install "rimless[basin]"`)."""
    try:
        from scipy.optimize import brentq as found
    except ImportError:
        raise ImportError("the basin of attraction needs SciPy's brentq: pip install \"rimless[basin]\"") from None
    return found
