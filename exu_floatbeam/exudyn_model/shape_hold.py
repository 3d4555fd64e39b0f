"""The shape feedback (10c) on the C++ side: local expansions refreshed per time window (``closest_points="hold"``).

Between two refreshes no Python runs at the solver's stages: the feedback is
Exudyn items with constant data, refreshed in a post-step function (chained to
the user's, :func:`~exu_floatbeam.exudyn_model.user_functions.chain_post_step`):

* modal (:class:`ModalShapeHold`): the constant spring term ``kb W^T diag(l) W``
  goes into the object's ``stiffnessMatrixReduced`` (exact); the rest force
  ``Q(pose)`` (:class:`~exu_floatbeam.model.expansion.ModalRestExpansion`) as
  ``Q0 + G (pose - pose0)``, an ``ObjectGenericODE2`` on the rigid and modal
  nodes with the stiffness ``-G`` on the b-rows and a constant force vector,
  plus ``(1/2) Q'' (t - t0)^2`` as one symbolic ``LoadCoordinate`` per
  b-amplitude (its coefficients in a named symbolic Matrix): the rest force to
  ``O(tau^3)`` at every stage, whatever the pose does within the window;
* nodal (:class:`NodalShapeHold`): per station an ``ObjectConnectorSpringDamper``
  of stiffness ``kb l_i`` and rest length ``R_i`` from a ground point at the
  center of the substrate's circle of curvature at the station's closest point
  (:class:`~exu_floatbeam.model.expansion.OsculatingCircles`), i.e. the spring
  toward that circle, exact to ``O(kappa' ds^2 (ds + |gap|))`` after a move ``ds``.

Windows (:class:`HoldSchedule`): each refresh compares what the expansion of the
last window predicts with the exact feedback at the current state and sets the
next window for an error ``tolerance`` (third order); a window ends before a
closest point can reach a curvature jump of the substrate (its breakpoints and
the ends of its domain, where the extensions start) and at the target's
breakpoint times. If the refreshes stop (the post-step function was replaced),
the symbolic loads turn NaN after ``stale_after`` time units and the run fails
instead of going on with stale loads.
"""

from __future__ import annotations

import bisect
import math

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from .._validate import positive
from ..errors import ParameterError, SolverError
from ..kernels.curves import curve_spec
from ..kernels.shape_expansion import modal_rest_expansion
from ..model.expansion import ModalRestExpansion, OsculatingCircles, RestExpansion, axis_velocities
from ..model.loads.feedback import FeedbackLoads
from ..model.shape import ModalShape, ModalShapeLoad
from .body import OVT, PLANE, FloatBeamItems
from .symbolic_head import named_matrix, symbolic_function
from .user_functions import chain_post_step, check_finite_state

_esym = exu.symbolic
_NAN = float("nan")
_PLANE = np.array(PLANE)
MIN_WINDOW, MAX_WINDOW = 0.01, 1.5     # bounds of a window between two refreshes (nondimensional time)


