"""The command line: ``exu-floatbeam paper`` reproduces the paper's simulation (Figs. 1 and 2),
``exu-floatbeam sweep SPEC.toml`` runs a parameter study (:mod:`exu_floatbeam.sweeps`)."""

from __future__ import annotations

import argparse
import sys
import time

from .errors import FloatBeamError, ParameterError

DESCRIPTION = """Floating Timoshenko beam (slender snake robot) for the Exudyn multibody library.

  exu-floatbeam paper [--deformation quasi_static|dynamic] [--n-modes N]
                      [--engine galerkin|exudyn|both] [--controller paper|conforming] [--out DIR]
                      [--animate FILE.gif|FILE.mp4]
  exu-floatbeam sweep SPEC.toml [--executor local|dask|mpi] [--workers N] [--resume]
  exu-floatbeam run SCENARIO.json [--engine galerkin|exudyn] --out RUN.npz
  exu-floatbeam warm-up
"""


class ProgressPrinter:
    """Prints the run's progress in ``t`` to stderr, a line per tenth of ``t_end``, as the integration advances.

    The clock starts at the first call, when the integrator has taken its first output step: what comes before
    it (building the model, compiling the kernels on a first run) is no progress of the run. Lines are printed
    once the run has taken more than ``delay`` seconds since then, with the time spent and an estimate of the
    time left; a short run prints none. The last ``t`` is remembered (for the interrupt message).

    Parameters
    ----------
    t_end : float
        The run's end time.
    delay : float
        Seconds of the run before the first line.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, t_end: float, *, delay: float = 2.0, stream=None):
        self.t_end, self.delay = t_end, delay
        self.stream = sys.stderr if stream is None else stream
        self.start: float | None = None
        self.t_first = 0.0
        self.next_fraction = 0.1
        self.t = 0.0

    def __call__(self, t: float) -> None:
        now = time.perf_counter()
        if self.start is None:
            self.start, self.t_first = now, t
        self.t = max(self.t, t)
        fraction = t / self.t_end
        if fraction < self.next_fraction:
            return
        self.next_fraction = (int(fraction * 10) + 1) / 10
        elapsed = now - self.start
        if elapsed >= self.delay:
            done = (t - self.t_first) / max(self.t_end - self.t_first, 1e-300)
            left = elapsed * (1.0 - done) / done if done > 0.0 else float("nan")
            print(f"  t = {t:8.2f} / {self.t_end:g} ({100 * fraction:3.0f} %), {elapsed:6.1f} s, about "
                  f"{left:.0f} s left", file=self.stream, flush=True)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from err
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def _folder(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("must name a folder, got an empty string (use --out . for this folder)")
    return text


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``exu-floatbeam``.

    Returns
    -------
    argparse.ArgumentParser
    """
    from . import __version__
    from .model.deformation import Deformation

    parser = argparse.ArgumentParser(prog="exu-floatbeam", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"exu-floatbeam {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="reproduce the paper's Sec. 5 simulation (Figs. 1 and 2)")
    paper.add_argument("--deformation", "--mode", dest="deformation", choices=Deformation.names(),
                       default="quasi_static",
                       help="quasi_static (the paper's Sec. 5) or dynamic (full eq. (9)); --mode is the old name")
    paper.add_argument("--n-modes", "--n", dest="n_modes", type=_positive_int, default=None,
                       help="mode shapes per field, 1 to 16 (default 1, with --controller conforming 2); --n is "
                            "the old name")
    paper.add_argument("--engine", choices=("galerkin", "exudyn", "both"), default="galerkin",
                       help="standalone solver, the Exudyn FFRF model (dynamic only), or both with a cross-check")
    paper.add_argument("--controller", choices=("paper", "conforming"), default="paper",
                       help="paper: the paper's laws; conforming: also the conforming controller (mean-axis target, "
                            "curvature feedforward and field, springs on the frame; docs/model.md), its figures "
                            "in OUT/conforming and both side by side in OUT/fig3_conforming.png")
    paper.add_argument("--out", default="results/paper", type=_folder, help="output folder (default results/paper)")
    paper.add_argument("--animate", metavar="FILE", default=None,
                       help="also write an animation of the run (the body on the substrate over time with its "
                            "target): FILE.gif (ffmpeg if present, else Pillow) or FILE.mp4 (needs ffmpeg)")
    from .sweeps.cli import add_parser  # the sweep subcommand
    add_parser(sub)
    run = sub.add_parser("run", help="run a Scenario from a JSON file (Scenario.to_dict(), e.g. with gravity, "
                                     "contact, plane_friction) and save its Solution")
    run.add_argument("scenario", help="JSON file of Scenario fields (missing fields take their defaults)")
    run.add_argument("--engine", choices=("galerkin", "exudyn"), default="galerkin")
    run.add_argument("--out", required=True, help="the Solution file to write (.npz)")
    sub.add_parser("warm-up", help="compile both engines' numba kernels once (make runs it after "
                                   "installing; later runs load them in about a second)")
    return parser


def main(argv=None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : list of str, optional
        Default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success, 1 when ``paper --engine both`` finds the engines' cross-check outside its bounds, 2 for bad
        input or a failed run or write, 130 when interrupted.
    """
    args = build_parser().parse_args(argv)
    if args.command == "sweep":
        from .sweeps.cli import run as run_sweep
        return run_sweep(args)
    if args.command == "warm-up":
        from .exudyn_model.warm_up import warm_up as warm_up_exudyn
        from .galerkin.warm_up import warm_up
        warm_up()
        warm_up_exudyn()
        return 0
    if args.command == "run":
        try:
            return _run(args)
        except KeyboardInterrupt:
            print("exu-floatbeam: interrupted", file=sys.stderr)
            return 130
        except (FloatBeamError, OSError) as err:
            print(f"exu-floatbeam: error: {err}", file=sys.stderr)
            return 2
    import matplotlib
    matplotlib.use("Agg")   # the command line draws into files only
    current: dict = {}    # the running job's ProgressPrinter, for the interrupt message
    made = _missing_folders(args.out)
    if args.animate is not None:
        from pathlib import Path
        made += _missing_folders(Path(args.animate).parent)
    try:
        return _paper(args, current)
    except KeyboardInterrupt:
        progress = current.get("progress")
        where = f" at t = {progress.t:.6g}" if progress is not None else ""
        print(f"exu-floatbeam: interrupted{where}", file=sys.stderr)
        _remove_empty(made)
        return 130
    except (FloatBeamError, OSError) as err:
        print(f"exu-floatbeam: error: {err}", file=sys.stderr)
        _remove_empty(made)
        return 2


def _missing_folders(folder) -> list:
    """``folder`` and those of its parents that do not exist yet (innermost first): what a run would create."""
    from pathlib import Path

    missing, path = [], Path(folder).absolute()
    while not path.exists() and path != path.parent:
        missing.append(path)
        path = path.parent
    return missing


def _remove_empty(folders) -> None:
    """Remove the folders a failed or interrupted run created, if they are (still) empty, innermost first."""
    for folder in folders:
        for inner in (folder / "conforming", folder):
            try:
                inner.rmdir()
            except OSError:       # not there, not empty, or not ours to remove
                pass


def _paper(args, current: dict) -> int:
    from ._io import check_output_folder
    from .scenario import conforming_scenario, paper_scenario

    scenario = paper_scenario(deformation=args.deformation, n_modes=args.n_modes or 1)
    if args.engine in ("exudyn", "both") and not scenario.deformation.inertia:
        raise ParameterError(f"--engine {args.engine} needs --deformation dynamic (the Exudyn FFRF model "
                             f"integrates the full dynamics), got --deformation {args.deformation}")
    movie = _animation_target(args.animate)   # the animation file, the output folder: before the run
    out = check_output_folder(args.out)
    runs = _paper_runs(args, scenario, "paper", out, current)
    if args.controller == "conforming":
        from ._io import atomic_write_bytes
        from .plotting import figure_bytes, plot_conformity_comparison

        conforming = conforming_scenario(deformation=args.deformation, n_modes=args.n_modes or 2)
        other = _paper_runs(args, conforming, "conforming", check_output_folder(out / "conforming"), current)
        t = min(310.0, conforming.t_end)
        fig = plot_conformity_comparison([runs[0].solution, other[0].solution],
                                         [f"paper's controller, n = {scenario.n_modes}",
                                          f"conforming, n = {conforming.n_modes}+1"], t)
        print(f"wrote {atomic_write_bytes(out / 'fig3_conforming.png', figure_bytes(fig))}")
    if movie is not None:
        print(f"wrote {runs[0].solution.animate(movie)}")
    if current.get("cross_check_failed"):
        print("exu-floatbeam: the cross-check is NOT within its bounds (above)", file=sys.stderr)
        return CROSS_CHECK_FAILED
    return 0


# --engine both: the C++-side shape feedback's window tolerance of the cross-check (the default's 1e-7 in the
# generalized forces moves the modal coordinates by ~3e-8; 1e-9 keeps the hold as exact as per-stage closest
# points at a tenth of their cost, docs/performance.md)
CROSS_CHECK_HOLD_TOLERANCE = 1e-9
CROSS_CHECK_FAILED = 1


def _animation_target(name):
    """The ``--animate`` file as a Path, checked (format, writer, folder) before the run; None without it."""
    if name is None:
        return None
    from pathlib import Path

    from ._io import check_output_folder
    from .plotting_animation import writer_for

    path = Path(name)
    writer_for(path, 20.0)
    check_output_folder(path.parent)
    return path


def _paper_runs(args, scenario, label: str, out, current: dict) -> list:
    """Run ``scenario`` with the engine(s) of ``args``, write its outputs to ``out`` and print its summary."""
    from .paper import cross_check_text, cross_check_within, run_paper, write_paper_outputs

    engines = ("galerkin", "exudyn") if args.engine == "both" else (args.engine,)
    if args.engine == "both":  # a cross-check needs both sides well below its bounds
        scenario = scenario.replace(rtol=min(scenario.rtol or 1e-8, 1e-10), atol=min(scenario.atol or 1e-10, 1e-12))
        print(f"cross-check: both engines at tight tolerances (standalone rtol {scenario.rtol:g}, atol "
              f"{scenario.atol:g}; Exudyn's absolute tolerance {min(scenario.rtol, scenario.atol):g}, its C++-side "
              f"shape feedback held to {CROSS_CHECK_HOLD_TOLERANCE:g}), so that their differences lie far below "
              f"the bounds: each run costs more than at its engine's defaults", file=sys.stderr, flush=True)
    runs = []
    for engine in engines:
        if engine == "galerkin":            # compile (once per install) before the run and its progress lines
            from .galerkin.warm_up import warm_up
            warm_up([scenario.replace(t_end=min(scenario.t_end, 1.0))])
        print(f"running the paper scenario ({label} controller) with engine {engine} ...", file=sys.stderr,
              flush=True)
        # the cross-check compares the same model at tight tolerances: Exudyn's tolerance follows the scenario's
        # (absolute: the conforming run's smallest modal peaks, ~1e-7, need its 1e-12)
        options = {"hold_tolerance": CROSS_CHECK_HOLD_TOLERANCE} if args.engine == "both" and engine == "exudyn" \
            else {}
        current["progress"] = ProgressPrinter(scenario.t_end)
        runs.append(run_paper(scenario, engine=engine, progress=current["progress"], **options))
    paths = write_paper_outputs(runs[0], out, cross_check=runs[1] if len(runs) == 2 else None)
    for run in runs:
        print(run.summary_text())
    if len(runs) == 2:
        print(cross_check_text(runs[0].solution, runs[1].solution))
        print(f"run times: {runs[0].solution.engine} {runs[0].wall_time:.2f} s, {runs[1].solution.engine} "
              f"{runs[1].wall_time:.2f} s")
        current["cross_check_failed"] = current.get("cross_check_failed", False) or \
            not cross_check_within(runs[0].solution, runs[1].solution)
    print("wrote " + ", ".join(str(p) for p in paths))
    return runs


def _run(args) -> int:
    """``exu-floatbeam run``: a Scenario from JSON, simulated and saved."""
    import json
    from pathlib import Path

    from .scenario import Scenario
    from .simulation import simulate

    out = Path(args.out)
    if out.suffix != ".npz":
        raise ParameterError(f"--out must end in .npz, got {args.out!r}")
    try:
        data = json.loads(Path(args.scenario).read_text())
    except json.JSONDecodeError as err:
        raise ParameterError(f"{args.scenario!r} is not a JSON file of Scenario fields: {err}") from err
    scenario = Scenario.from_dict(data)
    progress = ProgressPrinter(scenario.t_end)
    solution = simulate(scenario, args.engine, progress=progress)
    solution.save(out)
    line = f"{args.engine}: t = {solution.t[-1]:g}, head {solution.head[-1].round(6).tolist()}"
    if "contact_total_force" in solution.outputs:
        line += f", contact force {solution.outputs['contact_total_force'][-1].round(6).tolist()}"
    print(f"{line}; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
