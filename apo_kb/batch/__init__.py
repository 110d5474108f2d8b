"""Batches: one command over many demonstrations or recordings, on every core
of this machine or on a Dask cluster, into one resumable results table.

- :func:`run_batch` runs ``apo-kb COMMAND`` on every item (``apo-kb batch``);
- :func:`map_tasks` runs any module-level function over tasks on the same
  engine, with :class:`Limits` on each; :func:`map_values` gathers them (the
  benches use it);
- :func:`find_items` lists a batch's items, as :class:`Item`;
  :func:`plan_batch` says which of them a batch would run.
"""

from .engine import BatchPlan, BatchSummary, cluster_address, map_tasks, map_values, plan_batch, run_batch
from .items import Item, find_items
from .pool import Limits, default_workers

__all__ = ["run_batch", "plan_batch", "BatchPlan", "map_tasks", "map_values", "find_items", "Item", "Limits", "BatchSummary", "cluster_address",
           "default_workers"]
