"""The same sweep on a dask LocalCluster and under mpiexec gives the same result file as the local pool."""
import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import exu_floatbeam as fb

METRICS = ["peak_error_before", "late_position_error", "shape_gap"]     # no run_time: it differs per run
VARYING = {"finished", "host"}                                           # when and where a row was written


def points():
    return fb.grid(**{"gains.shape_gain": (5.0, 15.0, 3), "speed": [0.02, 0.03]})


def base():
    return fb.paper_scenario(t_end=20.0)


def content(path):
    """Rows without the columns that say when and where they ran, sorted by run id."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return sorted(({k: v for k, v in r.items() if k not in VARYING} for r in rows), key=lambda r: r["run_id"])


@pytest.fixture(scope="module")
def local_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "local.csv"
    fb.sweep(base(), points(), METRICS, out=out, workers=2, progress=False)
    return out


def test_dask_local_cluster_gives_the_local_pool_file(local_file, tmp_path):
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("dask.distributed")
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address=None) as cluster, distributed.Client(cluster) as client:
            result = fb.sweep(base(), points(), METRICS, out=tmp_path / "dask.csv", executor=client.get_executor(),
                              progress=False)
    assert result.counts()["ok"] == 6
    assert content(tmp_path / "dask.csv") == content(local_file)


MPI_SCRIPT = """
import sys
from mpi4py.futures import MPIPoolExecutor
import exu_floatbeam as fb

if __name__ == "__main__":      # the worker ranks import this file too
    pts = fb.grid(**{{"gains.shape_gain": (5.0, 15.0, 3), "speed": [0.02, 0.03]}})
    with MPIPoolExecutor() as executor:
        result = fb.sweep(fb.paper_scenario(t_end=20.0), pts, {metrics!r}, out=sys.argv[1], executor=executor,
                          progress=False)
    print(result.counts())
"""


def test_mpi_pool_executor_gives_the_local_pool_file(local_file, tmp_path):
    pytest.importorskip("mpi4py")
    mpiexec = shutil.which("mpiexec", path=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    if mpiexec is None:
        pytest.skip("no mpiexec (pip install mpich)")
    script = tmp_path / "mpi_sweep.py"
    script.write_text(MPI_SCRIPT.format(metrics=METRICS))
    out = tmp_path / "mpi.csv"
    run = subprocess.run([mpiexec, "-n", "3", sys.executable, "-m", "mpi4py.futures", str(script), str(out)],
                         capture_output=True, text=True, timeout=180, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "'ok': 6" in run.stdout
    assert content(out) == content(local_file)
