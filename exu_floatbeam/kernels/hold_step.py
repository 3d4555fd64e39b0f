"""The per-step work of the Exudyn engine's held loads, compiled: the model as two flat arrays, the evaluation
from Python, the time shift of the head feedback, the check of the hold and the hand-over of its data.

:func:`flatten` packs a :class:`~exu_floatbeam.kernels.linearized_loads.HeldArrays` into two arrays (a named tuple
of arrays costs ~12 us to pass from Python at every call, two arrays ~0.3 us); :func:`held_loads_flat` evaluates
:func:`~exu_floatbeam.kernels.linearized_loads.held_loads` from them; :func:`shift_head` moves an evaluation to
another commanded pose (the only time dependence); :func:`hold_error` compares the loads with the hold at a state;
:func:`scatter` and :func:`hand_over` write the hold's ``ObjectGenericODE2`` data in Exudyn's coordinates.
A mean-axis orientation target on a closed-form curve is the kernel's too: its own flat array ``target_model``
(:func:`~exu_floatbeam.kernels.targets.pack_mean_axis`), from which :func:`fill_target` fills the commanded pose and
its acceleration feedforward.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .curves import frame
from .linearized_loads import (
    ALL_PARTS,
    FRAME,
    NONE,
    HeldArrays,
    HeldLaw,
    _apply_point_force,
    _local,
    _point_rows,
    held_loads,
)
from .packing import ElasticArrays
from .rhs import INLINE
from .targets import TARGET_COMPILED, TARGET_KIND, mean_axis_target


@njit(cache=True, error_model="numpy")
def scatter(index, zeta, zeta_dot, f, jq, jv, force, stiffness, damping):
    """The hold's ``ObjectGenericODE2`` data in Exudyn's coordinates: ``force = f - Jq zeta - Jv zeta_dot``,
    ``stiffness = -Jq``, ``damping = -Jv`` on the rows and columns ``index`` (zero elsewhere).

    Parameters
    ----------
    index : ndarray, shape (n,), int64
        Where zeta's coordinates sit among the object's (``(0, 1, 5, 6, ...)``).
    zeta, zeta_dot, f : ndarray, shape (n,)
    jq, jv : ndarray, shape (n, n)
    force : ndarray, shape (size,)
    stiffness, damping : ndarray, shape (size, size)
        Written in place.
    """
    n = index.shape[0]
    force[:] = 0.0
    for i in range(n):
        acc = f[i]
        for j in range(n):
            acc -= jq[i, j] * zeta[j] + jv[i, j] * zeta_dot[j]
        force[index[i]] = acc
        for j in range(n):
            stiffness[index[i], index[j]] = -jq[i, j]
            damping[index[i], index[j]] = -jv[i, j]


@njit(cache=True, error_model="numpy")
def hold_error(index, ltg, coordinates, velocities, force, stiffness, damping, f, defect):
    """The difference between the loads ``f`` at a state and what the hold gives there, and its largest entry.

    Parameters
    ----------
    index : ndarray, shape (n,), int64
        Where zeta's coordinates sit among the object's.
    ltg : ndarray, shape (size,), int64
        Where the object's coordinates sit in the system's.
    coordinates, velocities : ndarray
        The system's coordinates and velocities.
    force : ndarray, shape (size,)
    stiffness, damping : ndarray, shape (size, size)
    f : ndarray, shape (n,)
    defect : ndarray, shape (n,)
        Written in place: ``f`` minus the hold.

    Returns
    -------
    float
    """
    size = force.shape[0]
    worst = 0.0
    for k in range(index.shape[0]):
        i = index[k]
        held = force[i]
        for j in range(size):
            held -= stiffness[i, j] * coordinates[ltg[j]] + damping[i, j] * velocities[ltg[j]]
        defect[k] = f[k] - held
        worst = max(worst, abs(defect[k]))
    return worst


# HeldArrays as two flat arrays (what held_loads_flat takes: a named tuple of arrays costs ~12 us to pass from
# Python at every call, two arrays ~0.3 us). The law's integers and flags, then one (offset, shape) row per array.
_LAW_INTS = ("head", "shape", "curve_kind", "target_in_kernel", "projection_in_kernel", "curvature_feedforward",
             "spring_reaction", "exact_strain", "friction")
_LAW_FLOATS = ("position_gain", "velocity_gain", "angle_gain", "angular_velocity_gain", "shape_gain", "speed", "gap1",
               "gap2", "forward", "backward", "lateral", "friction_gravity", "regularization_velocity")
_ELASTIC_INTS = ("u_start", "n_u", "w_start", "n_w", "psi_start", "n_psi")
_CONTACT_INTS = ("contact", "contact_kind")
_ARRAYS = ("curve", "stations", "weights", "axis_shapes", "head_shape", "head_rotation", "modal_w", "modal_w_weighted",
           "modal_rows", "modal_stiffness", "moment_weighted", "psi_rows", "station_psi", "nodal_shape_sum",
           "nodal_gram")
_ELASTIC_ARRAYS = ("stiffness", "du", "dw", "psi", "dpsi", "weights")
_CONTACT_ARRAYS = ("contact", "contact_curve", "contact_vertices")
_HEADER = len(_LAW_INTS) + len(_ELASTIC_INTS) + len(_CONTACT_INTS)


def flatten(model: HeldArrays) -> tuple[np.ndarray, np.ndarray]:
    """``model`` as the two arrays :func:`held_loads_flat` takes.

    Parameters
    ----------
    model : HeldArrays

    Returns
    -------
    ints : ndarray, int64
    floats : ndarray, float64
    """
    law, e = model.law, model.elastic
    ints = [int(getattr(law, name)) for name in _LAW_INTS] + [int(getattr(e, name)) for name in _ELASTIC_INTS] + \
        [int(getattr(law, name)) for name in _CONTACT_INTS]
    floats = [float(getattr(law, name)) for name in _LAW_FLOATS] + [float(e.alpha1), float(e.alpha2)]
    arrays = [getattr(model, name) for name in _ARRAYS] + [getattr(e, name) for name in _ELASTIC_ARRAYS] + \
        [getattr(model, name) for name in _CONTACT_ARRAYS]
    table, chunks, offset = [], [], len(floats)
    for a in arrays:
        a = np.asarray(a, dtype=float)
        shape = a.shape + (1,) * (3 - a.ndim)
        table += [offset, *shape]
        chunks.append(a.ravel())
        offset += a.size
    return (np.array(ints + table, dtype=np.int64),
            np.concatenate([np.array(floats)] + chunks).astype(np.float64))


@njit(**INLINE)
def _view(floats, ints, k, ndim):
    row = _HEADER + 4 * k
    start, d0, d1, d2 = ints[row], ints[row + 1], ints[row + 2], ints[row + 3]
    flat = floats[start:start + d0 * d1 * d2]
    return flat, d0, d1, d2


@njit(**INLINE)
def _view1(floats, ints, k):
    flat, d0, _, _ = _view(floats, ints, k, 1)
    return flat


@njit(**INLINE)
def _view2(floats, ints, k):
    flat, d0, d1, _ = _view(floats, ints, k, 2)
    return flat.reshape((d0, d1))


@njit(**INLINE)
def _view3(floats, ints, k):
    flat, d0, d1, d2 = _view(floats, ints, k, 3)
    return flat.reshape((d0, d1, d2))


@njit(**INLINE)
def _rows_of(values):
    out = np.empty(values.shape[0], dtype=np.int64)
    for i in range(values.shape[0]):
        out[i] = int(values[i] + 0.5)
    return out


@njit(**INLINE)
def _model_of(ints, floats):
    """The :class:`HeldArrays` of :func:`flatten`'s arrays (views into ``floats``)."""
    g = floats
    law = HeldLaw(head=ints[0], shape=ints[1], curve_kind=ints[2], position_gain=g[0], velocity_gain=g[1],
                  angle_gain=g[2], angular_velocity_gain=g[3], shape_gain=g[4], speed=g[5], gap1=g[6], gap2=g[7],
                  target_in_kernel=ints[3] != 0, projection_in_kernel=ints[4] != 0,
                  curvature_feedforward=ints[5] != 0, spring_reaction=ints[6] != 0, exact_strain=ints[7] != 0,
                  friction=ints[8] != 0, forward=g[8], backward=g[9], lateral=g[10], friction_gravity=g[11],
                  regularization_velocity=g[12], contact=ints[15] != 0, contact_kind=ints[16])
    elastic = ElasticArrays(exact_strain=ints[7] != 0, stiffness=_view2(floats, ints, 15), u_start=ints[9],
                            n_u=ints[10], w_start=ints[11], n_w=ints[12], psi_start=ints[13], n_psi=ints[14],
                            du=_view2(floats, ints, 16), dw=_view2(floats, ints, 17), psi=_view2(floats, ints, 18),
                            dpsi=_view2(floats, ints, 19), weights=_view1(floats, ints, 20), alpha1=g[13],
                            alpha2=g[14])
    return HeldArrays(law=law, curve=_view1(floats, ints, 0), elastic=elastic, stations=_view1(floats, ints, 1),
                      weights=_view1(floats, ints, 2), axis_shapes=_view3(floats, ints, 3),
                      head_shape=_view2(floats, ints, 4), head_rotation=_view1(floats, ints, 5),
                      modal_w=_view2(floats, ints, 6), modal_w_weighted=_view2(floats, ints, 7),
                      modal_rows=_rows_of(_view1(floats, ints, 8)), modal_stiffness=_view2(floats, ints, 9),
                      moment_weighted=_view2(floats, ints, 10), psi_rows=_rows_of(_view1(floats, ints, 11)),
                      station_psi=_view2(floats, ints, 12), nodal_shape_sum=_view2(floats, ints, 13),
                      nodal_gram=_view2(floats, ints, 14), contact=_view1(floats, ints, 21),
                      contact_curve=_view1(floats, ints, 22), contact_vertices=_view2(floats, ints, 23))


