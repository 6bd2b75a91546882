"""The compute engine: kernels generated for one DH table, compiled by numba, cached, run on threads or Dask.

Below the kinematics (``Robot.fk`` runs a generated kernel) and above :mod:`mjws.core`; the concept packages
generate their own fused kernels (:mod:`mjws.workspace.kernel`, :mod:`mjws.dexterity.kernel`) from the pieces
here. Which module for what:

* :mod:`~mjws.jit.codegen` — the chain multiplied out symbolically, constants folded (source lines);
* :mod:`~mjws.jit.kernels` — the ``fk``, Jacobian and cross-check kernels' sources and their callers;
* :mod:`~mjws.jit.runtime` — loading a kernel module through the disk cache, threads, chunked runs;
* :mod:`~mjws.jit.compiling` — compiling a kernel at mjws's optimisation level, once across processes;
* :mod:`~mjws.jit.names` — single-assignment names for a kernel's temporaries (the same code, compiled faster);
* :mod:`~mjws.jit.vectors` — the vector width (512 bits on AVX-512 CPUs), applied before numba is imported;
* :mod:`~mjws.jit.ahead` — compiling a kernel that a run needs later in a child process meanwhile;
* :mod:`~mjws.jit.diskcache` — the disk cache kept private: which folders and files may be used;
* :mod:`~mjws.jit.streams` — the sampling definition: which joint values sample ``i`` of seed ``s`` has;
* :mod:`~mjws.jit.bits` — a 64-bit integer's bits as a double, for the draws' unit doubles on AVX2;
* :mod:`~mjws.jit.vecmath` — branch-free ``atan2`` and batched eigen-ratios as generated lines;
* :mod:`~mjws.jit.cluster` — the samplers' chunks on a Dask cluster (``mjws[dask]``).
"""

from mjws.jit.runtime import cache_dir, num_threads

__all__ = ["cache_dir", "num_threads"]
