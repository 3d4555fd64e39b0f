"""Write the regression reference of the paper scenario (quasi-static n = 1 and dynamic n = 2, shortened).

    python tests/regression/make_reference.py

Records the package, numpy, scipy and Python versions and the date next to the arrays.
Re-run it only for an intended change of the numbers, and say why in the commit.
"""

from __future__ import annotations

import datetime
import json
import platform
import sys
from pathlib import Path

import numpy as np
import scipy

import exu_floatbeam as fb
from exu_floatbeam._io import atomic_write_bytes

DATA = Path(__file__).resolve().parent / "data"
CASES = {
    "paper_quasi_static_n1": dict(),
    "paper_dynamic_n2_offset": dict(deformation="dynamic", n_modes=2, t_end=60.0, initial_head_offset=(0.0, 0.05),
                                    initial_angle_offset=0.05),
}
# The tolerances the stored data were made with (then the Scenario defaults; the numpy backend, BDF for the
# quasi-static case). Pinned so that a change of the defaults leaves the regression test guarding the model;
# the runs take today's default method and backend, which agree with the stored arrays well inside the test's
# tolerances.
TOLERANCES = dict(rtol=1e-8, atol=1e-10)


def run(name: str) -> fb.Solution:
    return fb.simulate(fb.paper_scenario(**TOLERANCES, **CASES[name]))


def main() -> None:
    DATA.mkdir(exist_ok=True)
    meta = {"created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "exu_floatbeam": fb.__version__, "numpy": np.__version__, "scipy": scipy.__version__,
            "python": platform.python_version(), "cases": {k: repr(v) for k, v in CASES.items()}}
    for name in CASES:
        path = run(name).save(DATA / f"{name}.npz")
        print(f"wrote {path}")
    atomic_write_bytes(DATA / "versions.json", (json.dumps(meta, indent=2) + "\n").encode())


if __name__ == "__main__":
    sys.exit(main())
