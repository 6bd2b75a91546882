"""Foundations every other package uses: safe output files, the accepted bounds, units, the four views.

Depends on nothing of mjws but :mod:`mjws.errors`. Hands out nothing at the package level; import from the
module:

* :mod:`~mjws.core.arrays` — ``.npy`` data read only after its header's shape, dtype and size are checked;
* :mod:`~mjws.core.io` — files written whole or not at all (:func:`~mjws.core.io.atomic_open`), output checks;
* :mod:`~mjws.core.limits` — every bound mjws accepts, the shared argument checks, the memory budget;
* :mod:`~mjws.core.units` — spec length and angle units, to and from SI;
* :mod:`~mjws.core.views` — the study's four view directions (MuJoCo cameras, figures, renders).
"""
