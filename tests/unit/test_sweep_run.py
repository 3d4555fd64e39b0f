"""sweep() on the local pool: a record per finished run, resume after Ctrl-C or a kill, failures, crashes, refusals."""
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
from exu_floatbeam import OutputError, ParameterError
from exu_floatbeam.sweeps import Metric, SweepFileError, run_folder, run_id
from exu_floatbeam.sweeps.metrics import evaluate, resolve_metrics
from exu_floatbeam.sweeps.store import read_records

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


def record_files(out):
    """{run id: bytes} of the records beside ``out``."""
    return {p.stem: p.read_bytes() for p in run_folder(out).glob("*.json") if p.name != "sweep.json"}


def test_records_and_export_hold_point_values_metrics_and_provenance(tmp_path, base):
    pts = fb.grid(**{"gains.shape_gain": [5.0, 15.0], "initial_head_offset.1": [0.0, 0.01]})
    result = fb.sweep(base, pts, METRICS, out=tmp_path / "a.csv", workers=2, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "a.parquet", "a.runs"]
    records = read_records(tmp_path / "a.runs")
    assert set(records) == {run_id(p) for p in pts} and all(r["status"] == "ok" for r in records.values())
    table = rows(tmp_path / "a.csv")
    assert len(table) == 4 and [r["status"] for r in table] == ["ok"] * 4
    assert list(table[0])[:4] == ["run_id", "status", "gains.shape_gain", "initial_head_offset.1"]
    assert [r["run_id"] for r in table] == [run_id(p) for p in pts]          # the export is in point order
    for r in table:
        assert r["engine"] == "galerkin" and "exudyn " in r["versions"] and r["error"] == ""
        assert float(r["peak_error_before_e1"]) > 0.0 and float(r["late_position_error"]) > 0.0
    # the result is in point order and equals a plain loop; floats round-trip exactly through record and export
    assert list(result.column("gains.shape_gain")) == [5.0, 5.0, 15.0, 15.0]
    assert float(table[3]["late_position_error"]) == records[run_id(pts[3])]["metrics"]["late_position_error"]
    assert fb.SweepResult.load(tmp_path / "a.csv").records() == result.records()
    sol = fb.simulate(base.replace(initial_head_offset=(0.0, 0.01), gains=fb.ControlGains(shape_gain=15.0)))
    values = evaluate(resolve_metrics(METRICS), sol, 0.0)
    for column in ("late_position_error", "peak_error_before_angle"):
        np.testing.assert_allclose(result.column(column)[3], values[column], rtol=1e-9)
    pd = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    assert pd.read_parquet(tmp_path / "a.parquet")["run_id"].tolist() == [r["run_id"] for r in table]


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


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill"])
def test_a_stopped_sweep_resumes_without_losing_or_duplicating_runs(tmp_path, sig):
    out = tmp_path / "a.csv"
    code = INTERRUPTED.format(helpers=str(HERE), out=str(out))
    proc = subprocess.Popen([sys.executable, "-c", code], start_new_session=True, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and len(record_files(out)) < 2:
        time.sleep(0.05)                              # two finished runs
    os.killpg(proc.pid, sig)                          # Ctrl-C (or a kill) of the driver and its workers
    _, err = proc.communicate(timeout=30)
    assert proc.returncode != 0
    if sig == signal.SIGINT:
        assert "KeyboardInterrupt" in err and "run the same sweep again to resume" in err
    kept = record_files(out)
    assert 2 <= len(kept) < 8
    assert {rid: r["status"] for rid, r in read_records(run_folder(out)).items()} == dict.fromkeys(kept, "ok")
    if sig == signal.SIGINT:                          # the export was rebuilt at the stop
        assert {r["run_id"] for r in rows(out)} == set(kept)
    time.sleep(0.3)
    assert group_members(proc.pid) == []              # no worker left behind

    sys.path.insert(0, str(HERE))
    pts = fb.grid(**{"gains.shape_gain": (4.0, 18.0, 8)})
    result = fb.sweep(fb.paper_scenario(t_end=20.0), pts, ["late_position_error", helpers.slow], out=out,
                      workers=2, progress=False)
    after = record_files(out)
    assert len(after) == 8 and all(after[rid] == data for rid, data in kept.items())   # kept records untouched
    assert not [p for p in run_folder(out).iterdir() if p.name.endswith(".tmp")]
    table = rows(out)
    assert [r["run_id"] for r in table] == [run_id(p) for p in pts]
    assert result.counts() == {"ok": 8, "failed": 0, "crashed": 0}


def test_files_that_are_not_a_sweeps_are_refused_untouched(tmp_path, base):
    folder = tmp_path / "notes.runs"
    folder.mkdir()
    (folder / "todo.txt").write_text("mine")
    with pytest.raises(SweepFileError, match="is not a sweep's run folder"):
        fb.sweep(base, [{"speed": 0.02}], METRICS, out=tmp_path / "notes.csv", progress=False)
    assert [p.name for p in folder.iterdir()] == ["todo.txt"] and not (tmp_path / "notes.csv").exists()
    (tmp_path / "file.runs").write_text("x")
    with pytest.raises(SweepFileError, match="the run folder .*file.runs.* is a file"):
        fb.sweep(base, [{"speed": 0.02}], METRICS, out=tmp_path / "file.csv", progress=False)
    (tmp_path / "f").write_text("a file, not a folder")
    with pytest.raises(OutputError, match="cannot write into .*/f': it exists and is not a folder"):
        fb.sweep(base, [{"speed": 0.02}], METRICS, out=tmp_path / "f" / "s.csv", progress=False)


def test_a_damaged_record_is_named_and_not_repaired(tmp_path, base):
    out = tmp_path / "a.csv"
    fb.sweep(base, [{"speed": 0.02}, {"speed": 0.03}], ["late_position_error"], out=out, workers=1, progress=False)
    record = run_folder(out) / f"{run_id({'speed': 0.03})}.json"
    record.write_text('{"format": "exu_floatbeam.sweep.run", "run_id": ')       # edited by hand, say
    with pytest.raises(SweepFileError, match=f"cannot read the run record .*{record.name}.*delete it to run"):
        fb.sweep(base, [{"speed": 0.02}, {"speed": 0.03}], ["late_position_error"], out=out, progress=False)
    record.unlink()
    again = fb.sweep(base, [{"speed": 0.02}, {"speed": 0.03}], ["late_position_error"], out=out, workers=1,
                     progress=False)
    assert again.counts()["ok"] == 2 and len(record_files(out)) == 2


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
    before = record_files(out)
    inodes = {p.stem: p.stat().st_ino for p in run_folder(out).glob("*.json")}
    again = fb.sweep(base, pts, ["late_position_error"], out=out, workers=2, progress=False)
    assert record_files(out) == before and list(again.column("status")) == ["ok", "failed", "ok"]
    # ... unless asked; the new record replaces the old one
    retried = fb.sweep(base, pts, ["late_position_error"], out=out, workers=2, progress=False, retry_failed=True)
    after = record_files(out)
    assert len(rows(out)) == 3 and len(retried) == 3 and retried.counts()["failed"] == 1
    failed_id = run_id(pts[1])
    replaced = {p.stem for p in run_folder(out).glob("*.json") if p.stat().st_ino != inodes[p.stem]}
    assert replaced == {failed_id, "sweep"}              # a new file for the retried run (and the plan), no other
    assert all(after[k] == before[k] for k in before if k != failed_id)


def test_a_worker_that_dies_takes_only_its_point(tmp_path, base):
    pts = fb.grid(**{"gains.shape_gain": [5.0, helpers.CRASH_GAIN, 9.0, 11.0]})
    result = fb.sweep(base, pts, ["late_position_error", helpers.crash_on_gain], out=tmp_path / "a.csv",
                      workers=2, progress=False)
    assert list(result.column("status")) == ["ok", "crashed", "ok", "ok"]
    assert result.column("error")[1] == "worker process died with exit code 3"
    assert list(result.column("crash_on_gain")[[0, 2, 3]]) == [1.0, 1.0, 1.0]


def test_resume_against_another_base_engine_metrics_or_point_set_is_refused(tmp_path, base):
    out = tmp_path / "a.csv"
    pts = [{"speed": 0.02}]
    fb.sweep(base, pts, METRICS, out=out, workers=1, progress=False)
    before = record_files(out)
    with pytest.raises(SweepFileError, match=r"another base scenario.*differing fields: t_end 20.0 -> 21.0"):
        fb.sweep(base.replace(t_end=21.0), pts, METRICS, out=out, workers=1, progress=False)
    with pytest.raises(SweepFileError, match="holds 1 runs of engine 'galerkin'; this sweep uses engine 'exudyn'"):
        fb.sweep(base, pts, METRICS, out=out, engine="exudyn", workers=1, progress=False)
    with pytest.raises(SweepFileError, match=r"other columns: its metric columns are \['peak_error_before_e1'"):
        fb.sweep(base, pts, ["late_position_error"], out=out, workers=1, progress=False)
    with pytest.raises(SweepFileError, match=r"other columns: its point keys are \['speed'\]"):
        fb.sweep(base, [{"t_end": 15.0}], METRICS, out=out, workers=1, progress=False)
    with pytest.raises(SweepFileError, match=r"another point set: 1 of its 1 points are not points of this sweep "
                                             r"\(e.g. \{'speed': 0.02\}\)"):
        fb.sweep(base, [{"speed": 0.03}], METRICS, out=out, workers=1, progress=False)
    with pytest.raises(SweepFileError, match="already holds 1 runs .*; pass resume=True"):
        fb.sweep(base, pts, METRICS, out=out, workers=1, progress=False, resume=False)
    assert record_files(out) == before and len(rows(out)) == 1


def test_a_longer_sobol_sample_extends_the_sweep_and_reuses_its_runs(tmp_path, base):
    out = tmp_path / "a.csv"
    ranges = {"gains.shape_gain": (5.0, 15.0), "speed": (0.02, 0.03)}
    fb.sweep(base, fb.sobol(2, 1, **ranges), ["late_position_error"], out=out, workers=2, progress=False)
    first = record_files(out)
    result = fb.sweep(base, fb.sobol(4, 1, **ranges), ["late_position_error"], out=out, workers=2, progress=False)
    after = record_files(out)
    assert len(result) == 4 and result.counts()["ok"] == 4 and len(rows(out)) == 4
    assert all(after[rid] == data for rid, data in first.items())       # the two first runs were not rerun


def test_a_second_sweep_into_the_same_folder_is_refused(tmp_path, base):
    from exu_floatbeam.sweeps.store import RunStore
    out = tmp_path / "a.csv"
    run_folder(out).mkdir()
    plan = {"base": {}, "engine": "galerkin", "engine_options": {}, "base_hash": "x", "point_keys": ["speed"],
            "metric_columns": ["m"], "metrics": ["m"], "points": [{"speed": 0.02}]}
    code = ("import fcntl, os, sys, time\nfd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)\n"
            "fcntl.lockf(fd, fcntl.LOCK_EX)\nprint('locked', flush=True)\ntime.sleep(30)")
    proc = subprocess.Popen([sys.executable, "-c", code, str(run_folder(out) / ".lock")], stdout=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout.readline().strip() == "locked"
        with pytest.raises(SweepFileError, match="another sweep is writing into"):
            RunStore(out, plan, resume=True)
    finally:
        proc.kill()
        proc.wait()
    RunStore(out, plan, resume=True).close()          # free again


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
    ({"progress": "tqdm", "out": "OUT/a.csv"}, "progress='tqdm' needs tqdm"),
    ({"engine_options": ["tolerance"]}, "engine_options must be a dict"),
    ({"engine_options": {"tolerance": 1e-8}}, "engine 'galerkin' has no option tolerance; expected some of backend"),
    ({"engine": "exudyn", "engine_options": {"tolerances": 1e-8}}, "engine 'exudyn' has no option tolerances"),
    ({"start_method": "thread"}, "start_method must be"),
    ({"out": 3}, "out must be a file path or None, got 3"),
    ({"out": "OUT/a.txt"}, "out must name the CSV export .*ending in .csv.*got '.*a.txt'"),
])
def test_bad_arguments_name_the_argument_and_the_value(kwargs, match, base, tmp_path, monkeypatch):
    args = {"base": base, "points": [{"speed": 0.02}], "metrics": ["late_position_error"], "progress": False}
    args.update(kwargs)
    if str(args.get("out", "")).startswith("OUT/"):
        args["out"] = tmp_path / args["out"][4:]
    if args.get("progress") == "tqdm":
        monkeypatch.setitem(sys.modules, "tqdm", None)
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
    fb.sweep(base, fb.grid(speed=[0.02, 0.03, 0.04]), ["late_position_error"], out=tmp_path / "a.csv", workers=2,
             progress="line")
    assert "sweep: 1 runs to do, 2 already done" in capsys.readouterr().err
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
