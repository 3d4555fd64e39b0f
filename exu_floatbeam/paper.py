"""The paper's Sec. 5 simulation: run it, summarize it, write its figures and data."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ._io import atomic_write_bytes, check_output_folder
from .analysis import Conformity, PeakErrors, ShapeAdaptation, agreement, conformity, peak_errors, shape_adaptation
from .results import Solution
from .scenario import Scenario, paper_scenario
from .simulation import simulate

SNAPSHOT_TIMES = (0.0, 200.0, 320.0, 500.0)
ZOOM_TIME = 310.0


@dataclass(frozen=True)
class PaperRun:
    """One run of the paper scenario with its Fig. 1/2 summary figures."""

    solution: Solution
    peaks: PeakErrors
    shape: ShapeAdaptation
    wall_time: float
    conformity: Conformity | None = None

    def summary(self) -> dict:
        """JSON-serializable summary (errors, shape adaptation, run time).

        Returns
        -------
        dict
        """
        sc = self.solution.scenario
        p, s = self.peaks, self.shape
        return {
            "engine": self.solution.engine, "deformation": sc.deformation.name, "n_modes": sc.n_modes,
            "speed": sc.speed, "t_end": sc.t_end,
            "change_of_curvature_time": p.t_split,
            "peak_error_before": {"e1": p.before[0], "e2": p.before[1], "angle": p.before[2]},
            "peak_error_before_after_start_transient": {
                "t_from": p.t_settle, "e1": p.before_settled[0], "e2": p.before_settled[1],
                "angle": p.before_settled[2]},
            "peak_error_after": {"e1": p.after[0], "e2": p.after[1], "angle": p.after[2]},
            "shape_adaptation": {"t": s.t, "mean_curvature_axis": s.axis_curvature,
                                 "mean_curvature_substrate": s.substrate_curvature,
                                 "rms_gap_deformed": s.rms_gap_deformed, "rms_gap_undeformed": s.rms_gap_undeformed},
            "controller": sc.controller_options(),
            **({"conformity": self.conformity.to_dict()} if self.conformity is not None else {}),
            "wall_time_s": self.wall_time,
        }

    def summary_text(self) -> str:
        """The summary as printed lines.

        Returns
        -------
        str
        """
        d = self.summary()
        p, s = self.peaks, self.shape
        lines = [
            f"paper scenario: engine {d['engine']}, {d['deformation']}, n = {d['n_modes']}, speed = {d['speed']:g}, "
            f"t in [0, {d['t_end']:g}]",
            f"change of curvature at t = {p.t_split:.2f}",
            "peak |tracking error|          e1          e2       angle",
            "  before (whole)        " + " ".join(f"{v:11.3e}" for v in p.before),
            f"  before (t >= {p.t_settle:g})      " + " ".join(f"{v:11.3e}" for v in p.before_settled),
            "  after                 " + " ".join(f"{v:11.3e}" for v in p.after),
            f"shape adaptation at t = {s.t:g}: mean curvature of the deformed axis {s.axis_curvature:.5f} "
            f"vs substrate {s.substrate_curvature:.5f}",
            f"  RMS gap to the substrate: deformed {s.rms_gap_deformed:.3e}, undeformed {s.rms_gap_undeformed:.3e}",
            *([self.conformity.text()] if self.conformity is not None else []),
            f"run time {self.wall_time:.2f} s",
        ]
        return "\n".join(lines)


def run_paper(scenario: Scenario | None = None, *, engine: str = "galerkin",
              progress: Callable[[float], None] | None = None, **options) -> PaperRun:
    """Simulate the paper scenario (or a variant of it) and evaluate Fig. 1/2 quantities.

    Parameters
    ----------
    scenario : Scenario, optional
        Default :func:`~exu_floatbeam.paper_scenario`.
    engine : {"galerkin", "exudyn"}
    progress : callable, optional
        ``progress(t)`` as the run advances.
    **options
        Engine settings for :func:`exu_floatbeam.simulate`.

    Returns
    -------
    PaperRun
    """
    sc = paper_scenario() if scenario is None else scenario
    start = time.perf_counter()
    sol = simulate(sc, engine, progress=progress, **options)
    wall = time.perf_counter() - start
    breaks = sc.breakpoint_times()
    t_split = breaks[0] if breaks else 0.5 * sc.t_end
    zoom = min(ZOOM_TIME, sc.t_end)
    return PaperRun(solution=sol, peaks=peak_errors(sol, t_split, t_settle=min(50.0, 0.5 * t_split)),
                    shape=shape_adaptation(sol, zoom), wall_time=wall,
                    conformity=conformity(sol, zoom, window=(min(50.0, 0.5 * t_split), min(330.0, sc.t_end))))



CROSS_CHECK_BOUNDS = dict(head=1e-6, theta=1e-6, modal=1e-5)   # each modal coordinate's difference over its peak


def cross_check_within(a: Solution, b: Solution) -> bool:
    """True when two engines' solutions of one scenario agree within :data:`CROSS_CHECK_BOUNDS`.

    Parameters
    ----------
    a, b : Solution

    Returns
    -------
    bool
    """
    return agreement(a, b).within(**CROSS_CHECK_BOUNDS)


def cross_check_text(a: Solution, b: Solution) -> str:
    """Maximum differences between two engines' solutions of one scenario.

    Parameters
    ----------
    a, b : Solution

    Returns
    -------
    str
    """
    agree = agreement(a, b)
    bounds = ", ".join(f"{v:.0e}".replace("e-0", "e-") for v in CROSS_CHECK_BOUNDS.values())
    within = agree.within(**CROSS_CHECK_BOUNDS)
    text = (f"cross-check {a.engine} vs {b.engine}: max |d head| {agree.head:.3e}, max |d theta| {agree.theta:.3e}, "
            f"max |d q| / peak {agree.modal:.3e} (bounds {bounds}: {'within' if within else 'NOT within'})")
    extrapolated = [s for s in (a, b) if s.info.details.get("accuracy_requested")]
    if not within and extrapolated:    # why: the implicit engine's accuracy is absolute, the modal bound relative
        d = extrapolated[0].info.details
        text += (f"\n  why: the {extrapolated[0].engine} run is generalized-alpha extrapolated to the absolute "
                 f"accuracy {d['accuracy_requested']:.0e} of the coordinates (its estimate "
                 f"{d['accuracy_estimate']:.1e}, {'met' if d['accuracy_met'] else 'NOT met'}); the modal bound is "
                 f"relative to each coordinate's peak, and the largest absolute modal difference is "
                 f"{agree.modal_absolute:.2e}")
    return text


def write_paper_outputs(run: PaperRun, out_dir, cross_check: PaperRun | None = None) -> list[Path]:
    """Write Fig. 1, Fig. 2, the solution and the summary into ``out_dir``.

    With ``cross_check`` (a run of another engine) also its solution, the
    cross-check plot and the differences. Everything is rendered in memory
    first; each file is then written atomically, so a failure leaves no
    half-written file behind.

    Parameters
    ----------
    run : PaperRun
    out_dir : str or os.PathLike
        Created if missing.
    cross_check : PaperRun, optional

    Returns
    -------
    list of pathlib.Path
    """
    from .plotting import figure_bytes, plot_cross_check, plot_snapshots, plot_tracking_errors

    sol = run.solution
    times = tuple(t for t in SNAPSHOT_TIMES if t <= sol.t[-1])
    contents = {
        "fig1_tracking_errors.png": figure_bytes(plot_tracking_errors(sol)),
        "fig2_snapshots.png": figure_bytes(plot_snapshots(sol, times=times, zoom_time=run.shape.t)),
        "solution.npz": sol.to_bytes(),
        "summary.json": (json.dumps(run.summary(), indent=2, default=float) + "\n").encode(),
    }
    if cross_check is not None:
        other = cross_check.solution
        agree = agreement(sol, other)
        contents[f"solution_{other.engine}.npz"] = other.to_bytes()
        contents["crosscheck.png"] = figure_bytes(plot_cross_check(sol, other))
        contents["crosscheck.json"] = (json.dumps({"engines": [sol.engine, other.engine], **agree.__dict__,
                                                   "wall_time_s": [run.wall_time, cross_check.wall_time]},
                                                  indent=2) + "\n").encode()
    out = check_output_folder(out_dir)
    return [atomic_write_bytes(out / name, data) for name, data in contents.items()]
