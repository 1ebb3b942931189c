"""Time one engine cycle (run_engine) at the default 0.5° step.

Prints the time per cycle at 0.5°, and two ratios measured in the same process:
against the same cycle at 1° (the cost should scale about linearly with the
number of steps) and against a plain-Python loop that only evaluates the
first-law recurrence (Eq. 6) over the same grid (the floor set by the
sequential recurrence). Run: ``python benchmarks/bench_engine.py``.
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

from balancecam.engine.model import run_engine
from balancecam.problem import load_problem

ROOT = Path(__file__).resolve().parents[1]


def best_of(fn, repeat=15):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def plain_recurrence(n, gamma=1.3):
    """Eq. 6 alone over 2n steps in plain Python (no heat terms): the baseline."""
    v = [1.7e-5 + 1.2e-4 * 0.5 * (1 - math.cos(2 * math.pi * i / n)) for i in range(n)]
    g = (gamma + 1) / (gamma - 1)
    p = 1e5
    for k in range(1, 2 * n + 1):
        i, j = k % n, (k - 1) % n
        p = p * (g * v[j] - v[i]) / (g * v[i] - v[j])
    return p


def main():
    eng = load_problem(ROOT / "problems/gx120_idle.toml").engine
    coarse = dataclasses.replace(eng, crank_step_deg=1.0)
    run_engine(eng)  # warm up imports and caches
    t05 = best_of(lambda: run_engine(eng))
    t10 = best_of(lambda: run_engine(coarse))
    n = int(round(720 / 0.5))
    tloop = best_of(lambda: plain_recurrence(n))
    print(f"run_engine gx120_idle, 0.5° step ({n} points): {1e3 * t05:.2f} ms per cycle")
    print(f"  same cycle at 1° ({n // 2} points):          {1e3 * t10:.2f} ms  (ratio 0.5°/1° = {t05 / t10:.2f})")
    print(f"  plain-Python Eq. 6 loop, {2 * n} steps:      {1e3 * tloop:.2f} ms  (ratio model/loop = {t05 / tloop:.2f})")


if __name__ == "__main__":
    main()