@njit(cache=True, error_model="numpy")
def held_loads_flat(t, zeta, zeta_dot, ints, floats, target, points, projection, f, jq, jv, work, parts):
    """:func:`held_loads` of a model given as :func:`flatten` arrays (the call from Python).

    Parameters
    ----------
    t : float
    zeta, zeta_dot : ndarray, shape (n,)
    ints, floats : ndarray
        :func:`flatten` of the model.
    target, points, projection, f, jq, jv
        As for :func:`held_loads`.
    work : ndarray, shape (4, work_rows(N), n)
        Scratch space.
    parts : int
        As for :func:`held_loads`.
    """
    model = _model_of(ints, floats)
    held_loads(t, zeta, zeta_dot, model, target, points, projection, f, jq, jv, work[0], work[1], work[2], work[3],
               parts)


@njit(cache=True, error_model="numpy")
def target_at(t, ints, floats, target):
    """The paper's commanded pose at ``t`` on a closed-form curve into ``target`` (as :func:`held_loads` fills it).

    Parameters
    ----------
    t : float
    ints, floats : ndarray
        :func:`flatten` of the model.
    target : ndarray, shape (TARGET_SIZE,)
        Written in place.
    """
    law = _model_of(ints, floats).law
    x, y, dx, dy, angle, rate = frame(law.curve_kind, _view1(floats, ints, 0), law.speed * t)
    target[0], target[1], target[2], target[3] = x, y, law.speed * dx, law.speed * dy
    target[4], target[5] = angle, law.speed * rate
    target[6] = target[7] = target[8] = 0.0


