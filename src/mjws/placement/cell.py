"""The cell: the user's static surroundings as MJCF, with the arm attached at a base pose, and its contacts.

A cell file is an MJCF model of tables, walls and fixtures (geoms in ``worldbody``, meshes allowed; no
joints). The generated arm (:func:`~mjws.formats.mjcf.build_mjcf`) is attached with :meth:`mujoco.MjSpec.attach`
to a mocap body, its mounting frame at the base pose, names prefixed ``arm/``, so one compiled model serves
every candidate base: moving the mocap body moves the arm. Contacts are MuJoCo's own collision detection
(``mj_fwdPosition``) with the arm model's own exclusions (neighbouring links), between arm and cell and
between links. Without a cell file, the cell is the floor plane at z = 0.

Two rules make the mount itself no collision:

* surfaces that touch are not a collision: a contact counts when the geoms overlap by more than
  :data:`TOUCH_M` (a base standing on a table touches it);
* the support under the mount: the base and the links that rest on the mounting plane in every
  configuration (those the generated scene excludes from its floor, :func:`~mjws.formats.mjcf.contacts.floor_excluded`)
  may meet cell geoms at or below the mounting plane. Above it, such a contact is the base overlapping the
  cell (a wall through the column), reported as :meth:`CellModel.base_overlap`.
"""

from __future__ import annotations

import os
import stat
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from mjws._types import ArrayF
from mjws.errors import ArgumentError
from mjws.formats.mjcf import build_mjcf
from mjws.formats.mjcf.contacts import floor_excluded
from mjws.kinematics.robot import Robot

__all__ = ["TOUCH_M", "Cell", "CellModel", "load_cell"]

TOUCH_M = 1e-4  # [m] overlap below which two geoms touch rather than collide
PREFIX = "arm/"
MOUNT = "mjws_mount"
_MAX_CELL_BYTES = 64 << 20


@dataclass(frozen=True)
class Cell:
    """A cell: the MJCF text of its static surroundings, and the file it came from (None: the floor only).

    Attributes:
        xml: The cell's MJCF, or ``""`` for the default floor.
        path: The cell file (its folder resolves includes and meshes), or None.
    """

    xml: str = ""
    path: str | None = None

    @property
    def label(self) -> str:
        """The file, or ``"floor"``."""
        return self.path or "floor (z = 0)"

    def spec(self) -> mujoco.MjSpec:
        """A fresh :class:`mujoco.MjSpec` of the cell (the floor plane for the default cell)."""
        if not self.xml:
            spec = mujoco.MjSpec()
            spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
                                    rgba=[0.55, 0.6, 0.65, 1])  # fmt: skip
            return spec
        try:
            return mujoco.MjSpec.from_file(self.path) if self.path else mujoco.MjSpec.from_string(self.xml)
        except (ValueError, RuntimeError) as exc:  # pragma: no cover - load_cell already compiled it
            raise ArgumentError(f"{self.label}: MuJoCo cannot read the cell: {' '.join(str(exc).split())}") from None

    def model(self, robot: Robot) -> CellModel:
        """The cell with ``robot`` attached on a movable mount (see the module doc)."""
        return CellModel(self, robot)


