"""Command line: ``exu-floatbeam paper [--mode quasi_static|dynamic] [--n N] [--engine galerkin|exudyn|both] [--out DIR]``
and ``exu-floatbeam sweep SPEC.toml [--executor local|dask|mpi] [--workers N] [--resume]``."""

from __future__ import annotations

import argparse
import sys
import time

from .errors import FloatBeamError, ParameterError
from .parameters import MODES, paper_scenario


class ProgressPrinter:
    """Prints ``t`` progress to stderr once a run has taken more than ``delay`` seconds."""

    def __init__(self, t_end: float, *, delay: float = 2.0, stream=None):
        self.t_end, self.delay = t_end, delay
        self.stream = sys.stderr if stream is None else stream
        self.start = time.perf_counter()
        self.next_fraction = 0.1

    def __call__(self, t: float) -> None:
        fraction = t / self.t_end
        if fraction < self.next_fraction:
            return
        elapsed = time.perf_counter() - self.start
        self.next_fraction = (int(fraction * 10) + 1) / 10
        if elapsed >= self.delay:
            print(f"  t = {t:8.2f} / {self.t_end:g} ({100 * fraction:3.0f} %), {elapsed:6.1f} s",
                  file=self.stream, flush=True)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"--n must be an integer >= 1, got {text!r}") from err
    if value < 1:
        raise argparse.ArgumentTypeError(f"--n must be an integer >= 1, got {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="exu-floatbeam", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="reproduce the paper's Sec. 5 simulation (Figs. 1 and 2)")
    paper.add_argument("--mode", choices=MODES, default="quasi_static",
                       help="quasi_static (the paper's Sec. 5) or dynamic (full eq. (9))")
    paper.add_argument("--n", type=_positive_int, default=1, help="mode shapes per field (default 1)")
    paper.add_argument("--engine", choices=("galerkin", "exudyn", "both"), default="galerkin",
                       help="standalone solver, the Exudyn FFRF model (dynamic only), or both with a cross-check")
    paper.add_argument("--out", default="results/paper", help="output folder (default results/paper)")
    _add_sweep(sub)
    return parser


def _add_sweep(sub) -> None:
    """The ``sweep`` subcommand (exu_floatbeam.sweep.cli)."""
    from .sweep.cli import add_parser

    add_parser(sub)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "sweep":
        from .sweep.cli import run as run_sweep

        return run_sweep(args)
    from .paper import cross_check_text, run_paper, write_paper_outputs

    try:
        scenario = paper_scenario(mode=args.mode, n=args.n)
        if args.engine in ("exudyn", "both") and scenario.mode != "dynamic":
            raise ParameterError(f"--engine {args.engine} needs --mode dynamic (the Exudyn FFRF model integrates "
                                 f"the full dynamics), got --mode {args.mode}")
        engines = ("galerkin", "exudyn") if args.engine == "both" else (args.engine,)
        if args.engine == "both":  # a cross-check needs both sides well below its bounds
            scenario = scenario.replace(rtol=min(scenario.rtol, 1e-10), atol=min(scenario.atol, 1e-12))
        runs = []
        for engine in engines:
            print(f"running the paper scenario with engine {engine} ...", file=sys.stderr, flush=True)
            # the cross-check compares the same model: exact closest points at every stage on the Exudyn side
            options = {"closest_points": "stage"} if args.engine == "both" and engine == "exudyn" else {}
            runs.append(run_paper(scenario, engine=engine, progress=ProgressPrinter(scenario.t_end), **options))
        paths = write_paper_outputs(runs[0], args.out, cross_check=runs[1] if len(runs) == 2 else None)
    except FloatBeamError as err:
        print(f"exu-floatbeam: error: {err}", file=sys.stderr)
        return 2
    for run in runs:
        print(run.summary_text())
    if len(runs) == 2:
        print(cross_check_text(runs[0].solution, runs[1].solution))
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
