"""Where bench runs execute: local worker threads each driving one run process at a time
(``--jobs N``), or an existing Dask distributed cluster (``--scheduler ADDRESS``, the
``dask`` extra). Either way each run is its own process (runs.run_isolated), and rows come
back in the order of the specs."""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed

from ..errors import InputError
from .interrupt import Interruption
from .runs import RunSpec, run_isolated

Done = Callable[[RunSpec, dict], None]


def run_local(
    specs: list[RunSpec], jobs: int, on_done: Done, interruption: Interruption | None = None
) -> list[dict | None]:
    """The rows of ``specs``, ``jobs`` at once; after a Ctrl-C (``interruption``) the runs
    not started, and those abandoned, have none (None)."""
    rows: list[dict | None] = [None] * len(specs)
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = {
            pool.submit(run_isolated, s.to_json(), interruption): k for k, s in enumerate(specs)
        }
        for future in as_completed(futures):
            k = futures[future]
            rows[k] = future.result()
            if rows[k] is not None:
                on_done(specs[k], rows[k])
    return rows


def run_dask(
    specs: list[RunSpec], address: str, on_done: Done, interruption: Interruption | None = None
) -> list[dict | None]:
    """The rows of ``specs`` from the cluster; after a Ctrl-C the runs it has not started
    are cancelled (no row), and a second one stops the wait (``Interruption``)."""
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError as err:
        raise InputError("--scheduler needs Dask: pip install 'shycobra[dask]'") from err
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as err:
        raise InputError(f"--scheduler {address}: cannot reach the Dask scheduler ({err})") from err
    rows: list[dict | None] = [None] * len(specs)
    cancelled = False
    try:
        futures = client.map(run_isolated, [s.to_json() for s in specs], pure=False)
        index = {f.key: k for k, f in enumerate(futures)}
        for future in dask_completed(futures):
            if interruption is not None and interruption.stopping and not cancelled:
                started = {key for keys in client.processing().values() for key in keys}
                client.cancel([f for f in futures if not f.done() and f.key not in started])
                cancelled = True
            if future.cancelled():
                continue
            k = index[future.key]
            rows[k] = future.result()
            on_done(specs[k], rows[k])
    finally:
        client.close()
    return rows
