"""The reachable workspace of the tool point: Monte Carlo samples → voxels → volume, reach, envelope.

Uses the kinematics, the fused kernel it generates (:mod:`~mjws.workspace.kernel`) and the generated model
(collision-aware sampling). Which module for what:

* :mod:`~mjws.workspace.sampling` — :func:`sample_workspace`: the run, its stopping rule and its numbers;
* :mod:`~mjws.workspace.sampler` — the threaded (or Dask) sampler behind it;
* :mod:`~mjws.workspace.kernel` — the fused kernel's source: draw → chain → voxel, reaches, sweep cells;
  :mod:`~mjws.workspace.reaches` — its reach statistics' lines; :mod:`~mjws.workspace.indices` — its scratch
  layout and voxel and cell indices (integers, or floats on CPUs without AVX-512DQ:
  :func:`~mjws.workspace.kernel.default_floats`);
* :mod:`~mjws.workspace.grid` — the voxel grid; :mod:`~mjws.workspace.convergence` — when to stop;
* :mod:`~mjws.workspace.continuum` — the volume of the workspace itself, with its error;
* :mod:`~mjws.workspace.collisions` — configurations in contact rejected (MuJoCo);
* :mod:`~mjws.workspace.result` — :class:`Workspace`, the result and its files;
* :mod:`~mjws.workspace.envelope` — :class:`Envelope`, the boundary as a closed mesh (best, outer, inner);
* :mod:`~mjws.workspace.surface` — the best estimate: the smoothed occupancy's surface moved onto the samples;
* :mod:`~mjws.workspace.bounds` — the outer and inner bounds of the voxel cover, the outer margin;
* :mod:`~mjws.workspace.edt` — the exact Euclidean distance transform the bounds are cut from (SciPy's, compiled);
* :mod:`~mjws.workspace.arm` — the whole arm's swept volume (its collision geoms), an outer bound.
"""

from mjws.workspace.envelope import Envelope
from mjws.workspace.result import Workspace
from mjws.workspace.sampling import sample_workspace

__all__ = ["Envelope", "Workspace", "sample_workspace"]
