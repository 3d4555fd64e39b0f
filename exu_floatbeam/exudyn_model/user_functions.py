"""How the package's Python user functions live inside Exudyn: their errors, and chained step functions.

Exudyn turns an exception raised in a Python user function into a
``RuntimeError`` with its own trace text; :func:`recording_errors` keeps the
original in :data:`USER_FUNCTION_ERRORS`, so that the solver driver
(:mod:`~exu_floatbeam.exudyn_model.solver`) raises it with the time reached. A
``MainSystem`` has one pre-step and one post-step user function:
:func:`chain_pre_step` and :func:`chain_post_step` put the package's in front
of the one already set (a user's own keeps running).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable

import numpy as np

from ..errors import SolverError

# The last exception raised inside one of the package's user functions (module docstring).
USER_FUNCTION_ERRORS: list = []
# Calls of the package's Python user functions, by name (what Exudyn calls through recording_errors)
USER_FUNCTION_CALLS: Counter = Counter()


def recording_errors(function: Callable, name: str | None = None) -> Callable:
    """``function`` as an Exudyn user function whose exceptions are also kept in :data:`USER_FUNCTION_ERRORS` and
    whose calls are counted in :data:`USER_FUNCTION_CALLS`.

    Parameters
    ----------
    function : callable
    name : str, optional
        The key of its count (default the function's qualified name).

    Returns
    -------
    callable
    """
    key = name or getattr(function, "__qualname__", repr(function))

    def wrapper(*args):
        USER_FUNCTION_CALLS[key] += 1
        try:
            return function(*args)
        except BaseException as err:
            USER_FUNCTION_ERRORS[:] = [err]
            raise
    wrapper.unwrapped = function
    return wrapper


def _unwrapped(function):
    """The function a :func:`recording_errors` wrapper calls (chained functions call it directly: one count)."""
    return getattr(function, "unwrapped", function)


def check_finite_state(state, t: float) -> None:
    """Raise a SolverError naming ``t`` if the state a refresh reads is not finite (the motion diverged).

    Parameters
    ----------
    state : array_like
    t : float
    """
    if not np.all(np.isfinite(state)):
        raise SolverError(f"the body's state became non-finite by t = {t:.6g}: the motion diverged (feedback gains "
                          f"too stiff for an explicit solver at this tolerance, or an unstable setting)")


def _chain(mbs, first: Callable, stage: str) -> Callable | None:
    """Set the ``stage`` ("Pre" or "Post") step user function to ``first`` then the one set before."""
    previous = getattr(mbs, f"Get{stage}StepUserFunction")(asDict=True)  # 0 when none is set
    previous = _unwrapped(previous.get("function")) if isinstance(previous, dict) else None

    def _chained(mbs_, t):
        if not first(mbs_, t):
            return False
        return previous(mbs_, t) if callable(previous) else True

    getattr(mbs, f"Set{stage}StepUserFunction")(recording_errors(_chained, f"{stage.lower()}-step"))
    return previous


def chain_post_newton(mbs, first: Callable) -> Callable | None:
    """Set a post-Newton user function that runs ``first(mbs, t)`` and then the one set before.

    Exudyn calls it after each Newton solve of its implicit solver, with the converged state; each function
    returns ``[error, step]``: the chain returns the largest error (above the discontinuous iteration's tolerance
    Exudyn repeats the step's Newton) and the smallest positive recommended step (-1: none).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    first : callable
        ``first(mbs, t) -> [error, step]``.

    Returns
    -------
    callable or None
        The previous function (None when there was none).
    """
    previous = mbs.GetPostNewtonUserFunction(asDict=True)
    previous = _unwrapped(previous.get("function")) if isinstance(previous, dict) else None

    def _chained(mbs_, t):
        error, step = first(mbs_, t)
        if callable(previous):
            other_error, other_step = previous(mbs_, t)
            error = max(error, other_error)
            if other_step > 0.0:
                step = other_step if step <= 0.0 else min(step, other_step)
        return [error, step]

    mbs.SetPostNewtonUserFunction(recording_errors(_chained, "post-Newton"))
    return previous


def chain_pre_step(mbs, first: Callable) -> Callable | None:
    """Set a pre-step user function that runs ``first(mbs, t)`` and then the one set before (if ``first`` goes on).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    first : callable
        ``first(mbs, t) -> bool``; False stops the solver.

    Returns
    -------
    callable or None
        The previous function (None when there was none).
    """
    return _chain(mbs, first, "Pre")


def chain_post_step(mbs, first: Callable) -> Callable | None:
    """Set a post-step user function that runs ``first(mbs, t)`` and then the one set before (if ``first`` goes on).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    first : callable
        ``first(mbs, t) -> bool``; False stops the solver.

    Returns
    -------
    callable or None
        The previous function (None when there was none).
    """
    return _chain(mbs, first, "Post")
