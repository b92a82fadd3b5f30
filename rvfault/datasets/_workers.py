"""The worker processes of a generation, a feature table and a benchmark: loky processes or
dask workers that run one task each and return its result; they never write files (the parent
does, atomically).

* Workers ignore Ctrl-C: SIGINT is ignored while they are spawned (a spawned interpreter keeps
  an inherited SIG_IGN), so a Ctrl-C in the first second prints no worker traceback; the parent
  stops them.
* Orphans: a worker that is the parent's child (loky, a dask local cluster) runs a watchdog
  thread that exits the process within :data:`WATCHDOG_PERIOD_S` of the parent's death.
* At most two tasks per worker are in flight: tasks are drawn lazily from an iterator, so a
  scenario of millions of batches starts at once and holds little memory.
* A dask scheduler address is checked (syntax, then a TCP connection with a 3 s timeout) before
  anything starts.
* A local dask cluster that rvfault started shuts down quietly: a worker whose heartbeat is in
  flight while the cluster closes logs a ``CommClosedError`` traceback (dask/distributed#7105,
  open); its workers drop that one message once rvfault has started to close the cluster, and
  nothing else (:class:`ShutdownHeartbeatFilter`).
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
import socket
import threading
import time

from ..errors import ParameterError

__all__ = ["execute", "worker_init", "check_scheduler", "check_backend", "check_parallel",
           "dask_client", "worker_name",
           "worker_memory_limits", "ShutdownHeartbeatFilter", "WATCHDOG_PERIOD_S"]

#: Seconds between two checks by a worker that its parent is alive.
WATCHDOG_PERIOD_S = 0.5

_WATCHDOG = {"pid": None}


def _watch_parent(parent_pid: int):
    while True:
        time.sleep(WATCHDOG_PERIOD_S)
        if os.getppid() != parent_pid:
            os._exit(70)                  # the parent is gone: nobody will use this batch


def worker_init(parent_pid: int):
    """In a worker: ignore Ctrl-C (the parent stops the workers) and exit when the parent
    dies (only when the worker is the parent's child: loky, dask local cluster)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    if os.getppid() == parent_pid and _WATCHDOG["pid"] != parent_pid:
        _WATCHDOG["pid"] = parent_pid
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                         name="rvfault-parent-watchdog").start()



#: Seconds a dask scheduler has to answer its identity request (after the TCP connection).
ANSWER_TIMEOUT_S = 5.0


def _scheduler_identity(address: str, timeout: float):
    """The identity of the dask scheduler at ``address``, or the exception that stopped it
    within ``timeout`` seconds (a hard deadline: distributed's own connect timeout does not
    cover a listener that accepts and never answers), from a thread of its own so that a
    caller's running event loop (a notebook's) is not in the way."""
    import asyncio

    out = {}

    async def ask():
        from distributed.core import rpc

        async with rpc(address) as r:
            return await r.identity()

    def run():
        try:
            out["identity"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except BaseException as exc:               # noqa: BLE001 - reported by the caller
            out["error"] = exc

    t = threading.Thread(target=run, daemon=True, name="rvfault-scheduler-probe")
    t.start()
    t.join(timeout + 1.0)
    return out.get("identity", out.get("error", TimeoutError()))


def check_scheduler(address: str) -> None:
    """Refuse, in at most ~8 s, a dask scheduler address that is malformed, unreachable (a TCP
    connection with a 3 s timeout) or that does not answer as a dask scheduler within
    :data:`ANSWER_TIMEOUT_S`.

    Raises
    ------
    ParameterError
    """
    m = re.fullmatch(r"(?:(tcp|tls)://)?(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+):(\d{1,5})",
                     address.strip())
    if not m:
        raise ParameterError("--scheduler", f"malformed address {address!r}",
                             "give tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786")
    host, port = m.group(2).strip("[]"), int(m.group(3))
    try:
        socket.create_connection((host, port), timeout=3.0).close()
    except OSError as exc:
        raise ParameterError("--scheduler", f"cannot reach {address} "
                             f"({exc.strerror or exc})", "start the dask scheduler there, "
                             "or leave --scheduler out for a local cluster") from None
    try:
        import distributed  # noqa: F401
    except ImportError:
        return                       # dask_client says what to install
    ident = _scheduler_identity(address if "://" in address else f"tcp://{address}",
                                ANSWER_TIMEOUT_S)
    if not (isinstance(ident, dict) and ident.get("type") == "Scheduler"):
        if isinstance(ident, dict):
            why = f"it is a dask {ident.get('type', '?')}, not a scheduler"
        elif isinstance(ident, TimeoutError) or not str(ident):
            why = f"no answer within {ANSWER_TIMEOUT_S:g} s"
        else:
            why = str(ident).splitlines()[0][:120]
        raise ParameterError("--scheduler", f"{address} accepts connections but is not an "
                             f"answering dask scheduler ({why})", "give the address the "
                             "dask scheduler prints (tcp://HOST:PORT), or leave --scheduler "
                             "out for a local cluster")


def check_backend(backend, scheduler, what: str = "backend") -> None:
    """Refuse an unknown backend, or a scheduler without the dask backend; check the
    scheduler's address (:func:`check_scheduler`: one line within seconds when it does not
    answer) before any work.

    Raises
    ------
    ParameterError
    """
    if backend not in ("loky", "dask"):
        raise ParameterError(what, f"unknown backend {backend!r}", "use loky or dask")
    if scheduler is not None:
        if backend != "dask":
            raise ParameterError("scheduler", "only applies to the dask backend",
                                 "add --backend dask (backend='dask') or drop --scheduler")
        check_scheduler(str(scheduler))


def check_parallel(jobs, backend, scheduler, what: str = "jobs") -> int:
    """:func:`check_backend`, then the worker count: capped at this machine's CPUs
    (:func:`rvfault._checks.check_jobs`) unless the workers are those of a remote scheduler."""
    from .. import _checks

    check_backend(backend, scheduler)
    if backend == "dask" and scheduler is not None:
        _checks.positive(what, jobs, integer=True)        # the cluster's, not this machine's
        return int(jobs)
    return _checks.check_jobs(jobs, what)[0]


class _NoSigint:
    """Ignore SIGINT while worker processes are spawned: they inherit SIG_IGN, so a Ctrl-C in
    the first second never prints a worker's traceback (the parent handles it)."""

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread():
            self.old = signal.signal(signal.SIGINT, signal.SIG_IGN)

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)


