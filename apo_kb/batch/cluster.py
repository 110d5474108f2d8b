"""A cluster through Dask's distributed scheduler (the ``cluster`` extra).

Dask rather than Ray: its distributed scheduler is pure Python (about 45 MB
installed against Ray's 200 and more), a cluster is ``dask scheduler`` and
``dask worker ADDRESS`` on any machines with apo_kb installed, and a test
starts a local one in two seconds. The items run exactly as locally: each
Dask worker thread keeps one worker process of :mod:`apo_kb.batch.pool`, so
the time and memory limits, the outcome and the knowledge loaded once per
worker are the same, and a Dask worker's daemonic process may still have one.

Imported only for ``--cluster``: distributed is heavy, and a local batch must
not pay for it.
"""

from __future__ import annotations

import logging
import sys
import uuid

from ..errors import InputError
from .pool import Limits, call_in_worker, failure

__all__ = ["map_cluster"]

log = logging.getLogger("apo_kb.batch")


def _client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise InputError("expected Dask's distributed for --cluster (pip install 'apo-kb[cluster]'); "
                         "found it is not installed") from None
    try:
        return Client(address, timeout="10s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"expected a Dask scheduler at {address!r} (--cluster or APO_KB_CLUSTER); found none answering "
                         f"({type(exc).__name__}: {' '.join(str(exc).split())})") from None


def map_cluster(function, tasks, address, limits: Limits = Limits(), initializer=None, initargs=()):
    """Run ``function(task)`` for every task on the Dask cluster at ``address``
    (``tcp://host:8786``); yields
    ``(index, outcome)`` as :func:`apo_kb.batch.pool.map_local` does."""
    from distributed import as_completed

    from .child import reference_of

    client = _client(address)
    batch = uuid.uuid4().hex[:8]
    ref, init = reference_of(function), reference_of(initializer) if initializer else None
    sys_path = [p for p in sys.path if p]
    futures = {client.submit(call_in_worker, ref, task, limits, init, tuple(initargs), sys_path, pure=False,
                             key=f"apo-kb-{batch}-{k}"): k for k, task in enumerate(tasks)}
    log.info("%d items on the cluster at %s", len(futures), getattr(client, "scheduler", address))
    try:
        for future in as_completed(futures, loop=client.loop):
            k = futures[future]
            try:
                outcome = future.result()
            except Exception as exc:  # the cluster lost it (a worker died, the scheduler went away)
                outcome = failure("crashed", f"the cluster lost the item: {type(exc).__name__}: {exc}")
            yield k, outcome
    finally:
        client.cancel(list(futures))
        client.close()
