"""Running the points of a sweep: the task a worker runs, the local pool, any Executor.

Workers receive ``Scenario.to_dict()`` as JSON (under 1 KB) with the point's
overrides, rebuild the scenario, simulate and return the metric values only
(a pickled Scenario or Solution weighs about 260 KB).

The default executor is :class:`LocalPool`: worker processes owned by the
sweep that each run one point at a time, so a worker that dies (a segfault,
``os._exit``, the kernel's OOM killer) is known to have died on its point,
which becomes a ``crashed`` row while a fresh worker takes the next point.
Any ``concurrent.futures.Executor`` works too (``dask.distributed``'s
``Client.get_executor()``, ``mpi4py.futures.MPIPoolExecutor``); there a crash
is isolated as far as that executor isolates it (dask retries, then raises
``KilledWorker`` for the point; MPI aborts the whole job).
"""

from __future__ import annotations

import collections
import concurrent.futures as cf
import json
import math
import multiprocessing as mp
import multiprocessing.connection
import os
import signal
import socket
import sys
import time
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError
from ._errors import SweepInterrupted
from .metrics import evaluate
from .points import apply_point
from .progress import Progress  # noqa: F401 (re-exported)

_BASES: dict[str, dict] = {}      # per worker process: parsed base scenarios by their JSON text
_VERSIONS: list[str] = []


def versions() -> str:
    """Versions of the packages that produce a run's numbers (cached per process).

    Returns
    -------
    str
        E.g. ``"exu_floatbeam 0.1.0; exudyn 1.13.6; numpy 2.4.6; scipy 1.16.0; python 3.11.7"``.
    """
    if not _VERSIONS:
        from importlib import metadata

        import exu_floatbeam

        parts = [f"exu_floatbeam {exu_floatbeam.__version__}"]
        for name in ("exudyn", "numpy", "scipy"):
            try:
                parts.append(f"{name} {metadata.version(name)}")
            except metadata.PackageNotFoundError:
                parts.append(f"{name} -")
        parts.append(f"python {sys.version.split()[0]}")
        _VERSIONS.append("; ".join(parts))
    return _VERSIONS[0]


def run_point(task: dict) -> dict:
    """Run one point (in a worker): rebuild the scenario, simulate, evaluate the metrics.

    Every exception of the run or the metrics is caught and returned as a failed
    run; only the death of the process itself escapes.

    Parameters
    ----------
    task : dict
        ``base`` (JSON of ``Scenario.to_dict()``), ``point`` (dotted overrides), ``engine``,
        ``options`` (engine options), ``metrics`` (tuple of Metric).

    Returns
    -------
    dict
        ``status`` ("ok" or "failed"), ``metrics`` (column -> float), ``error`` (one line, "" if ok),
        ``versions``, ``host``.
    """
    from ..simulation import simulate
    from ..spatial_scenario import scenario_from_dict

    result = {"status": "ok", "metrics": {}, "error": "", "versions": "", "host": socket.gethostname()}
    try:
        result["versions"] = versions()
        text = task["base"]
        if text not in _BASES:
            _BASES.clear()
            _BASES[text] = json.loads(text)
        scenario = scenario_from_dict(apply_point(_BASES[text], task["point"]))      # planar or spatial
        start = time.perf_counter()
        solution = simulate(scenario, task["engine"], **task["options"])
        elapsed = time.perf_counter() - start
        result["metrics"] = evaluate(task["metrics"], solution, elapsed)
    except Exception as err:  # a failed run is a row, not the end of the sweep
        result.update(status="failed", metrics={}, error=f"{type(err).__name__}: {err}")
    return result


@dataclass(frozen=True)
class Outcome:
    """What came back for one submitted point.

    Attributes
    ----------
    key : int
        The index the point was submitted with.
    kind : {"result", "crashed", "lost"}
        A result of :func:`run_point`; the worker died or the executor raised for this point (``error``
        says how); or the point did not run (cancelled, interrupted) and is to be rerun.
    result : dict or None
    error : str
    """

    key: int
    kind: str
    result: dict | None = None
    error: str = ""


def _signal_text(exitcode: int | None) -> str:
    if exitcode is None:
        return "worker process died"
    if exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        return f"worker process died: killed by {name}"
    return f"worker process died with exit code {exitcode}"


