"""Figures: the paper's Fig. 1 and Fig. 2 and engine cross-checks.

They read a :class:`~exu_floatbeam.results.Solution`'s arrays and scenario (any object with them will do) and
never import the results module: ``Solution.plot`` builds on this one.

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


def _curvature_change_time(solution):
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


_ENGINE_NAMES = {"galerkin": "standalone solver", "exudyn": "Exudyn FFRF model"}
_DEFORMATION_NAMES = {"quasi_static": "quasi-static deformation", "dynamic": "dynamic deformation"}


def _run_title(solution) -> str:
    sc = solution.scenario
    return (f"{_ENGINE_NAMES.get(solution.engine, solution.engine)}, "
            f"{_DEFORMATION_NAMES.get(sc.deformation.name, sc.deformation.name)}, n = {sc.n_modes} modes per field, "
            f"target speed {sc.speed:g}")


def _clip_start_transient(ax, t: np.ndarray, values: np.ndarray) -> None:
    """Scale ``ax`` to the errors after the start transient, and say where the transient went off scale.

    The start (the target moving off while the body is at rest) is a spike 100x the errors that follow; on a
    linear axis it would hide the change of curvature, which is the paper's point.
    """
    settle = min(50.0, 0.1 * (t[-1] - t[0])) + t[0]
    late = np.abs(values[t >= settle])
    if late.size == 0 or not np.isfinite(late).any():
        return
    top = 1.15 * float(np.nanmax(late)) or 1.0
    ax.set_ylim(-top, top)
    peak = float(np.nanmax(np.abs(values[t < settle]))) if np.any(t < settle) else 0.0
    if peak > top:
        ax.annotate(f"start transient, peak {peak:.1e}\n(off scale)", (t[0], top), xytext=(8, -4),
                    textcoords="offset points", ha="left", va="top", fontsize=7.5, color="0.35",
                    arrowprops=dict(arrowstyle="->", color="0.5", lw=0.8))


def _mark_curvature_changes(solution, axes) -> None:
    for tc in _curvature_change_time(solution):
        for ax in axes:
            ax.axvline(tc, color="0.45", lw=0.9, ls=":")
            ax.annotate(f"change of curvature\nt = {tc:.1f}", (tc, 1.0), xycoords=("data", "axes fraction"),
                        xytext=(-4, -4), textcoords="offset points", ha="right", va="top", fontsize=7.5,
                        color="0.35")


def plot_tracking_errors(solution, *, axes=None):
    """Fig. 1: (a) ``(eta(s_t) - p(1,t)) . e_i`` (solid i = 1, dashed i = 2), (b) ``theta_eta(s_t) - theta(t)``.

    The axes are scaled to the errors after the start transient (whose peak, 100x larger, is stated on the
    plot), so that the perturbation at the change of curvature, the paper's point, is visible; the change of
    curvature is marked in both panels.

    Parameters
    ----------
    solution : Solution
    axes : sequence of two matplotlib Axes, optional
        Where to draw (panels a and b); a new figure if omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax_a, ax_b) = _axes(axes, 2, figsize=(7.5, 6.0), sharex=True)
    e = solution.tracking_error
    ax_a.plot(solution.t, e[:, 0], "k-", lw=1.1, label=r"along $e_1$: $(\eta(s_t)-p(1,t))\cdot e_1$")
    ax_a.plot(solution.t, e[:, 1], "C3--", lw=1.1, label=r"along $e_2$: $(\eta(s_t)-p(1,t))\cdot e_2$")
    ax_b.plot(solution.t, e[:, 2], "k-", lw=1.1, label=r"$\theta_\eta(s_t)-\theta(t)$")
    _clip_start_transient(ax_a, solution.t, e[:, :2])
    _clip_start_transient(ax_b, solution.t, e[:, 2])
    _mark_curvature_changes(solution, (ax_a, ax_b))
    ax_a.set_ylabel(r"head position error [$\ell$]")
    ax_b.set_ylabel("orientation error [rad]")
    ax_b.set_xlabel(r"time $t$ [$\bar t$]")
    ax_a.set_title("(a) head position error in the body frame", fontsize=10)
    ax_b.set_title("(b) orientation error of the body frame", fontsize=10)
    for ax in (ax_a, ax_b):
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        ax.legend(loc="lower left", fontsize=8)
    if axes is None:
        fig.suptitle(f"Tracking errors (paper Fig. 1): {_run_title(solution)}", fontsize=10)
        fig.tight_layout()
    return fig


def _deformation_scale(solution, t: float) -> float:
    """A magnification that makes the largest elastic displacement at ``t`` about 8 % of the body length."""
    zeta = solution.state_at(t)
    rigid = zeta.copy()
    rigid[3:] = 0.0
    x1 = np.linspace(0.0, 1.0, 101)
    largest = np.abs(solution.body.axis_points(zeta, x1) - solution.body.axis_points(rigid, x1)).max()
    if largest == 0.0:
        return 1.0
    raw = 0.08 / largest
    return float(10.0 ** np.floor(np.log10(raw)) * (5.0 if raw / 10.0 ** np.floor(np.log10(raw)) >= 5 else 1.0))