class HoldSchedule:
    """When the next refresh is due.

    Parameters
    ----------
    tolerance : float
        Largest difference between the expansion of a window at its end and the exact feedback (max norm of the
        generalized forces, modal; of the station forces, nodal); the windows follow ``tau (tolerance / error)^(1/3)``.
    min_window, max_window : float
        Bounds of a window (nondimensional time).
    s_breaks : array_like, shape (k,)
        Curve parameters where the curvature jumps (breakpoints and the ends of the domain).
    t_breaks : array_like, shape (j,)
        Times at which the target passes a curvature jump (``Scenario.breakpoint_times``).
    speed : float
        The target's speed.
    rate_floor : float
        Closest points are taken to move along the curve at least ``rate_floor * speed`` fast (toward the next
        curvature jump ahead); a window ends just after the first one is predicted to reach it.
    """

    def __init__(self, tolerance: float, min_window: float, max_window: float, s_breaks=(), t_breaks=(),
                 speed: float = 0.0, rate_floor: float = 1.0):
        self.tolerance = float(tolerance)
        self.min_window = positive("min_window", min_window)
        self.max_window = positive("max_window", max_window)
        if self.max_window < self.min_window:
            raise ParameterError(f"max_window must be >= min_window={min_window!r}, got {max_window!r}")
        self.s_breaks = np.asarray(s_breaks, dtype=float)
        self.t_breaks = np.sort(np.asarray(t_breaks, dtype=float))
        self._t_breaks = [float(v) for v in self.t_breaks]
        self.speed, self.rate_floor = float(speed), float(rate_floor)
        self._controlled = self.min_window          # the last window the error control proposed

    def window(self, t: float, elapsed: float | None, error: float, s, s_rate) -> float:
        """The length of the next window.

        Parameters
        ----------
        t : float
            Now (the refresh).
        elapsed : float or None
            Length of the window that just ended (None at the first refresh).
        error : float
            Its error at the end.
        s, s_rate : ndarray, shape (N,)
            Closest-point parameters and their rates.

        Returns
        -------
        float
        """
        if elapsed is None or elapsed <= 0.0:
            window = self.min_window
        else:   # at most twice the last error-controlled window (not the last window, which may have been cut)
            grow = 0.9 * elapsed * (self.tolerance / max(error, 1e-300)) ** (1.0 / 3.0)
            window = min(self.max_window, 2.0 * self._controlled, max(self.min_window, grow))
        self._controlled = window
        if self.s_breaks.size:
            window = min(window, max(self._crossing(np.asarray(s), np.asarray(s_rate)), self.min_window))
        k = bisect.bisect_right(self._t_breaks, t + 1e-12)
        if k < len(self._t_breaks):
            window = min(window, self._t_breaks[k] - t)
        return window

    def _crossing(self, s: np.ndarray, s_rate: np.ndarray) -> float:
        """When the first closest point reaches a curvature jump ahead of it (just after: the refresh follows it)."""
        floor = self.rate_floor * self.speed
        apart = np.abs(s[:, None] - self.s_breaks[None, :])
        if apart.min() > np.abs(s_rate).max() * self.max_window + floor * self.max_window:
            return math.inf                      # no closest point can reach a jump within the longest window
        ahead = (self.s_breaks[None, :] - s[:, None]) * np.where(s_rate < 0.0, -1.0, 1.0)[:, None]
        slow = np.abs(s_rate) < floor            # no clear direction: the nearest jump either way
        ahead = np.where((ahead > 0.0) | slow[:, None], np.abs(ahead), np.inf).min(axis=1)
        return float(np.min(ahead / np.maximum(np.abs(s_rate), max(floor, 1e-300)))) * (1.0 + 1e-3)