@njit(cache=True, error_model="numpy")
def fill_target(t, ints, floats, target_model, target):
    """The kernel's commanded pose at ``t`` into ``target``: the mean axis of ``target_model``, or the paper's
    (:func:`target_at`); False (``target`` untouched) when the target is the caller's.

    Parameters
    ----------
    t : float
    ints, floats : ndarray
        :func:`flatten` of the model.
    target_model : ndarray
        :func:`~exu_floatbeam.kernels.targets.pack_mean_axis`'s array (the mean axis), or
        :func:`~exu_floatbeam.kernels.targets.no_target`'s.
    target : ndarray, shape (TARGET_SIZE,)

    Returns
    -------
    bool
    """
    if target_model[TARGET_KIND] == TARGET_COMPILED:
        mean_axis_target(t, target_model, target)
        return True
    if ints[3] != 0:
        target_at(t, ints, floats, target)
        return True
    return False


@njit(cache=True, error_model="numpy")
def shift_head(zeta, zeta_dot, ints, floats, target_from, target_to, f, jq, rows):
    """Move an evaluation of :func:`held_loads` (with Jacobians) from one commanded pose to another.

    The head loads are linear in the commanded pose: the force changes by ``kd dx + kbd dv + d feedforward``, the
    torque by ``kt d angle + kbt d rate + d feedforward``; of the Jacobians only the section head's geometric terms
    depend on the force.

    Parameters
    ----------
    zeta, zeta_dot : ndarray, shape (n,)
        The evaluation's state.
    ints, floats : ndarray
        :func:`flatten` of the model.
    target_from, target_to : ndarray, shape (TARGET_SIZE,)
    f, jq : ndarray, shape (n,), (n, n)
        The evaluation; changed in place.
    rows : ndarray, shape (>= 4, n)
        Scratch space.
    """
    model = _model_of(ints, floats)
    law = model.law
    if law.head == NONE:
        return
    kd, kbd, kt, kbt = law.position_gain, law.velocity_gain, law.angle_gain, law.angular_velocity_gain
    dfx = kd * (target_to[0] - target_from[0]) + kbd * (target_to[2] - target_from[2]) + target_to[6] - target_from[6]
    dfy = kd * (target_to[1] - target_from[1]) + kbd * (target_to[3] - target_from[3]) + target_to[7] - target_from[7]
    dtau = kt * (target_to[4] - target_from[4]) + kbt * (target_to[5] - target_from[5]) + target_to[8] - target_from[8]
    if law.head == FRAME:
        f[0] += dfx
        f[1] += dfy
        f[2] += dtau
        return
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    shape, rot = model.head_shape, model.head_rotation
    ux, uy = _local(zeta, 1.0, shape)
    aux, auy = _point_rows(zeta_dot, ux, uy, shape, cos, sin, rows, rows[2:], 0)
    _apply_point_force(dfx, dfy, aux, auy, rows, 0, f, jq, True)
    f[2] += dtau
    for j in range(zeta.shape[0] - 3):
        f[3 + j] += rot[j] * dtau


