"""Reproduce the paper's Sec. 5 simulation (Figs. 1 and 2) with the standalone solver, reproducibly published.

``.venv/bin/python -m validation.paper_figures`` writes what ``exu-floatbeam paper`` writes (the two figures,
the solution and the summary with the run's wall time) to ``results/validation/paper/`` (``--out DIR``:
``DIR/paper/``). ``--publish`` writes the reproducible part of it into the tracked ``validation/out/paper/``:
the two figures and ``summary.json`` without the wall time (printed instead), its floats rounded to
``PUBLISHED_DIGITS`` significant digits; a rerun writes these three files again byte for byte
(tests/test_validation_published.py).
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from exu_floatbeam import paper_scenario
from exu_floatbeam.paper import run_paper, write_paper_outputs
from validation._lib.publish import out_dir, parser, write_files

FIGURES = ("fig1_tracking_errors.png", "fig2_snapshots.png")
PUBLISHED_DIGITS = 6
"""Significant digits of the published summary's floats. The run's tolerance (rtol 1e-8) leaves its peaks and
gaps uncertain in about the eighth digit, and there another CPU's round-off can change them (through the adaptive
step sequence); six digits are the run's result, the rest is noise that would change the tracked file."""
RUN_DEPENDENT = ("wall_time_s",)
"""Summary fields that differ on every run (left out of the published summary)."""


def compute(fast: bool = False) -> dict:
    """The quasi-static paper run, t in [0, 500] (fast: [0, 40]).

    Parameters
    ----------
    fast : bool

    Returns
    -------
    dict
        ``run``: the :class:`exu_floatbeam.paper.PaperRun`.
    """
    return {"run": run_paper(paper_scenario(t_end=40.0 if fast else 500.0))}


def _rounded(value, digits: int = PUBLISHED_DIGITS):
    """``value`` with every float in it rounded to ``digits`` significant digits (dicts and lists walked)."""
    if isinstance(value, dict):
        return {k: _rounded(v, digits) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v, digits) for v in value]
    if isinstance(value, float):
        return float(f"{value:.{digits}g}")
    return value


def published_summary(run) -> dict:
    """The run's summary without the fields that differ on every run, its floats rounded.

    Parameters
    ----------
    run : PaperRun

    Returns
    -------
    dict
    """
    summary = {k: v for k, v in run.summary().items() if k not in RUN_DEPENDENT}
    return _rounded(json.loads(json.dumps(summary, default=float)))     # numpy scalars to floats


def published(result: dict) -> dict[str, bytes]:
    """The files ``--publish`` writes into ``validation/out/`` for :func:`compute`'s ``result``: name -> bytes."""
    run = result["run"]
    with tempfile.TemporaryDirectory(prefix="exu_floatbeam_paper_") as scratch:
        write_paper_outputs(run, scratch)                   # the figures exactly as `exu-floatbeam paper` draws them
        files = {f"paper/{name}": (Path(scratch) / name).read_bytes() for name in FIGURES}
    files["paper/summary.json"] = (json.dumps(published_summary(run), indent=2) + "\n").encode()
    return files


def main(argv=None) -> None:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish``.

    Parameters
    ----------
    argv : list of str, optional
    """
    args = parser(__doc__).parse_args(argv)
    folder = out_dir(args)
    result = compute(fast=args.fast)
    print(result["run"].summary_text())
    if args.publish:
        paths = write_files(published(result), folder)
    else:
        paths = write_paper_outputs(result["run"], folder / "paper")
    print("wrote " + ", ".join(map(str, paths)))


if __name__ == "__main__":
    main()
