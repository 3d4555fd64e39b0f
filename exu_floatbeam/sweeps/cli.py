"""The ``sweep`` subcommand: ``exu-floatbeam sweep SPEC.toml [--executor local|dask|mpi] [--workers N] [--resume]``.

Kept apart from :mod:`exu_floatbeam.cli`, which only registers it
(:func:`add_parser`) and hands the parsed arguments over (:func:`run`).
"""

from __future__ import annotations

import argparse
import sys
from contextlib import ExitStack

from ..errors import FloatBeamError

EXECUTORS = ("local", "dask", "mpi")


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
                              description=__doc__.split("\n\n")[0])
    p.add_argument("spec", help="the TOML spec (see docs/sweeps.md)")
    p.add_argument("--executor", choices=EXECUTORS, default="local",
                   help="local process pool (default), dask (a LocalCluster, or --scheduler) or mpi "
                        "(MPIPoolExecutor; start with mpiexec -n N python -m mpi4py.futures ...)")
    p.add_argument("--workers", type=_workers, default=None,
                   help="worker processes (default: the spec's, else the CPUs)")
    p.add_argument("--scheduler", default=None, help="with --executor dask: the address of a running scheduler")
    p.add_argument("--resume", action="store_true", help="continue the spec's result file if it exists")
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
        0 on success, 2 for bad input (a one-line message on stderr), 130 after Ctrl-C.
    """
    from .api import sweep
    from .plotting import save_figure
    from .spec import load_spec

    if args.scheduler and args.executor != "dask":
        print("exu-floatbeam: error: --scheduler needs --executor dask", file=sys.stderr)
        return 2
    try:
        spec = load_spec(args.spec)
        workers = args.workers or spec.workers
        with ExitStack() as stack:
            executor = _executor(stack, args.executor, workers, args.scheduler)
            result = sweep(spec.base, spec.points, spec.metrics, out=spec.out, executor=executor,
                           workers=workers if executor is None else None, engine=spec.engine,
                           engine_options=spec.engine_options or None, resume=args.resume)
        written = []
        for fig_spec in spec.figures:
            options = {k: v for k, v in fig_spec.items() if k not in ("kind", "file", "x", "y", "value")}
            draw = result.heatmap if fig_spec["kind"] == "heatmap" else result.scatter
            written.append(save_figure(draw(fig_spec["x"], fig_spec["y"], fig_spec.get("value"), **options),
                                       fig_spec["file"]))
    except KeyboardInterrupt:
        print("exu-floatbeam: interrupted; the finished runs are kept: rerun with --resume", file=sys.stderr)
        return 130
    except (FloatBeamError, ValueError, ImportError, OSError) as err:
        print(f"exu-floatbeam: error: {err}", file=sys.stderr)
        return 2
    c = result.counts()
    print(f"{len(result)} runs in {spec.out} ({c['ok']} ok, {c['failed']} failed, {c['crashed']} crashed)")
    for path in written:
        print(f"wrote {path}")
    return 0
