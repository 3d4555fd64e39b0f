"""Figures: the paper's Fig. 1 and Fig. 2 and engine cross-checks.

The only module of the core that imports matplotlib; it leaves the user's
backend alone (the command line and the tests choose Agg). Every function
draws into the axes it is given (``axes=``) or into a new figure, and returns
the figure; none shows a window or writes a file (callers decide, see
:mod:`exu_floatbeam.paper`).
"""

from __future__ import annotations

import io

import matplotlib.pyplot as plt
import numpy as np

from .analysis import shape_adaptation
from .errors import ParameterError
from .results import Solution


def figure_bytes(fig, dpi: int = 150) -> bytes:
    """PNG content of ``fig`` (and close it).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : int

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def _curvature_change_time(solution: Solution):
    return [tb for tb in solution.scenario.breakpoint_times() if solution.t[0] < tb < solution.t[-1]]


def _axes(axes, count: int, **figure):
    """``axes`` (a sequence of ``count`` Axes) and their figure, or a new figure with ``count`` rows."""
    if axes is None:
        fig, created = plt.subplots(count, 1, **figure)
        return fig, list(np.atleast_1d(created))
    axes = list(np.atleast_1d(axes))
    if len(axes) != count:
        raise ParameterError(f"axes must be {count} matplotlib Axes, got {len(axes)}")
    return axes[0].figure, axes


def plot_tracking_errors(solution: Solution, *, axes=None):
    """Fig. 1: (a) ``(eta(s_t) - p(1,t)) . e_i`` (solid i = 1, dashed i = 2), (b) ``theta_eta(s_t) - theta(t)``.

    Parameters
    ----------
    solution : Solution
    axes : sequence of two matplotlib Axes, optional
        Where to draw (panels a and b); a new figure if omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax_a, ax_b) = _axes(axes, 2, figsize=(7.0, 5.5), sharex=True)
    e = solution.tracking_error
    ax_a.plot(solution.t, e[:, 0], "k-", lw=1.2, label=r"$(\eta(s_t)-p(1,t))\cdot e_1$")
    ax_a.plot(solution.t, e[:, 1], "k--", lw=1.2, label=r"$(\eta(s_t)-p(1,t))\cdot e_2$")
    ax_b.plot(solution.t, e[:, 2], "k-", lw=1.2, label=r"$\theta_\eta(s_t)-\theta(t)$")
    for tc in _curvature_change_time(solution):
        for ax in (ax_a, ax_b):
            ax.axvline(tc, color="0.6", lw=0.8, ls=":")
        ax_b.annotate(f"change of curvature, t = {tc:.0f}", (tc, 0), xytext=(-5, 8), ha="right",
                      textcoords="offset points", fontsize=8, color="0.4")   # left of the line: clear of the legend
    ax_a.set_ylabel("position error")
    ax_b.set_ylabel("angle error [rad]")
    ax_b.set_xlabel(r"time $t$ [$\bar t$]")
    ax_a.set_title("(a) head tracking errors")
    ax_b.set_title("(b) orientation tracking error")
    for ax in (ax_a, ax_b):
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    sc = solution.scenario
    if axes is None:
        fig.suptitle(f"Fig. 1 - {solution.engine}, {sc.deformation}, n = {sc.n_modes}, speed = {sc.speed:g}",
                     fontsize=10)
        fig.tight_layout()
    return fig


