"""Benchmark harness: each benchmark times a candidate and a baseline in the same process and
reports the ratio, so figures from different machines stay comparable."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable


@dataclasses.dataclass(frozen=True)
class Measurement:
    name: str
    figure: str  # the candidate's own figure, e.g. "1.2e7 cycles/s"
    baseline: str  # what it is compared with
    ratio: float  # candidate throughput / baseline throughput


def best_seconds(action: Callable[[], object], repeats: int = 5) -> float:
    """Shortest wall time of ``repeats`` calls (the least disturbed one)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return min(times)
