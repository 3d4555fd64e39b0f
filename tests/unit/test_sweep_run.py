"""sweep() on the local pool: rows as runs finish, resume after Ctrl-C, repair, failures, crashes, refusals."""
import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import _sweep_helpers as helpers
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam import ParameterError
from exu_floatbeam.sweeps import Metric, SweepFileError, run_id
from exu_floatbeam.sweeps.metrics import evaluate, resolve_metrics
from exu_floatbeam.sweeps.store import read_file

HERE = Path(__file__).resolve().parent
METRICS = ("peak_error_before", "late_position_error")


@pytest.fixture(scope="module")
def base():
    return fb.paper_scenario(t_end=20.0)


def group_members(pgid):
    """Live processes of process group ``pgid`` (from /proc)."""
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            members.append(int(stat.parent.name))
    return members


def rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_rows_hold_point_values_metrics_and_provenance(tmp_path, base):
    pts = fb.grid(**{"gains.shape_gain": [5.0, 15.0], "initial_head_offset.1": [0.0, 0.01]})
    result = fb.sweep(base, pts, METRICS, out=tmp_path / "a.csv", workers=2, progress=False)
    table = rows(tmp_path / "a.csv")
    assert len(table) == 4 and [r["status"] for r in table] == ["ok"] * 4
    assert list(table[0])[:4] == ["run_id", "status", "gains.shape_gain", "initial_head_offset.1"]
    assert {r["run_id"] for r in table} == {run_id(p) for p in pts}
    for r in table:
        assert r["engine"] == "galerkin" and "exudyn " in r["versions"] and r["error"] == ""
        assert float(r["peak_error_before_e1"]) > 0.0 and float(r["late_position_error"]) > 0.0
    # the result is in point order and equals a plain loop (floats round-trip exactly through the file)
    assert list(result.column("gains.shape_gain")) == [5.0, 5.0, 15.0, 15.0]
    sol = fb.simulate(base.replace(initial_head_offset=(0.0, 0.01), gains=fb.ControlGains(shape_gain=15.0)))
    values = evaluate(resolve_metrics(METRICS), sol, 0.0)
    assert result.column("late_position_error")[3] == values["late_position_error"]
    assert result.column("peak_error_before_angle")[3] == values["peak_error_before_angle"]


def test_memory_sweep_without_out_writes_nothing(tmp_path, base, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = fb.sweep(base, [{"speed": 0.02}], ["late_position_error"], workers=1, progress=False)
    assert len(result) == 1 and result.counts()["ok"] == 1 and result.path is None
    assert list(tmp_path.iterdir()) == []


INTERRUPTED = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)   # as in a terminal, also when run as a background job
sys.path.insert(0, {helpers!r})
import exu_floatbeam as fb
import _sweep_helpers as helpers
pts = fb.grid(**{{"gains.shape_gain": (4.0, 18.0, 8)}})
fb.sweep(fb.paper_scenario(t_end=20.0), pts, ["late_position_error", helpers.slow], out={out!r}, workers=2,
         progress="line")
