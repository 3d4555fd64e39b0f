"""Simulation results: one :class:`Solution` type from every engine, stored as ``.npz``.

Files carry ``format_version`` and the scenario as JSON; nothing is pickled.
Writes are atomic (temporary file in the target folder, then ``os.replace``).
Files of format 1 (before :class:`RunInfo`) are still read.
"""

from __future__ import annotations

import io
import json
import platform
import zipfile
from dataclasses import asdict, dataclass, field, fields
from functools import cached_property
from pathlib import Path

import numpy as np

from ._io import atomic_write_bytes
from ._validate import named_arrays
from .analysis import conformity
from .discretization import build_body
from .errors import FloatBeamError, ParameterError, ParameterTypeError, SolutionFileError
from .model.control import tracking_errors
from .scenario import Scenario

FORMAT_VERSION = 2
_ARRAYS = ("t", "s", "head", "theta", "tracking_error", "modal", "velocity", "head_section")
_OUTPUT_PREFIX = "output__"


def package_versions() -> dict:
    """Versions of the packages a result depends on.

    Returns
    -------
    dict
        ``{"exu_floatbeam", "numpy", "scipy", "python", "exudyn" (if installed)}``.
    """
    import importlib.metadata as md

    import scipy

    from . import __version__
    out = {"exu_floatbeam": __version__, "numpy": np.__version__, "scipy": scipy.__version__,
           "python": platform.python_version()}
    try:
        out["exudyn"] = md.version("exudyn")
    except md.PackageNotFoundError:
        pass
    return out


