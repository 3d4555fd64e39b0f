"""The tracked paper outputs (validation/out/paper/) are what `python -m validation.paper_figures --publish` writes.

A fresh full run is compared with the tracked files. On the machine that published them the files are equal byte
for byte (a rerun reproduces them: tests/test_validation_smoke.py::test_paper_figures_fast). What may differ on
another CPU, and only that: the summary's floats by one unit in their last published digit (round-off moves the
adaptive run's results in about the eighth digit, which can cross a rounding boundary of the sixth), and figure
pixels by a few levels of their 8-bit colour where a line's anti-aliased edge moved by that round-off.
"""
import io
import json

import numpy as np
import pytest
from matplotlib.image import imread

from validation import paper_figures
from validation._lib.publish import OUT


def _same_summary(tracked, fresh, rel: float, where: str = "summary") -> None:
    """Same fields and the same strings, ints and booleans; floats equal to ``rel``."""
    assert type(tracked) is type(fresh), where
    if isinstance(tracked, dict):
        assert list(tracked) == list(fresh), where
        for key in tracked:
            _same_summary(tracked[key], fresh[key], rel, f"{where}.{key}")
    elif isinstance(tracked, list):
        assert len(tracked) == len(fresh), where
        for k, (a, b) in enumerate(zip(tracked, fresh)):
            _same_summary(a, b, rel, f"{where}[{k}]")
    elif isinstance(tracked, float):
        assert tracked == pytest.approx(fresh, rel=rel, abs=1e-300), where
    else:
        assert tracked == fresh, where


@pytest.fixture(scope="module")
def fresh():
    return paper_figures, paper_figures.published(paper_figures.compute())


def test_the_tracked_summary_is_a_rerun(fresh):
    mod, files = fresh
    tracked = OUT / "paper"
    assert sorted(p.name for p in tracked.iterdir()) == sorted(name.split("/")[1] for name in files)
    # one unit in the last of PUBLISHED_DIGITS significant digits, relative to the value
    _same_summary(json.loads((tracked / "summary.json").read_text()), json.loads(files["paper/summary.json"]),
                  rel=10.0 ** (1 - mod.PUBLISHED_DIGITS))


@pytest.mark.parametrize("name", ["fig1_tracking_errors.png", "fig2_snapshots.png"])
def test_the_tracked_figures_are_a_rerun(fresh, name):
    _, files = fresh
    tracked, again = (imread(io.BytesIO(data), format="png")
                      for data in ((OUT / "paper" / name).read_bytes(), files[f"paper/{name}"]))
    assert tracked.shape == again.shape
    # Measured: Fig. 1 drawn from data 1e-8 apart (before and after a change of the integrator) differs in 39
    # pixels by at most 2 of 255 levels. A changed drawing (a label, a marker, a line moved by a twentieth of a
    # pixel) changes pixels by tens to hundreds of levels; 8 levels separate the two.
    worst = float(np.abs(tracked - again).max()) * 255.0
    assert worst <= 8.0, f"{name}: pixels differ by up to {worst:.0f} of 255 levels (a stale or changed figure)"