class ShapeHold:
    """Common part of the holds: the post-step refresh, the window, the staleness guard.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    feedback : FeedbackLoads
    schedule : HoldSchedule
    """

    closest_points = "hold"

    def __init__(self, mbs, items: FloatBeamItems, feedback: FeedbackLoads, schedule: HoldSchedule):
        self.mbs, self.items, self.feedback, self.schedule = mbs, items, feedback, schedule
        self.stale_after = 10.0 * schedule.max_window + 1.0
        self.guard = named_matrix(f"hold_guard_{id(self)}", [[-1e300, self.stale_after]])  # [t of refresh, limit]
        self.t_refresh, self.t_due, self.refreshes, self.max_error = None, 0.0, 0, 0.0
        self.functions = []
        chain_post_step(mbs, self._post_step)

    def _post_step(self, mbs, t) -> bool:
        if t >= self.t_due:
            self.refresh(mbs, t)
        return True

    def refresh(self, mbs, t: float, initial: bool = False) -> None:
        """Exact feedback at the current state; the next window.

        Parameters
        ----------
        mbs : exudyn.MainSystem
        t : float
        initial : bool
            Read the nodes' initial values (before ``Assemble``).
        """
        if not initial:
            check_finite_state(mbs.systemData.GetODE2Coordinates(), t)
        elapsed = None if self.t_refresh is None else t - self.t_refresh
        error, s, s_rate = self._update(mbs, t, elapsed, initial)
        if elapsed is not None and elapsed > 0.0:
            self.max_error = max(self.max_error, error)
        self.t_due = t + self.schedule.window(t, elapsed, error, s, s_rate) * (1.0 - 1e-9)
        self.t_refresh = t
        self.guard.SetMatrix([[t, self.stale_after]])
        self.refreshes += 1

    def check(self, t: float) -> None:
        """Raise a SolverError if the last refresh is more than ``stale_after`` before ``t``.

        Parameters
        ----------
        t : float
        """
        if self.t_refresh is None or t - self.t_refresh > self.stale_after:
            raise SolverError(f"closest_points='hold': the shape feedback was last refreshed at t = "
                              f"{self.t_refresh} and the run reached t = {t:.6g}; its post-step function was "
                              f"replaced (set your own before add_path_following: it is chained)")

    def _pose(self, mbs, initial: bool):
        node = self.items.rigid_node
        if initial:
            c = np.asarray(mbs.GetNodeParameter(node, "initialCoordinates"), dtype=float)
            c_t = np.asarray(mbs.GetNodeParameter(node, "initialVelocities"), dtype=float)
        else:
            c, c_t = mbs.GetNodeOutput(node, OVT.Coordinates), mbs.GetNodeOutput(node, OVT.Coordinates_t)
        return c[_PLANE], c_t[_PLANE]

    def _update(self, mbs, t, elapsed, initial):
        raise NotImplementedError


def _symbolic_load(mbs, node: int, coordinate: int, function):
    """A ``LoadCoordinate`` on ``coordinate`` of ``node`` with a symbolic ``function(mbs, t, load)``."""
    symbolic = symbolic_function(mbs, function, "loadUserFunction", "LoadCoordinate")
    marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
    return mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=0.0, loadUserFunction=symbolic)), symbolic


