"""A smooth curve through user points (natural cubic spline), also read from CSV."""

import dataclasses
import io
import re
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import CurveError
from ._curve import Curve


def _validate_points(points, name="points", labels=None):
    """Check points, shape (N, 2); ``labels(i)`` names row i in messages (default ``"row i"``)."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"{name} must be a real array of shape (N, 2): {err}") from err
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise CurveError(f"{name} must have shape (N, 2), got shape {arr.shape}")
    label = labels or (lambda i: f"row {i}")
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if len(bad):
        raise CurveError(f"{name} contains NaN or inf values "
                         f"({', '.join(label(i) for i in bad[:5])})")
    if len(arr) < 2 or not np.any(arr != arr[0]):
        distinct = min(len(arr), 1)
        raise CurveError(f"{name} must contain at least two distinct points, got {len(arr)} "
                         f"point(s) with {distinct} distinct")
    repeated = np.flatnonzero(np.all(arr[1:] == arr[:-1], axis=1))
    if len(repeated):
        pairs = "; ".join(f"{label(i)} and {label(i + 1)}" for i in repeated[:5])
        raise CurveError(f"{name} has repeated consecutive points ({pairs}); "
                         "remove the duplicates")
    return arr


@dataclasses.dataclass(frozen=True, repr=False)
class SplineCurve(Curve):
    """C2 interpolating cubic spline through user points.

    A natural cubic spline (`scipy.interpolate.CubicSpline`) of both
    coordinates over the cumulative chord length (u_0 = 0,
    u_i = u_{i-1} + |x_i - x_{i-1}|), so s in [0, total chord length]; through
    two points it is the straight segment.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Interpolated points: N >= 2, at least two distinct, no repeated
        consecutive points.
    """

    points: tuple

    def __post_init__(self):
        arr = _validate_points(self.points)
        object.__setattr__(self, "points", tuple(map(tuple, arr.tolist())))
        chord = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(arr, axis=0).T))])
        spline = CubicSpline(chord, arr, axis=0, bc_type="natural")
        # complex power-basis coefficients per interval, eta = c3 h^3 + c2 h^2 + c1 h + c0
        # with h = s - knot, plus the derivative's 3 c3, 2 c2 and 6 c3
        c3, c2, c1, c0 = spline.c[..., 0] + 1j * spline.c[..., 1]
        coefficients = (c3, c2, c1, c0, 3.0 * c3, 2.0 * c2, 6.0 * c3)
        for value in coefficients + (spline.x,):
            value.flags.writeable = False
        object.__setattr__(self, "_knots", spline.x)
        object.__setattr__(self, "_coefficients", coefficients)
        self._build_table()

    s_start = property(lambda self: 0.0, doc="0.")
    s_end = property(lambda self: float(self._knots[-1]), doc="Total chord length.")
    breakpoints = property(lambda self: (), doc="() (the spline is C2).")

    def _nodes(self):
        return self._knots

    def _eval(self, s):
        i = np.searchsorted(self._knots[1:-1], s, side="right")  # interval index
        h = s - self._knots[i]
        c3, c2, c1, c0, d2, d1, e1 = (c[i] for c in self._coefficients)
        return ((c3 * h + c2) * h + c1) * h + c0, (d2 * h + d1) * h + c1, e1 * h + 2.0 * c2

    def _parameters(self):
        return {"points": [list(p) for p in self.points]}

    def __repr__(self):
        return f"SplineCurve(<{len(self.points)} points>, s_end={self.s_end:.6g})"

    @classmethod
    def from_csv(cls, path, *, header: bool | None = None):
        """Read the points from a text file of two numeric columns x, y, one point per line.

        The columns are separated by a comma, a semicolon, tabs or spaces; blank
        lines and lines starting with ``#`` are ignored. A header line is the first
        data line when every one of its fields is non-numeric (``x,y``); a line
        with a number and a typo (``0,O``) is an error naming the line, not a header.

        Parameters
        ----------
        path : str or os.PathLike
            The file.
        header : bool, optional
            True: the first data line is a header (skipped whatever it holds); False: there is none;
            None (default): decide by the rule above.

        Returns
        -------
        SplineCurve
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as err:
            raise CurveError(f"cannot read curve file '{path}': {err}") from err
        if header not in (None, True, False):
            raise CurveError(f"header must be True, False or None, got {header!r}")
        lines = text.splitlines()
        first = next((k for k, line in enumerate(lines) if _is_data(line)), None)
        if first is not None:
            fields = [f for f in re.split(r"[,;\s]+", lines[first].strip()) if f]
            if header is True or (header is None and not any(_is_number(f) for f in fields)):
                lines[first] = ""                    # the header: skipped like a blank line
        if first is None or not any(_is_data(line) for line in lines[first:]):
            raise CurveError(f"curve file '{path}' contains no data rows")
        rows = _fast_rows(lines)
        numbers = None

        def label(i: int) -> str:                    # the file line of data row i, counted when a message needs it
            nonlocal numbers
            numbers = numbers or [k for k, line in enumerate(lines, start=1) if _is_data(line)]
            return f"line {numbers[i]}"

        if rows is None:                 # some line is not two numbers: find it and say which
            rows = _checked_rows(path, lines)
        return cls(_validate_points(rows, name=f"curve file '{path}'", labels=label))


def _is_data(line: str) -> bool:
    text = line.strip()
    return bool(text) and not text.startswith("#")


_SEPARATORS = str.maketrans(",;", "  ")


def _fast_rows(lines):
    """The data lines as an (N, 2) array by numpy's parser (blank and ``#`` lines skipped), or None if one is
    not two numbers."""
    body = "\n".join(lines).translate(_SEPARATORS)
    try:
        rows = np.loadtxt(io.StringIO(body), dtype=float, ndmin=2, comments="#")
    except ValueError:
        return None
    return rows if rows.shape[1] == 2 else None


def _checked_rows(path, lines):
    """The data lines parsed one by one; the first that is not two numbers is an error naming it."""
    rows = []
    for number, line in enumerate(lines, start=1):
        if not _is_data(line):
            continue
        text = line.strip()
        fields = [f for f in re.split(r"[,;\s]+", text) if f]
        if not all(_is_number(f) for f in fields):
            raise CurveError(f"line {number} of '{path}' is not numeric: {text!r} (a header is accepted only "
                             f"as the first line, with no numeric field)")
        if len(fields) != 2:
            raise CurveError(f"line {number} of '{path}' has {len(fields)} columns, expected 2 (x, y)")
        rows.append([float(f) for f in fields])
    return rows


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
