"""Gain map of the paper scenario: the head's position and velocity gains vs the peak tracking errors.

Every other setting is the paper's (quasi-static, n = 1, speed 0.03, t in [0, 500],
angle and shape gains 3, 4, 10). The map is one :func:`exu_floatbeam.sweep` over
the grid of the two gains of (10a) on the local process pool.

``.venv/bin/python -m validation.gain_map [--workers N] [--resume] [--publish]`` writes
``gain_map/gain_map.csv`` (the CSV export of the sweep's run records in ``gain_map/gain_map.runs``),
``gain_map/gain_map.png`` and ``gain_map.md`` into ``results/validation`` (``--publish``:
``validation/out``).
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.sweeps import save_figure
from validation._lib.publish import out_dir, parser, report

POSITION = "gains.position_gain"
VELOCITY = "gains.velocity_gain"
POSITION_GAINS = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0]     # kappa_d; the paper's 2.0 is on the grid
VELOCITY_GAINS = [0.75, 1.5, 3.0, 6.0, 12.0, 24.0]   # kappa_bar_d; the paper's 3.0 is on the grid
METRICS = ("peak_error_before", "peak_error_after", "late_position_error", "run_time")
PAPER_GAINS = (2.0, 3.0)
PANELS = (("peak_error_before_e1", "(a) peak |e1| before the change (start transient)"),
          ("peak_error_after_e2", "(b) peak |e2| after the change of curvature"),
          ("peak_error_after_angle", "(c) peak |angle error| after the change"))


def compute(fast: bool = False, *, out=None, workers: int | None = None, resume: bool = False) -> dict:
    """Run the gain map (fast: a 2 x 2 grid, speed 0.25 so that the change of curvature comes at t = 40 of 50).

    Parameters
    ----------
    fast : bool
        The smoke-test version.
    out : str or Path, optional
        The sweep's result file; default a temporary file (removed again).
    workers : int, optional
        Local pool size (default: the CPUs).
    resume : bool
        Continue ``out`` if it exists.

    Returns
    -------
    dict
        ``result`` (SweepResult), ``position_gains``, ``velocity_gains`` (lists), ``t_end``, ``wall_time`` [s],
        ``csv`` and ``sidecar`` (the bytes of the CSV export and of the sweep's plan ``sweep.json``).
    """
    kp = POSITION_GAINS[1:3] if fast else POSITION_GAINS
    kv = VELOCITY_GAINS[1:3] if fast else VELOCITY_GAINS
    t_end = 50.0 if fast else 500.0
    base = fb.paper_scenario(t_end=t_end, speed=0.25) if fast else fb.paper_scenario()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(out) if out is not None else Path(tmp) / "gain_map.csv"
        start = time.perf_counter()
        result = fb.sweep(base, fb.grid(**{POSITION: kp, VELOCITY: kv}), METRICS, out=path, workers=workers,
                          resume=resume, progress="line")
        wall = time.perf_counter() - start
        csv_bytes = path.read_bytes()
        sidecar = (fb.sweeps.run_folder(path) / "sweep.json").read_bytes()
    return {"result": result, "position_gains": kp, "velocity_gains": kv, "t_end": t_end, "speed": base.speed,
            "wall_time": wall,
            "csv": csv_bytes, "sidecar": sidecar}


def figure(r: dict):
    """The three heat maps of :func:`compute`'s result ``r`` side by side."""
    from matplotlib.figure import Figure

    n = len(r["position_gains"])
    fig = Figure(figsize=(4.6 * len(PANELS) + 1.0, 0.6 * n + 2.2), layout="constrained")
    for ax, (column, title) in zip(fig.subplots(1, len(PANELS)), PANELS):
        r["result"].heatmap(POSITION, VELOCITY, column, ax=ax, title=title)
        ax.set_xlabel("position gain kappa_d")
        ax.set_ylabel("velocity gain kappa_bar_d")
    fig.suptitle(f"Paper scenario (quasi-static, n = 1, speed {r['speed']:g}, t in [0, {r['t_end']:g}]): tracking "
                 f"errors vs the head "
                 f"gains of (10a); the paper's gains are 2, 3", fontsize=10)
    return fig


def _table(r: dict, column: str) -> list[str]:
    _, _, values = r["result"].grid_values(POSITION, VELOCITY, column)
    lines = ["| kappa_bar_d \\ kappa_d | " + " | ".join(f"{k:g}" for k in r["position_gains"]) + " |",
             "|---|" + "---|" * len(r["position_gains"])]
    for kv, row in zip(r["velocity_gains"], values):
        lines.append(f"| {kv:g} | " + " | ".join("failed" if np.isnan(v) else f"{v:.2e}" for v in row) + " |")
    return lines


def markdown(r: dict) -> str:
    """The gain map of :func:`compute`'s result ``r`` as markdown tables."""
    res = r["result"]
    c = res.counts()
    run_time = res.column("run_time_s")
    lines = [f"# Gain map of the paper scenario (speed {r['speed']:g}, t in [0, {r['t_end']:g}], quasi-static, "
             f"n = 1)", "",
             f"One `exu_floatbeam.sweep` over {len(res)} points ({c['ok']} ok, {c['failed']} failed, "
             f"{c['crashed']} crashed): position gain kappa_d x velocity gain kappa_bar_d of the head PD force "
             f"(10a); angle, angular velocity and shape gains as in the paper (3, 4, 10). "
             f"Result file: `validation/out/gain_map/gain_map.csv`; figure: `gain_map/gain_map.png`.", ""]
    for column, title in PANELS:
        lines += [f"## {title[4:]} (`{column}`)", ""] + _table(r, column) + [""]
    paper = res.select({POSITION: PAPER_GAINS[0], VELOCITY: PAPER_GAINS[1]}, ok_only=True)
    if paper.any():
        i = int(np.flatnonzero(paper)[0])
        lines += [f"At the paper's gains ({PAPER_GAINS[0]:g}, {PAPER_GAINS[1]:g}): peak |e1| before "
                  f"{res.column('peak_error_before_e1')[i]:.2e}, peak |e2| and |angle| after "
                  f"{res.column('peak_error_after_e2')[i]:.2e} and {res.column('peak_error_after_angle')[i]:.2e} "
                  f"(the README's paper run).", ""]
    for column, title in PANELS:
        values = res.column(column)
        if not np.isfinite(values).any():
            continue
        k = int(np.nanargmin(values))
        kp, kv = res.column(POSITION)[k], res.column(VELOCITY)[k]
        edge = kp in (min(r["position_gains"]), max(r["position_gains"])) or kv in (
            min(r["velocity_gains"]), max(r["velocity_gains"]))
        lines.append(f"- smallest {title[4:]}: {values[k]:.2e} at kappa_d = {kp:g}, kappa_bar_d = {kv:g}"
                     + (" (on the edge of the grid)" if edge else ""))
    lines.append("")
    lines += [f"Run time per point {np.nanmin(run_time):.2f} to {np.nanmax(run_time):.2f} s (median "
              f"{np.nanmedian(run_time):.2f} s); the whole sweep took {r['wall_time']:.1f} s.", ""]
    return "\n".join(lines)


def main(argv=None) -> None:
    p = parser(__doc__)
    p.add_argument("--workers", type=int, default=None, help="local pool size (default: the CPUs)")
    p.add_argument("--resume", action="store_true", help="continue the result file gain_map/gain_map.csv")
    args = p.parse_args(argv)
    root = out_dir(args)
    folder = root / "gain_map"
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "gain_map.csv"
    if not args.resume:
        shutil.rmtree(fb.sweeps.run_folder(out), ignore_errors=True)   # start over: the run records go
        for old in (out, out.with_suffix(".parquet")):
            old.unlink(missing_ok=True)
    r = compute(fast=args.fast, out=out, workers=args.workers, resume=args.resume)
    png = save_figure(figure(r), folder / "gain_map.png")
    print(f"wrote {out}, {png}")
    report({"gain_map.md": markdown(r)}, root)


if __name__ == "__main__":
    main()
