"""The reduced body against the reference mesh: the common scenario, the compared axis points and their errors.

Both models get the loads defined by material points alone: the head PD on the head cross-section
(``head_feedback="section"``) and springs pulling axis points toward the substrate (``shape_feedback="nodal"``).
Compared are the global positions of the tail, middle and head axis points (X1 = 0, 0.5, 1) at the output
times, as the max over all t and over t >= ``SETTLED`` (after the start transient: the target starts moving at
t = 0 with the body at rest, a step in the head force).
"""

from __future__ import annotations

import numpy as np

import exu_floatbeam as fb

STARTS = ((0.02, 0.03), (0.05, 0.075), (0.1, 0.15), (0.2, 0.3))   # perturbed starts: head offset, angle [rad]
POINTS = np.array([0.0, 0.5, 1.0])                                 # X1 of the compared axis points
SETTLED = 5.0                                                      # the start transient is over


def scenario(offset: float, angle: float, n_modes: int = 1, t_end: float = 30.0) -> fb.Scenario:
    """The paper scenario with the mesh's loads, dynamic, from the head ``offset`` off the path and turned ``angle``.

    Parameters
    ----------
    offset : float
        Initial head offset along the path's normal (nondimensional).
    angle : float
        Initial angle offset [rad].
    n_modes : int
    t_end : float

    Returns
    -------
    Scenario
    """
    return fb.paper_scenario(deformation="dynamic", n_modes=n_modes, t_end=t_end, output_step=0.5,
                             head_feedback="section", shape_feedback="nodal", initial_head_offset=(0.0, offset),
                             initial_angle_offset=angle, rtol=1e-9, atol=1e-11)


def axis_errors(points: np.ndarray, ref) -> np.ndarray:
    """Distance of axis points to the mesh's tail, middle and head, shape (T, 3).

    Parameters
    ----------
    points : ndarray, shape (T, 3, 2)
        Global positions of the axis points ``POINTS`` at the mesh's output times.
    ref : ReferenceResult

    Returns
    -------
    ndarray, shape (T, 3)
    """
    return np.linalg.norm(np.asarray(points) - np.stack([ref.tail, ref.middle, ref.head], axis=1), axis=2)


def point_errors(reduced: fb.Solution, ref) -> np.ndarray:
    """Distance of the reduced body's tail, middle and head axis points to the mesh's, shape (T, 3).

    Parameters
    ----------
    reduced : Solution
    ref : ReferenceResult
        The mesh run on the same output times.

    Returns
    -------
    ndarray, shape (T, 3)
    """
    return axis_errors([reduced.centerline(t, POINTS) for t in reduced.t], ref)


def reference_differences(a, b) -> np.ndarray:
    """Distance of the tail, middle and head between two mesh runs on the same output times, shape (T, 3).

    Parameters
    ----------
    a, b : ReferenceResult

    Returns
    -------
    ndarray, shape (T, 3)
    """
    return np.column_stack([np.linalg.norm(getattr(a, k) - getattr(b, k), axis=1) for k in ("tail", "middle", "head")])


def windows(t: np.ndarray, errors: np.ndarray, settled: float) -> dict:
    """The max of ``errors`` over the points and over all t, and over t >= ``settled``.

    Parameters
    ----------
    t : ndarray, shape (T,)
    errors : ndarray, shape (T, 3)
    settled : float

    Returns
    -------
    dict
        ``{"all": float, "settled": float}``.
    """
    worst = errors.max(axis=1)
    return {"all": float(worst.max()), "settled": float(worst[t >= settled].max())}
