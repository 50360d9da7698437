"""Issue #18: the rimless wheel gives the same bits after its move into walkers/rimless_wheel/.

The reference was recorded at commit 1f17640, before the move (tests/walker_baseline.py says how);
every float is compared exactly, through its hex spelling.
"""
from __future__ import annotations

import json
from pathlib import Path

import walker_baseline

BASELINE = Path(__file__).parent / "data" / "rimless_wheel_baseline.json"


def _diff(a, b, path="") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        keys = sorted(set(a) | set(b))
        return [d for k in keys for d in _diff(a.get(k), b.get(k), f"{path}/{k}")]
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _diff(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: recorded {a!r}, now {b!r}"]


def test_rimless_wheel_reproduces_the_recorded_bits():
    recorded = json.loads(BASELINE.read_text())
    now = json.loads(json.dumps(walker_baseline.record(), sort_keys=True))
    differences = _diff(recorded, now)
    assert not differences, f"{len(differences)} values changed, first: {differences[:5]}"
    # The recording is not empty: every section holds values of all three walkers.
    assert len(recorded["analytic"]) == 3 and len(recorded["hybrid"]) == 3
    assert sum(len(v) for v in recorded["analytic"]["paper"].values()) > 100
