"""Cost of the closest-point queries of the substrate curves (what the shape feedback pays per evaluation).

For 30 points near each curve it prints the time per ``closest`` call: the closed form of the paper's path, the
general search (k-d tree and clipped Newton steps) of the same path, a circular arc and a spline.

    .venv/bin/python bench/bench_substrate.py
"""

from __future__ import annotations

import dataclasses
import os
import timeit

import numpy as np

import exu_floatbeam as fb


@dataclasses.dataclass(frozen=True)
class _GeneralPaperPath(fb.PaperPath):
    """The paper's path through the general search (no closed form)."""

    def closest(self, points):
        return fb.Curve.closest(self, points)


def per_call_us(curve, points, number=200) -> float:
    return min(timeit.repeat(lambda: curve.closest(points), number=number, repeat=5)) / number * 1e6


def main() -> None:
    print(f"machine load (1 min): {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    x = np.linspace(0.0, 12.0, 25)
    curves = {"PaperPath (closed form)": fb.PaperPath(), "PaperPath (general search)": _GeneralPaperPath(),
              "CircularArc": fb.CircularArc((0.0, 0.0), 3.0, 0.0, 2.5),
              "SplineCurve (25 points)": fb.SplineCurve(np.column_stack([x, np.sin(x)]))}
    for name, curve in curves.items():
        s = np.linspace(curve.s_start + 0.2 * (curve.s_end - curve.s_start), curve.s_end * 0.8, 30)
        points = curve.position(s) + 0.02
        print(f"{name}: closest of 30 points {per_call_us(curve, points):.1f} us per call")


if __name__ == "__main__":
    main()