"""


def test_interrupted_sweep_resumes_without_losing_or_duplicating_runs(tmp_path):
    out = tmp_path / "a.csv"
    code = INTERRUPTED.format(helpers=str(HERE), out=str(out))
    proc = subprocess.Popen([sys.executable, "-c", code], start_new_session=True, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and (not out.exists() or out.read_text().count("\n") < 3):
        time.sleep(0.05)                              # header + two finished runs
    os.killpg(proc.pid, signal.SIGINT)               # Ctrl-C: the driver and its workers
    _, err = proc.communicate(timeout=30)
    assert proc.returncode != 0 and "KeyboardInterrupt" in err and "run the same sweep again to resume" in err
    before = out.read_bytes()
    assert before.endswith(b"\n")
    _, kept = read_file(out)
    assert 2 <= len(kept) < 8 and len({r["run_id"] for r in kept}) == len(kept)
    time.sleep(0.3)
    assert group_members(proc.pid) == []              # no worker left behind

    sys.path.insert(0, str(HERE))
    pts = fb.grid(**{"gains.shape_gain": (4.0, 18.0, 8)})
    result = fb.sweep(fb.paper_scenario(t_end=20.0), pts, ["late_position_error", helpers.slow], out=out,
                      workers=2, progress=False)
    after = out.read_bytes()
    assert after.startswith(before)                   # append-only: the kept rows are untouched
    table = rows(out)
    assert len(table) == 8 and len({r["run_id"] for r in table}) == 8
    assert result.counts() == {"ok": 8, "failed": 0, "crashed": 0}


def test_truncated_last_line_is_repaired_and_its_run_rerun(tmp_path, base):
    out = tmp_path / "a.csv"
    pts = fb.grid(speed=[0.02, 0.025, 0.03])
    fb.sweep(base, pts, METRICS, out=out, workers=2, progress=False)
    data = out.read_bytes()
    out.write_bytes(data[:-25])                       # a kill in the middle of the last write
    complete = data[:data.rfind(b"\n", 0, len(data) - 25) + 1]
    assert len(read_file(out)[1]) == 2
    with pytest.warns(UserWarning, match="removed an incomplete last line"):
        result = fb.sweep(base, pts, METRICS, out=out, workers=2, progress=False)
    table = rows(out)
    assert len(table) == 3 and len({r["run_id"] for r in table}) == 3 and result.counts()["ok"] == 3
    assert out.read_bytes().startswith(complete)


def test_a_file_that_is_not_a_sweeps_is_refused_untouched(tmp_path, base):
    notes = tmp_path / "notes.csv"
    notes.write_bytes(b"a,b\n1,2\nno newline at the end")
    with pytest.raises(SweepFileError, match="is not a sweep result file"):
        fb.sweep(base, [{"speed": 0.02}], METRICS, out=notes, progress=False)
    notes.write_bytes(b"no line at all")
    with pytest.raises(SweepFileError, match="is not a sweep result file"):
        fb.sweep(base, [{"speed": 0.02}], METRICS, out=notes, progress=False)
    assert notes.read_bytes() == b"no line at all"


def test_failures_are_rows_and_the_sweep_goes_on(tmp_path, base):
    out = tmp_path / "a.csv"
    pts = [{"t_end": 20.0}, {"t_end": -1.0}, {"t_end": 15.0}]
    result = fb.sweep(base, pts, ["late_position_error"], out=out, workers=2, progress=False)
    assert list(result.column("status")) == ["ok", "failed", "ok"]
    assert "ParameterError: t_end must be finite and > 0, got -1.0" in result.column("error")[1]
    assert np.isnan(result.column("late_position_error")[1])
    failing = fb.sweep(base, [{"speed": 0.02}], [Metric("broken", helpers.broken), Metric("text", helpers.text)],
                       out=tmp_path / "b.csv", workers=1, progress=False)
    assert failing.column("status")[0] == "failed"
    assert failing.column("error")[0] == "RuntimeError: this metric always fails"
    # failed runs are not rerun on resume ...
    again = fb.sweep(base, pts, ["late_position_error"], out=out, workers=2, progress=False)
    assert len(rows(out)) == 3 and list(again.column("status")) == ["ok", "failed", "ok"]
    # ... unless asked; the new row supersedes the old one
    retried = fb.sweep(base, pts, ["late_position_error"], out=out, workers=2, progress=False, retry_failed=True)
    assert len(rows(out)) == 4 and len(retried) == 3 and retried.counts()["failed"] == 1


def test_a_worker_that_dies_takes_only_its_point(tmp_path, base):
    pts = fb.grid(**{"gains.shape_gain": [5.0, helpers.CRASH_GAIN, 9.0, 11.0]})
    result = fb.sweep(base, pts, ["late_position_error", helpers.crash_on_gain], out=tmp_path / "a.csv",
                      workers=2, progress=False)
    assert list(result.column("status")) == ["ok", "crashed", "ok", "ok"]
    assert result.column("error")[1] == "worker process died with exit code 3"
    assert list(result.column("crash_on_gain")[[0, 2, 3]]) == [1.0, 1.0, 1.0]


def test_resume_against_another_base_engine_or_metrics_is_refused(tmp_path, base):
    out = tmp_path / "a.csv"
    pts = [{"speed": 0.02}]
    fb.sweep(base, pts, METRICS, out=out, workers=1, progress=False)
    with pytest.raises(SweepFileError, match=r"another base scenario.*differing fields: t_end 20.0 -> 21.0"):
        fb.sweep(base.replace(t_end=21.0), pts, METRICS, out=out, workers=1, progress=False)
    with pytest.raises(SweepFileError, match="holds runs of engine 'galerkin'; this sweep uses engine 'exudyn'"):
        fb.sweep(base, pts, METRICS, out=out, engine="exudyn", workers=1, progress=False)
    with pytest.raises(SweepFileError, match="other columns"):
        fb.sweep(base, pts, ["late_position_error"], out=out, workers=1, progress=False)
    with pytest.raises(SweepFileError, match="already holds 1 runs; pass resume=True"):
        fb.sweep(base, pts, METRICS, out=out, workers=1, progress=False, resume=False)
    assert len(rows(out)) == 1


def test_a_second_sweep_into_the_same_file_is_refused(tmp_path, base):
    from exu_floatbeam.sweeps.store import ResultFile, columns_for
    out = tmp_path / "a.csv"
    meta = {"base": {}, "engine": "galerkin", "engine_options": {}, "base_hash": "x"}
    code = ("import fcntl, os, sys, time\nfd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)\n"
            "fcntl.lockf(fd, fcntl.LOCK_EX)\nprint('locked', flush=True)\ntime.sleep(30)")
    proc = subprocess.Popen([sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "locked"
        with pytest.raises(SweepFileError, match="another sweep is writing"):
            ResultFile(out, columns_for(["speed"], ["m"]), meta, resume=True)
    finally:
        proc.kill()
        proc.wait()


@pytest.mark.parametrize("kwargs, match", [
    ({"base": 42}, "base must be a Scenario .* got int"),
    ({"points": []}, "at least one point"),
    ({"points": {"speed": 0.02}}, "points must be a list of dicts"),
    ({"points": [0.02]}, r"points\[0\] must be a dict"),
    ({"points": [{"speed": 0.02}, {"speed": 0.02}]}, r"points\[0\] and points\[1\] are the same point"),
    ({"points": [{"sped": 0.02}]}, "unknown point key 'sped'"),
    ({"metrics": ["peak"]}, "unknown metric 'peak'; named metrics: peak_error_before"),
    ({"metrics": [lambda s: 1.0]}, "has no usable name"),
    ({"metrics": ["late_position_error", "late_position_error"]}, "more than once"),
    ({"engine": "ansys"}, "engine must be one of 'galerkin', 'exudyn', got 'ansys'"),
    ({"executor": "dask"}, "executor must be a concurrent.futures.Executor"),
    ({"workers": 0}, "workers must be >= 1, got 0"),
    ({"progress": "bar"}, "progress must be True, False or one of"),
    ({"engine_options": ["tolerance"]}, "engine_options must be a dict"),
    ({"start_method": "thread"}, "start_method must be"),
    ({"out": 3}, "out must be a file path or None, got 3"),
])
def test_bad_arguments_name_the_argument_and_the_value(kwargs, match, base, tmp_path):
    args = {"base": base, "points": [{"speed": 0.02}], "metrics": ["late_position_error"], "progress": False}
    args.update(kwargs)
    with pytest.raises(ParameterError, match=match):
        fb.sweep(args.pop("base"), args.pop("points"), args.pop("metrics"), **args)
    assert list(tmp_path.iterdir()) == []


def test_a_nested_metric_function_is_refused_before_anything_runs(base, tmp_path):
    def local_metric(solution):
        return 1.0
    with pytest.raises(ParameterError, match="metric 'local_metric' cannot be sent to worker processes"):
        fb.sweep(base, [{"speed": 0.02}], [local_metric], out=tmp_path / "a.csv", progress=False)
    assert not (tmp_path / "a.csv").exists()


def test_progress_line_reports_counts_and_time_left(tmp_path, base, capsys):
    fb.sweep(base, fb.grid(speed=[0.02, 0.03]), ["late_position_error"], out=tmp_path / "a.csv", workers=2,
             progress="line")
    err = capsys.readouterr().err
    assert "sweep: 2 runs to do" in err and "sweep: 2/2 runs" in err
    import io

    from exu_floatbeam.sweeps.runner import Progress
    stream = io.StringIO()
    p = Progress(4, 1, mode="line", interval=0.0, stream=stream)
    p.update("ok")
    p.update("failed")
    assert "2/4 runs (1 failed)" in stream.getvalue() and "left" in stream.getvalue()


def test_local_pool_workers_run_single_threaded_blas():
    from exu_floatbeam.sweeps import LocalPool
    pytest.importorskip("threadpoolctl")
    counts = {}
    for threads in (1, None):
        pool = LocalPool(1, function=helpers.blas_threads, blas_threads=threads)
        try:
            pool.submit(0, 0)
            outcomes = []
            while pool.pending():
                outcomes += pool.wait(5.0)
        finally:
            pool.close()
        counts[threads] = outcomes[0].result
    assert counts[1] == 1 and counts[None] >= 1


def test_spawned_workers_give_the_same_rows(tmp_path, base):
    pts = fb.grid(speed=[0.02, 0.03])
    forked = fb.sweep(base, pts, METRICS, out=tmp_path / "f.csv", workers=2, progress=False, start_method="fork")
    spawned = fb.sweep(base, pts, METRICS, out=tmp_path / "s.csv", workers=2, progress=False, start_method="spawn")
    for column in forked.metric_columns:
        assert list(forked.column(column)) == list(spawned.column(column))


def test_a_sweep_over_contact_and_gravity_fields(tmp_path):
    """Dotted keys reach the contact law's fields; every run comes to rest on its weight."""
    from exu_floatbeam.model.loads.contact import Contact
    radius = 0.05
    base = fb.Scenario(deformation="dynamic", n_modes=1, substrate=fb.StraightLine(start=(0.0, 0.0), end=(5.0, 0.0)),
                       path_following=False, gravity=1.0, contact=Contact(stiffness=1e4, radius=radius,
                                                                          damping_ratio=0.7),
                       initial_head_offset=(0.0, radius - 1e-4), t_end=1.0, output_step=0.5)
    pts = fb.grid(**{"contact.stiffness": [1e4, 4e4], "gravity": [1.0, 2.0]})
    result = fb.sweep(base, pts, [helpers.rest_reaction, helpers.head_height], out=tmp_path / "contact.csv",
                      workers=1, progress=False)
    table = rows(tmp_path / "contact.csv")
    assert [r["status"] for r in table] == ["ok"] * 4
    assert sorted({float(r["contact.stiffness"]) for r in table}) == [1e4, 4e4]
    np.testing.assert_allclose(result.column("rest_reaction"), 1.0, atol=1e-6)
    # the penetration is the weight over the layer's stiffness: each point's own stiffness and gravity were used
    expected = radius - result.column("gravity") / result.column("contact.stiffness")
    np.testing.assert_allclose(result.column("head_height"), expected, atol=1e-9)
