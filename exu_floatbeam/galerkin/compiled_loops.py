"""The compiled step loops (:mod:`~exu_floatbeam.galerkin.dop853`, :mod:`~exu_floatbeam.galerkin.radau`) run
through an output grid: one segment per stretch between the substrate's breakpoints, each restarted with a
fresh starting step, and with a progress callback one call of the loop per output time.
"""

from __future__ import annotations

import numpy as np

from . import dop853, radau
from .dop853 import BETA
from .loop_shared import OK, initial_step


def integrate(compiled, y0, t_eval, cuts, *, rtol, atol, budget, stats, progress=None, beta=BETA,
              method="DOP853", rate_times=None):
    """Integrate a compiled model through ``t_eval``, restarting at the times ``cuts`` (breakpoints).

    Parameters
    ----------
    compiled : CompiledModel
    y0 : ndarray, shape (n,)
        The state at ``t_eval[0]``.
    t_eval : ndarray, shape (T,)
        Increasing output times.
    cuts : sequence of float
        Times inside ``(t_eval[0], t_eval[-1])`` at which the integration restarts with a fresh step size
        (the substrate's curvature jumps).
    rtol : float
    atol : ndarray, shape (n,)
    budget : int
        Right-hand sides allowed per output interval.
    stats : ndarray, shape (5,), int64
        ``[right-hand sides, accepted steps, rejected steps, Jacobians, LU factorizations]``, incremented.
    progress : callable, optional
        ``progress(t)`` at every output time (the loop then returns to Python once per output interval).
    beta : float
        The step-size control's weight of the last error (:mod:`~exu_floatbeam.galerkin.dop853`; DOP853 only).
    method : {"DOP853", "Radau"}
        The loop of :mod:`~exu_floatbeam.galerkin.dop853` or of :mod:`~exu_floatbeam.galerkin.radau`.
    rate_times : sequence of float, optional
        For each segment (``len(cuts) + 1``), the time of its first rate: past a breakpoint the right-hand
        side must take its value on the segment's side (default: the segment starts).

    Returns
    -------
    states : ndarray, shape (T, n)
    status : int
        :data:`~exu_floatbeam.galerkin.loop_shared.OK`, or the reason the loop stopped.
    t : float
        The time reached.
    """
    model = compiled.packed
    out = np.empty((len(t_eval), len(y0)))
    out[0] = y0
    y = np.array(y0, dtype=float)
    atol = np.ascontiguousarray(atol, dtype=float)
    edges = [float(t_eval[0]), *cuts, float(t_eval[-1])]
    rate_times = edges[:-1] if rate_times is None else rate_times
    for lo, hi, t_rate in zip(edges[:-1], edges[1:], rate_times):
        inside = np.flatnonzero((t_eval > lo) & (t_eval <= hi))
        seg_t = t_eval[inside]
        if seg_t.size == 0 or seg_t[-1] < hi:
            seg_t = np.append(seg_t, hi)   # the next segment restarts from the exact end state
        f0 = compiled.rhs(t_rate, y)
        stats[0] += 1
        h = initial_step(model, lo, y, f0, hi, rtol, atol, stats, 7 if method == "DOP853" else 3)
        seg_out = np.empty((len(seg_t), len(y)))
        chunks = [(0, len(seg_t))] if progress is None else [(i, i + 1) for i in range(len(seg_t))]
        t = lo
        for start, stop in chunks:
            t_first = t_rate if start == 0 else t
            if method == "DOP853":
                status, t, h = dop853.advance(model, t, t_first, y, h, seg_t[start:stop], seg_out[start:stop], rtol,
                                              atol, budget, dop853.TABLEAU, stats, beta)
            else:
                status, t, h = radau.advance(model, t, t_first, y, h, seg_t[start:stop], seg_out[start:stop], rtol,
                                             atol, budget, radau.TABLEAU, stats)
            if status != OK:
                return out, status, t
            if progress is not None:
                progress(t)
        out[inside] = seg_out[:len(inside)]
    return out, OK, float(t_eval[-1])
