"""Per-task overheads of the executors a sweep runs on, and sweep timings (2 workers each).

1. A no-op task (``abs(1)``) submitted ``--tasks`` times: the wall time per task of
   concurrent.futures' ProcessPoolExecutor, the sweep's own LocalPool, a dask
   LocalCluster (worker profiler off, as the sweep's CLI starts it) and mpi4py's
   MPIPoolExecutor (under ``mpiexec -n 3 python -m mpi4py.futures``).
2. What a sweep adds per point beyond ``simulate``: a 24-point grid of short runs
   (paper scenario, t in [0, 20]) on each executor, twice (cold: fresh workers;
   warm: the same dask/MPI workers again, a new local pool); overhead per point =
   wall x workers / points - mean run time (rebuild of the scenario, metrics, the
   record file, dispatch, and for the local pool its start). And the cost of one
   run record (a JSON file written atomically with fsync) and of rebuilding the
   CSV export of 2000 runs.

    python bench/bench_sweep.py [--tasks 2000]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import exu_floatbeam as fb
from exu_floatbeam.sweeps.api import write_exports
from exu_floatbeam.sweeps.runner import LocalPool
from exu_floatbeam.sweeps.store import RunStore, make_record

WORKERS = 2
GRID = {"gains.shape_gain": (5.0, 15.0, 4), "speed": [0.015, 0.02, 0.025, 0.03, 0.035, 0.04]}
METRICS = ["peak_error_before", "late_position_error", "shape_gap", "run_time"]


def per_task_executor(executor, n: int) -> float:
    """Seconds per no-op task through ``executor`` (after one warm-up round)."""
    list(executor.map(abs, range(-4, 0)))
    start = time.perf_counter()
    futures = [executor.submit(abs, -i) for i in range(n)]
    cf.wait(futures)
    return (time.perf_counter() - start) / n


def per_task_local_pool(n: int) -> float:
    pool = LocalPool(WORKERS, function=abs)
    try:
        for i in range(4):
            pool.submit(i, -i)
        while pool.pending():
            pool.wait(1.0)
        start = time.perf_counter()
        for i in range(n):
            pool.submit(i, -i)
        while pool.pending():
            pool.wait(1.0)
        return (time.perf_counter() - start) / n
    finally:
        pool.close()


def sweep_overhead(executor=None) -> list[dict]:
    """Wall time of the grid, cold then warm, and the overhead per point beyond simulate."""
    pts = fb.grid(**GRID)
    out = []
    for _ in range(2):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            r = fb.sweep(fb.paper_scenario(t_end=20.0), pts, METRICS, out=Path(tmp) / "a.csv", executor=executor,
                         workers=None if executor is not None else WORKERS, progress=False)
            wall = time.perf_counter() - start
        run = float(r.column("run_time_s").mean())
        out.append({"wall": wall, "run": run, "overhead": wall * WORKERS / len(pts) - run})
    return out


def record_costs(n: int = 200, rows: int = 2000) -> tuple[float, float]:
    """Seconds per run record (atomic, fsynced JSON file) and per rebuild of the CSV export of ``rows`` runs."""
    points = [{"speed": 0.01 + 1e-5 * i} for i in range(rows)]
    plan = {"base": fb.paper_scenario().to_dict(), "engine": "galerkin", "engine_options": {}, "base_hash": "x",
            "point_keys": ["speed"], "metric_columns": ["m"], "metrics": ["m"], "points": points}
    with tempfile.TemporaryDirectory() as tmp:
        store = RunStore(Path(tmp) / "a.csv", plan, resume=True)
        try:
            records = [make_record(fb.sweeps.run_id(p), "ok", p, metrics={"m": 0.1 * i}, error="", engine="galerkin",
                                   base_hash="x", versions="v" * 80, host="h", finished="t")
                       for i, p in enumerate(points)]
            start = time.perf_counter()
            for record in records[:n]:
                store.add(record)
            per_record = (time.perf_counter() - start) / n
            store.records.update({r["run_id"]: r for r in records})
            start = time.perf_counter()
            write_exports(store, parquet=False)
            return per_record, time.perf_counter() - start
        finally:
            store.close()


def dask_figures(n: int) -> dict:
    import logging

    import dask
    from dask.distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.CRITICAL)   # heartbeat noise while the cluster closes
    out = {}
    for profile in (False, True):
        with dask.config.set({"distributed.worker.profile.enabled": profile}):
            start = time.perf_counter()
            with LocalCluster(n_workers=WORKERS, threads_per_worker=1, processes=True, host="127.0.0.1",
                              dashboard_address=None) as cluster, Client(cluster) as client:
                out.setdefault("start", time.perf_counter() - start)
                ex = client.get_executor()
                out[f"task_profile_{'on' if profile else 'off'}"] = per_task_executor(ex, n)
                if not profile:
                    out["sweep"] = sweep_overhead(ex)
    return out


def mpi_child(n: int) -> None:
    from mpi4py.futures import MPIPoolExecutor

    with MPIPoolExecutor() as ex:
        print(json.dumps({"task": per_task_executor(ex, n), "sweep": sweep_overhead(ex)}))


def mpi_figures(n: int) -> dict | None:
    mpiexec = shutil.which("mpiexec", path=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    if mpiexec is None:
        return None
    run = subprocess.run([mpiexec, "-n", str(WORKERS + 1), sys.executable, "-m", "mpi4py.futures", __file__,
                          "--mpi-child", "--tasks", str(n)], capture_output=True, text=True, timeout=600)
    if run.returncode:
        print(run.stderr[-2000:], file=sys.stderr)
        return None
    return json.loads(run.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", type=int, default=2000, help="no-op tasks per executor (dask: a fifth)")
    parser.add_argument("--mpi-child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.mpi_child:
        mpi_child(args.tasks)
        return
    n = args.tasks
    print(f"{WORKERS} workers; no-op task round trips (wall per task):")
    with cf.ProcessPoolExecutor(WORKERS) as ex:
        print(f"  ProcessPoolExecutor      {1e3 * per_task_executor(ex, n):7.3f} ms")
    print(f"  sweep LocalPool          {1e3 * per_task_local_pool(n):7.3f} ms")
    dask_out = dask_figures(max(n // 5, 50))
    print(f"  dask (profiler off)      {1e3 * dask_out['task_profile_off']:7.3f} ms   "
          f"(profiler on: {1e3 * dask_out['task_profile_on']:.3f} ms; LocalCluster start {dask_out['start']:.2f} s)")
    mpi = mpi_figures(n)
    if mpi:
        print(f"  MPIPoolExecutor          {1e3 * mpi['task']:7.3f} ms")
    per_record, export = record_costs()
    print(f"one run record: {1e3 * per_record:.3f} ms; rebuilding the CSV export of 2000 runs: {1e3 * export:.1f} ms")
    n_pts = len(fb.grid(**GRID))
    print(f"sweep of {n_pts} points (t in [0, 20]): wall, mean run time, overhead per point "
          f"(wall x {WORKERS} / {n_pts} - run time), cold / warm")
    rows = [("local pool", sweep_overhead()), ("dask", dask_out["sweep"])] + ([("MPI", mpi["sweep"])] if mpi else [])
    for name, (cold, warm) in rows:
        print(f"  {name:12s} " + "   /  ".join(f"{s['wall']:5.2f} s {s['run']:6.3f} s {1e3 * s['overhead']:6.1f} ms"
                                               for s in (cold, warm)))


if __name__ == "__main__":
    main()
