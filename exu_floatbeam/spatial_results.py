"""Results of the spatial model: :class:`SpatialSolution`, one type from both engines, stored as ``.npz``.

The sibling of :class:`~exu_floatbeam.results.Solution` with the same API (``from_coordinates``, ``save`` /
``load`` with a ``format_version`` and the scenario as JSON, ``state_at``, ``centerline``, ``summary``,
``plot``) for three-dimensional results: positions of shape (N, 3), the orientation as unit quaternions, and
the tracking error as the head's position error in the body frame and the rotation error
``log(R^T R_t)`` (the rotation that takes the body onto the target). ``tracking_error`` condenses them into the
planar layout the sweep metrics read: along the track, across it (the length of the e2, e3 part) and the angle
of the rotation error.
"""

from __future__ import annotations

import io
import json
import zipfile
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ._io import atomic_write_bytes
from ._validate import named_arrays
from .errors import FloatBeamError, ParameterError, SolutionFileError
from .model.rotations import quaternion_to_matrix
from .model.spatial_control import spatial_tracking_errors
from .results import RunInfo
from .spatial_discretization import build_spatial_body
from .spatial_scenario import MODEL, SpatialScenario

FORMAT_VERSION = 1
_ARRAYS = ("t", "s", "head", "orientation", "position_error", "rotation_error", "modal", "velocity", "head_section")
_OUTPUT_PREFIX = "output__"


@dataclass(frozen=True)
class SpatialShapeAdaptation:
    """The distance of the deformed and the undeformed axis to the substrate at one time.

    Attributes
    ----------
    t : float
    x1 : ndarray, shape (k,)
    gap_deformed, gap_undeformed : ndarray, shape (k,)
        Distances of the axis points to their closest substrate points.
    rms_gap_deformed, rms_gap_undeformed, max_gap_deformed : float
    """

    t: float
    x1: np.ndarray
    gap_deformed: np.ndarray
    gap_undeformed: np.ndarray
    rms_gap_deformed: float
    rms_gap_undeformed: float
    max_gap_deformed: float