@dataclass(frozen=True)
class RunInfo:
    """How a solution was computed.

    Attributes
    ----------
    engine : str
        ``"galerkin"`` or ``"exudyn"``.
    deformation : str
        ``"quasi_static"`` or ``"dynamic"``.
    method : str
        The integrator (scipy method name, or the Exudyn solver).
    rtol, atol : float
        Its tolerances (for Exudyn: the one tolerance it applies as both).
    wall_time : float
        Seconds spent integrating (NaN if unknown).
    versions : dict
        :func:`package_versions` at run time.
    details : dict
        Engine-specific counters and settings (JSON values), e.g. ``n_rhs``, ``closest_points``.
    """

    engine: str
    deformation: str = ""
    method: str = ""
    rtol: float = float("nan")
    atol: float = float("nan")
    wall_time: float = float("nan")
    versions: dict = field(default_factory=dict)
    details: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-serializable dict.

        Returns
        -------
        dict
        """
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> RunInfo:
        """Inverse of :meth:`to_dict` (unknown keys are kept in ``details``).

        Parameters
        ----------
        data : dict

        Returns
        -------
        RunInfo
        """
        known = {f.name for f in fields(cls)}
        kwargs = {k: v for k, v in data.items() if k in known}
        extra = {k: v for k, v in data.items() if k not in known}
        if extra:
            kwargs["details"] = {**kwargs.get("details", {}), **extra}
        return cls(**kwargs)


@dataclass(frozen=True, eq=False)
class Solution:
    """Time history of one simulation (nondimensional paper units).

    Build one with :meth:`from_coordinates`.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Output times.
    s : ndarray, shape (N,)
        Target path parameter ``speed * t``.
    head : ndarray, shape (N, 2)
        Global position of the frame origin, the undeformed head point ``p(1)``.
    theta : ndarray, shape (N,)
        Frame angle [rad] (continuous).
    tracking_error : ndarray, shape (N, 3)
        ``((eta(s) - p(1)) . e1, (eta(s) - p(1)) . e2, theta_eta(s) - theta)`` (Fig. 1).
    modal : ndarray, shape (N, m)
        Modal amplitudes ``(a, b, c)`` (``m = 3 n`` for the free-free basis).
    velocity : ndarray, shape (N, 3 + m)
        Generalized velocities; in ``quasi_static`` runs the modal part is NaN
        (the deformation is slaved to the rigid state and has no state velocity).
    head_section : ndarray, shape (N, 2)
        Global position of the deformed head axis point (X1 = 1, X2 = 0).
    scenario : Scenario
    info : RunInfo
        Engine, integrator, tolerances, run time, versions.
    outputs : dict of str to ndarray
        Named arrays of shape (N, ...) that the run's loads report at the output times, e.g.
        ``contact_normal_force`` (N, stations), ``contact_total_force`` (N, 2) (docs/contact.md); empty
        for the paper's model.
    """

    t: np.ndarray
    s: np.ndarray
    head: np.ndarray
    theta: np.ndarray
    tracking_error: np.ndarray
    modal: np.ndarray
    velocity: np.ndarray
    head_section: np.ndarray
    scenario: Scenario
    info: RunInfo
    outputs: dict = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "outputs", named_arrays("outputs", self.outputs, np.shape(self.t)[0]))

    @classmethod
    def from_coordinates(cls, scenario: Scenario, t, zeta, zeta_dot, info: RunInfo,
                         outputs: dict | None = None) -> Solution:
        """The solution of ``scenario`` from the body's coordinates at the output times (every engine's assembly).

        Parameters
        ----------
        scenario : Scenario
        t : array_like, shape (N,)
            Output times.
        zeta, zeta_dot : array_like, shape (N, 3 + m)
            Generalized coordinates ``(d1, d2, theta, q)`` and their rates.
        info : RunInfo
        outputs : dict of str to ndarray, optional
            Named arrays of shape (N, ...) (see the class docstring).

        Returns
        -------
        Solution
        """
        t, zeta, zeta_dot = (np.asarray(a, dtype=float) for a in (t, zeta, zeta_dot))
        if t.ndim != 1 or zeta.ndim != 2 or zeta.shape[0] != t.size or zeta_dot.shape != zeta.shape:
            raise ParameterError(f"zeta and zeta_dot must have shape (len(t), 3 + m) = ({t.size}, 3 + m), got "
                                 f"{zeta.shape} and {zeta_dot.shape}")
        body = build_body(scenario)
        if zeta.shape[1] != body.n_coordinates:
            raise ParameterError(f"zeta has {zeta.shape[1]} coordinates, the scenario's body {body.n_coordinates}")
        q = zeta[:, 3:]
        local = q @ body.head_shape.T                                  # (N, 2) in the body frame
        c, s_ = np.cos(zeta[:, 2]), np.sin(zeta[:, 2])
        head_section = zeta[:, :2] + np.column_stack([c * local[:, 0] - s_ * local[:, 1],
                                                      s_ * local[:, 0] + c * local[:, 1]])
        s = scenario.path_parameter(t)
        solution = cls(t=t, s=s, head=zeta[:, :2].copy(), theta=zeta[:, 2].copy(),
                       tracking_error=tracking_errors(scenario.substrate, s, zeta[:, :2], zeta[:, 2]),
                       modal=q.copy(), velocity=zeta_dot.copy(), head_section=head_section, scenario=scenario,
                       info=info, outputs=dict(outputs or {}))
        solution.__dict__["body"] = body      # the cached_property's slot
        return solution

    @property
    def engine(self) -> str:
        """``self.info.engine``."""
        return self.info.engine

    @property
    def wall_time(self) -> float:
        """``self.info.wall_time``: seconds spent integrating."""
        return self.info.wall_time

    @property
    def n(self) -> int:
        """Modes per field (the scenario's ``n_modes``)."""
        return self.scenario.n_modes

    @cached_property
    def body(self):
        """The discrete body (:class:`~exu_floatbeam.model.body.FloatingBody`) of the scenario, rebuilt on demand."""
        return build_body(self.scenario)

    def state_at(self, t: float) -> np.ndarray:
        """Generalized coordinates ``zeta = (d1, d2, theta, q)`` at ``t``, linearly interpolated.

        Parameters
        ----------
        t : float
            Within the solution's time range.

        Returns
        -------
        ndarray, shape (3 + m,)
        """
        t = float(t)
        if not self.t[0] - 1e-12 <= t <= self.t[-1] + 1e-12:
            raise ParameterError(f"t must lie in [{self.t[0]}, {self.t[-1]}], got {t!r}")
        columns = np.column_stack([self.head, self.theta, self.modal])
        return np.array([np.interp(t, self.t, col) for col in columns.T])

    def centerline(self, t: float, X1=None) -> np.ndarray:
        """Global points of the deformed axis at time ``t``.

        Parameters
        ----------
        t : float
            Time within the solution's range (linear interpolation between outputs).
        X1 : array_like, shape (k,), optional
            Material coordinates in [0, 1]; default 101 equally spaced points.

        Returns
        -------
        ndarray, shape (k, 2)
        """
        if X1 is None:
            x1 = np.linspace(0.0, 1.0, 101)
        else:
            try:
                x1 = np.atleast_1d(np.asarray(X1, dtype=float))
            except (TypeError, ValueError) as err:
                raise ParameterTypeError(f"X1 must be a 1-D array of real values in [0, 1], got {X1!r}") from err
            if x1.ndim != 1:
                raise ParameterError(f"X1 must be a 1-D array of values in [0, 1], got shape {x1.shape}")
            bad = np.flatnonzero(~((x1 >= 0.0) & (x1 <= 1.0)))   # also NaN
            if bad.size:
                raise ParameterError(f"X1 must hold material coordinates in [0, 1], got {float(x1[bad[0]])!r} at index "
                                     f"{bad[0]}" + (f" (and {bad.size - 1} more outside)" if bad.size > 1 else ""))
        return self.body.axis_points(self.state_at(t), x1)

    def summary(self, t: float | None = None) -> dict:
        """The conformity metrics at ``t`` (default: the last output time) with the run's controller choices.

        Parameters
        ----------
        t : float, optional

        Returns
        -------
        dict
            ``engine``, ``controller`` and :meth:`~exu_floatbeam.analysis.Conformity.to_dict` of
            :func:`~exu_floatbeam.analysis.conformity` (peaks over t in [50, 330]).
        """
        t = float(self.t[-1]) if t is None else float(t)
        return {"engine": self.engine, "controller": self.scenario.controller_options(), "n_modes": self.n,
                "deformation": self.scenario.deformation.name, **conformity(self, t).to_dict()}

    def plot(self, ax=None):
        """Fig. 1 of this solution (:func:`exu_floatbeam.plotting.plot_tracking_errors`).

        Parameters
        ----------
        ax : sequence of two matplotlib Axes, optional
            Where to draw (a new figure if omitted).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import plot_tracking_errors  # deferred: importing the package imports no matplotlib
        return plot_tracking_errors(self, axes=ax)

    def animate(self, path, *, frames: int = 100, fps: float = 20.0, dpi: int = 80, progress: bool = True) -> Path:
        """Write an animation of this run: the body on its substrate over time with the head's target.

        :func:`exu_floatbeam.plotting_animation.animate`: GIF (ffmpeg when present, else Pillow) or MP4
        (ffmpeg), written atomically, with a progress bar on stderr.

        Parameters
        ----------
        path : str or os.PathLike
            ``.gif`` or ``.mp4``; its folder must exist.
        frames : int
            Frames over the run's time range.
        fps : float
            Frames per second.
        dpi : int
            Resolution (the frame is 7.2 x 4.5 inches).
        progress : bool
            Draw the progress bar.

        Returns
        -------
        pathlib.Path
        """
        from .plotting_animation import animate  # deferred: importing the package imports no matplotlib
        return animate(self, path, frames=frames, fps=fps, dpi=dpi, progress=progress)

    # ------------------------------------------------------------------ files
    def save(self, path) -> Path:
        """Write the solution to ``path`` (``.npz``, atomically).

        Parameters
        ----------
        path : str or os.PathLike
            Target file, ending in ``.npz``; its folder must exist.

        Returns
        -------
        pathlib.Path
        """
        path = _path("path", path)
        if path.suffix != ".npz":
            raise ParameterError(f"path must end in .npz, got {str(path)!r}")
        return atomic_write_bytes(path, self.to_bytes())

    def to_bytes(self) -> bytes:
        """The ``.npz`` file content that :meth:`save` writes.

        Returns
        -------
        bytes
        """
        buf = io.BytesIO()
        meta = {"format_version": FORMAT_VERSION, "scenario": self.scenario.to_dict(), "info": self.info.to_dict(),
                "outputs": sorted(self.outputs)}
        extra = {_OUTPUT_PREFIX + k: v for k, v in self.outputs.items()}
        np.savez_compressed(buf, meta=np.array(json.dumps(meta)), **{k: getattr(self, k) for k in _ARRAYS}, **extra)
        return buf.getvalue()

    @classmethod
    def load(cls, path, *, scenario: Scenario | None = None) -> Solution:
        """Read a file written by :meth:`save`.

        Parameters
        ----------
        path : str or os.PathLike
        scenario : Scenario, optional
            Use this scenario instead of the one stored (needed when the run used objects that a file
            cannot hold, e.g. a user's own basis).

        Returns
        -------
        Solution

        Raises
        ------
        SolutionFileError
            Naming the file and what is wrong (missing, truncated, corrupt, another format, wrong shapes).
        """
        path = _path("path", path)
        meta, arrays = _read_npz(path)
        try:
            version = meta.get("format_version")
            if version not in (1, FORMAT_VERSION):
                raise SolutionFileError(f"{str(path)!r} has format_version {version!r}; this version reads 1 and "
                                        f"{FORMAT_VERSION}")
            if scenario is None:
                scenario = Scenario.from_dict(meta["scenario"])
            info = (RunInfo(engine=meta["engine"], wall_time=meta.get("wall_time", float("nan")),
                            details=dict(meta.get("info", {}))) if version == 1 else RunInfo.from_dict(meta["info"]))
        except SolutionFileError:
            raise
        except (KeyError, TypeError, AttributeError, FloatBeamError, ValueError) as err:
            raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: its metadata is incomplete or "
                                    f"wrong ({type(err).__name__}: {err})") from err
        _check_shapes(path, arrays)
        _check_values(path, arrays)
        outputs = arrays.pop("outputs")
        try:
            return cls(scenario=scenario, info=info, outputs=outputs, **arrays)
        except ParameterError as err:
            raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: {err}") from err


def _read_npz(path: Path) -> tuple[dict, dict]:
    if not path.is_file():
        raise SolutionFileError(f"cannot read a Solution from {str(path)!r}: no such file")
    try:
        with np.load(path, allow_pickle=False) as data:
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise SolutionFileError(f"{str(path)!r} is a single .npy array, not a Solution file (.npz)")
            missing = [k for k in ("meta", *_ARRAYS) if k not in data.files]
            if missing:
                raise SolutionFileError(f"{str(path)!r} is not a Solution file: it lacks {', '.join(missing)}")
            meta = json.loads(str(data["meta"]))
            arrays = {k: np.asarray(data[k], dtype=float) for k in _ARRAYS}
            names = meta.get("outputs", []) if isinstance(meta, dict) else []
            missing = [n for n in names if not isinstance(n, str) or _OUTPUT_PREFIX + n not in data.files]
            if missing:
                raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: its outputs "
                                        f"{', '.join(map(str, missing))} are missing")
            arrays["outputs"] = {n: np.asarray(data[_OUTPUT_PREFIX + n], dtype=float) for n in names}
    except SolutionFileError:
        raise
    except (OSError, zipfile.BadZipFile, EOFError, ValueError, KeyError, TypeError) as err:
        raise SolutionFileError(f"cannot read a Solution from {str(path)!r}: the file is truncated, corrupt or not "
                                f"an .npz file ({type(err).__name__})") from err
    if not isinstance(meta, dict):
        raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: its metadata is a "
                                f"{type(meta).__name__}, not a dict")
    return meta, arrays


def _check_shapes(path: Path, arrays: dict) -> None:
    n = arrays["t"].shape[0] if arrays["t"].ndim == 1 else -1
    m = arrays["modal"].shape[1] if arrays["modal"].ndim == 2 else -1
    expected = {"t": (n,), "s": (n,), "head": (n, 2), "theta": (n,), "tracking_error": (n, 3), "modal": (n, m),
                "velocity": (n, 3 + m), "head_section": (n, 2)}
    wrong = [f"{k} {arrays[k].shape} (expected {v})" for k, v in expected.items() if arrays[k].shape != v]
    if n < 1 or m < 0 or wrong:
        raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: wrong array shapes: "
                                + (", ".join(wrong) if wrong else "t must be 1-D and modal 2-D"))



def _check_values(path: Path, arrays: dict) -> None:
    """Finite, increasing output times and finite coordinates (the velocity may hold NaN: quasi-static runs)."""
    t = arrays["t"]
    if not np.all(np.isfinite(t)):
        raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: its output times t hold "
                                f"{np.count_nonzero(~np.isfinite(t))} non-finite values (of {t.size})")
    if np.any(np.diff(t) <= 0.0):
        k = int(np.flatnonzero(np.diff(t) <= 0.0)[0])
        raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: its output times t do not increase "
                                f"(t[{k}] = {t[k]!r}, t[{k + 1}] = {t[k + 1]!r})")
    for name in ("head", "theta", "modal"):
        if not np.all(np.isfinite(arrays[name])):
            raise SolutionFileError(f"{str(path)!r} is not a valid Solution file: {name} holds non-finite values")


def _path(name: str, value) -> Path:
    """``value`` as a Path, or a ParameterTypeError naming it (a str or an os.PathLike is expected)."""
    import os
    if not isinstance(value, (str, os.PathLike)):
        raise ParameterTypeError(f"{name} must be a str or os.PathLike file name, got {type(value).__name__} "
                                 f"{value!r}")
    if str(value) == "":
        raise ParameterError(f"{name} must name a file, got an empty string")
    return Path(value)
