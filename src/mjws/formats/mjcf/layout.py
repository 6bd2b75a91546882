"""Where each DH row becomes a MuJoCo body: the one place the model's kinematic layout is computed.

Body layout (see :mod:`mjws.kinematics.robot` for ``pre``/``post``): each joint row (revolute or
prismatic, locked or not) is a body ``link<j>`` (``j`` its joint number) at joint j's axis
frame, ``pre_i`` after the DH frame before it; its hinge or slide ``joint<j>`` is about local
z (−z for ``direction = -1``); site ``frame<i>`` (``i`` the row number) is DH frame i,
``post_i`` in the body. A locked joint has no joint element: its fixed motion is folded into
the body's pose. A fixed row has no body: its constant transform is carried into the next
body's pose, and its ``frame<i>`` site sits on the current body. Site ``frame0`` (on the base
body) is DH frame 0, ``attachment_site`` (on the last body) the tool.

The MjSpec writer (:mod:`mjws.formats.mjcf.writer`) and the full-precision rewrite
(:mod:`mjws.formats.mjcf.precision`) both read these values, so they cannot disagree.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from mjws._types import ArrayF

if TYPE_CHECKING:
    from mjws.kinematics.robot import JointType, Robot

__all__ = ["Body", "Layout", "Site", "body_of_row", "child_origin", "layout"]


@dataclass(frozen=True, eq=False)
class Site:
    """A named frame: ``name`` at ``pose`` (4×4, [m]) in its body."""

    name: str
    pose: ArrayF


@dataclass(frozen=True, eq=False)
class Body:
    """One joint row as a body.

    Attributes:
        row: 0-based DH row.
        number: Joint number (1-based, fixed rows not counted).
        body: Body name, ``link<number>``.
        pose: 4×4 pose of the body in its parent (the base body for the first) [m].
        moving: False for a locked row, which has no joint or actuator element.
        joint: Joint name ``joint<number>``.
        actuator: Actuator name ``actuator<number>``.
        kind: ``"revolute"`` (a hinge) or ``"prismatic"`` (a slide), about local z.
        limits: The joint's range [rad or m].
        direction: ``+1`` (axis +z) or ``-1`` (axis −z).
        continuous: An unlimited hinge.
        sites: Its ``frame<i>`` sites (its own row's, then any fixed rows' after it) and, on the
            last body, ``attachment_site``.
    """

    row: int
    number: int
    body: str
    pose: ArrayF
    moving: bool
    joint: str
    actuator: str
    kind: JointType
    limits: tuple[float, float]
    direction: int
    continuous: bool
    sites: tuple[Site, ...]


@dataclass(frozen=True, eq=False)
class Layout:
    """The base body's sites (``frame0`` and leading fixed rows') and the bodies in order."""

    base_sites: tuple[Site, ...]
    bodies: tuple[Body, ...]

    @property
    def sites(self) -> tuple[Site, ...]:
        """Every site, in order."""
        return self.base_sites + tuple(s for b in self.bodies for s in b.sites)


def layout(robot: Robot) -> Layout:
    """The kinematic layout of ``robot``'s model (see the module doc)."""
    acc = robot.base  # the latest DH frame, in the current body's frame
    current: list[Site] = [Site("frame0", acc)]
    base_sites = current
    pending: list[dict] = []
    for i, joint in enumerate(robot.joints):
        pre, post = robot.pre_post(i)
        if not joint.is_joint:
            acc = acc @ pre @ post
            current.append(Site(f"frame{i + 1}", acc))
            continue
        pose = acc @ pre
        if i in robot.locked:
            pose = pose @ robot.motion(i, robot.locked[i])
        acc = post
        current = [Site(f"frame{i + 1}", acc)]
        number = robot.joint_number(i)
        pending.append(
            dict(
                row=i,
                number=number,
                body=f"link{number}",
                pose=pose,
                moving=i not in robot.locked,
                joint=f"joint{number}",
                actuator=f"actuator{number}",
                kind=joint.type,
                limits=joint.limits,
                direction=joint.direction,
                continuous=joint.continuous,
                sites=current,
            )
        )
    current.append(Site("attachment_site", acc @ robot.tool))
    bodies = tuple(Body(**{**b, "sites": tuple(b["sites"])}) for b in pending)
    return Layout(base_sites=tuple(base_sites), bodies=bodies)


def body_of_row(lay: Layout, row: int) -> int:
    """Index in ``lay.bodies`` of the body of joint row ``row`` (0-based)."""
    for k, b in enumerate(lay.bodies):
        if b.row == row:
            return k
    raise KeyError(f"row {row} is not a joint row")


def child_origin(robot: Robot, row: int) -> ArrayF:
    """Where the next body (or the tool, after the last) starts, in the frame of joint row ``row``'s body [m]."""
    lay = layout(robot)
    k = body_of_row(lay, row)
    if k + 1 < len(lay.bodies):
        return lay.bodies[k + 1].pose[:3, 3]
    return lay.bodies[k].sites[-1].pose[:3, 3]
