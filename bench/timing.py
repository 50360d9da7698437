"""The one way the benchmarks time contenders side by side (bench/__main__.py, bench/chaos.py):
in turn within each repeat, so that the machine's noise falls on all of them alike; medians."""
from __future__ import annotations

import statistics
import time

REPEATS = 7


def interleaved(contenders: dict, repeats: int = REPEATS) -> dict[str, float]:
    """Median wall time per contender, running them in turn within each repeat."""
    times = {k: [] for k in contenders}
    for fn in contenders.values():
        fn()  # warm-up (library loading, JIT-free caches)
    for _ in range(repeats):
        for name, fn in contenders.items():
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}
