"""A serial chain in a URDF or MJCF file → an exact DH :class:`~mjws.kinematics.robot.Robot`.

MuJoCo compiles the file (both formats; for URDF with ``fusestatic`` off so that no link is
fused away). The chain runs from the world to the tip: the single leaf below the last jointed
body (where that body's rigid subtree branches, the body itself), or ``tip=`` a body or site.
At q = 0 each hinge or slide joint is a line in the world (MuJoCo's ``xanchor``, ``xaxis``);
the DH frames are built on the common normals of consecutive lines (:mod:`mjws.kinematics.dh_geometry`),
and each row is read off the relative pose of two frames. ``base`` maps the world (the
mounting frame) to DH frame 0, ``tool`` the last DH frame to the tip's frame. Hinge ranges are
the limits (an unlimited hinge is continuous), masses and inertias are MuJoCo's compiled ones
(the rigid bodies each joint moves, combined, in DH frame i).

Mesh files MuJoCo cannot open (a ROS ``package://`` path) are dropped with their geoms and the
file compiled again: kinematics and explicit inertials do not need them (a mass MuJoCo would have
computed from a mesh is then missing).

The result is verified before it is returned: its :meth:`~mjws.kinematics.robot.Robot.fk_reference` against
MuJoCo's own kinematics of the file at 256 seeded configurations inside the limits; a
disagreement above 1e-9 m or 1e-9 rad raises :class:`~mjws.errors.SpecError`. Nothing in the file
is executed: MuJoCo parses it as data.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
import warnings
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np

from mjws._types import ArrayF
from mjws.core.limits import MAX_ROWS
from mjws.errors import MjwsWarning, SpecError
from mjws.formats.intake import (
    PLACEHOLDER_MASS,
    ModelFile,
    check_constraints,
    compile_model_file,
    joint_range,
    pass_on,
    read_model_file,
    read_model_text,
)
from mjws.kinematics.dh_geometry import Line, dh_frames, rows_from_frames
from mjws.kinematics.robot import Joint, LinkDynamics, Robot
from mjws.kinematics.transforms import rotation_angle_between

__all__ = ["TOL", "robot_from_file", "robot_from_mjcf_text"]

TOL = 1e-9  # [m] and [rad]: the extraction's own check against MuJoCo
_OBJ = mujoco.mjtObj


def robot_from_file(
    path: str | Path, *, tip: str | None = None, convention: Literal["standard", "modified"] = "standard"
) -> Robot:
    """The serial chain of a ``.urdf`` or MJCF ``.xml`` file as a DH robot.

    Args:
        path: The file.
        tip: A body or site name ending the chain (default: the single leaf; see the module doc).
        convention: ``"standard"`` or ``"modified"`` DH for the result.

    Raises:
        SpecError: No such file, MuJoCo cannot read it, a branched tree without ``tip``, a closed
            loop, a ball or free joint on the chain, a slide without a range — naming the body or joint.
    """
    p = Path(path)
    return _extract(read_model_file(p), p, tip, convention, fallback_name=p.stem)


def robot_from_mjcf_text(
    xml: str,
    *,
    tip: str | None = None,
    convention: Literal["standard", "modified"] = "standard",
    label: str = "<string>",
) -> Robot:
    """:func:`robot_from_file` for MJCF text (``label`` names it in errors)."""
    return _extract(read_model_text(xml, label), label, tip, convention, fallback_name="robot")


def _name(model: mujoco.MjModel, obj: mujoco.mjtObj, i: int, kind: str) -> str:
    return mujoco.mj_id2name(model, obj, i) or f"{kind} #{i}"


def _chain(model: mujoco.MjModel, tip: str | None, where: str | Path) -> tuple[list[int], int, bool]:
    """Bodies from the world's child to the tip body, the tip's id, and whether the tip is a site."""
    parent = model.body_parentid
    children: dict[int, list[int]] = {b: [] for b in range(model.nbody)}
    for b in range(1, model.nbody):
        children[int(parent[b])].append(b)

    def path_to(b: int) -> list[int]:
        out = []
        while b != 0:
            out.append(b)
            b = int(parent[b])
        return out[::-1]

    if tip is not None:
        site = mujoco.mj_name2id(model, _OBJ.mjOBJ_SITE, tip)
        body = mujoco.mj_name2id(model, _OBJ.mjOBJ_BODY, tip)
        if body >= 0:
            return path_to(body), body, False
        if site >= 0:
            return path_to(int(model.site_bodyid[site])), site, True
        bodies = [_name(model, _OBJ.mjOBJ_BODY, b, "body") for b in range(1, model.nbody)]
        raise SpecError(
            f"no body or site named {tip!r}; bodies: {', '.join(bodies[:12])}{' …' if len(bodies) > 12 else ''}",
            path=where,
            key="tip",
        )
    jointed = [b for b in range(1, model.nbody) if model.body_jntnum[b] > 0]
    if not jointed:
        raise SpecError("has no joints: nothing moves", path=where)
    deepest = max(jointed, key=lambda b: len(path_to(b)))
    on_path = set(path_to(deepest))
    for b in jointed:
        if b not in on_path:
            j = int(model.body_jntadr[b])
            raise SpecError(
                f"branched tree: joint {_name(model, _OBJ.mjOBJ_JOINT, j, 'joint')!r} (body "
                f"{_name(model, _OBJ.mjOBJ_BODY, b, 'body')!r}) is not on the chain to body "
                f"{_name(model, _OBJ.mjOBJ_BODY, deepest, 'body')!r}; choose the chain with tip=NAME (--tip)",
                path=where,
            )
    end = deepest
    while len(children[end]) == 1:  # a rigid flange chain below the last joint: its leaf
        end = children[end][0]
    return path_to(end), end, False


def _extract(
    file: ModelFile,
    where: str | Path,
    tip: str | None,
    convention: str,
    *,
    fallback_name: str,
) -> Robot:
    if convention not in ("standard", "modified"):
        raise SpecError(f"must be 'standard' or 'modified', got {convention!r}", path=where, key="convention")
    spec = file.spec
    model, placeholders = compile_model_file(spec, where)
    bodies, tip_id, tip_is_site = _chain(model, tip, where)
    joints = [j for b in bodies for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b])]
    check_constraints(model, joints, where)
    if not joints:
        raise SpecError(f"no joint between the world and the tip {tip!r}", path=where, key="tip")
    if len(joints) > MAX_ROWS:
        raise SpecError(f"{len(joints)} joints on the chain: more than the bound of {MAX_ROWS} DH rows", path=where)
    for j in joints:
        t = int(model.jnt_type[j])
        if t not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            kind = "free" if t == int(mujoco.mjtJoint.mjJNT_FREE) else "ball"
            raise SpecError(
                f"joint {_name(model, _OBJ.mjOBJ_JOINT, j, 'joint')!r} (body "
                f"{_name(model, _OBJ.mjOBJ_BODY, int(model.jnt_bodyid[j]), 'body')!r}) is a {kind} joint; "
                "a DH chain has hinge and slide joints only",
                path=where,
            )
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0  # the DH zero is q = 0 (not qpos0: MuJoCo turns a joint by q - ref)
    mujoco.mj_kinematics(model, data)
    lines = [
        Line(
            point=data.xanchor[j].copy(),
            axis=data.xaxis[j] / np.linalg.norm(data.xaxis[j]),
            kind="revolute" if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE else "prismatic",
            name=_name(model, _OBJ.mjOBJ_JOINT, j, "joint"),
        )
        for j in joints
    ]
    T_tip = _tip_pose(data, tip_id, tip_is_site)
    frames = dh_frames(lines, T_tip, convention)  # type: ignore[arg-type]
    geometry = rows_from_frames(frames, convention)  # type: ignore[arg-type]
    rows = []
    for k, (j, line, (a, alpha, d, theta)) in enumerate(zip(joints, lines, geometry, strict=True)):
        lim = joint_range(model, j, line.name, line.kind, where)
        home = min(max(_home(model, j), lim[0]), lim[1])
        continuous = not model.jnt_limited[j] and line.kind == "revolute"
        if continuous:
            home = min(max(home, -math.pi), math.pi)
        values = dict(a=a, alpha=alpha, d=d if line.kind == "revolute" else 0.0, offset=theta if line.kind ==
                      "revolute" else d, theta=theta if line.kind == "prismatic" else 0.0)  # fmt: skip
        try:
            rows.append(Joint(type=line.kind, limits=lim, home=home, continuous=bool(continuous), **values))  # type: ignore[arg-type]
        except SpecError as exc:
            raise SpecError(f"joint {line.name!r}: {exc.reason}", path=where, joint=k + 1) from None
    dynamics = _dynamics(model, data, bodies, joints, frames, placeholders, lines, where)
    for k, (dyn, line) in enumerate(zip(dynamics, lines, strict=True)):  # a URDF's effort and velocity limits
        try:
            rates: dict[str, Any] = file.limits.get(line.name, {})
            dynamics = (*dynamics[:k], dataclasses.replace(dyn, **rates), *dynamics[k + 1 :])
        except SpecError as exc:
            raise SpecError(f"joint {line.name!r}: {exc.reason}", path=where, joint=k + 1) from None
    name = re.sub(r"[^A-Za-z0-9_-]", "_", spec.modelname or "") or re.sub(r"[^A-Za-z0-9_-]", "_", fallback_name)
    tip_name = _name(model, _OBJ.mjOBJ_SITE if tip_is_site else _OBJ.mjOBJ_BODY, tip_id, "body")
    try:
        robot = Robot(
            name=name or "robot",
            convention=convention,  # type: ignore[arg-type]
            joints=tuple(rows),
            base=frames[0],
            tool=np.linalg.inv(frames[-1]) @ T_tip,
            source=f"extracted by mjws from {Path(str(where)).name} (chain to {tip_name!r}, {convention} DH)",
            path=str(where),
            dynamics=dynamics,
        )
        robot.check_extent()  # the spec reader's own checks: what `mjws dh -o` writes, `mjws show` reads
    except SpecError as exc:
        raise SpecError(exc.reason, path=where, joint=exc.joint) from None  # no spec key: the file is no spec
    _verify(robot, model, joints, tip_id, tip_is_site, lines, where)
    pass_on(file.said, where)  # MuJoCo's warnings, now that nothing was refused
    return robot


def _tip_pose(data: mujoco.MjData, tip_id: int, is_site: bool) -> ArrayF:
    T = np.eye(4)
    if is_site:
        T[:3, :3], T[:3, 3] = data.site_xmat[tip_id].reshape(3, 3), data.site_xpos[tip_id]
    else:
        T[:3, :3], T[:3, 3] = data.xmat[tip_id].reshape(3, 3), data.xpos[tip_id]
    return T


def _home(model: mujoco.MjModel, j: int) -> float:
    key = mujoco.mj_name2id(model, _OBJ.mjOBJ_KEY, "home")
    return float(model.key_qpos[key, model.jnt_qposadr[j]]) if key >= 0 else 0.0


def _dynamics(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    bodies: list[int],
    joints: list[int],
    frames: list[ArrayF],
    placeholders: frozenset[int],
    lines: list[Line],
    where: str | Path,
) -> tuple[LinkDynamics, ...]:
    """Each row's link: the bodies its joint moves rigidly (the body, and joint-free bodies hanging on it),
    combined; its mass [kg], centre of mass in DH frame i and inertia about it in frame i's axes. Bodies that
    MuJoCo compiled with a placeholder mass (intake.py) count as massless, and a warning names them."""
    last_joint_of = {int(model.jnt_bodyid[j]): k for k, j in enumerate(joints)}  # a body's last joint owns it
    groups: list[list[int]] = [[] for _ in joints]
    owner = -1
    children: dict[int, list[int]] = {}
    for b in range(1, model.nbody):
        children.setdefault(int(model.body_parentid[b]), []).append(b)
    on_chain = set(bodies)
    for b in bodies:
        owner = last_joint_of.get(b, owner)
        if owner < 0:
            continue
        stack = [b]
        while stack:  # the body and its off-chain, joint-free subtree
            c = stack.pop()
            groups[owner].append(c)
            stack += [x for x in children.get(c, []) if x not in on_chain and model.body_jntnum[x] == 0]
    massless = [_name(model, _OBJ.mjOBJ_BODY, b, "body") for g in groups for b in g if b in placeholders]
    if massless:
        warnings.warn(
            f"{where}: {', '.join(map(repr, massless))} ha{'s' if len(massless) == 1 else 've'} no mass or inertia: "
            f"MuJoCo compiled {'it' if len(massless) == 1 else 'them'} with a {PLACEHOLDER_MASS:g} kg placeholder for "
            "the extraction only; the table gives no mass there (the MJCF writer estimates it)",
            MjwsWarning,
            stacklevel=4,
        )
    out = []
    for k, all_bodies in enumerate(groups):
        group = [b for b in all_bodies if b not in placeholders]
        mass = float(sum(model.body_mass[b] for b in group))
        if mass <= 0.0:
            out.append(LinkDynamics())
            continue
        com = sum(model.body_mass[b] * data.xipos[b] for b in group) / mass
        inertia = np.zeros((3, 3))
        for b in group:
            R = data.ximat[b].reshape(3, 3)
            r = data.xipos[b] - com
            parallel_axis = model.body_mass[b] * (r @ r * np.eye(3) - np.outer(r, r))
            inertia += R @ np.diag(model.body_inertia[b]) @ R.T + parallel_axis
        F = frames[k + 1]  # DH frame i rides on link i in both conventions
        com_i = F[:3, :3].T @ (com - F[:3, 3])
        inertia_local = F[:3, :3].T @ inertia @ F[:3, :3]
        full = inertia_local[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
        try:
            try:
                out.append(LinkDynamics(mass=mass, com=tuple(com_i), inertia=tuple(float(v) for v in full)))  # type: ignore[arg-type]
            except SpecError as exc:  # a degenerate compiled inertia: keep the mass and centre of mass
                if exc.key != "inertia":
                    raise
                out.append(LinkDynamics(mass=mass, com=tuple(float(v) for v in com_i)))  # type: ignore[arg-type]
        except SpecError as exc:
            link = ", ".join(repr(_name(model, _OBJ.mjOBJ_BODY, b, "body")) for b in group)
            raise SpecError(f"joint {lines[k].name!r} moves {link}: {exc.reason}", path=where, joint=k + 1) from None
    return tuple(out)


def _verify(
    robot: Robot,
    model: mujoco.MjModel,
    joints: list[int],
    tip_id: int,
    is_site: bool,
    lines: list[Line],
    where: str | Path,
) -> None:
    """The extracted chain against MuJoCo's kinematics of the file at 256 seeded configurations."""
    lo, hi = robot.limits.T
    q = np.random.default_rng(0).uniform(lo, hi, (256, robot.dof))
    q[0] = 0.0 if np.all((lo <= 0) & (hi >= 0)) else q[0]
    T = robot.fk_reference(q)
    data = mujoco.MjData(model)
    adr = model.jnt_qposadr[joints]
    worst_pos = worst_rot = 0.0
    for k in range(len(q)):
        data.qpos[:] = 0.0
        data.qpos[adr] = q[k]
        mujoco.mj_kinematics(model, data)
        M = _tip_pose(data, tip_id, is_site)
        worst_pos = max(worst_pos, float(np.abs(M[:3, 3] - T[k, :3, 3]).max()))
        worst_rot = max(worst_rot, float(rotation_angle_between(M, T[k])))
    if worst_pos > TOL or worst_rot > TOL:
        near = [
            f"{a.name!r}/{b.name!r}"
            for a, b in itertools.pairwise(lines)
            if 0.0 < np.linalg.norm(np.cross(a.axis, b.axis)) < 1e-6
        ]
        hint = f"; nearly parallel axes ({', '.join(near)}) make the common normal ill-conditioned" if near else ""
        raise SpecError(
            f"the extracted DH chain disagrees with MuJoCo's kinematics of the file by {worst_pos:.3g} m / "
            f"{worst_rot:.3g} rad (tolerance {TOL:g}){hint}",
            path=where,
        )
