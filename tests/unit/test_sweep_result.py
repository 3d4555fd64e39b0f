"""SweepResult: table with and without pandas, heat maps and scatter plots as PNG, CSV and Parquet exports."""
import sys

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam import ParameterError
from exu_floatbeam.sweeps import Metric, MissingDependencyError, SweepResult, save_figure
from exu_floatbeam.sweeps.metrics import evaluate, resolve_metrics
from exu_floatbeam.sweeps.plotting import use_log
from exu_floatbeam.sweeps.table import HEAD, TAIL, columns_for, decode, encode

PNG = b"\x89PNG\r\n\x1a\n"


def fake_result(values=None):
    """A 3 x 2 grid result without running anything (values span four decades)."""
    kp, kv = [0.5, 1.0, 2.0], [1.0, 3.0]
    values = values if values is not None else [1e-5, 3e-4, 2e-3, 1e-2, 5e-2, 1e-1]
    header = (*HEAD, "gains.position_gain", "gains.velocity_gain", "m", *TAIL)
    rows = []
    for i, (p, v) in enumerate((p, v) for p in kp for v in kv):
        status = "failed" if i == 4 else "ok"
        rows.append({"run_id": f"{i:016x}", "status": status, "gains.position_gain": p, "gains.velocity_gain": v,
                     "m": None if status == "failed" else values[i], "engine": "galerkin", "base_hash": "h",
                     "versions": "v", "host": "h", "finished": "t",
                     "error": "ParameterError: x\nsecond line" if status == "failed" else ""})
    return SweepResult.from_rows(header, rows, point_keys=["gains.position_gain", "gains.velocity_gain"],
                                 metric_columns=["m"], meta={"engine": "galerkin"})


def test_columns_are_typed_arrays():
    r = fake_result()
    assert len(r) == 6 and r.column("gains.position_gain").dtype == float and np.isnan(r.column("m")[4])
    assert r.counts() == {"ok": 5, "failed": 1, "crashed": 0}
    ints = SweepResult.from_rows(r.columns, [dict(r.records()[0], **{"gains.position_gain": 1})],
                                 point_keys=r.point_keys, metric_columns=["m"])
    assert ints.column("gains.position_gain").dtype == np.int64
    mixed = SweepResult.from_rows(r.columns, [dict(r.records()[0], **{"gains.position_gain": [1, 2]})],
                                  point_keys=r.point_keys, metric_columns=["m"])
    assert mixed.column("gains.position_gain").dtype == object
    with pytest.raises(ParameterError, match="no column 'x'; columns: run_id"):
        r.column("x")
    with pytest.raises(ParameterError, match=r"the columns \['status'\] occur twice"):
        columns_for(["status"], ["m"])


def test_csv_export_reads_back_bit_for_bit(tmp_path):
    r = fake_result([1 / 3, 2e-17, 1e300, 0.1 + 0.2, 5.0, 7.0])
    path = r.to_csv(tmp_path / "a.csv")
    text = path.read_text()
    assert text.splitlines()[0] == ",".join(r.columns) and "ParameterError: x | second line" in text
    back = SweepResult.load(path)                                # no run folder: every middle column a metric
    assert back.metric_columns == ("gains.position_gain", "gains.velocity_gain", "m") and len(back) == 6
    for c in ("gains.position_gain", "gains.velocity_gain", "m"):
        np.testing.assert_array_equal(back.column(c), r.column(c))   # repr round trip: the same numbers
    assert list(back.column("run_id")) == list(r.column("run_id"))  # hex ids stay text (not 1e...)
    assert [decode(encode(v)) for v in (3, 0.1, "a", [1, 2.5], True, None)] == [3, 0.1, "a", [1, 2.5], True, None]
    with pytest.raises(ParameterError, match="path must end in .csv"):
        r.to_csv(tmp_path / "a.txt")
    (tmp_path / "b.csv").write_text("a,b\n1,2\n")
    with pytest.raises(fb.sweeps.SweepFileError, match="is not a sweep's CSV export"):
        SweepResult.load(tmp_path / "b.csv")


def test_table_is_pandas_if_installed_else_a_structured_array(monkeypatch):
    r = fake_result()
    pd = pytest.importorskip("pandas")
    assert isinstance(r.table, pd.DataFrame) and list(r.table.columns) == list(r.columns)
    monkeypatch.setitem(sys.modules, "pandas", None)            # as if pandas were not installed
    table = r.table
    assert isinstance(table, np.ndarray) and table.dtype.names == r.columns and table["m"][0] == 1e-5
    assert r.records()[1]["gains.velocity_gain"] == 3.0