@dataclass(frozen=True, eq=False)
class SpatialSolution:
    """Time history of one simulation of the spatial model (nondimensional units). Build with
    :meth:`from_coordinates`.

    Attributes
    ----------
    t, s : ndarray, shape (N,)
        Output times and the target's path parameter.
    head : ndarray, shape (N, 3)
        The frame origin (the undeformed head point p(1)), global.
    orientation : ndarray, shape (N, 4)
        The frame's unit quaternion (scalar first).
    position_error : ndarray, shape (N, 3)
        ``R^T (eta(s) - p(1))``.
    rotation_error : ndarray, shape (N, 3)
        ``log(R^T R_t(s))``.
    modal : ndarray, shape (N, m)
    velocity : ndarray, shape (N, 6 + m)
        ``(v, omega, q_dot)``, omega in body components.
    head_section : ndarray, shape (N, 3)
        The deformed head axis point.
    scenario : SpatialScenario
    info : RunInfo
    outputs : dict of str to ndarray
    """

    t: np.ndarray
    s: np.ndarray
    head: np.ndarray
    orientation: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    modal: np.ndarray
    velocity: np.ndarray
    head_section: np.ndarray
    scenario: SpatialScenario
    info: RunInfo
    outputs: dict = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "outputs", named_arrays("outputs", self.outputs, np.shape(self.t)[0]))

    @classmethod
    def from_coordinates(cls, scenario: SpatialScenario, t, coordinates, velocities, info: RunInfo,
                         outputs: dict | None = None) -> SpatialSolution:
        """The solution from the body's coordinates at the output times (every engine's assembly).

        Parameters
        ----------
        scenario : SpatialScenario
        t : array_like, shape (N,)
        coordinates : array_like, shape (N, 7 + m)
            ``(d, p, q)`` (any nonzero quaternion p; normalized here).
        velocities : array_like, shape (N, 6 + m)
            ``(v, omega, q_dot)``.
        info : RunInfo
        outputs : dict, optional

        Returns
        -------
        SpatialSolution
        """
        t, coordinates, velocities = (np.asarray(a, dtype=float) for a in (t, coordinates, velocities))
        body = build_spatial_body(scenario)
        m = body.n_elastic
        if coordinates.shape != (t.size, 7 + m) or velocities.shape != (t.size, 6 + m):
            raise ParameterError(f"coordinates and velocities must have shapes ({t.size}, {7 + m}) and "
                                 f"({t.size}, {6 + m}), got {coordinates.shape} and {velocities.shape}")
        p = coordinates[:, 3:7] / np.linalg.norm(coordinates[:, 3:7], axis=1, keepdims=True)
        rotations = quaternion_to_matrix(p)
        q = coordinates[:, 7:]
        head = coordinates[:, :3]
        s = scenario.path_parameter(t)
        position_error, eps = spatial_tracking_errors(scenario.substrate, s, head, rotations)
        section = head + np.einsum("kij,kj->ki", rotations, q @ body.head_shape.T)
        solution = cls(t=t, s=s, head=head.copy(), orientation=p, position_error=position_error, rotation_error=-eps,
                       modal=q.copy(), velocity=velocities.copy(), head_section=section, scenario=scenario, info=info,
                       outputs=dict(outputs or {}))
        solution.__dict__["body"] = body
        return solution

    # ----------------------------------------------------------------- views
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
        """The discrete body (:class:`~exu_floatbeam.model.spatial_body.SpatialBody`), rebuilt on demand."""
        return build_spatial_body(self.scenario)

    @property
    def rotations(self) -> np.ndarray:
        """The frame's rotation matrices, shape (N, 3, 3)."""
        return quaternion_to_matrix(self.orientation)

    @property
    def tracking_error(self) -> np.ndarray:
        """``(along, across, angle)``, shape (N, 3): ``position_error[:, 0]``, the length of
        ``position_error[:, 1:]`` and the angle of ``rotation_error`` (the planar layout of the sweep metrics)."""
        return np.column_stack([self.position_error[:, 0], np.linalg.norm(self.position_error[:, 1:], axis=1),
                                np.linalg.norm(self.rotation_error, axis=1)])

    def state_at(self, t: float):
        """The frame pose and the modal amplitudes at ``t`` (linear interpolation, the quaternion renormalized).

        Parameters
        ----------
        t : float

        Returns
        -------
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        """
        t = float(t)
        if not self.t[0] - 1e-12 <= t <= self.t[-1] + 1e-12:
            raise ParameterError(f"t must lie in [{self.t[0]}, {self.t[-1]}], got {t!r}")
        columns = np.column_stack([self.head, self.orientation, self.modal])
        values = np.array([np.interp(t, self.t, col) for col in columns.T])
        return values[:3], quaternion_to_matrix(values[3:7]), values[7:]

    def centerline(self, t: float, X1=None) -> np.ndarray:
        """Global points of the deformed axis at ``t``.

        Parameters
        ----------
        t : float
        X1 : array_like, shape (k,), optional
            Material coordinates in [0, 1]; default 101 equally spaced points.

        Returns
        -------
        ndarray, shape (k, 3)
        """
        x1 = np.linspace(0.0, 1.0, 101) if X1 is None else np.atleast_1d(np.asarray(X1, dtype=float))
        if x1.ndim != 1 or np.any(~np.isfinite(x1)) or np.any(x1 < 0.0) or np.any(x1 > 1.0):
            raise ParameterError("X1 must be a 1-D array of values in [0, 1]")
        return self.body.axis_points(*self.state_at(t), x1)

    def shape_adaptation(self, t: float, n_points: int = 201) -> SpatialShapeAdaptation:
        """The distance of the deformed and the undeformed axis to the substrate at ``t``.

        Parameters
        ----------
        t : float
        n_points : int

        Returns
        -------
        SpatialShapeAdaptation
        """
        position, rotation, q = self.state_at(t)
        x1 = np.linspace(0.0, 1.0, n_points)
        sub = self.scenario.substrate
        deformed = self.body.axis_points(position, rotation, q, x1)
        undeformed = self.body.axis_points(position, rotation, np.zeros_like(q), x1)
        gaps = [np.linalg.norm(sub.project(points)[1] - points, axis=1) for points in (deformed, undeformed)]
        return SpatialShapeAdaptation(t=float(t), x1=x1, gap_deformed=gaps[0], gap_undeformed=gaps[1],
                                      rms_gap_deformed=float(np.sqrt(np.mean(gaps[0] ** 2))),
                                      rms_gap_undeformed=float(np.sqrt(np.mean(gaps[1] ** 2))),
                                      max_gap_deformed=float(gaps[0].max()))

    def summary(self, t: float | None = None) -> dict:
        """Peaks of the tracking errors and the shape gaps at ``t`` (default: the end), with the run's choices.

        Parameters
        ----------
        t : float, optional

        Returns
        -------
        dict
            JSON-serializable.
        """
        t = float(self.t[-1]) if t is None else float(t)
        shape = self.shape_adaptation(t)
        peaks = np.abs(self.tracking_error).max(axis=0)
        return {"engine": self.engine, "model": MODEL, "controller": self.scenario.controller_options(),
                "n_modes": self.n, "t": t, "peak_along": float(peaks[0]), "peak_across": float(peaks[1]),
                "peak_angle": float(peaks[2]), "rms_gap_deformed": shape.rms_gap_deformed,
                "rms_gap_undeformed": shape.rms_gap_undeformed}

    def plot(self, ax=None):
        """The tracking errors over time (:func:`exu_floatbeam.plotting_spatial.plot_spatial_tracking_errors`).

        Parameters
        ----------
        ax : sequence of two matplotlib Axes, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting_spatial import plot_spatial_tracking_errors
        return plot_spatial_tracking_errors(self, axes=ax)

    def plot_views(self, times=None, ax=None):
        """The substrate and the body at ``times`` from two views (:func:`~exu_floatbeam.plotting_spatial.plot_views`).

        Parameters
        ----------
        times : sequence of float, optional
        ax : sequence of two matplotlib Axes, optional (the first a 3D axes)

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting_spatial import plot_views
        return plot_views(self, times=times, axes=ax)

    # ------------------------------------------------------------------ files
    def save(self, path) -> Path:
        """Write the solution to ``path`` (``.npz``, atomically).

        Parameters
        ----------
        path : str or os.PathLike
            Ends in ``.npz``; its folder must exist.

        Returns
        -------
        pathlib.Path
        """
        path = Path(path)
        if path.suffix != ".npz":
            raise ParameterError(f"path must end in .npz, got {str(path)!r}")
        return atomic_write_bytes(path, self.to_bytes())

    def to_bytes(self) -> bytes:
        """The ``.npz`` content :meth:`save` writes.

        Returns
        -------
        bytes
        """
        buf = io.BytesIO()
        meta = {"format_version": FORMAT_VERSION, "model": MODEL, "scenario": self.scenario.to_dict(),
                "info": self.info.to_dict(), "outputs": sorted(self.outputs)}
        extra = {_OUTPUT_PREFIX + k: v for k, v in self.outputs.items()}
        np.savez_compressed(buf, meta=np.array(json.dumps(meta)), **{k: getattr(self, k) for k in _ARRAYS}, **extra)
        return buf.getvalue()

    @classmethod
    def load(cls, path) -> SpatialSolution:
        """Read a file written by :meth:`save`.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        SpatialSolution

        Raises
        ------
        SolutionFileError
            Naming the file and what is wrong.
        """
        path = Path(path)
        meta, arrays = _read(path)
        try:
            if meta.get("model") != MODEL:
                raise SolutionFileError(f"{str(path)!r} holds a planar Solution (exu_floatbeam.Solution.load reads "
                                        f"it), not a SpatialSolution")
            if meta.get("format_version") != FORMAT_VERSION:
                raise SolutionFileError(f"{str(path)!r} has format_version {meta.get('format_version')!r}; this "
                                        f"version reads {FORMAT_VERSION}")
            scenario = SpatialScenario.from_dict(meta["scenario"])
            info = RunInfo.from_dict(meta["info"])
        except SolutionFileError:
            raise
        except (KeyError, TypeError, AttributeError, FloatBeamError, ValueError) as err:
            raise SolutionFileError(f"{str(path)!r} is not a valid SpatialSolution file: its metadata is incomplete "
                                    f"or wrong ({type(err).__name__}: {err})") from err
        n, m = arrays["t"].shape[0], arrays["modal"].shape[1] if arrays["modal"].ndim == 2 else -1
        expected = {"t": (n,), "s": (n,), "head": (n, 3), "orientation": (n, 4), "position_error": (n, 3),
                    "rotation_error": (n, 3), "modal": (n, m), "velocity": (n, 6 + m), "head_section": (n, 3)}
        wrong = [f"{k} {arrays[k].shape} (expected {v})" for k, v in expected.items() if arrays[k].shape != v]
        if wrong:
            raise SolutionFileError(f"{str(path)!r} is not a valid SpatialSolution file: wrong array shapes: "
                                    + ", ".join(wrong))
        outputs = arrays.pop("outputs")
        return cls(scenario=scenario, info=info, outputs=outputs, **arrays)