def _quiet_loky_teardown() -> None:
    """Silence the one known traceback of loky's teardown (issue 23): after rvfault has
    stopped a generation on an error of its own (a full disk) and killed the workers, loky's
    executor manager thread may still look up a work item that the kill removed and print a
    ``KeyError`` thread traceback under rvfault's one-line error. Only that exception of that
    thread is dropped; every other thread exception reaches the previous hook."""
    import threading

    previous = threading.excepthook
    if getattr(previous, "_rvfault", False):
        return

    def hook(args):
        if (args.exc_type is KeyError and args.thread is not None
                and type(args.thread).__name__ == "_ExecutorManagerThread"
                and getattr(args.thread, "_rvfault_killed", False)):
            return
        previous(args)

    hook._rvfault = True
    threading.excepthook = hook


def execute(fn, tasks, jobs: int, backend: str, scheduler, preflight=None):
    """Yield the results of the tasks as they finish (at most 2 per worker in flight).

    ``preflight(client)``, with the dask backend, is called once the cluster answers and
    before any task is submitted (e.g. to check what the workers can see)."""
    if backend == "dask":
        yield from _execute_dask(fn, tasks, jobs, scheduler, preflight)
        return
    if jobs == 1:
        for t in tasks:
            yield fn(t)
        return
    from concurrent.futures import FIRST_COMPLETED, wait

    from joblib.externals.loky import ProcessPoolExecutor

    ex = ProcessPoolExecutor(max_workers=jobs, initializer=worker_init,
                             initargs=(os.getpid(),))
    ok = False
    try:
        pending = set()
        it = iter(tasks)
        with _NoSigint():
            for t in it:
                pending.add(ex.submit(fn, t))
                if len(pending) >= 2 * jobs:
                    break
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                res = fut.result()
                for t in it:
                    pending.add(ex.submit(fn, t))
                    break
                yield res
        ok = True
    finally:
        if not ok:
            _quiet_loky_teardown()
            manager = getattr(ex, "_executor_manager_thread", None)
            if manager is not None:
                manager._rvfault_killed = True
            for fut in pending:
                fut.cancel()
        ex.shutdown(wait=ok, kill_workers=not ok)


#: The dask setting whose value the nanny exports to a worker as ``MALLOC_TRIM_THRESHOLD_``
#: (None: not exported). Workers of a cluster started elsewhere take it from their own dask
#: configuration (a YAML file: ``MALLOC_TRIM_THRESHOLD_: null`` under
#: ``distributed.nanny.pre-spawn-environ``; an environment variable cannot unset it).
TRIM_KEY = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"