def limit_blas_threads(threads: int) -> bool:
    """Limit the BLAS/OpenMP thread pools of this process to ``threads`` (via threadpoolctl).

    Parallel workers with multithreaded BLAS oversubscribe the cores: on the 2-core
    reference machine a t = 20 paper run took 0.36 s per point in a 2-worker pool
    with numpy's default OpenBLAS threads and 0.12 s with one thread each.

    Parameters
    ----------
    threads : int

    Returns
    -------
    bool
        False if threadpoolctl is not installed (nothing was limited).
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return False
    threadpool_limits(limits=threads)
    return True


def _worker_main(conn, parent_pid: int, function, blas_threads: int | None) -> None:
    """Loop of a LocalPool worker: receive a task, send ``function(task)``; stop on None, EOF or an orphaned parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # Ctrl-C is the driver's business: it ends the workers
    if blas_threads is not None:
        limit_blas_threads(blas_threads)
    while True:
        try:
            while not conn.poll(0.5):
                if os.getppid() != parent_pid:
                    return
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        conn.send(function(task))


def _receive(conn) -> tuple[bool, Any]:
    """(True, the message) if one is waiting on ``conn``, else (False, None), also when the pipe broke."""
    try:
        if conn.poll():
            return True, conn.recv()
    except (EOFError, OSError):
        pass
    return False, None


class _Worker:
    def __init__(self, ctx, function, blas_threads):
        parent, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=_worker_main, args=(child, os.getpid(), function, blas_threads), daemon=True,
                                   name="exu_floatbeam-sweep-worker")
        self.process.start()
        child.close()
        self.conn = parent
        self.key: int | None = None

    def stop(self, *, abort: bool) -> None:
        """End the worker process.

        Parameters
        ----------
        abort : bool
            True: kill it at once; False: ask it to finish, then wait up to 5 s.
        """
        if not abort and self.process.is_alive():
            try:
                self.conn.send(None)
            except OSError:
                pass
            self.process.join(5.0)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(2.0)
        if self.process.is_alive():  # pragma: no cover - ignores SIGTERM
            self.process.kill()
            self.process.join(2.0)
        self.conn.close()


class LocalPool:
    """Worker processes owned by one sweep, one point per worker at a time (crashes isolated to their point).

    Parameters
    ----------
    workers : int
        Number of worker processes (>= 1).
    start_method : {"fork", "spawn", "forkserver"} or None
        ``multiprocessing`` start method; None takes the platform default (as
        ``ProcessPoolExecutor`` does). With "spawn", a script that calls
        :func:`sweep` must guard it with ``if __name__ == "__main__":``.
    function : callable
        What a worker does with a task (default :func:`run_point`); picklable, and it must not raise.
    blas_threads : int or None
        BLAS threads per worker (:func:`limit_blas_threads`; needs threadpoolctl); None leaves them.
    """

    def __init__(self, workers: int, start_method: str | None = None, function=run_point,
                 blas_threads: int | None = 1):
        self.ctx = mp.get_context(start_method)
        self.function = function
        self.blas_threads = blas_threads
        self.size = workers
        self.workers: list[_Worker] = []
        self.queue: collections.deque[tuple[int, dict]] = collections.deque()

    def submit(self, key: int, task: dict) -> None:
        """Queue ``task`` under ``key``.

        Parameters
        ----------
        key : int
            Comes back in the task's :class:`Outcome`.
        task : dict
            The argument of the worker function.
        """
        self.queue.append((key, task))

    def pending(self) -> int:
        """Points queued or running.

        Returns
        -------
        int
        """
        return len(self.queue) + sum(w.key is not None for w in self.workers)

    def _dispatch(self) -> None:
        for w in list(self.workers):
            if w.key is None and not w.process.is_alive():   # died while idle (never with a point)
                w.stop(abort=True)
                self.workers.remove(w)
        while self.queue and len(self.workers) < self.size:
            self.workers.append(_Worker(self.ctx, self.function, self.blas_threads))
        for w in self.workers:
            if w.key is None and self.queue:
                key, task = self.queue.popleft()
                try:
                    w.conn.send(task)
                except OSError:   # the worker died before it took the point: the point waits for another
                    self.queue.appendleft((key, task))
                    continue
                w.key = key

    def wait(self, timeout: float) -> list[Outcome]:
        """Start queued points on idle workers and return what finished within ``timeout`` seconds.

        Parameters
        ----------
        timeout : float

        Returns
        -------
        list of Outcome
        """
        self._dispatch()
        busy = [w for w in self.workers if w.key is not None]
        if not busy:
            return []
        ready = set(mp.connection.wait([x for w in busy for x in (w.conn, w.process.sentinel)], timeout))
        woken = (self._collect(w, ready) for w in busy if not ready.isdisjoint((w.conn, w.process.sentinel)))
        return [outcome for outcome in woken if outcome is not None]

    def _collect(self, w: _Worker, ready: set) -> Outcome | None:
        """What a busy worker that woke up has for us: its result, its death (it is then removed), or nothing yet."""
        received, result = _receive(w.conn)
        key = w.key
        if received:
            w.key = None
            return Outcome(key, "result", result)
        if w.process.sentinel not in ready and w.process.is_alive():
            return None
        w.process.join(1.0)
        w.key = None
        w.stop(abort=True)
        self.workers.remove(w)
        return Outcome(key, "crashed", error=_signal_text(w.process.exitcode))

    def close(self, *, abort: bool = False) -> None:
        """Stop the workers.

        Parameters
        ----------
        abort : bool
            End running points at once (Ctrl-C) instead of letting the idle workers finish cleanly.
        """
        for w in self.workers:
            w.stop(abort=abort or w.key is not None)
        self.workers.clear()
        self.queue.clear()