def _read(path: Path) -> tuple[dict, dict]:
    if not path.is_file():
        raise SolutionFileError(f"cannot read a SpatialSolution from {str(path)!r}: no such file")
    try:
        with np.load(path, allow_pickle=False) as data:
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise SolutionFileError(f"{str(path)!r} is a single .npy array, not a SpatialSolution file (.npz)")
            meta = json.loads(str(data["meta"])) if "meta" in data.files else {}
            if not isinstance(meta, dict):
                raise SolutionFileError(f"{str(path)!r} is not a valid SpatialSolution file: bad metadata")
            if meta.get("model") != MODEL:
                raise SolutionFileError(f"{str(path)!r} holds a planar Solution (exu_floatbeam.Solution.load reads "
                                        f"it), not a SpatialSolution")
            missing = [k for k in _ARRAYS if k not in data.files]
            if missing:
                raise SolutionFileError(f"{str(path)!r} is not a SpatialSolution file: it lacks {', '.join(missing)}")
            arrays = {k: np.asarray(data[k], dtype=float) for k in _ARRAYS}
            names = meta.get("outputs", [])
            arrays["outputs"] = {n: np.asarray(data[_OUTPUT_PREFIX + n], dtype=float) for n in names}
    except SolutionFileError:
        raise
    except (OSError, zipfile.BadZipFile, EOFError, ValueError, KeyError, TypeError) as err:
        raise SolutionFileError(f"cannot read a SpatialSolution from {str(path)!r}: the file is truncated, corrupt "
                                f"or not an .npz file ({type(err).__name__})") from err
    return meta, arrays

