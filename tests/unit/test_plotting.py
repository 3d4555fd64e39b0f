"""Figures behave like a library's: they draw into the axes they are given and return the figure."""
import matplotlib.pyplot as plt
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.plotting import figure_bytes, plot_cross_check, plot_snapshots, plot_tracking_errors


@pytest.fixture(scope="module")
def solution():
    return fb.simulate(fb.paper_scenario(t_end=340.0, output_step=1.0))


def test_fig1_into_given_axes_scaled_after_the_start(solution):
    fig, axes = plt.subplots(2, 1)
    assert plot_tracking_errors(solution, axes=axes) is fig
    late = np.abs(solution.tracking_error[solution.t >= 34.0, :2]).max()
    assert axes[0].get_ylim()[1] == pytest.approx(1.15 * late)           # the start spike is off scale ...
    texts = [t.get_text() for t in axes[0].texts]
    assert any("start transient, peak 1.6e-02" in t for t in texts)      # ... and said so
    assert sum("change of curvature" in t.get_text() for ax in axes for t in ax.texts) == 2
    assert axes[1].get_ylabel() == "orientation error [rad]"
    plt.close(fig)


def test_fig2_states_its_magnification_and_the_gap_convention(solution):
    fig = plot_snapshots(solution, times=(0.0, 200.0), zoom_time=310.0)
    titles = [ax.get_title() for ax in fig.axes]
    assert any("true scale" in t for t in titles)
    magnified = [t for t in titles if "deformation x" in t]
    assert magnified and float(magnified[0].split("deformation x")[1]) > 1.0
    assert any("the substrate lies on the $e_2$ side" in t for t in titles)
    assert len(figure_bytes(fig)) > 10_000
    fig, axes = plt.subplots(1, 4)
    assert plot_snapshots(solution, magnification=20.0, axes=axes) is fig
    assert "deformation x 20" in axes[2].get_title()
    plt.close(fig)
    with pytest.raises(fb.ParameterError, match="axes must be 4 matplotlib Axes, got 2"):
        plot_snapshots(solution, axes=axes[:2])


def test_solution_plot_and_cross_check(solution):
    fig = solution.plot()
    assert len(fig.axes) == 2
    plt.close(fig)
    fig = plot_cross_check(solution, solution)
    assert len(fig.axes) == 3
    plt.close(fig)