@njit(cache=True, error_model="numpy")
def gather_state(coordinates, velocities, where, zeta, zeta_dot):
    """``zeta``, ``zeta_dot`` from the system's coordinates and velocities; False if any is not finite.

    Parameters
    ----------
    coordinates, velocities : ndarray
        The system's ODE2 coordinates and velocities.
    where : ndarray, shape (n,), int64
        Their positions of zeta's coordinates.
    zeta, zeta_dot : ndarray, shape (n,)
        Written in place.

    Returns
    -------
    bool
    """
    finite = True
    for k in range(where.shape[0]):
        zeta[k], zeta_dot[k] = coordinates[where[k]], velocities[where[k]]
        finite = finite and math.isfinite(zeta[k]) and math.isfinite(zeta_dot[k])
    return finite


@njit(cache=True, error_model="numpy")
def hand_over(zeta, zeta_dot, f, jq, jv, added, index, force, stiffness, damping, last_jv):
    """The hold's data from an evaluation (plus the extrapolated defect ``added``): :func:`scatter`; True when the
    damping changed (``last_jv`` is updated then).

    Parameters
    ----------
    zeta, zeta_dot, f : ndarray, shape (n,)
    jq, jv : ndarray, shape (n, n)
    added : ndarray, shape (n,)
        Added to ``f`` (the extrapolated defect; zeros for none).
    index : ndarray, shape (n,), int64
    force : ndarray, shape (size,)
    stiffness, damping : ndarray, shape (size, size)
    last_jv : ndarray, shape (n, n)

    Returns
    -------
    bool
    """
    n = index.shape[0]
    for i in range(n):
        f[i] += added[i]
    scatter(index, zeta, zeta_dot, f, jq, jv, force, stiffness, damping)
    changed = False
    for i in range(n):
        for j in range(n):
            if jv[i, j] != last_jv[i, j]:
                changed = True
                last_jv[i, j] = jv[i, j]
    return changed


