"""Post-processing of a :class:`~exu_floatbeam.results.Solution`: tracking peaks, shape adaptation, conformity.

It reads a solution's arrays and its scenario (any object with them will do) and never imports the results
module: :class:`~exu_floatbeam.results.Solution` builds on this one (``Solution.summary``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError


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


def peak_errors(solution, t_split: float, t_settle: float = 50.0) -> PeakErrors:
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
    max_gap_deformed : float
        Max over X1 of the distance of the deformed axis to the substrate.
    """

    t: float
    axis_curvature: float
    substrate_curvature: float
    rms_gap_deformed: float
    rms_gap_undeformed: float
    x1: np.ndarray
    gap_deformed: np.ndarray
    gap_undeformed: np.ndarray
    max_gap_deformed: float = float("nan")

    @property
    def curvature_ratio(self) -> float:
        """``axis_curvature / substrate_curvature`` (NaN on a straight stretch, where it has no meaning)."""
        if abs(self.substrate_curvature) < 1e-12:
            return float("nan")
        return self.axis_curvature / self.substrate_curvature


def shape_adaptation(solution, t: float, n_points: int = 201) -> ShapeAdaptation:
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
                           x1=x1, gap_deformed=gap_def, gap_undeformed=gap_und,
                           max_gap_deformed=float(np.max(dist_def)))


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


def agreement(a, b, modal_floor: float = 1e-12) -> Agreement:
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


def commanded_errors(solution) -> np.ndarray:
    """The head PD's own errors against the pose it is commanded, at every output time.

    The commanded pose is the scenario's ``orientation_target`` (the paper's target point and tangent, or the
    mean-axis chord pose); the measured one is what the head feedback measures (the frame for the paper's).
    For ``orientation_target="head_tangent"`` and a zero gap these are :attr:`Solution.tracking_error`.

    Parameters
    ----------
    solution : Solution

    Returns
    -------
    ndarray, shape (N, 3)
        ``((d* - p - g) . e1, (d* - p - g) . e2, theta* - theta_measured)``, e1, e2 the body axes.
    """
    sc, body = solution.scenario, solution.body
    commanded = sc.orientation_target.bind(sc.substrate, sc.speed, body)
    zeta = np.column_stack([solution.head, solution.theta, solution.modal])
    zeta_dot = np.nan_to_num(solution.velocity)           # quasi-static runs: the measurement reads no rates
    out = np.empty((len(solution.t), 3))
    for k, t in enumerate(solution.t):
        target = commanded(float(t))
        m = sc.head_feedback.measure(body, zeta[k], zeta_dot[k])
        c, s = np.cos(zeta[k, 2]), np.sin(zeta[k, 2])
        gap = np.array([c * sc.gap[0] - s * sc.gap[1], s * sc.gap[0] + c * sc.gap[1]])
        diff = target.position - m.position - gap
        out[k] = diff @ np.array([c, s]), diff @ np.array([-s, c]), target.angle - m.angle
    return out


def head_point_errors(solution) -> np.ndarray:
    """Position and tangent-angle errors of the material head point (X1 = 1 of the deformed axis) against the target.

    Parameters
    ----------
    solution : Solution

    Returns
    -------
    ndarray, shape (N, 2)
        ``|eta(s) - x(1)|`` and ``theta_eta(s) - (theta + atan2(w'(1), 1 + u'(1)))`` [rad].
    """
    body, sub = solution.body, solution.scenario.substrate
    lay, one = body.layout, np.array([1.0])
    du, dw = body.basis.u(one, 1)[0], body.basis.w(one, 1)[0]
    slope = np.arctan2(solution.modal[:, lay.w] @ dw, 1.0 + solution.modal[:, lay.u] @ du)
    distance = np.linalg.norm(sub.position(solution.s) - solution.head_section, axis=1)
    return np.column_stack([distance, sub.angle(solution.s) - (solution.theta + slope)])