class ExecutorRunner:
    """Points on a user's ``concurrent.futures.Executor`` (the sweep never shuts it down).

    Parameters
    ----------
    executor : concurrent.futures.Executor
    max_pending : int or None
        At most this many points submitted and not finished; None submits every point at once.
    """

    def __init__(self, executor: cf.Executor, max_pending: int | None = None):
        self.executor = executor
        self.max_pending = max_pending
        self.queue: collections.deque[tuple[int, dict]] = collections.deque()
        self.futures: dict[cf.Future, int] = {}

    def submit(self, key: int, task: dict) -> None:
        """Queue ``task`` under ``key``.

        Parameters
        ----------
        key : int
            Comes back in the task's :class:`Outcome`.
        task : dict
            The argument of the worker function.
        """
        self.queue.append((key, task))

    def pending(self) -> int:
        """Points queued or submitted and not finished.

        Returns
        -------
        int
        """
        return len(self.queue) + len(self.futures)

    def wait(self, timeout: float) -> list[Outcome]:
        """Submit queued points (up to ``max_pending``) and return those finished within ``timeout`` seconds.

        Parameters
        ----------
        timeout : float

        Returns
        -------
        list of Outcome
        """
        limit = math.inf if self.max_pending is None else self.max_pending
        while self.queue and len(self.futures) < limit:
            key, task = self.queue.popleft()
            self.futures[self.executor.submit(run_point, task)] = key
        if not self.futures:
            return []
        done, _ = cf.wait(list(self.futures), timeout=timeout, return_when=cf.FIRST_COMPLETED)
        out = []
        for fut in done:
            key = self.futures.pop(fut)
            if fut.cancelled():
                out.append(Outcome(key, "lost"))
                continue
            err = fut.exception()
            if err is None:
                out.append(Outcome(key, "result", fut.result()))
            elif isinstance(err, (KeyboardInterrupt, cf.CancelledError)):
                out.append(Outcome(key, "lost"))
            elif isinstance(err, cf.BrokenExecutor):
                raise SweepInterrupted(f"the executor broke ({type(err).__name__}: {err}); the rows written so "
                                       f"far are kept: run the sweep again to resume, with executor=None to "
                                       f"isolate a point that kills its worker") from err
            else:
                out.append(Outcome(key, "crashed", error=f"{type(err).__name__}: {err}"))
        return out

    def close(self, *, abort: bool = False) -> None:
        """Forget the submitted points; the executor itself stays open.

        Parameters
        ----------
        abort : bool
            Cancel the submitted points that have not started.
        """
        if abort:
            for fut in self.futures:
                fut.cancel()
        self.futures.clear()
        self.queue.clear()


def default_workers() -> int:
    """CPUs this process may use.

    Returns
    -------
    int
    """
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def check_executor(executor: Any) -> None:
    """Raise ParameterError unless ``executor`` is None or a ``concurrent.futures.Executor``.

    Parameters
    ----------
    executor : object
    """
    if executor is not None and not isinstance(executor, cf.Executor):
        raise ParameterError(f"executor must be a concurrent.futures.Executor (e.g. dask's Client.get_executor(), "
                             f"mpi4py.futures.MPIPoolExecutor()) or None for the local pool, got {executor!r}")
