"""Figures of a sweep: heat maps of grids, scatter plots of samples (the sweep's only matplotlib user).

matplotlib is imported inside the functions, and figures are made as
``matplotlib.figure.Figure`` objects (or drawn into a given ``ax``): no pyplot
state, no backend switch, no window. :func:`save_figure` writes a PNG atomically.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write_bytes
from ..errors import ParameterError

LOG_SPAN = 10.0   # values whose max/min reaches this (a decade or more) use a log colour scale (log="auto")


def use_log(values: np.ndarray, log: bool | str) -> bool:
    """Whether to draw ``values`` on a log colour scale.

    Parameters
    ----------
    values : ndarray, shape (k,)
    log : bool or "auto"
        "auto": when every finite value is > 0 and they span a decade or more.

    Returns
    -------
    bool
    """
    finite = values[np.isfinite(values)]
    if log == "auto":
        return bool(finite.size and finite.min() > 0 and finite.max() / finite.min() >= LOG_SPAN)
    if log and finite.size and not finite.min() > 0:
        raise ParameterError(f"log=True needs positive values, got a minimum of {finite.min()!r}")
    return bool(log)


def _axes(ax, figsize):
    if ax is not None:
        return ax.figure, ax
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _norm(values: np.ndarray, log: bool):
    from matplotlib.colors import LogNorm, Normalize

    finite = values[np.isfinite(values)]
    if not finite.size:
        return Normalize(0.0, 1.0)
    return LogNorm(finite.min(), finite.max()) if log else Normalize(finite.min(), finite.max())


def _label(v: Any) -> str:
    return f"{v:.3g}" if isinstance(v, (float, np.floating)) else str(v)


def _short(v: float) -> str:
    """A cell annotation: two significant digits, ``4.6e-4`` style below 0.01 and from 1000."""
    if v == 0 or 0.01 <= abs(v) < 1000:
        return f"{v:.2g}"
    mantissa, exponent = f"{v:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def heatmap(xs: Sequence, ys: Sequence, values: np.ndarray, *, x_label: str, y_label: str, value_label: str,
            log: bool | str = "auto", ax=None, cmap: str = "viridis", annotate: bool | None = None, title: str = ""):
    """Cells of a grid, one per (x, y) pair, coloured by value (NaN cells grey).

    Parameters
    ----------
    xs : sequence, shape (n_x,)
        The sorted distinct x values (one column of cells each, equally wide).
    ys : sequence, shape (n_y,)
        The sorted distinct y values.
    values : ndarray, shape (n_y, n_x)
        Cell values; NaN for a missing or failed run.
    x_label, y_label, value_label : str
    log : bool or "auto"
        Log colour scale (see :func:`use_log`).
    ax : matplotlib Axes, optional
        Draw into it; default a new Figure.
    cmap : str
    annotate : bool, optional
        Write each value into its cell (default: grids up to 12 x 12).
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib

    values = np.asarray(values, dtype=float)
    fig, ax = _axes(ax, (1.6 + 0.75 * max(len(xs), 4), 1.2 + 0.55 * max(len(ys), 4)))
    logscale = use_log(values.ravel(), log)
    colormap = matplotlib.colormaps[cmap].with_extremes(bad="0.85")
    norm = _norm(values.ravel(), logscale)
    mesh = ax.pcolormesh(np.arange(len(xs) + 1) - 0.5, np.arange(len(ys) + 1) - 0.5,
                         np.ma.masked_invalid(values), cmap=colormap, norm=norm, shading="flat")
    ax.set_xticks(range(len(xs)), [_label(v) for v in xs], rotation=45 if len(xs) > 6 else 0)
    ax.set_yticks(range(len(ys)), [_label(v) for v in ys])
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    if title:
        ax.set_title(title, fontsize=10)
    fig.colorbar(mesh, ax=ax, label=value_label + (" (log scale)" if logscale else ""))
    if annotate if annotate is not None else max(len(xs), len(ys)) <= 12:
        _annotate(ax, values, norm)
    return fig


def _annotate(ax, values: np.ndarray, norm) -> None:
    """Each cell's value in the cell (white on dark colours), ``-`` in the cells without one."""
    for (j, i), v in np.ndenumerate(values):
        if math.isfinite(v):
            ax.text(i, j, _short(v), ha="center", va="center", fontsize=7, color="white" if norm(v) < 0.5 else "black")
        else:
            ax.text(i, j, "-", ha="center", va="center", fontsize=7, color="0.3")


def scatter(x: np.ndarray, y: np.ndarray, values: np.ndarray | None, *, x_label: str, y_label: str,
            value_label: str = "", log: bool | str = "auto", xlog: bool = False, ylog: bool = False, ax=None,
            cmap: str = "viridis", title: str = ""):
    """Points at (x, y) coloured by value; runs without a value (failed) as grey crosses.

    Parameters
    ----------
    x, y : ndarray, shape (k,)
    values : ndarray, shape (k,), optional
        Colour values; None draws plain points.
    x_label, y_label, value_label : str
    log : bool or "auto"
        Log colour scale (see :func:`use_log`).
    xlog, ylog : bool
        Log axes.
    ax : matplotlib Axes, optional
    cmap : str
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    fig, ax = _axes(ax, (6.0, 4.6))
    if values is None:
        ax.scatter(x, y, s=18, color="C0")
    else:
        values = np.asarray(values, dtype=float)
        good = np.isfinite(values)
        logscale = use_log(values, log)
        points = ax.scatter(x[good], y[good], c=values[good], s=22, cmap=cmap, norm=_norm(values, logscale))
        if (~good).any():
            ax.scatter(x[~good], y[~good], marker="x", s=22, color="0.5", label="no value (failed run)")
            ax.legend(loc="best", fontsize=8)
        fig.colorbar(points, ax=ax, label=value_label + (" (log scale)" if logscale else ""))
    if xlog:
        ax.set_xscale("log")
    if ylog:
        ax.set_yscale("log")
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(alpha=0.3)
    if title:
        ax.set_title(title, fontsize=10)
    return fig


def figure_png(fig, dpi: int = 150) -> bytes:
    """PNG content of ``fig``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    dpi : int

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def save_figure(fig, path, dpi: int = 150) -> Path:
    """Write ``fig`` as a PNG to ``path`` atomically.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path
        Must end in ``.png``.
    dpi : int

    Returns
    -------
    Path
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ParameterError(f"path must end in .png, got {str(path)!r}")
    return atomic_write_bytes(path, figure_png(fig, dpi))