@njit(cache=True, error_model="numpy")
def check_step(t, coordinates, velocities, where, ltg, index, ints, floats, target_model, target, points, projection,
               f, jq, jv, work, force, stiffness, damping, defect, zeta, zeta_dot):
    """One post-Newton check in one call: the state from the system's vectors, the loads and their Jacobians there
    (the kernel's own target -- the paper's or the mean axis -- and closest points), and the hold's error (NaN for
    a non-finite state).

    Parameters
    ----------
    t : float
    coordinates, velocities : ndarray
        The system's coordinates and velocities.
    where, ltg, index : ndarray, int64
        As for :func:`gather_state` and :func:`hold_error`.
    ints, floats : ndarray
        :func:`flatten` of the model (``target_in_kernel`` and ``projection_in_kernel`` where they apply).
    target_model : ndarray
        :func:`~exu_floatbeam.kernels.targets.pack_mean_axis`'s array (the mean axis), or
        :func:`~exu_floatbeam.kernels.targets.no_target`'s.
    target, points, projection, f, jq, jv, work
        As for :func:`held_loads_flat`.
    force, stiffness, damping, defect
        As for :func:`hold_error`.
    zeta, zeta_dot : ndarray, shape (n,)
        Written in place: the state.

    Returns
    -------
    float
    """
    if not gather_state(coordinates, velocities, where, zeta, zeta_dot):
        return np.nan
    if target_model[TARGET_KIND] == TARGET_COMPILED:
        mean_axis_target(t, target_model, target)
    model = _model_of(ints, floats)
    held_loads(t, zeta, zeta_dot, model, target, points, projection, f, jq, jv, work[0], work[1], work[2], work[3],
               ALL_PARTS)
    return hold_error(index, ltg, coordinates, velocities, force, stiffness, damping, f, defect)


@njit(cache=True, error_model="numpy")
def finish_step(t_next, zeta, zeta_dot, ints, floats, target_model, target, target_next, f, jq, jv, added, index,
                force, stiffness, damping, last_jv, rows):
    """The next step's hold from an accepted check in one call: the evaluation moved to ``t_next``
    (:func:`shift_head`, the kernel's target there unless ``target_next`` was filled), the extrapolated defect
    added, the data handed over (:func:`hand_over`); True when the damping changed.

    Parameters
    ----------
    t_next : float
    zeta, zeta_dot : ndarray, shape (n,)
    ints, floats : ndarray
    target_model : ndarray
        :func:`~exu_floatbeam.kernels.targets.pack_mean_axis`'s array (the mean axis), or
        :func:`~exu_floatbeam.kernels.targets.no_target`'s.
    target : ndarray, shape (TARGET_SIZE,)
        The commanded pose of the evaluation.
    target_next : ndarray, shape (TARGET_SIZE,)
        The one at ``t_next``: filled here when the model's target is the kernel's (:func:`fill_target`).
    f, jq, jv, added, index, force, stiffness, damping, last_jv
        As for :func:`hand_over`.
    rows : ndarray, shape (>= 4, n)
        Scratch space.

    Returns
    -------
    bool
    """
    fill_target(t_next, ints, floats, target_model, target_next)
    shift_head(zeta, zeta_dot, ints, floats, target, target_next, f, jq, rows)
    return hand_over(zeta, zeta_dot, f, jq, jv, added, index, force, stiffness, damping, last_jv)


# the hold's bookkeeping between post-Newton calls, one float array (what :func:`post_newton_step` reads and writes)
HOLD_T, HOLD_REPEATS, HOLD_T_LAST, HOLD_MAX_ERROR, HOLD_TOLERANCE, HOLD_MAX_REPEATS, HOLD_EXTRAPOLATE = range(7)
HOLD_STATE_SIZE = 7
ACCEPTED, ACCEPTED_DAMPING_CHANGED, REPEAT, REPEAT_DAMPING_CHANGED, NOT_FINITE = 0, 1, 2, 3, -1


