"""The Dask client of a parallel run (``bench sweep``, ``bench batch``): a local cluster or a scheduler.

Dask is optional (the ``cluster`` extra) and imported only here, only when a cluster is asked for.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from bench.errors import BenchError

__all__ = ["dask_client"]


@contextmanager
def dask_client(*, n_workers: int, scheduler: str | None) -> Iterator[tuple[Any, str]]:
    """A connected ``dask.distributed.Client`` and a description of the backend; closed on exit.

    Parameters
    ----------
    n_workers : int
        Worker processes of a local cluster (one thread each) [1], when ``scheduler`` is None.
    scheduler : str or None
        Address of a running Dask scheduler, e.g. ``tcp://10.0.0.5:8786``.

    Yields
    ------
    (Client, str)
        The client, and e.g. ``"dask LocalCluster, 2 worker(s)"``.

    Raises
    ------
    BenchError
        If dask.distributed is not installed or the scheduler cannot be reached.
    """
    import importlib.util

    if importlib.util.find_spec("distributed") is None:
        raise BenchError("--workers/--scheduler need dask.distributed: pip install '.[cluster]'")
    import dask
    from dask.distributed import Client, LocalCluster

    cluster = None
    if scheduler is None:
        # the workers' statistical profiler interrupts these Python-heavy tasks every 10 ms: off
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            # dashboard on a free port: None means the default 8787, and a second cluster on the
            # machine (another user's) makes that a "port in use" warning, an error under pytest
            cluster = LocalCluster(
                n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0"
            )
        client = Client(cluster)
        backend = f"dask LocalCluster, {n_workers} worker(s)"
    else:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as err:
            raise BenchError(f"cannot reach the Dask scheduler at {scheduler}: {err}") from err
        backend = f"dask scheduler {scheduler}, {len(client.scheduler_info()['workers'])} worker(s)"
    try:
        yield client, backend
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