def plot_snapshots(solution: Solution, times=(0.0, 200.0, 320.0, 500.0), zoom_time: float = 310.0,
                   magnification: float = 1.0, *, axes=None):
    """Fig. 2: (a) snapshots on the substrate, (b) zoom at ``zoom_time``, (c) gap to the substrate along X1.

    Parameters
    ----------
    solution : Solution
    times : sequence of float
        Snapshot times of panel (a) (those outside the solution are skipped).
    zoom_time : float
        Time of the zoom (b) and gap plot (c).
    magnification : float
        Factor applied to the elastic displacement in (b) (1: true scale).
    axes : sequence of three matplotlib Axes, optional
        Where to draw (panels a, b, c); a new figure if omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    sc = solution.scenario
    sub = sc.substrate
    if axes is None:
        fig = plt.figure(figsize=(11.0, 7.5))
        grid = fig.add_gridspec(2, 2, height_ratios=[1.15, 1.0])
        ax_a, ax_b, ax_c = fig.add_subplot(grid[0, :]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])
    else:
        fig, (ax_a, ax_b, ax_c) = _axes(axes, 3)
    s = np.linspace(sub.s_start - 1.0, sub.s_end, 600)
    path = sub.position(s)
    ax_a.plot(path[:, 0], path[:, 1], color="0.55", lw=1.0, label="substrate $\\eta$")
    x1 = np.linspace(0.0, 1.0, 101)
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(times)))
    for t, c in zip(times, colors):
        if not solution.t[0] <= t <= solution.t[-1]:
            continue
        line = solution.centerline(t, x1)
        ax_a.plot(line[:, 0], line[:, 1], color=c, lw=3.0, solid_capstyle="round", label=f"t = {t:g}")
        ax_a.plot(*line[-1], "o", color=c, ms=4)
        target = sub.position(sc.path_parameter(t))
        ax_a.plot(*target, "x", color="k", ms=5)
    ax_a.set_aspect("equal")
    ax_a.set_xlabel("$x_1$")
    ax_a.set_ylabel("$x_2$")
    ax_a.set_title("(a) snapshots (dot: head, x: target point $\\eta(s_t)$)")
    ax_a.legend(fontsize=8, loc="upper right")
    ax_a.grid(alpha=0.3)

    shape = shape_adaptation(solution, zoom_time)
    zeta = solution.state_at(zoom_time)
    rigid = zeta.copy()
    rigid[3:] = 0.0
    body = solution.body
    deformed = body.axis_points(rigid + magnification * (zeta - rigid), x1)
    undeformed = body.axis_points(rigid, x1)
    s_near = sub.closest(undeformed)
    s_zoom = np.linspace(s_near.min() - 0.3, s_near.max() + 0.3, 200)
    near = sub.position(s_zoom)
    ax_b.plot(near[:, 0], near[:, 1], color="0.55", lw=1.5, label="substrate")
    ax_b.plot(undeformed[:, 0], undeformed[:, 1], "k--", lw=1.0, label="undeformed axis (rigid placement)")
    mag = "true scale" if magnification == 1.0 else f"deformation x{magnification:g}"
    ax_b.plot(deformed[:, 0], deformed[:, 1], "C3-", lw=2.0, label=f"deformed axis ({mag})")
    ax_b.plot(*deformed[-1], "C3o", ms=4)
    ax_b.set_aspect("equal")
    ax_b.set_title(f"(b) zoom at t = {zoom_time:g}: deformed shape, {mag}")
    ax_b.legend(fontsize=7, loc="best")
    ax_b.grid(alpha=0.3)

    ax_c.plot(shape.x1, shape.gap_undeformed, "k--", lw=1.0,
              label=f"undeformed, RMS {shape.rms_gap_undeformed:.2e}")
    ax_c.plot(shape.x1, shape.gap_deformed, "C3-", lw=1.5, label=f"deformed, RMS {shape.rms_gap_deformed:.2e}")
    ax_c.axhline(0.0, color="0.6", lw=0.8)
    ax_c.set_xlabel("$X_1$ (tail 0, head 1)")
    ax_c.set_ylabel("normal gap to substrate")
    ax_c.set_title(f"(c) gap at t = {zoom_time:g}; mean curvature axis {shape.axis_curvature:.4f}, "
                   f"substrate {shape.substrate_curvature:.4f}", fontsize=9)
    ax_c.legend(fontsize=8)
    ax_c.grid(alpha=0.3)
    if axes is None:
        fig.suptitle(f"Fig. 2 - {solution.engine}, {sc.deformation}, n = {sc.n_modes}", fontsize=10)
        fig.tight_layout()
    return fig


def plot_cross_check(a: Solution, b: Solution, *, axes=None):
    """Differences of head position, angle and modal coordinates between two solutions of one scenario.

    Parameters
    ----------
    a, b : Solution
        On the same output times.
    axes : sequence of three matplotlib Axes, optional
        Where to draw; a new figure if omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if a.t.shape != b.t.shape or np.abs(a.t - b.t).max() > 1e-9:
        raise ParameterError("the two solutions must share their output times")
    created = axes is None
    fig, axes = _axes(axes, 3, figsize=(7.0, 7.0), sharex=True)
    axes[0].semilogy(a.t, np.linalg.norm(a.head - b.head, axis=1) + 1e-300, "k-")
    axes[0].set_ylabel(r"$|\Delta$ head$|$")
    axes[1].semilogy(a.t, np.abs(a.theta - b.theta) + 1e-300, "k-")
    axes[1].set_ylabel(r"$|\Delta\theta|$")
    peak = np.abs(a.modal).max(axis=0)
    rel = np.abs(a.modal - b.modal) / np.where(peak > 0, peak, 1.0)
    for k in range(rel.shape[1]):
        axes[2].semilogy(a.t, rel[:, k] + 1e-300, lw=0.8, label=f"q{k}")
    axes[2].set_ylabel(r"$|\Delta q|$ / peak")
    axes[2].set_xlabel("t")
    axes[2].legend(fontsize=7, ncol=3)
    for ax in axes:
        ax.grid(alpha=0.3)
    if created:
        fig.suptitle(f"{a.engine} vs {b.engine}", fontsize=10)
        fig.tight_layout()
    return fig
