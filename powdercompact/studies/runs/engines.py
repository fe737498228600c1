"""Where tasks run: local processes, a Dask cluster, or this process (serial)."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os

from powdercompact.signals import worker_defaults

# -- engines -----------------------------------------------------------------------------------

class _Serial:
    """Runs each task when it is submitted, in this process."""

    def submit(self, fn, *args):
        f = cf.Future()
        try:
            f.set_result(fn(*args))
        except BaseException as exc:  # noqa: B036 - handed to the caller through the future
            f.set_exception(exc)
        return f

    def wait(self, futures):
        return set(futures)

    def close(self, abort=False):
        pass


class _Processes:
    def __init__(self, max_workers):
        # The platform's default start method (fork on Linux before Python 3.14, where a
        # script needs no ``if __name__ == "__main__":`` guard; spawn/forkserver elsewhere,
        # where it does). POWDERCOMPACT_MP_START (fork, forkserver, spawn) overrides it.
        method = os.environ.get("POWDERCOMPACT_MP_START") or None
        self.pool = cf.ProcessPoolExecutor(max_workers=max_workers,
                                           mp_context=multiprocessing.get_context(method),
                                           initializer=worker_defaults)

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def wait(self, futures):
        done, _ = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
        return done

    def close(self, abort=False):
        """Wait for the workers to finish; ``abort`` (an interrupted study): stop them first."""
        if abort:
            # The pool has no public way to stop a running task: end its processes (SIGTERM,
            # which kills a worker at once: worker_defaults), then reap them.
            workers = list((self.pool._processes or {}).values())
            for p in workers:
                if p.is_alive():
                    p.terminate()
            for p in workers:
                p.join(timeout=10)
                if p.is_alive():
                    p.kill()
                    p.join()
        self.pool.shutdown(wait=True, cancel_futures=True)


class _Dask:
    def __init__(self, scheduler):
        # lazy: distributed loads only for a Dask scheduler
        from distributed import Client

        if isinstance(scheduler, Client):
            self.client, self.own = scheduler, False
        else:  # an address or a cluster object (LocalCluster, ...)
            self.client, self.own = Client(scheduler), True
        self.futures = set()

    def submit(self, fn, *args):
        future = self.client.submit(fn, *args, pure=False)
        self.futures.add(future)
        return future

    def wait(self, futures):
        # lazy: distributed loads only for a Dask scheduler
        from distributed import wait

        done, _ = wait(list(futures), return_when="FIRST_COMPLETED")
        return set(done)

    def close(self, abort=False):
        """Close the client (it was ours); ``abort``: cancel the tasks still queued or running."""
        if abort and self.futures:
            self.client.cancel(list(self.futures), force=True)
        if self.own:
            self.client.close()


def _engine(scheduler, max_workers, n_runs):
    if scheduler == "serial":
        return _Serial()
    if scheduler is None:
        workers = max_workers or os.cpu_count() or 1
        return _Processes(max(1, min(workers, n_runs)))
    return _Dask(scheduler)