def load_cell(path: str | Path | None) -> Cell:
    """The cell in an MJCF file (checked: a regular file MuJoCo compiles, static), or the floor for None."""
    if path is None:
        return Cell()
    p = Path(path)
    try:
        st = os.stat(p)
    except OSError as exc:
        raise ArgumentError(f"{p}: cannot read the cell file: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise ArgumentError(f"{p}: the cell must be a regular MJCF file")
    if st.st_size > _MAX_CELL_BYTES:
        raise ArgumentError(f"{p}: larger than {_MAX_CELL_BYTES >> 20} MiB: not a cell file")
    try:
        xml = p.read_text(encoding="utf-8")
        spec = mujoco.MjSpec.from_file(str(p))
        model = spec.compile()
    except UnicodeDecodeError:
        raise ArgumentError(f"{p}: not a UTF-8 MJCF file") from None
    except (ValueError, RuntimeError) as exc:
        raise ArgumentError(f"{p}: MuJoCo cannot read the cell: {' '.join(str(exc).split())}") from None
    if model.njnt:
        body = model.body(int(model.jnt_bodyid[0])).name or f"body {int(model.jnt_bodyid[0])}"
        raise ArgumentError(f"{p}: the cell must be static, but {body!r} has a joint (fixtures are geoms, no joints)")
    if model.ngeom == 0:
        raise ArgumentError(f"{p}: the cell has no geoms")
    return Cell(xml, str(p))


@dataclass(eq=False)
class CellModel:
    """The cell with the arm on a mocap mount: set a base, then ask for contacts of configurations."""

    cell: Cell
    robot: Robot
    model: mujoco.MjModel = field(init=False)
    data: mujoco.MjData = field(init=False)

    def __post_init__(self) -> None:
        spec = self.cell.spec()
        arm = mujoco.MjSpec.from_string(build_mjcf(self.robot))
        for key in list(arm.keys):  # the arm's home keyframe has no meaning in the cell
            arm.delete(key)
        arm.nkey = spec.nkey
        spec.option.integrator = arm.option.integrator
        spec.option.timestep = arm.option.timestep
        spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, 1600)  # for the pictures
        spec.visual.global_.offheight = max(spec.visual.global_.offheight, 1600)
        spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
        spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
        mount = spec.worldbody.add_body(name=MOUNT, mocap=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # MuJoCo's note that the parent keeps its own options
            mount.add_frame().attach_body(arm.worldbody.bodies[0], PREFIX, "")
        try:
            self.model = spec.compile()
        except ValueError as exc:
            raise ArgumentError(f"{self.cell.label}: the cell and {self.robot.name} do not compile together: "
                                f"{' '.join(str(exc).split())}") from None  # fmt: skip
        m = self.model
        self.data = mujoco.MjData(m)
        self.mocap = int(m.body(MOUNT).mocapid[0])
        self._base_z = 0.0
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
        self.qadr = np.array([m.jnt_qposadr[names.index(f"{PREFIX}joint{k + 1}")] for k in range(self.robot.dof)])
        body_names = [m.body(b).name for b in range(m.nbody)]
        arm_bodies = {b for b, n in enumerate(body_names) if n.startswith(PREFIX) or n == MOUNT}
        static = {f"{PREFIX}base", MOUNT, *(PREFIX + link for link in floor_excluded(self.robot))}
        self.arm_geom = np.isin(m.geom_bodyid, list(arm_bodies))
        self.mount_geom = np.isin(m.geom_bodyid, [b for b, n in enumerate(body_names) if n in static])
        if not np.any(~self.arm_geom):
            raise ArgumentError(f"{self.cell.label}: the cell has no geoms")

    def set_base(self, base: ArrayF) -> None:
        """Puts the mount at ``base`` = ``(x, y, z, yaw)``."""
        x, y, z, yaw = (float(v) for v in base)
        self.data.mocap_pos[self.mocap] = [x, y, z]
        self.data.mocap_quat[self.mocap] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
        self._base_z = z

    def cell_geoms(self) -> list[int]:
        """The cell's own geoms (not the arm's)."""
        return [int(g) for g in np.flatnonzero(~self.arm_geom)]

    def pose(self, base: ArrayF, q: ArrayF) -> None:
        """Puts the mount at ``base`` and the arm at ``q`` and computes the kinematics (for pictures)."""
        self.set_base(base)
        self.data.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, self.data)

    def _names(self, g: int) -> str:
        m = self.model
        name = m.geom(g).name
        if self.arm_geom[g]:
            return m.body(int(m.geom_bodyid[g])).name
        return name or m.body(int(m.geom_bodyid[g])).name or f"geom {g}"

    def _offending(self, mount_only: bool) -> tuple[str, str] | None:
        m, d = self.model, self.data
        mujoco.mj_fwdPosition(m, d)
        for c in d.contact[: d.ncon]:
            if c.dist > -TOUCH_M:
                continue
            g1, g2 = int(c.geom1), int(c.geom2)
            mount = (self.mount_geom[g1] and not self.arm_geom[g2]) or (self.mount_geom[g2] and not self.arm_geom[g1])
            if mount and c.pos[2] <= self._base_z + TOUCH_M:
                continue  # the support under the mount
            if mount_only and not mount:
                continue
            a, b = self._names(g1), self._names(g2)
            return (a, b) if self.arm_geom[g1] else (b, a)
        return None

    def contacts(self, base: ArrayF, q: ArrayF) -> list[tuple[str, str] | None]:
        """For each configuration ``q`` ``(N, dof)`` with the mount at ``base``: its first colliding pair
        (arm body, other body or geom) or None when it is contact-free."""
        self.set_base(base)
        out: list[tuple[str, str] | None] = []
        for row in np.atleast_2d(q):
            self.data.qpos[self.qadr] = row
            out.append(self._offending(mount_only=False))
        return out

    def base_overlap(self, base: ArrayF) -> tuple[str, str] | None:
        """The first cell geom the mount (base and the links resting on the mounting plane) overlaps above the
        mounting plane at ``base``, or None."""
        self.set_base(base)
        self.data.qpos[self.qadr] = self.robot.home
        return self._offending(mount_only=True)