class ModalShapeHold(ShapeHold):
    """The modal feedback as reduced stiffness, a GenericODE2 (pose-affine rest force) and time-quadratic loads.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    feedback : FeedbackLoads
        With the modal shape feedback.
    schedule : HoldSchedule
    """

    def __init__(self, mbs, items: FloatBeamItems, feedback: FeedbackLoads, schedule: HoldSchedule):
        load = feedback.shape_load
        if not isinstance(load, ModalShapeLoad):
            raise ParameterError(f"ModalShapeHold needs the modal shape feedback, got {type(load).__name__}")
        super().__init__(mbs, items, feedback, schedule)
        self.expansion = ModalRestExpansion(load, feedback.substrate, schedule.s_breaks)
        # a closed-form substrate: the refresh's expansion compiled (kernels.shape_expansion), else numpy
        self._spec = curve_spec(feedback.substrate)
        self._xi = np.ascontiguousarray(load.p_local, dtype=float)
        self._weighted = np.ascontiguousarray(self.expansion.weighted, dtype=float)
        self._gap2 = float(load.gap[1])
        body, w = items.body, items.body.layout.w
        stiffness = np.array(items.elastic.stiffness, dtype=float)
        stiffness[w, w] += load.stiffness                                   # kb W^T diag(l) W: exact, constant
        mbs.SetObjectParameter(items.object, "stiffnessMatrixReduced", exu.MatrixContainer(stiffness))
        self.size = 6 + body.n_elastic
        self.rows = np.arange(6 + w.start, 6 + w.stop)
        # the b-rows times the pose columns, as sparse triplets (row, column, value)
        self._triplets = np.array([[r, c, 0.0] for r in self.rows for c in PLANE], dtype=float)
        self.generic = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=[items.rigid_node, items.modal_node], massMatrix=exu.MatrixContainer(),
            stiffnessMatrix=self._sparse(), forceVector=[0.0] * self.size))
        self._force = np.zeros(self.size)
        n_w = len(self.rows)
        self.coefficients = named_matrix(f"modal_hold_{id(self)}", np.zeros((n_w, 1)).tolist())  # Q2 / 2
        self.loads = tuple(self._quadratic_load(mbs, k) for k in range(n_w))
        self.previous = None
        self.refresh(mbs, 0.0, initial=True)

    def _sparse(self):
        """The GenericODE2's stiffness: ``-G`` on the b-rows and pose columns, sparse."""
        matrix = exu.MatrixContainer()
        matrix.SetWithSparseMatrixCSR(self.size, self.size, self._triplets, useDenseMatrix=False)
        return matrix

    def _quadratic_load(self, mbs, k: int) -> int:
        coefficients, guard = self.coefficients, self.guard

        def quadratic(mbs, t, load):
            """The symbolic load ``c_k (t - t0)^2``, NaN once the refreshes are overdue.

            Parameters
            ----------
            mbs : exudyn.MainSystem
            t : float
            load : float

            Returns
            -------
            symbolic Real
            """
            tau = t - guard[0, 0]
            return _esym.IfThenElse(tau > guard[0, 1], _esym.Real(_NAN), coefficients[k, 0] * tau * tau)

        number, symbolic = _symbolic_load(mbs, self.items.modal_node, int(self.rows[k]) - 6, quadratic)
        self.functions.append(symbolic)
        return number

    def _expand(self, pose, rate, elapsed) -> RestExpansion:
        """The rest force's expansion at ``pose``: compiled on a closed-form curve, else (or where its closed form
        fails) :meth:`ModalRestExpansion.at` from the last refresh's closest points."""
        if self._spec is not None:
            n_w, n = self._weighted.shape[1], self._xi.shape[0]
            out = (np.empty(n_w), np.empty((n_w, 3)), np.empty(n_w), np.empty(n), np.empty(n), np.empty(n))
            if modal_rest_expansion(self._spec.kind, self._spec.parameters, pose, rate, self._xi, self._weighted,
                                    self._gap2, *out):
                return RestExpansion(*out)
        guess = None if self.previous is None or elapsed is None else self.previous[1].guess(elapsed)
        return self.expansion.at(pose, rate, guess)

    def _update(self, mbs, t, elapsed, initial):
        pose, rate = self._pose(mbs, initial)
        expansion = self._expand(pose, rate, elapsed)
        error = 0.0
        if self.previous is not None and elapsed is not None:
            pose0, previous = self.previous
            error = float(np.abs(previous.predict(pose0, pose, elapsed) - expansion.force).max())
        self.previous = (pose, expansion)
        force = self._force
        self._triplets[:, 2] = -expansion.gradient.ravel()
        force[self.rows] = expansion.force - expansion.gradient @ pose
        mbs.SetObjectParameter(self.generic, "stiffnessMatrix", self._sparse())
        mbs.SetObjectParameter(self.generic, "forceVector", force.tolist())
        self.coefficients.SetMatrix((0.5 * expansion.second)[:, None].tolist())
        return error, expansion.s, expansion.s_rate


