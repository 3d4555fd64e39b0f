"""Metric functions for the sweep tests (module level, so worker processes can unpickle them)."""
import os
import time

CRASH_GAIN = 7.0


def crash_on_gain(solution):
    """Kill the worker process (as a segfault would) for shape_gain == CRASH_GAIN; else 1.0."""
    if solution.scenario.gains.shape_gain == CRASH_GAIN:
        os._exit(3)
    return 1.0


def slow(solution):
    """0.25 s of waiting, so that a sweep can be interrupted in the middle."""
    time.sleep(0.25)
    return float(solution.t[-1])


def broken(solution):
    """A metric that raises."""
    raise RuntimeError("this metric always fails")


def text(solution):
    """A metric that returns no number."""
    return "abc"


def blas_threads(task):
    """The largest BLAS thread count of this (worker) process, for LocalPool(function=...)."""
    import numpy  # noqa: F401  (loads OpenBLAS)
    from threadpoolctl import threadpool_info
    return max(info["num_threads"] for info in threadpool_info())


def rest_reaction(solution):
    """The substrate's total vertical reaction at the last output time over the body's weight (1 at rest)."""
    return float(solution.outputs["contact_total_force"][-1, 1] / solution.scenario.gravity)


def head_height(solution):
    """The head's height at the last output time."""
    return float(solution.head[-1, 1])