#: The logger and the message of a worker's failed heartbeat (distributed.worker.Worker.heartbeat).
HEARTBEAT_LOGGER = "distributed.worker"
HEARTBEAT_MESSAGE = "Failed to communicate with scheduler during heartbeat"


class ShutdownHeartbeatFilter:
    """A :mod:`logging` filter that drops a worker's "failed to communicate with scheduler
    during heartbeat" record, and passes every other record.

    Installed on the workers of a local cluster only when rvfault closes that cluster: a
    heartbeat in flight then meets a closed connection, which is the shutdown, not a fault
    (dask/distributed#7105). A heartbeat that fails while the cluster works is still logged.

    Examples
    --------
    >>> import logging
    >>> f = ShutdownHeartbeatFilter()
    >>> def rec(msg):
    ...     return logging.LogRecord("distributed.worker", logging.ERROR, "", 0, msg, (), None)
    >>> f.filter(rec("Failed to communicate with scheduler during heartbeat."))
    False
    >>> f.filter(rec("Compute Failed"))
    True
    """

    def filter(self, record) -> bool:
        return not str(record.msg).startswith(HEARTBEAT_MESSAGE)


def quiet_heartbeat_at_shutdown() -> bool:
    """In a worker: install :class:`ShutdownHeartbeatFilter` on the worker's logger (once).
    Returns True when it is installed."""
    import logging

    log = logging.getLogger(HEARTBEAT_LOGGER)
    if not any(isinstance(f, ShutdownHeartbeatFilter) for f in log.filters):
        log.addFilter(ShutdownHeartbeatFilter())
    return True


@contextlib.contextmanager
def dask_client(jobs: int, scheduler=None):
    """A dask.distributed client: of the scheduler at ``scheduler`` (checked first by
    :func:`check_scheduler`: one line within seconds when it does not answer), else of a local
    cluster of ``jobs`` worker processes (one thread each) closed on exit.

    Raises
    ------
    ParameterError
        dask.distributed missing, or the scheduler unreachable.
    """
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ParameterError("backend", "dask.distributed is not installed",
                             "pip install 'rvfault[dask]' or use --backend loky") from None
    if scheduler:
        check_scheduler(str(scheduler))       # again: the address may have gone since
    cluster = None
    with _NoSigint():
        try:
            if scheduler:
                client = Client(scheduler, timeout="10s")
            else:
                import dask

                # the workers' allocator as loky's: the nanny's MALLOC_TRIM_THRESHOLD_ (65536)
                # also fixes glibc's mmap threshold, so every large numpy temporary is mapped
                # and faulted in anew (measured: a feature chunk 2.4x slower)
                with dask.config.set({TRIM_KEY: None}):
                    cluster = LocalCluster(n_workers=jobs, threads_per_worker=1,
                                           host="127.0.0.1", dashboard_address=None)
                client = Client(cluster)
        except (OSError, TimeoutError) as exc:
            if cluster is not None:
                cluster.close()
            raise ParameterError("--scheduler", f"cannot connect to {scheduler} ({exc})",
                                 "start the dask scheduler, or leave --scheduler out") \
                from None
    try:
        yield client
    finally:
        if cluster is not None:                # ours to close: its workers close quietly
            with contextlib.suppress(Exception):   # a worker already gone: nothing to quiet
                client.run(quiet_heartbeat_at_shutdown)
        client.close()
        if cluster is not None:
            cluster.close()


def worker_name() -> str:
    """This process as a worker: its dask address (in a dask worker), else host and pid."""
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return f"{socket.gethostname()} pid {os.getpid()}"


def worker_memory_limits(client) -> dict:
    """Worker address -> ``(memory limit [B] (0: none), threads)`` of the cluster of
    ``client`` (a worker of T threads runs T tasks at once)."""
    return {a: (int(w.get("memory_limit") or 0), int(w.get("nthreads") or 1))
            for a, w in client.scheduler_info().get("workers", {}).items()}


def _execute_dask(fn, tasks, jobs: int, scheduler, preflight=None):
    from dask.distributed import as_completed

    with dask_client(jobs, scheduler) as client:
        if preflight is not None:
            preflight(client)
        it = iter(tasks)
        ac = as_completed()
        n = 0
        for t in it:
            ac.add(client.submit(fn, t, pure=False))
            n += 1
            if n >= 2 * max(jobs, len(client.scheduler_info().get("workers", {})) or 1):
                break
        for fut in ac:
            res = fut.result()
            for t in it:
                ac.add(client.submit(fn, t, pure=False))
                break
            yield res