def _snapshots_panel(ax, solution, times) -> None:
    sc, sub = solution.scenario, solution.scenario.substrate
    s = np.linspace(sub.s_start - 1.0, sub.s_end, 600)
    path = sub.position(s)
    ax.plot(path[:, 0], path[:, 1], color="0.55", lw=1.0, label=r"substrate $\eta(s)$")
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(times)))
    for t, c in zip(times, colors):
        if not solution.t[0] <= t <= solution.t[-1]:
            continue
        line = solution.centerline(t)
        ax.plot(line[:, 0], line[:, 1], color=c, lw=3.0, solid_capstyle="round", label=f"body at t = {t:g}")
        ax.plot(*line[-1], "o", mfc="none", mec=c, ms=9, mew=1.5)
        ax.plot(*sub.position(sc.path_parameter(t)), "x", color="k", ms=5, mew=1.2)
    ax.plot([], [], "o", mfc="none", mec="0.3", ms=9, mew=1.5, label="head (X1 = 1)")
    ax.plot([], [], "x", color="k", ms=5, mew=1.2, label=r"target $\eta(s_t)$")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(r"$x_1$ [$\ell$]")
    ax.set_ylabel(r"$x_2$ [$\ell$]")
    ax.set_title("(a) snapshots on the substrate (true scale)", fontsize=10)
    ax.legend(fontsize=7.5, loc="upper right", ncol=2)
    ax.grid(alpha=0.3)


def _zoom_panel(ax, solution, zoom_time: float, magnification: float, label: str, *, body_frame: bool = False) -> None:
    """The body at ``zoom_time`` with its undeformed (rigid) placement and the substrate near it.

    With ``body_frame`` the panel is drawn in the body's frame (x along the undeformed axis, the head at 0), the
    axis limits tight around the body: at true scale the bend of the axis toward the substrate then shows in a
    wide, low panel.
    """
    sub, body = solution.scenario.substrate, solution.body
    zeta = solution.state_at(zoom_time)
    rigid = zeta.copy()
    rigid[3:] = 0.0
    x1 = np.linspace(0.0, 1.0, 101)
    undeformed = body.axis_points(rigid, x1)
    deformed = body.axis_points(rigid + magnification * (zeta - rigid), x1)
    s_near = sub.closest(undeformed)
    near = sub.position(np.linspace(s_near.min() - 0.3, s_near.max() + 0.3, 200))
    if body_frame:
        c, s_ = np.cos(zeta[2]), np.sin(zeta[2])

        def _local(points):
            d = points - zeta[:2]
            return np.column_stack([c * d[:, 0] + s_ * d[:, 1], -s_ * d[:, 0] + c * d[:, 1]])

        undeformed, deformed, near = _local(undeformed), _local(deformed), _local(near)
        keep = (near[:, 0] > -1.15) & (near[:, 0] < 0.15)
        near = near[keep]
    ax.plot(near[:, 0], near[:, 1], color="0.55", lw=1.5, label="substrate")
    ax.plot(undeformed[:, 0], undeformed[:, 1], "k--", lw=1.0, label="undeformed axis (rigid placement)")
    scale = "true scale" if magnification == 1.0 else f"deformation x {magnification:g}"
    ax.plot(deformed[:, 0], deformed[:, 1], "C3-", lw=2.0, label=f"deformed axis ({scale})")
    ax.plot(*deformed[-1], "o", mfc="none", mec="C3", ms=7)
    if body_frame:
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(r"along the undeformed axis, head at 0 [$\ell$]")
        ax.set_ylabel(r"normal to it [$\ell$]")
    else:
        ax.set_aspect("equal", adjustable="datalim")   # true shapes; the panel keeps its size
        ax.set_xlabel(r"$x_1$ [$\ell$]")
        ax.set_ylabel(r"$x_2$ [$\ell$]")
    where = " in the body frame" if body_frame else ""
    ax.set_title(f"{label} t = {zoom_time:g}{where}, {scale}", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)


