"""What a person looks at: matplotlib figures, MuJoCo offscreen renders, the data-sheet drawing.

Consumes results (:class:`~mjws.workspace.Workspace`, :class:`~mjws.workspace.Envelope`,
:class:`~mjws.dexterity.DexterityMap`) and computes no number of its own. MuJoCo's GL backend is chosen in
:mod:`mjws._gl` before ``mujoco`` is first imported. Which module for what:

* :mod:`~mjws.pictures.plots` — the paper's four views, density sections, frame comparisons;
* :mod:`~mjws.pictures.render` — renders of the arm in its workspace, animations;
* :mod:`~mjws.pictures.datasheet` — the envelope's side and top views with dimensions in mm;
* :mod:`~mjws.pictures.dexterity_plots`, :mod:`~mjws.pictures.dexterity_render` — the map's pictures;
* :mod:`~mjws.pictures.placement` — a base placement: the score map, renders in the cell, the tour video.
"""
