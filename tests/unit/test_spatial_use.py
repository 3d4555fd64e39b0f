"""The spatial model in the package's tools: the sweep runner (both engines) and the figures."""
import dataclasses

import numpy as np

import exu_floatbeam as fb


def test_a_sweep_runs_spatial_scenarios_in_both_engines():
    base = fb.spatial_scenario(t_end=3.0, output_step=0.5)
    points = fb.grid(**{"gains.shape_gain": [5.0, 20.0]})
    results = {engine: fb.sweep(base, points, engine=engine, progress=False) for engine in ("galerkin", "exudyn")}
    for result in results.values():
        assert list(result.data["status"]) == ["ok", "ok"], result.data["error"]
        assert result.meta["base"]["model"] == "spatial"
        gap = result.data["shape_gap"].astype(float)
        assert np.all(np.isfinite(gap)) and np.all(gap > 0.0)
    a, b = (results[e].data["late_position_error"].astype(float) for e in ("galerkin", "exudyn"))
    assert np.allclose(a, b, rtol=1e-3)                              # the same runs in the two engines
    direct = fb.simulate(base.replace(gains=dataclasses.replace(base.gains, shape_gain=20.0)))
    assert results["galerkin"].data["shape_gap"][1] == direct.shape_adaptation(3.0).rms_gap_deformed


def test_the_spatial_figures_draw():
    from matplotlib.figure import Figure

    sol = fb.simulate(fb.spatial_scenario(t_end=2.0))
    errors = sol.plot()
    views = sol.plot_views(times=[0.0, 2.0])
    assert isinstance(errors, Figure) and isinstance(views, Figure)
    assert len(views.axes) == 2 and views.axes[0].name == "3d"
    lines = [line for ax in views.axes for line in ax.get_lines()]
    assert len(lines) >= 4                                             # the substrate and two bodies per view
