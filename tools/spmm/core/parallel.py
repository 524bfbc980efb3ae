"""The fit's per-cluster stages in worker processes (`spmm fit --workers N`, issue 18).

A cluster's lobe search (BLasso, refinement, the texels' NNLS) and its residual and LPCA depend
on that cluster's texels and on read-only arrays every cluster shares (the BTF, the dictionary's
design matrix, the lobe table): embarrassingly parallel. Workers are forked, so they read those
arrays from the parent's memory (copy-on-write pages, never written) instead of receiving a
copy each; only a cluster's index goes out and its small result comes back. Results are
gathered in cluster order and each cluster's work is seeded from the fit's seed alone (not from
which worker ran it or when), so N workers give the bytes one worker gives.

In a worker, BLAS and OpenMP run at one thread (threadpoolctl): N workers on N cores, not
N × cores threads fighting over them. The thread count shows in the bits: OpenBLAS splits a
product differently over 2 threads than over 1, and the continuous refinement's least squares
turn those last-bit differences into different lobes (measured on an 8 × 8 tiny-weave, 3
clusters: lobes, weights and residual all differ between 2 BLAS threads and 1; identical
without refinement). So N workers give the bytes of one worker at one BLAS thread
(`OMP_NUM_THREADS=1`, or threadpoolctl's limit, as tests/python/test_fit_workers.py runs it).
One worker (the default) keeps BLAS's own threads, as the fit did before --workers: limiting it
would change the bytes of every fit made so far (the committed demo materials among them).
"""

import multiprocessing
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from spmm.errors import SPMMError

_task = None  # (function, shared) of the stage being run: set before the fork, read by workers


def worker_count_error(workers):
    """The --workers error for a bad count, or None."""
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        return f"--workers: {workers!r} must be a whole number of at least 1"
    if workers > 1 and "fork" not in multiprocessing.get_all_start_methods():
        return "--workers: more than 1 needs the fork start method (Linux, macOS)"
    return None


def _start_worker():
    """In each forked worker: one BLAS/OpenMP thread, and the parent alone handles the signals
    (its pool shuts the workers down; a worker must not unwind the parent's atomic writers)."""
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for name in ("SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_DFL)


def _stop(pool):
    """Terminate a pool's workers now (SIGTERM: their default action), instead of letting the
    clusters they work on finish (Python 3.14 has ProcessPoolExecutor.terminate_workers)."""
    terminate = getattr(pool, "terminate_workers", None)
    if terminate is not None:
        terminate()
        return
    for process in list(getattr(pool, "_processes", {}).values()):
        process.terminate()


def _run(item):
    function, shared = _task
    return function(shared, item)


def map_ordered(function, shared, items, workers=1, bar=None):
    """[function(shared, item) for item in items], in the items' order, on `workers` forked
    processes, each at one BLAS thread (1: in this process, no pool, at BLAS's own threads).
    `shared` reaches the workers through the fork, not through a pipe; items and results are
    pickled. bar: a tqdm
    bar updated as each item is done. A worker that dies (out of memory, killed) raises
    SPMMError naming --workers."""
    global _task
    items = list(items)
    if workers <= 1 or len(items) <= 1:
        out = []
        for item in items:  # BLAS's own threads: the bytes of fits made before --workers
            out.append(function(shared, item))
            if bar is not None:
                bar.update(1)
        return out
    error = worker_count_error(workers)
    if error:
        raise SPMMError(error)
    _task = (function, shared)
    try:
        context = multiprocessing.get_context("fork")
        count = min(workers, len(items))
        pool = ProcessPoolExecutor(count, mp_context=context, initializer=_start_worker)
        try:
            futures = [pool.submit(_run, item) for item in items]
            for _ in as_completed(futures):
                if bar is not None:
                    bar.update(1)
            return [f.result() for f in futures]
        except BaseException:
            _stop(pool)  # a signal or a failed cluster: do not wait for the others to finish
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    except BrokenProcessPool:
        raise SPMMError(
            "--workers: a worker process died (out of memory or killed); fewer workers need "
            "less memory"
        ) from None
    finally:
        _task = None
