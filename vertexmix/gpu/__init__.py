"""Ensembles on a GPU: B replicas of one tissue size stepped together by one CUDA kernel.

Needs numba-cuda (``pip install "vertexmix[gpu]"``); nothing in the CPU path imports this
package. Under numba-cuda's simulator (``NUMBA_ENABLE_CUDASIM=1`` before numba is
imported) the same kernel runs on the CPU, slowly, which is how the tests check it.

* :class:`Batch`: the replicas' state on the device, :meth:`Batch.advance` steps it;
* :func:`run_batch`: runs configurations into run folders (trajectories, summaries) with
  checkpoints and resume of the whole batch;
* :mod:`vertexmix.gpu.kernels` (the kernel), :mod:`~vertexmix.gpu.cells` and
  :mod:`~vertexmix.gpu.t1` (its geometry and T1 device functions), :mod:`~vertexmix.gpu.rng`
  (Philox random numbers), :mod:`~vertexmix.gpu.sweep` (a sweep's runs in batches).
  Design: docs/gpu.md.
"""

from numba import cuda

from .batch import Batch
from .rng import replica_key
from .runner import run_batch


def available() -> bool:
    """Whether a CUDA GPU (or the simulator) can run the kernel."""
    return bool(cuda.is_available())


__all__ = ["Batch", "available", "replica_key", "run_batch"]