def plot_snapshots(solution, times=(0.0, 200.0, 320.0, 500.0), zoom_time: float = 310.0,
                   magnification: float | None = None, *, axes=None):
    """Fig. 2: (a) snapshots, (b) zoom at ``zoom_time`` at true scale, (c) magnified, (d) gap along X1.

    The zooms (b) and (c) are wide panels in the body's frame (x along the undeformed axis), tight around the
    body, so that the bend toward the substrate shows at true scale in (b), not only magnified in (c).

    Parameters
    ----------
    solution : Solution
    times : sequence of float
        Snapshot times of panel (a) (those outside the solution are skipped).
    zoom_time : float
        Time of the zooms (b), (c) and the gap plot (d).
    magnification : float, optional
        Factor applied to the elastic displacement in (c) (stated in its title); default one that makes the
        largest displacement about 8 % of the body length.
    axes : sequence of four matplotlib Axes, optional
        Where to draw (panels a, b, c, d); a new figure if omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if axes is None:
        fig = plt.figure(figsize=(13.0, 10.0))
        grid = fig.add_gridspec(3, 6, height_ratios=(2.2, 1.0, 1.0))
        ax_a, ax_d = fig.add_subplot(grid[0, :4]), fig.add_subplot(grid[0, 4:])
        ax_b, ax_c = fig.add_subplot(grid[1, :]), fig.add_subplot(grid[2, :])
    else:
        fig, (ax_a, ax_b, ax_c, ax_d) = _axes(axes, 4)
    factor = _deformation_scale(solution, zoom_time) if magnification is None else float(magnification)
    _snapshots_panel(ax_a, solution, times)
    _zoom_panel(ax_b, solution, zoom_time, 1.0, "(b) zoom at", body_frame=True)
    _zoom_panel(ax_c, solution, zoom_time, factor, "(c) zoom at", body_frame=True)
    shape = shape_adaptation(solution, zoom_time)
    ax_d.plot(shape.x1, shape.gap_undeformed, "k--", lw=1.0, label=f"undeformed, RMS {shape.rms_gap_undeformed:.2e}")
    ax_d.plot(shape.x1, shape.gap_deformed, "C3-", lw=1.5, label=f"deformed, RMS {shape.rms_gap_deformed:.2e}")
    ax_d.axhline(0.0, color="0.6", lw=0.8)
    ax_d.set_xlabel("$X_1$ (tail 0, head 1)")
    ax_d.set_ylabel(r"gap $(\eta(\bar s) - x)\cdot e_2$ [$\ell$]")
    ax_d.set_title(f"(d) gap to the substrate at t = {zoom_time:g}\n(> 0: the substrate lies on the $e_2$ side)",
                   fontsize=9)
    ax_d.legend(fontsize=7.5, title=f"mean curvature: axis {shape.axis_curvature:.3f}, substrate "
                                    f"{shape.substrate_curvature:.3f}", title_fontsize=7.5)
    ax_d.grid(alpha=0.3)
    if axes is None:
        fig.suptitle(f"Snapshots and shape adaptation (paper Fig. 2): {_run_title(solution)}", fontsize=10)
        fig.tight_layout()
    return fig


def plot_cross_check(a, b, *, axes=None):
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


def plot_conformity_comparison(solutions, labels, t: float = 310.0, *, axes=None):
    """Controllers side by side at ``t``: deformation to scale, magnified, and the normal gap along X1.

    Parameters
    ----------
    solutions : sequence of Solution
        Runs of the same substrate (e.g. the paper's controller and the conforming one).
    labels : sequence of str
        One per solution (column titles).
    t : float
        The instant shown.
    axes : array of matplotlib Axes, shape (3, len(solutions)), optional
        Where to draw; a new figure if omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .analysis import conformity

    solutions, labels = list(solutions), list(labels)
    if len(labels) != len(solutions) or not solutions:
        raise ParameterError(f"labels must name each of the {len(solutions)} solutions, got {len(labels)}")
    if axes is None:
        fig, axes = plt.subplots(3, len(solutions), figsize=(6.0 * len(solutions), 11.0), squeeze=False)
    else:
        axes = np.asarray(axes, dtype=object).reshape(3, len(solutions))
        fig = axes[0, 0].figure
    for column, (sol, label) in enumerate(zip(solutions, labels)):
        c = conformity(sol, t)
        factor = _deformation_scale(sol, t)
        _zoom_panel(axes[0, column], sol, t, 1.0, f"{label}:")
        _zoom_panel(axes[1, column], sol, t, factor, f"{label}:")
        shape = shape_adaptation(sol, t)
        ax = axes[2, column]
        ax.plot(shape.x1, shape.gap_undeformed, "k--", lw=1.0, label=f"undeformed, RMS {shape.rms_gap_undeformed:.2e}")
        ax.plot(shape.x1, shape.gap_deformed, "C3-", lw=1.5, label=f"deformed, RMS {shape.rms_gap_deformed:.2e}")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("$X_1$ (tail 0, head 1)")
        ax.set_ylabel(r"gap $(\eta(\bar s) - x)\cdot e_2$ [$\ell$]")
        ax.set_title(f"{label}: gap at t = {t:g}; curvature ratio {c.curvature_ratio:.3f},\nhead point "
                     f"{c.head_point_error[0]:.1e} off, tangent {abs(c.head_point_error[1]):.1e} rad", fontsize=9)
        ax.legend(fontsize=7.5)
        ax.grid(alpha=0.3)
    sc = solutions[0].scenario
    fig.suptitle(f"Shape adaptation at t = {t:g} on {type(sc.substrate).__name__}: "
                 f"{_DEFORMATION_NAMES.get(sc.deformation.name, sc.deformation.name)}", fontsize=10)
    fig.tight_layout()
    return fig
