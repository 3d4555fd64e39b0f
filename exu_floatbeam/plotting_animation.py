"""An animation of a run: the body on its substrate over time, with the head's target, written as GIF or MP4.

Drawn with matplotlib's animation writers: ffmpeg when it is on the PATH (MP4, and GIF), else Pillow (GIF
only; Pillow comes with matplotlib). The body is its surface through the stations (the deformed axis offset by
the half-thickness along the deformed cross-sections, from the body's point cloud); the view follows the body,
and an inset shows where it is on the whole substrate. The file is written atomically (a temporary file in the
target folder, renamed when complete), and a progress bar goes to stderr while the frames are drawn.

Like :mod:`exu_floatbeam.plotting` it reads a solution's arrays and scenario (any object with them will do) and
leaves the user's matplotlib backend alone.
"""

from __future__ import annotations

import math
import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from ._io import atomic_output_path
from ._validate import integer, positive
from .errors import ParameterError, ParameterTypeError

FORMATS = (".gif", ".mp4")
VIEW_HALF_WIDTH = 1.2     # body lengths shown on either side of the body's middle


def body_outline(body, zeta: np.ndarray, half_thickness: float | None = None) -> np.ndarray:
    """The body's surface in the plane: a closed polygon through the stations at X2 = -h/2 and +h/2.

    The point cloud sits at X2 = -r and +r (r = sqrt(alpha2), the radius of gyration); the displacement is
    linear in X2, so the surface at X2 = +-h/2 is the axis plus (h / 2r) times each point's offset from it.

    Parameters
    ----------
    body : FloatingBody
    zeta : ndarray, shape (3 + m,)
        Generalized coordinates.
    half_thickness : float, optional
        h/2; default that of a rectangular section, sqrt(3 alpha2) (nondimensional).

    Returns
    -------
    ndarray, shape (2 N + 1, 2)
        Tail to head along X2 = -h/2, back along X2 = +h/2, closed.
    """
    n = len(body.stations)
    points = body.point_positions(np.asarray(zeta, dtype=float))
    axis = body.axis_points(zeta)
    h = math.sqrt(3.0) * body.radius if half_thickness is None else half_thickness
    factor = h / body.radius
    lower = axis + factor * (points[:n] - axis)
    upper = axis + factor * (points[n:] - axis)
    return np.concatenate([lower, upper[::-1], lower[:1]])