def test_heatmap_png_with_a_log_scale_for_values_spanning_decades(tmp_path):
    r = fake_result()
    xs, ys, values = r.grid_values("gains.position_gain", "gains.velocity_gain", "m")
    assert xs == [0.5, 1.0, 2.0] and ys == [1.0, 3.0] and values.shape == (2, 3)
    assert values[1, 0] == 3e-4 and np.isnan(values[0, 2])                   # the failed run is a gap
    fig = r.heatmap("gains.position_gain", "gains.velocity_gain", "m")
    mesh = fig.axes[0].collections[0]
    assert type(mesh.norm).__name__ == "LogNorm"
    path = save_figure(fig, tmp_path / "map.png")
    assert path.read_bytes().startswith(PNG) and path.stat().st_size > 5000
    linear = fake_result([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).heatmap("gains.position_gain", "gains.velocity_gain", "m")
    assert type(linear.axes[0].collections[0].norm).__name__ == "Normalize"
    assert use_log(np.array([1e-3, 1.0, np.nan]), "auto") and not use_log(np.array([-1.0, 1.0]), "auto")
    with pytest.raises(ParameterError, match="log=True needs positive values"):
        use_log(np.array([-1.0, 1.0]), True)
    with pytest.raises(ParameterError, match="path must end in .png"):
        save_figure(fig, tmp_path / "map.jpg")


def test_heatmap_needs_reduce_or_where_when_other_keys_vary():
    r = fake_result()
    with pytest.raises(ParameterError, match="2 runs share the cell .*gains.velocity_gain.*reduce="):
        r.heatmap("gains.position_gain", "status", "m")
    _, _, worst = r.grid_values("gains.position_gain", "status", "m", reduce="max")
    assert worst[1].tolist() == [3e-4, 1e-2, 1e-1] and np.isnan(worst[0]).all()   # rows: failed, ok
    _, _, fixed = r.grid_values("gains.position_gain", "gains.velocity_gain", "m", where={"gains.velocity_gain": 3.0})
    assert fixed.shape == (1, 3)
    with pytest.raises(ParameterError, match="reduce must be one of min, max, mean, median or None, got 'sum'"):
        r.grid_values("gains.position_gain", "status", "m", reduce="sum")


def test_scatter_and_drawing_into_a_given_axes(tmp_path):
    from matplotlib.figure import Figure
    r = fake_result()
    fig = r.scatter("gains.position_gain", "gains.velocity_gain", "m", xlog=True)
    assert fig.axes[0].get_xscale() == "log"
    assert save_figure(fig, tmp_path / "s.png").read_bytes().startswith(PNG)
    own = Figure()
    ax_a, ax_b = own.subplots(1, 2)
    assert r.heatmap("gains.position_gain", "gains.velocity_gain", "m", ax=ax_b) is own
    with pytest.raises(ParameterError, match="scatter needs numeric columns, 'status'"):
        r.scatter("status", "gains.velocity_gain")


def test_plotting_leaves_the_matplotlib_backend_alone():
    import matplotlib
    before = matplotlib.get_backend()
    fake_result().heatmap("gains.position_gain", "gains.velocity_gain", "m")
    assert matplotlib.get_backend() == before


def test_to_parquet_round_trip_and_a_clear_error_without_pyarrow(tmp_path, monkeypatch):
    r = fake_result()
    with pytest.raises(ParameterError, match="path must end in .parquet"):
        r.to_parquet(tmp_path / "a.csv")
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    with pytest.raises(MissingDependencyError, match="SweepResult.to_parquet needs pyarrow.*pip install"):
        r.to_parquet(tmp_path / "a.parquet")
    monkeypatch.undo()
    pd = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    path = r.to_parquet(tmp_path / "a.parquet")
    back = pd.read_parquet(path)
    assert list(back.columns) == list(r.columns) and back["m"].iloc[1] == 3e-4
    assert [p.name for p in tmp_path.iterdir()] == ["a.parquet"]


def test_named_metrics_against_analysis_across_the_change_of_curvature():
    sc = fb.paper_scenario(speed=0.1, t_end=120.0)             # the target passes s = 10 at t = 100
    sol = fb.simulate(sc)
    values = evaluate(resolve_metrics(["peak_error_before", "peak_error_after", "shape_gap"]), sol, 0.0)
    from exu_floatbeam import analysis
    peaks = analysis.peak_errors(sol, 100.0)
    assert values["peak_error_before_e1"] == peaks.before[0] and values["peak_error_after_angle"] == peaks.after[2]
    shape = analysis.shape_adaptation(sol, 120.0)
    assert values["shape_gap"] == shape.rms_gap_deformed and values["shape_gap_rigid"] == shape.rms_gap_undeformed
    short = evaluate(resolve_metrics(["peak_error_after"]), fb.simulate(fb.paper_scenario(t_end=20.0)), 0.0)
    assert all(np.isnan(v) for v in short.values())             # the change of curvature is not reached


def test_metric_objects_check_names_columns_and_values():
    sol = fb.simulate(fb.paper_scenario(t_end=5.0))
    two = Metric("pair", lambda s: {"a": 1, "b": 2.5}, ("a", "b"))
    assert two.evaluate(sol) == {"a": 1.0, "b": 2.5}
    with pytest.raises(ParameterError, match=r"returned the keys \['a'\], expected \['a', 'b'\]"):
        Metric("pair", lambda s: {"a": 1}, ("a", "b")).evaluate(sol)
    with pytest.raises(ParameterError, match="returned 'x' for column 'one', expected a real number"):
        Metric("one", lambda s: "x").evaluate(sol)
    with pytest.raises(ParameterError, match="identifier-like"):
        Metric("two words", len)
    metrics = resolve_metrics({"first": lambda s: 1.0, "late": lambda s: 2.0})
    assert [m.columns for m in metrics] == [("first",), ("late",)]