@dataclass(frozen=True)
class Conformity:
    """What a user of the conforming controller needs to know of one run (:func:`conformity`).

    Attributes
    ----------
    t : float
        The instant of the shape metrics.
    rms_gap, max_gap : float
        RMS and max over X1 of the deformed axis' distance to the substrate at ``t``.
    curvature_ratio : float
        Mean curvature of the deformed axis over the substrate's at the closest points, at ``t``.
    commanded_error : ndarray, shape (3,)
        The head PD's errors against its commanded pose at ``t`` (:func:`commanded_errors`).
    commanded_peak : ndarray, shape (3,)
        Their peaks ``max |.|`` over ``window``.
    head_point_error : ndarray, shape (2,)
        Material head point position and tangent-angle errors at ``t`` (:func:`head_point_errors`).
    head_point_peak : ndarray, shape (2,)
        Their peaks over ``window``.
    window : (float, float)
        The time window of the peaks.
    """

    t: float
    rms_gap: float
    max_gap: float
    curvature_ratio: float
    commanded_error: np.ndarray
    commanded_peak: np.ndarray
    head_point_error: np.ndarray
    head_point_peak: np.ndarray
    window: tuple

    def to_dict(self) -> dict:
        """JSON-serializable fields.

        Returns
        -------
        dict
        """
        return {"t": self.t, "rms_gap": self.rms_gap, "max_gap": self.max_gap,
                "curvature_ratio": self.curvature_ratio,
                "commanded_error": dict(zip(("e1", "e2", "angle"), map(float, self.commanded_error))),
                "commanded_peak": dict(zip(("e1", "e2", "angle"), map(float, self.commanded_peak))),
                "head_point_error": dict(zip(("position", "angle"), map(float, self.head_point_error))),
                "head_point_peak": dict(zip(("position", "angle"), map(float, self.head_point_peak))),
                "window": list(self.window)}

    def text(self) -> str:
        """The metrics as printed lines.

        Returns
        -------
        str
        """
        lo, hi = self.window
        return "\n".join([
            f"conformity at t = {self.t:g}: normal gap to the substrate RMS {self.rms_gap:.3e}, max "
            f"{self.max_gap:.3e}; curvature ratio {self.curvature_ratio:.4f}",
            f"  {'head PD vs its commanded pose':<32}" + "".join(f"{h:>12}" for h in ("e1", "e2", "angle")),
            f"    {f'at t = {self.t:g}':<30}" + "".join(f"{abs(v):12.3e}" for v in self.commanded_error),
            f"    {f'peak over [{lo:g}, {hi:g}]':<30}" + "".join(f"{v:12.3e}" for v in self.commanded_peak),
            f"  material head point vs the target: at t = {self.t:g} {self.head_point_error[0]:.3e} off, tangent "
            f"{abs(self.head_point_error[1]):.3e} rad; peak over [{lo:g}, {hi:g}] {self.head_point_peak[0]:.3e}, "
            f"{self.head_point_peak[1]:.3e} rad"])


def conformity(solution, t: float, window=(50.0, 330.0), n_points: int = 201) -> Conformity:
    """Gap, curvature ratio, the PD's own errors and the material head point's errors (see :class:`Conformity`).

    Parameters
    ----------
    solution : Solution
    t : float
        Within the solution's time range.
    window : (float, float)
        Time window of the peaks (clipped to the solution's times; the whole run if it misses them).
    n_points : int
        Equally spaced X1 values of the gap.

    Returns
    -------
    Conformity
    """
    shape = shape_adaptation(solution, t, n_points)
    lo, hi = float(window[0]), float(window[1])
    inside = (solution.t >= lo) & (solution.t <= hi)
    if not inside.any():
        inside[:] = True
        lo, hi = float(solution.t[0]), float(solution.t[-1])
    commanded, head = commanded_errors(solution), head_point_errors(solution)
    k = int(np.argmin(np.abs(solution.t - t)))
    return Conformity(t=float(t), rms_gap=shape.rms_gap_deformed, max_gap=shape.max_gap_deformed,
                      curvature_ratio=shape.curvature_ratio, commanded_error=commanded[k],
                      commanded_peak=np.abs(commanded[inside]).max(axis=0), head_point_error=head[k],
                      head_point_peak=np.abs(head[inside]).max(axis=0), window=(lo, min(hi, float(solution.t[-1]))))
