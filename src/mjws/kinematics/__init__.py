"""The arm as mathematics: DH rows, the :class:`Robot` value object, transforms, reach references.

Everything SI (metres, radians). Uses :mod:`mjws.jit` for its compiled ``fk`` and ``jacobian``; knows no file
format (readers live in :mod:`mjws.spec` and :mod:`mjws.formats`). Which module for what:

* :mod:`~mjws.kinematics.joint` — one DH row (:class:`Joint`) and its link's physical data;
* :mod:`~mjws.kinematics.robot` — :class:`Robot`: validation, ``fk``, ``jacobian``, the reference chain;
* :mod:`~mjws.kinematics.transforms` — homogeneous transforms, roll-pitch-yaw, quaternions;
* :mod:`~mjws.kinematics.dh_geometry` — joint axes as lines ↔ DH frames and rows (common normals);
* :mod:`~mjws.kinematics.references` — joint 1's axis, the shoulder, the wrist centre;
* :mod:`~mjws.kinematics.describe` — the DH table as text (``mjws show``).
"""

from mjws.kinematics.joint import Joint, LinkDynamics
from mjws.kinematics.robot import Robot

__all__ = ["Joint", "LinkDynamics", "Robot"]
