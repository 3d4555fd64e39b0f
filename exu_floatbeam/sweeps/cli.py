"""The ``sweep`` subcommand: ``exu-floatbeam sweep SPEC.toml [--executor local|dask|mpi] [--workers N] [--resume]``.

Kept apart from :mod:`exu_floatbeam.cli`, which only registers it
(:func:`add_parser`) and hands the parsed arguments over (:func:`run`).

Exit codes: 0 every run ok; 1 every run failed or crashed; 3 some runs failed or
crashed (the others are ok); 2 bad input (the spec, its engine options, metrics or
figure columns, a result folder of another sweep, a file that cannot be written);
130 interrupted (Ctrl-C; the finished runs are kept).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from contextlib import ExitStack
from typing import Any

from ..errors import FloatBeamError

EXECUTORS = ("local", "dask", "mpi")
ALL_OK, ALL_FAILED, BAD_INPUT, SOME_FAILED, INTERRUPTED = 0, 1, 2, 3, 130


def _setting(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` of ``--set``, the value read as TOML (``t_end=20``, ``gains.shape_gain=5.0``, ``name="x"``)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"--set needs KEY=VALUE (e.g. t_end=20), got {text!r}")
    from .spec import toml_module

    tomllib = toml_module()
    try:
        return key.strip(), tomllib.loads(f"value = {value.strip()}")["value"]
    except tomllib.TOMLDecodeError as err:
        raise argparse.ArgumentTypeError(f"--set {text!r}: the value must be a TOML value (a number, true/false, "
                                         f"a quoted string or a list), got {value!r}") from err


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"--workers must be an integer >= 1, got {text!r}") from err
    if value < 1:
        raise argparse.ArgumentTypeError(f"--workers must be an integer >= 1, got {text!r}")
    return value


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``sweep`` on the main parser's subparsers.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction

    Returns
    -------
    argparse.ArgumentParser
    """
    p = subparsers.add_parser("sweep", help="a parameter study from a TOML spec (resumable; local, dask or MPI)",
                              description=__doc__.split("\n\n")[0],
                              epilog="exit codes: 0 every run ok, 1 every run failed, 3 some runs failed, 2 bad "
                                     "input, 130 interrupted")
    p.add_argument("spec", help="the TOML spec (see docs/sweeps.md)")
    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="local process pool (default), dask (a LocalCluster, or --scheduler) or mpi "
                        "(MPIPoolExecutor; start with mpiexec -n N python -m mpi4py.futures ...)")
    p.add_argument("--workers", type=_workers, default=None,
                   help="worker processes (default: the spec's, else the CPUs)")
    p.add_argument("--scheduler", default=None, help="with --executor dask: the address of a running scheduler")
    p.add_argument("--resume", action="store_true", help="continue the runs recorded for the spec's out file")
    p.add_argument("--set", dest="settings", metavar="KEY=VALUE", type=_setting, action="append", default=[],
                   help="change a field of the base scenario after the spec's [overrides] (repeatable), e.g. "
                        "--set t_end=20 for a short trial of a spec")
    return p


def _executor(stack: ExitStack, kind: str, workers: int | None, scheduler: str | None):
    from ._errors import require
    from .runner import default_workers

    if kind == "local":
        return None
    if kind == "dask":
        dask = require("dask", "--executor dask", "pip install 'exu_floatbeam[dask]'")
        distributed = require("dask.distributed", "--executor dask", "pip install 'exu_floatbeam[dask]'")
        if scheduler:
            client = stack.enter_context(distributed.Client(scheduler))
        else:
            stack.enter_context(dask.config.set({"distributed.worker.profile.enabled": False}))
            cluster = stack.enter_context(distributed.LocalCluster(
                n_workers=workers or default_workers(), threads_per_worker=1, processes=True,
                dashboard_address=None))
            client = stack.enter_context(distributed.Client(cluster))
        return client.get_executor()
    futures = require("mpi4py.futures", "--executor mpi", "pip install 'exu_floatbeam[mpi]'")
    return stack.enter_context(futures.MPIPoolExecutor(max_workers=workers))


def run(args: argparse.Namespace) -> int:
    """Run the ``sweep`` subcommand.

    Parameters
    ----------
    args : argparse.Namespace
        From the parser :func:`add_parser` registered.

    Returns
    -------
    int
        0 when every run is ok, 1 when every run failed or crashed, 3 when some did, 2 for bad input (a
        one-line message on stderr), 130 after Ctrl-C.
    """
    if args.scheduler and args.executor != "dask":
        print("exu-floatbeam: error: --scheduler needs --executor dask", file=sys.stderr)
        return BAD_INPUT
    try:
        spec, result, written = _sweep_spec(args)
    except KeyboardInterrupt:
        print("exu-floatbeam: interrupted; the finished runs are kept: rerun with --resume", file=sys.stderr)
        return INTERRUPTED
    except (FloatBeamError, ValueError, ImportError, OSError) as err:
        print(f"exu-floatbeam: error: {err}", file=sys.stderr)
        return BAD_INPUT
    c = result.counts()
    print(f"{len(result)} runs in {spec.out} ({c['ok']} ok, {c['failed']} failed, {c['crashed']} crashed)")
    for path in written:
        print(f"wrote {path}")
    return _report_failures(result)


def _sweep_spec(args: argparse.Namespace):
    """Read the spec, run its sweep, draw its figures: (spec, SweepResult, figure paths)."""
    from .api import sweep
    from .spec import load_spec

    spec = load_spec(args.spec, overrides=dict(args.settings))
    workers = args.workers or spec.workers
    with ExitStack() as stack:
        executor = _executor(stack, args.executor, workers, args.scheduler)
        result = sweep(spec.base, spec.points, spec.metrics, out=spec.out, executor=executor,
                       workers=workers if executor is None else None, engine=spec.engine,
                       engine_options=spec.engine_options or None, resume=args.resume)
    return spec, result, [_draw(result, fig) for fig in spec.figures]


def _draw(result, fig: dict):
    from .plotting import save_figure

    options = {k: v for k, v in fig.items() if k not in ("kind", "file", "x", "y", "value")}
    draw = result.heatmap if fig["kind"] == "heatmap" else result.scatter
    return save_figure(draw(fig["x"], fig["y"], fig.get("value"), **options), fig["file"])


def _report_failures(result) -> int:
    """Say on stderr how many runs failed and why (the commonest errors); the exit code for that."""
    bad = result.column("status") != "ok"
    if not bad.any():
        return ALL_OK
    errors = Counter(result.column("error")[bad].tolist()).most_common(3)
    every = bool(bad.all())
    which = "every run" if every else f"{int(bad.sum())} of {len(result)} runs"
    print(f"exu-floatbeam: {which} failed or crashed; the commonest errors:", file=sys.stderr)
    for text, count in errors:
        print(f"  {count} x {text}", file=sys.stderr)
    return ALL_FAILED if every else SOME_FAILED