@njit(cache=True, error_model="numpy")
def hold_decision(t, t_next, error, defect, added, expansion_defect, hold):
    """The decision after a check of the hold at the converged state of the step ending at ``t``: True to repeat
    the step's Newton (its hold to be re-expanded there, ``added`` zeroed), False to go on (``added`` set to the
    next step's extrapolated defect); the bookkeeping ``hold`` updated.

    The step is repeated when the hold was prepared for another time (stale) or the loads differ from it by more
    than the tolerance (``error``), at most ``hold[HOLD_MAX_REPEATS]`` times per step. Going on, the next step's
    hold (prepared for ``t_next``) gets, with ``hold[HOLD_EXTRAPOLATE]``, this step's expansion defect -- the loads
    minus their first-order expansion at this step's end, kept from its first Newton solve -- as the estimate of
    the next one's.

    Parameters
    ----------
    t, t_next : float
        The step's end and the next step's.
    error : float
        The check's largest difference (:func:`hold_error`).
    defect : ndarray, shape (n,)
        The check's difference (:func:`hold_error`).
    added : ndarray, shape (n,)
        The extrapolated defect in the hold; written in place.
    expansion_defect : ndarray, shape (n,)
        This step's expansion defect (NaN first entry: none); written in place.
    hold : ndarray, shape (HOLD_STATE_SIZE,)
        The time the hold is prepared for, the step's repeats, the last step's end, the largest accepted error,
        the tolerance, the repeats allowed, the extrapolation flag; updated in place (the time to ``t`` or
        ``t_next``, which the caller's hand-over then serves).

    Returns
    -------
    bool
    """
    if t != hold[HOLD_T_LAST]:
        hold[HOLD_T_LAST], hold[HOLD_REPEATS] = t, 0.0
    stale = abs(t - hold[HOLD_T]) > 1e-12 * (1.0 + abs(t))
    if hold[HOLD_REPEATS] == 0.0:
        if stale:
            expansion_defect[0] = np.nan
        else:
            for i in range(defect.shape[0]):
                expansion_defect[i] = defect[i] + added[i]
    if (stale or error > hold[HOLD_TOLERANCE]) and hold[HOLD_REPEATS] < hold[HOLD_MAX_REPEATS]:
        hold[HOLD_REPEATS] += 1.0
        hold[HOLD_T] = t
        added[:] = 0.0
        return True
    if not stale:
        hold[HOLD_MAX_ERROR] = max(hold[HOLD_MAX_ERROR], error)
    if hold[HOLD_EXTRAPOLATE] != 0.0 and expansion_defect[0] == expansion_defect[0]:
        added[:] = expansion_defect
    else:
        added[:] = 0.0
    hold[HOLD_T] = t_next
    return False


@njit(cache=True, error_model="numpy")
def post_newton_step(t, t_next, coordinates, velocities, where, ltg, index, ints, floats, target_model, target,
                     target_next, points, projection, f, jq, jv, work, force, stiffness, damping, defect, added,
                     expansion_defect, last_jv, zeta, zeta_dot, hold):
    """One post-Newton call of the held loads in one compiled call: :func:`check_step` at the converged state of
    the step ending at ``t``, :func:`hold_decision`, and the hold it leads to -- the step's again
    (:func:`hand_over`), or the next one's at ``t_next`` (:func:`finish_step`).

    Parameters
    ----------
    t, t_next : float
        The step's end and the next step's.
    coordinates, velocities, where, ltg, index, ints, floats, target_model, target, points, projection, f, jq, jv,
    work, force, stiffness, damping, defect, zeta, zeta_dot
        As for :func:`check_step`.
    target_next, last_jv
        As for :func:`finish_step`.
    added, expansion_defect, hold
        As for :func:`hold_decision`.

    Returns
    -------
    int
        ``ACCEPTED`` or ``ACCEPTED_DAMPING_CHANGED`` (the next step's hold is ready), ``REPEAT`` or
        ``REPEAT_DAMPING_CHANGED`` (this step's again), ``NOT_FINITE`` (the state is not finite; nothing done).
    """
    error = check_step(t, coordinates, velocities, where, ltg, index, ints, floats, target_model, target, points,
                       projection, f, jq, jv, work, force, stiffness, damping, defect, zeta, zeta_dot)
    if error != error:
        return NOT_FINITE
    if hold_decision(t, t_next, error, defect, added, expansion_defect, hold):
        changed = hand_over(zeta, zeta_dot, f, jq, jv, added, index, force, stiffness, damping, last_jv)
        return REPEAT_DAMPING_CHANGED if changed else REPEAT
    changed = finish_step(t_next, zeta, zeta_dot, ints, floats, target_model, target, target_next, f, jq, jv, added,
                          index, force, stiffness, damping, last_jv, work[0])
    return ACCEPTED_DAMPING_CHANGED if changed else ACCEPTED
