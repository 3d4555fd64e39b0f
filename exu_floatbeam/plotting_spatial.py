"""Figures of the spatial model: the tracking errors over time and the body on the space curve from two views.

They read a :class:`~exu_floatbeam.spatial_results.SpatialSolution`'s arrays (any object with them will do),
draw into the axes they are given or a new figure and return the figure; none shows a window or writes a file,
and the user's matplotlib backend is left alone (as in :mod:`exu_floatbeam.plotting`).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from .errors import ParameterError

_ENGINE_NAMES = {"galerkin": "standalone solver", "exudyn": "Exudyn FFRF model"}


def _title(solution) -> str:
    sc = solution.scenario
    return (f"{_ENGINE_NAMES.get(solution.engine, solution.engine)}, n = {sc.n_modes} modes per field, "
            f"target speed {sc.speed:g}")


def plot_spatial_tracking_errors(solution, axes=None):
    """The head's position error (body frame) and the rotation error ``log(R^T R_t)`` over time.

    Parameters
    ----------
    solution : SpatialSolution
    axes : sequence of two matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    if axes is None:
        fig, created = plt.subplots(2, 1, figsize=(7.0, 5.5), sharex=True)
        axes = list(created)
    else:
        axes = list(np.atleast_1d(axes))
        if len(axes) != 2:
            raise ParameterError(f"axes must be 2 matplotlib Axes, got {len(axes)}")
        fig = axes[0].figure
    t = solution.t
    for k, style in enumerate(("-", "--", ":")):
        axes[0].plot(t, solution.position_error[:, k], style, label=f"along e{k + 1}")
        axes[1].plot(t, solution.rotation_error[:, k], style, label=f"about e{k + 1}")
    axes[0].set_ylabel("position error (eta - p) . e_k")
    axes[1].set_ylabel("rotation error log(R^T R_t)")
    axes[1].set_xlabel("t")
    for ax in axes:
        ax.legend(loc="upper right", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[0].set_title(_title(solution), fontsize="medium")
    return fig


def plot_views(solution, times=None, axes=None, n_curve: int = 600):
    """The substrate and the deformed body at ``times``: a perspective view and the view from above.

    Parameters
    ----------
    solution : SpatialSolution
    times : sequence of float, optional
        Snapshots (default: five times spread over the run).
    axes : sequence of two matplotlib Axes, optional
        A 3D axes (``projection="3d"``) and a plain one.
    n_curve : int
        Points drawn along the substrate.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if axes is None:
        fig = plt.figure(figsize=(11.0, 5.0))
        axes = [fig.add_subplot(1, 2, 1, projection="3d"), fig.add_subplot(1, 2, 2)]
    else:
        axes = list(axes)
        if len(axes) != 2:
            raise ParameterError(f"axes must be 2 matplotlib Axes (a 3D one first), got {len(axes)}")
        fig = axes[0].figure
    t = solution.t
    times = np.linspace(t[0], t[-1], 5) if times is None else np.asarray(times, dtype=float)
    sub = solution.scenario.substrate
    s_hi = max(float(solution.s[-1]) + 1.0, sub.s_start + 1e-9)
    s = np.linspace(sub.s_start, min(sub.s_end, s_hi), n_curve)
    curve = sub.position(s)
    view3d, top = axes
    view3d.plot(curve[:, 0], curve[:, 1], curve[:, 2], color="0.6", lw=1.0, label="substrate")
    top.plot(curve[:, 0], curve[:, 1], color="0.6", lw=1.0, label="substrate")
    colors = plt.cm.viridis(np.linspace(0.0, 0.9, len(times)))
    for time, color in zip(times, colors):
        axis = solution.centerline(float(time))
        view3d.plot(axis[:, 0], axis[:, 1], axis[:, 2], color=color, lw=2.5, label=f"t = {time:g}")
        view3d.scatter(*axis[-1], color=color, s=12)
        top.plot(axis[:, 0], axis[:, 1], color=color, lw=2.5, label=f"t = {time:g}")
    view3d.set_xlabel("x")
    view3d.set_ylabel("y")
    view3d.set_zlabel("z")
    view3d.set_title("perspective", fontsize="medium")
    top.set_xlabel("x")
    top.set_ylabel("y")
    top.set_aspect("equal", adjustable="datalim")
    top.set_title("from above (z axis)", fontsize="medium")
    top.legend(loc="best", fontsize="small")
    top.grid(True, alpha=0.3)
    fig.suptitle(_title(solution), fontsize="medium")
    return fig