class ProgressBar:
    """A text progress bar on ``stream`` (stderr): redrawn in place on a terminal, a line per 10 % otherwise.

    Parameters
    ----------
    total : int
        Steps to come.
    label : str
        What is counted.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, total: int, label: str, stream=None):
        self.total, self.label = max(int(total), 1), label
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start, self.next_tenth = time.perf_counter(), 1

    def __call__(self, done: int, total: int | None = None) -> None:
        """Report ``done`` of ``total`` steps (matplotlib's ``progress_callback(i, n)`` passes the index)."""
        total = self.total if total is None else max(int(total), 1)
        fraction = min(max(done / total, 0.0), 1.0)
        elapsed = time.perf_counter() - self.start
        bar = "#" * int(30 * fraction) + "." * (30 - int(30 * fraction))
        text = f"  {self.label} [{bar}] {done}/{total} ({elapsed:.1f} s)"
        if self.tty:
            print("\r" + text, end="\n" if done >= total else "", file=self.stream, flush=True)
        elif fraction * 10 >= self.next_tenth or done >= total:
            self.next_tenth = int(fraction * 10) + 1
            print(text, file=self.stream, flush=True)


def writer_for(path: Path, fps: float):
    """The matplotlib writer for ``path``: ffmpeg if available (MP4, GIF), else Pillow (GIF).

    Parameters
    ----------
    path : pathlib.Path
        Ending in ``.gif`` or ``.mp4``.
    fps : float
        Frames per second.

    Returns
    -------
    matplotlib.animation.AbstractMovieWriter
    """
    from matplotlib import animation

    if path.suffix.lower() not in FORMATS:
        raise ParameterError(f"the animation file must end in {' or '.join(FORMATS)}, got {str(path)!r}")
    if animation.writers.is_available("ffmpeg") and shutil.which("ffmpeg"):
        return animation.FFMpegWriter(fps=fps)
    if path.suffix.lower() == ".mp4":
        raise ParameterError(f"writing {str(path)!r} needs ffmpeg on the PATH, which is not found; install ffmpeg "
                             f"or write a .gif (drawn with Pillow)")
    return animation.PillowWriter(fps=fps)


def animate(solution, path, *, frames: int = 100, fps: float = 20.0, dpi: int = 80, progress: bool = True) -> Path:
    """Write an animation of ``solution``: the body on the substrate over time with the head's target.

    Parameters
    ----------
    solution : Solution
    path : str or os.PathLike
        The file, ``.gif`` (ffmpeg or Pillow) or ``.mp4`` (ffmpeg); its folder must exist.
    frames : int
        Frames, equally spaced over the solution's time range (2 to 5000).
    fps : float
        Frames per second of the file.
    dpi : int
        Resolution of the frames (the figure is 7.2 x 4.5 inches).
    progress : bool
        Draw a progress bar on stderr.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    if not isinstance(path, (str, os.PathLike)) or str(path) == "":
        raise ParameterTypeError(f"path must be a str or os.PathLike file name, got {path!r}")
    path = Path(path)
    frames = integer("frames", frames, 2, 5000)
    fps, dpi = positive("fps", fps), integer("dpi", dpi, 10, 600)
    writer = writer_for(path, fps)
    bar = ProgressBar(frames, f"animation {path.name}") if progress else None
    import matplotlib.pyplot as plt
    from matplotlib import animation

    with atomic_output_path(path) as temporary:          # the folder is checked before anything is drawn
        fig, update = _scene(solution, np.linspace(solution.t[0], solution.t[-1], frames))
        try:
            movie = animation.FuncAnimation(fig, update, frames=frames, blit=False, repeat=False)
            movie.save(str(temporary), writer=writer, dpi=dpi,
                       progress_callback=None if bar is None else (lambda i, n: bar(i + 1, n)))
        finally:
            plt.close(fig)
    return path


def _scene(solution, times):
    """The figure and its ``update(frame)``: substrate, body surface, head target, an overview inset."""
    import matplotlib.pyplot as plt

    sc, body = solution.scenario, solution.body
    sub = sc.substrate
    s = np.linspace(sub.s_start - 1.0, sub.s_end, 1200)
    curve = sub.position(s)
    fig, ax = plt.subplots(figsize=(7.2, 4.5))
    ax.plot(curve[:, 0], curve[:, 1], color="0.45", lw=1.5, label=r"substrate $\eta(s)$")
    (outline,) = ax.fill(*body_outline(body, solution.state_at(times[0])).T, color="C0", alpha=0.85, lw=1.0,
                         ec="C0", label="body (surface through the stations)")
    (axis_line,) = ax.plot([], [], color="white", lw=0.8)
    (head,) = ax.plot([], [], "o", mfc="none", mec="C3", ms=7, mew=1.5, label="head (X1 = 1)")
    (target,) = ax.plot([], [], "x", color="k", ms=7, mew=1.5, label=r"target $\eta(s_t)$")
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(r"$x_1$ [$\ell$]")
    ax.set_ylabel(r"$x_2$ [$\ell$]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.9)
    title = ax.set_title("", fontsize=9)
    inset = fig.add_axes([0.74, 0.62, 0.22, 0.28])
    inset.plot(curve[:, 0], curve[:, 1], color="0.45", lw=1.0)
    (where,) = inset.plot([], [], "o", color="C0", ms=4)
    inset.set_aspect("equal", adjustable="datalim")
    inset.set_xticks([])
    inset.set_yticks([])
    inset.set_title("whole substrate", fontsize=7)

    def _update(frame: int):
        t = float(times[frame])
        zeta = solution.state_at(t)
        outline.set_xy(body_outline(body, zeta))
        axis = body.axis_points(zeta)
        axis_line.set_data(axis[:, 0], axis[:, 1])
        head.set_data([axis[-1, 0]], [axis[-1, 1]])
        goal = sub.position(sc.path_parameter(t))
        target.set_data([goal[0]], [goal[1]])
        middle = 0.5 * (axis.min(axis=0) + axis.max(axis=0))
        ax.set_xlim(middle[0] - VIEW_HALF_WIDTH, middle[0] + VIEW_HALF_WIDTH)
        ax.set_ylim(middle[1] - 0.625 * VIEW_HALF_WIDTH, middle[1] + 0.625 * VIEW_HALF_WIDTH)
        where.set_data([middle[0]], [middle[1]])
        title.set_text(f"t = {t:7.2f} (of {times[-1]:g}), {sc.deformation.name}, n = {sc.n_modes}, "
                       f"{solution.engine}")
        return outline, axis_line, head, target, where, title

    _update(0)
    return fig, _update