class NodalShapeHold(ShapeHold):
    """The nodal feedback as one spring per station toward the substrate's circle of curvature.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    feedback : FeedbackLoads
        With the nodal shape feedback.
    schedule : HoldSchedule
    radius_max : float
        Radius standing for straight parts of the substrate (:class:`OsculatingCircles`).
    """

    def __init__(self, mbs, items: FloatBeamItems, feedback: FeedbackLoads, schedule: HoldSchedule,
                 radius_max: float = 1e5):
        super().__init__(mbs, items, feedback, schedule)
        self.circles = OsculatingCircles(feedback.substrate, radius_max, schedule.s_breaks)
        self.stiffness = feedback.gains.shape_gain * items.body.weights
        ground = mbs.AddObject(eii.ObjectGround())
        self.centers = tuple(mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
                             for _ in items.station_markers)
        self.springs = tuple(
            mbs.AddObject(eii.ObjectConnectorSpringDamper(markerNumbers=[center, station], stiffness=float(k),
                                                          damping=0.0, referenceLength=1.0))
            for center, station, k in zip(self.centers, items.station_markers, self.stiffness))
        guard = self.guard

        def watchdog(mbs, t, load):
            """A zero load that turns NaN once the refreshes are overdue (the springs have no symbolic data).

            Parameters
            ----------
            mbs : exudyn.MainSystem
            t : float
            load : float

            Returns
            -------
            symbolic Real
            """
            return _esym.IfThenElse(t - guard[0, 0] > guard[0, 1], _esym.Real(_NAN), _esym.Real(0.0))

        self.watchdog, symbolic = _symbolic_load(mbs, items.modal_node, 0, watchdog)
        self.functions.append(symbolic)
        self.previous = None
        self.refresh(mbs, 0.0, initial=True)

    def _state(self, mbs, initial):
        it = self.items
        if not initial:
            return it.coordinates(mbs)
        pose, rate = self._pose(mbs, True)
        q = np.asarray(mbs.GetNodeParameter(it.modal_node, "initialCoordinates"), dtype=float)
        q_t = np.asarray(mbs.GetNodeParameter(it.modal_node, "initialCoordinates_t"), dtype=float)
        return np.concatenate([pose, q]), np.concatenate([rate, q_t])

    def _update(self, mbs, t, elapsed, initial):
        zeta, zeta_dot = self._state(mbs, initial)
        body = self.items.body
        points = body.axis_points(zeta)
        guess = None if self.previous is None or elapsed is None else self.previous.guess(elapsed)
        fit = self.circles.at(points, axis_velocities(body, zeta, zeta_dot), guess)
        error = 0.0
        if guess is not None:
            predicted = OsculatingCircles.spring_forces(self.stiffness, self.previous.centers, self.previous.radii,
                                                        points)
            error = float(np.abs(predicted - self.stiffness[:, None] * (fit.feet - points)).max())
        self.previous = fit
        for center, spring, (cx, cy), radius in zip(self.centers, self.springs, fit.centers, fit.radii):
            mbs.SetMarkerParameter(center, "localPosition", [float(cx), float(cy), 0.0])
            mbs.SetObjectParameter(spring, "referenceLength", float(radius))
        return error, fit.s, fit.s_rate


# shape_feedback name -> its C++-side hold (optional for a variant: without one, closest_points='auto' is Python)
HOLD_ADAPTERS = {"modal": ModalShapeHold, "nodal": NodalShapeHold}


def hold_schedule(feedback: FeedbackLoads, tolerance: float, min_window: float | None = None,
                  max_window: float | None = None) -> HoldSchedule:
    """The schedule for ``feedback``: the substrate's breakpoints and domain ends, the target passing them.

    Parameters
    ----------
    feedback : FeedbackLoads
    tolerance : float
    min_window, max_window : float, optional
        Default :data:`MIN_WINDOW`, :data:`MAX_WINDOW`.

    Returns
    -------
    HoldSchedule
    """
    min_window = MIN_WINDOW if min_window is None else min_window
    max_window = MAX_WINDOW if max_window is None else max_window
    sub = feedback.substrate
    s_breaks = tuple(sub.breakpoints) + tuple(v for v in (sub.s_start, sub.s_end) if math.isfinite(v))
    t_breaks = tuple(s / feedback.speed for s in s_breaks if s > 0.0)     # the target s = speed t from s = 0
    # the nodal feedback's points are the deformed axis points: the body's vibration is in their rates
    rate_floor = 1.0 if isinstance(feedback.shape, ModalShape) else 2.0
    return HoldSchedule(tolerance, min_window, max_window, s_breaks, t_breaks, feedback.speed, rate_floor)
