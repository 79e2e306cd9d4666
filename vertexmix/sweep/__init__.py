"""Ensembles and parameter sweeps: a sweep file, local or Dask execution, aggregation."""

from .collect import collect
from .execute import execute, load_manifest, refresh, run_one, status_counts
from .spec import RunSpec, Sweep, load, parse, replica_seed

__all__ = ["RunSpec", "Sweep", "collect", "execute", "load", "load_manifest", "parse",
           "refresh", "replica_seed", "run_one", "status_counts"]
