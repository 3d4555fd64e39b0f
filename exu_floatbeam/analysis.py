"""Post-processing of a :class:`~exu_floatbeam.results.Solution`: tracking peaks, shape adaptation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .results import Solution


@dataclass(frozen=True)
class PeakErrors:
    """Peak absolute tracking errors (Fig. 1) before and after a time ``t_split``.

    Attributes
    ----------
    t_split : float
        The split time (the change of curvature of the paper's path, ``s = 10``).
    before, after : ndarray, shape (3,)
        ``max |e_i|`` over ``t < t_split`` and ``t >= t_split`` for the errors
        along e1, along e2 and of the angle.
    before_settled : ndarray, shape (3,)
        The same over ``t_settle <= t < t_split``, after the start transient.
    t_settle : float
    """

    t_split: float
    before: np.ndarray
    after: np.ndarray
    before_settled: np.ndarray
    t_settle: float


def peak_errors(solution: Solution, t_split: float, t_settle: float = 50.0) -> PeakErrors:
    """Peaks of ``solution.tracking_error`` before/after ``t_split`` (see :class:`PeakErrors`).

    Parameters
    ----------
    solution : Solution
    t_split : float
        Within ``(t[0], t[-1]]``.
    t_settle : float
        Start of the settled window before ``t_split``.

    Returns
    -------
    PeakErrors
    """
    t = solution.t
    if not t[0] < t_split <= t[-1]:
        raise ParameterError(f"t_split must lie in ({t[0]}, {t[-1]}], got {t_split!r}")
    err = np.abs(solution.tracking_error)
    before = t < t_split
    settled = before & (t >= t_settle)
    return PeakErrors(t_split=float(t_split), before=err[before].max(axis=0), after=err[~before].max(axis=0),
                      before_settled=err[settled].max(axis=0) if settled.any() else np.full(3, np.nan),
                      t_settle=float(t_settle))


@dataclass(frozen=True)
class ShapeAdaptation:
    """How well the deformed axis follows the substrate at one instant.

    Attributes
    ----------
    t : float
    axis_curvature : float
        Mean over X1 of the signed curvature of the deformed axis.
    substrate_curvature : float
        Mean over X1 of the substrate's signed curvature at the closest points.
    rms_gap_deformed, rms_gap_undeformed : float
        RMS over X1 of the distance to the substrate of the deformed and of the
        undeformed (rigid placement) axis.
    x1 : ndarray, shape (k,)
    gap_deformed, gap_undeformed : ndarray, shape (k,)
        Signed normal distances (along e2, substrate minus axis) per X1.
    """

    t: float
    axis_curvature: float
    substrate_curvature: float
    rms_gap_deformed: float
    rms_gap_undeformed: float
    x1: np.ndarray
    gap_deformed: np.ndarray
    gap_undeformed: np.ndarray


def shape_adaptation(solution: Solution, t: float, n_points: int = 201) -> ShapeAdaptation:
    """Curvature and gap of the deformed and undeformed axis against the substrate at ``t``.

    Parameters
    ----------
    solution : Solution
    t : float
        Within the solution's time range.
    n_points : int
        Equally spaced X1 values on [0, 1].

    Returns
    -------
    ShapeAdaptation
    """
    body = solution.body
    basis = body.basis
    sub = solution.scenario.substrate
    zeta = solution.state_at(t)
    q = zeta[3:]
    a, b = q[body.layout.u], q[body.layout.w]
    x1 = np.linspace(0.0, 1.0, n_points)
    # deformed axis in the body frame: (X1 - 1 + u, w); curvature of a plane curve
    dx, dy = 1.0 + basis.u(x1, 1) @ a, basis.w(x1, 1) @ b
    ddx, ddy = basis.u(x1, 2) @ a, basis.w(x1, 2) @ b
    kappa = (dx * ddy - dy * ddx) / np.hypot(dx, dy) ** 3
    deformed = body.axis_points(zeta, x1)
    rigid = zeta.copy()
    rigid[3:] = 0.0
    undeformed = body.axis_points(rigid, x1)
    e2 = np.array([-np.sin(zeta[2]), np.cos(zeta[2])])

    def _gaps(points):
        s_bar = sub.closest(points)
        diff = sub.position(s_bar) - points
        return s_bar, np.linalg.norm(diff, axis=1), diff @ e2

    s_bar, dist_def, gap_def = _gaps(deformed)
    _, dist_und, gap_und = _gaps(undeformed)
    return ShapeAdaptation(t=float(t), axis_curvature=float(np.mean(kappa)),
                           substrate_curvature=float(np.mean(sub.curvature(s_bar))),
                           rms_gap_deformed=float(np.sqrt(np.mean(dist_def ** 2))),
                           rms_gap_undeformed=float(np.sqrt(np.mean(dist_und ** 2))),
                           x1=x1, gap_deformed=gap_def, gap_undeformed=gap_und)


@dataclass(frozen=True)
class Agreement:
    """Differences between two solutions of the same scenario on the same output times.

    Attributes
    ----------
    head : float
        ``max_t |head_a - head_b|``.
    theta : float
        ``max_t |theta_a - theta_b|``.
    modal : float
        ``max_k max_t |q_a,k - q_b,k| / max_t |q_a,k|`` (relative to each coordinate's peak;
        coordinates whose peak is below ``modal_floor`` are compared absolutely).
    modal_absolute : float
        ``max_k max_t |q_a,k - q_b,k|``.
    """

    head: float
    theta: float
    modal: float
    modal_absolute: float

    def within(self, head: float = 1e-6, theta: float = 1e-6, modal: float = 1e-5) -> bool:
        """True when every difference is within its bound.

        Parameters
        ----------
        head, theta, modal : float
            Bounds of :attr:`head`, :attr:`theta` and :attr:`modal`.

        Returns
        -------
        bool
        """
        return self.head <= head and self.theta <= theta and self.modal <= modal


def agreement(a: Solution, b: Solution, modal_floor: float = 1e-12) -> Agreement:
    """Compare two solutions (see :class:`Agreement`); they must share their output times.

    Parameters
    ----------
    a, b : Solution
        ``a`` is the reference (its peaks scale the modal differences).
    modal_floor : float
        Peaks below this are compared absolutely.

    Returns
    -------
    Agreement
    """
    if a.t.shape != b.t.shape or np.max(np.abs(a.t - b.t)) > 1e-9:
        raise ParameterError("the two solutions must have the same output times")
    if a.modal.shape != b.modal.shape:
        raise ParameterError(f"the solutions have different modal sizes {a.modal.shape[1]} and {b.modal.shape[1]}")
    dq = np.abs(a.modal - b.modal).max(axis=0)
    peak = np.abs(a.modal).max(axis=0)
    rel = np.where(peak > modal_floor, dq / np.maximum(peak, modal_floor), dq)
    return Agreement(head=float(np.linalg.norm(a.head - b.head, axis=1).max()),
                     theta=float(np.abs(a.theta - b.theta).max()),
                     modal=float(rel.max()), modal_absolute=float(dq.max()))
