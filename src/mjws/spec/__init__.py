"""Spec files: the TOML a user writes, read into a :class:`~mjws.kinematics.robot.Robot` and written back.

A spec is data, never executed: parsed by :mod:`tomllib`, angle strings by a small grammar. Every problem is a
:class:`~mjws.errors.SpecError` naming the file, the joint and the key. Which module for what:

* :mod:`~mjws.spec.reader` — :func:`parse_spec`, :func:`read_spec` (with ``extends``, ``[lock]``, overrides);
* :mod:`~mjws.spec.fields` — typed values: numbers, limits, units, keys, base and tool poses;
* :mod:`~mjws.spec.expressions` — the arithmetic grammar of ``"-pi/2"`` and friends;
* :mod:`~mjws.spec.writer` — :func:`spec_toml`, a robot back to TOML;
* :mod:`~mjws.spec.catalog` — the bundled robots and where their specs live.

:func:`mjws.load_robot`, which also reads URDF and MJCF, is :mod:`mjws.formats.load`'s.
"""

from mjws.spec.catalog import list_robots
from mjws.spec.reader import parse_spec, read_spec
from mjws.spec.writer import spec_toml

__all__ = ["list_robots", "parse_spec", "read_spec", "spec_toml"]
