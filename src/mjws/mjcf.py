"""DH table → MuJoCo model (MJCF), built with :class:`mujoco.MjSpec`.

Body layout (see :mod:`mjws.robot` for ``pre``/``post``): body ``link<i>`` sits at
joint i's axis frame, ``pre_i`` after DH frame i-1; its hinge or slide joint
``joint<i>`` is about local z; site ``frame<i>`` is DH frame i (``post_i`` in the body);
the next body is ``post_i · pre_{i+1}`` further on. A locked joint has no joint
element: its fixed motion is folded into the body's pose. Site ``frame0`` is DH frame 0
and ``attachment_site`` the tool (flange).

Precision: ``MjSpec.to_xml()`` writes 6 significant digits, which moves a body by up to
~1e-7 m for an arbitrary twist. After writing, every kinematic attribute (body and site
``pos``/``quat``, joint ``range``, actuator ``ctrlrange``, keyframe values) is rewritten
with the shortest repr that round-trips the float64 exactly, so the file agrees with
:meth:`Robot.fk` to rounding.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from mjws.robot import Robot
from mjws.transforms import matrix_to_quat, rot_z, trans

__all__ = [
    "GRAVITY",
    "TIMESTEP",
    "VIEWS",
    "LinkGeometry",
    "build_mjcf",
    "build_scene",
    "build_spec",
    "compile_model",
    "link_geometry",
    "write_model_folder",
]

ArrayF = npt.NDArray[np.float64]
TIMESTEP = 0.002  # [s]
GRAVITY = 9.81  # [m/s^2]
DEFAULT_DENSITY = 1000.0  # [kg/m^3] of the estimated link solids
_VISUAL_RGBA = [(0.85, 0.86, 0.88, 1.0), (0.22, 0.45, 0.75, 1.0)]
_HOUSING_RGBA = (0.15, 0.15, 0.17, 1.0)


@dataclass(frozen=True)
class LinkGeometry:
    """Primitive solids of one body, in the body's frame [m].

    Attributes:
        segments: Capsules as ``(start, end)`` points between consecutive DH origins.
        radius: Capsule radius.
        housing: Radius and half-length of the joint-housing cylinder along local z.
    """

    segments: tuple[tuple[ArrayF, ArrayF], ...]
    radius: float
    housing: tuple[float, float]


def _radius(robot: Robot, i: int) -> float:
    """Link radius: 4.5 % of the reach bound at the base, tapering to 60 % of that at the tool."""
    base = min(0.08, max(0.015, 0.045 * robot.reach_bound()))
    return base * (1.0 - 0.4 * i / max(1, robot.n_joints))


def _body_pose(robot: Robot, i: int) -> ArrayF:
    """Pose of body ``link<i+1>`` (0-based row ``i``) in its parent's frame (``base`` for row 0)."""
    pre, _ = robot.pre_post(i)
    parent = robot.base if i == 0 else robot.pre_post(i - 1)[1]
    T = parent @ pre
    if i in robot.locked:
        v = robot.locked[i]
        T = T @ (rot_z(v) if robot.joints[i].type == "revolute" else trans(z=v))
    return T


def _child_origin(robot: Robot, i: int) -> ArrayF:
    """Where the next body (or the tool, after the last row) starts, in body ``i``'s frame."""
    _, post = robot.pre_post(i)
    nxt = _body_pose(robot, i + 1) if i + 1 < robot.n_joints else post @ robot.tool
    return nxt[:3, 3]


def link_geometry(robot: Robot, i: int) -> LinkGeometry:
    """The solids of body ``link<i+1>``: a z-step along the joint axis, then the step to the next origin.

    A prismatic link also gets the rod it slides on: along its axis, back to the parent's joint at
    every extension in the limits (it protrudes behind the joint when retracted, like a boom).
    """
    r = _radius(robot, i)
    joint = robot.joints[i]
    knee = np.array([0.0, 0.0, joint.post_length])
    points = [np.zeros(3), knee, _child_origin(robot, i)]
    segs = [(a, b) for a, b in itertools.pairwise(points) if float(np.linalg.norm(b - a)) > 1e-6]
    if joint.type == "prismatic":
        # The parent's joint point sits at z = -q in this (moving) body.
        lo, hi = (robot.locked[i],) * 2 if i in robot.locked else joint.limits
        z0, z1 = min(-hi, 0.0), max(-lo, 0.0)
        if z1 - z0 > 1e-6:
            segs.insert(0, (np.array([0.0, 0.0, z0]), np.array([0.0, 0.0, z1])))
    return LinkGeometry(tuple(segs), r, (1.25 * r, 1.1 * r))


def _shape(g: mujoco.MjsGeom, kind: str, size: list[float], where: list[float]) -> mujoco.MjsGeom:
    """Makes ``g`` a capsule (``where`` = fromto) or a z-aligned cylinder (``where`` = centre)."""
    g.size = size
    if kind == "capsule":
        g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        g.fromto = where
    else:
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        g.pos = where
    return g


def _solid_inertial(
    geoms: list[tuple[str, list[float], list[float]]], mass: float | None
) -> tuple[float, ArrayF, ArrayF]:
    """Mass [kg], centre of mass and 3×3 inertia about it of uniform-density primitives.

    MuJoCo computes it (one body, ``geoms`` as (type, size, fromto-or-pos)) so that
    the estimate uses exactly MuJoCo's solid formulas.
    """
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="b")
    for solid in geoms:
        _shape(body.add_geom(density=DEFAULT_DENSITY), *solid)
    body.add_joint(type=mujoco.mjtJoint.mjJNT_FREE)
    m = spec.compile()
    total = float(m.body_mass[1])
    flat = np.zeros(9)
    mujoco.mju_quat2Mat(flat, m.body_iquat[1])
    R = flat.reshape(3, 3)
    inertia = R @ np.diag(m.body_inertia[1]) @ R.T
    scale = 1.0 if mass is None else mass / total
    return total * scale, m.body_ipos[1].copy(), inertia * scale


def _geoms_of(robot: Robot, i: int) -> list[tuple[str, list[float], list[float]]]:
    g = link_geometry(robot, i)
    out: list[tuple[str, list[float], list[float]]] = [("cylinder", [g.housing[0], g.housing[1], 0.0], [0.0, 0.0, 0.0])]
    out += [("capsule", [g.radius, 0.0, 0.0], [*a, *b]) for a, b in g.segments]
    return out


def _base_radius(robot: Robot) -> float:
    """Radius of the base column (the mounting plate is 1.2 times wider)."""
    return 1.3 * _radius(robot, 0)


def _base_geoms(robot: Robot) -> list[tuple[str, list[float], list[float]]]:
    r = _base_radius(robot)
    h = max(0.02, 0.25 * r)
    out: list[tuple[str, list[float], list[float]]] = [("cylinder", [1.2 * r, h / 2, 0.0], [0.0, 0.0, h / 2])]
    top = robot.base[:3, 3]
    if float(np.linalg.norm(top[:2])) < 1e-9 and top[2] > h:  # a column up to a raised DH frame 0
        out.append(("cylinder", [r, (top[2] - h) / 2, 0.0], [0.0, 0.0, (top[2] + h) / 2]))
    elif float(np.linalg.norm(top)) > 1e-6:
        out.append(("capsule", [r, 0.0, 0.0], [0.0, 0.0, 0.0, *top]))
    return out


Inertial = tuple[float, ArrayF, ArrayF]


def link_inertials(robot: Robot) -> tuple[Inertial, list[Inertial]]:
    """The base's and each row's mass [kg], centre of mass and inertia (3×3 about it), body frame.

    Given values (mass, com and inertia in DH frame i) are moved into the body frame
    through ``post_i``. Missing inertia is estimated from the solids about the given
    com (parallel axis); missing mass is shared out of ``robot.mass`` (base included)
    by volume, or taken at 1000 kg/m³.
    """
    solids = [_solid_inertial(_geoms_of(robot, i), None) for i in range(robot.n_joints)]
    base_m, base_c, base_I = _solid_inertial(_base_geoms(robot), None)
    given = sum(d.mass for d in robot.dynamics if d.mass is not None)
    free_volume = base_m + sum(s[0] for s, d in zip(solids, robot.dynamics, strict=True) if d.mass is None)
    share = 1.0 if robot.mass is None else max(robot.mass - given, 0.0) / free_volume
    base = (base_m * share, base_c, base_I * share)
    out = []
    for i, (dyn, (m_s, c_s, I_s)) in enumerate(zip(robot.dynamics, solids, strict=True)):
        if dyn.mass is None:
            out.append((m_s * share, c_s, I_s * share))
            continue
        _, post = robot.pre_post(i)
        R = post[:3, :3]
        com = c_s if dyn.com is None else R @ np.asarray(dyn.com) + post[:3, 3]
        if dyn.inertia is not None:
            ixx, iyy, izz, ixy, ixz, iyz = dyn.inertia
            inertia = R @ np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) @ R.T
        else:
            # The solids scaled to the given mass, taken about the given centre of mass.
            d = com - c_s
            inertia = I_s * (dyn.mass / m_s) + dyn.mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        out.append((dyn.mass, com, inertia))
    return base, out


def _fmt(x: float) -> str:
    """Shortest string that round-trips ``x`` (float64 noise below 1e-15 snapped to 0)."""
    x = 0.0 if abs(x) < 1e-15 else float(x)
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def _fmts(v: npt.ArrayLike) -> str:
    return " ".join(_fmt(float(x)) for x in np.asarray(v, dtype=np.float64).ravel())


def _pose_attrs(T: ArrayF) -> dict[str, str | None]:
    """``pos``/``quat`` attributes of a 4×4 pose at full precision (None: leave out, the default)."""
    q = matrix_to_quat(T[:3, :3])
    pos = T[:3, 3]
    return {
        "pos": None if np.all(np.abs(pos) < 1e-15) else _fmts(pos),
        "quat": None if abs(q[0] - 1.0) < 1e-16 and np.all(np.abs(q[1:]) < 1e-16) else _fmts(q),
    }


@dataclass(frozen=True)
class Servo:
    """Position-servo parameters of one moving joint."""

    kp: float
    kd: float
    armature: float
    effort: float | None


def _servos(robot: Robot, spec: mujoco.MjSpec) -> list[Servo]:
    """Gains for each moving joint: the spec's, or chosen from the model's own mechanics.

    From 256 seeded configurations inside the limits: ``kp`` holds the worst gravity
    torque within 0.01 rad and gives at least 2 Hz at the largest joint inertia seen;
    ``kd`` damps critically at that inertia; armature keeps each servo's period above 25
    time steps at the smallest inertia (``ω·dt ≤ 0.25``) so that the integrator stays
    stable. Spec values of kp, kd and effort win.
    """
    model = spec.compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    lo, hi = robot.limits.T
    qs = lo + (hi - lo) * rng.random((256, robot.dof))
    tau = np.zeros(robot.dof)
    mdiag = np.full(robot.dof, np.inf)
    mmax = np.zeros(robot.dof)
    M = np.zeros((model.nv, model.nv))
    for q in qs:
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        tau = np.maximum(tau, np.abs(data.qfrc_bias))
        mujoco.mj_fullM(model, data, M)
        mdiag = np.minimum(mdiag, np.diag(M))
        mmax = np.maximum(mmax, np.diag(M))
    out = []
    for k, row in enumerate(robot.free):
        dyn = robot.dynamics[row]
        kp = dyn.kp if dyn.kp is not None else float(max(tau[k] / 0.01, mmax[k] * (2 * math.pi * 2.0) ** 2, 1.0))
        armature = max(0.0, kp * (TIMESTEP / 0.25) ** 2 - mdiag[k])
        kd = dyn.kd if dyn.kd is not None else 2.0 * math.sqrt(kp * (mmax[k] + armature))
        out.append(Servo(kp=kp, kd=kd, armature=armature, effort=dyn.effort))
    return out


def _excluded_pairs(robot: Robot) -> list[tuple[str, str]]:
    """Body pairs whose contacts are excluded.

    * Bodies joined rigidly or by one joint (neighbours, counting locked links as part of
      their parent). MuJoCo's own parent filter does not apply to a parent welded to the
      world (the base, locked leading links), so these are listed explicitly.
    * Bodies further apart whose solids always touch: the links between them are shorter
      than their housings are wide (a spherical wrist, coincident shoulder axes).
    """
    names = ["base"] + [f"link{i + 1}" for i in range(robot.n_joints)]
    radius = [1.2 * _base_radius(robot)] + [link_geometry(robot, i).housing[0] for i in range(robot.n_joints)]
    length = [float(np.linalg.norm(_body_pose(robot, 0)[:3, 3]))]
    length += [
        sum(float(np.linalg.norm(b - a)) for a, b in link_geometry(robot, i).segments) for i in range(robot.n_joints)
    ]
    locked = [False] + [i in robot.locked for i in range(robot.n_joints)]
    pairs = []
    for a in range(len(names)):
        for b in range(a + 1, len(names)):
            rigid_between = all(locked[a + 1 : b])  # body b hangs on body a by joint b alone
            chain = sum(length[a + 1 : b])  # from the end of body a's solids to body b's origin
            if rigid_between or chain < 1.5 * (radius[a] + radius[b]):
                pairs.append((names[a], names[b]))
    return pairs


def floor_excluded(robot: Robot) -> list[str]:
    """Links that touch the floor (the mounting plane z = 0) in every configuration: their joint
    origin does not move and lies within their housing radius of the floor."""
    rng = np.random.default_rng(0)
    lo, hi = robot.limits.T
    q = lo + (hi - lo) * rng.random((64, robot.dof))
    out = []
    for i in range(robot.n_joints):
        # World pose of body i's origin: DH frame i-1, then pre_i (and a locked slide's offset).
        body = robot.fk_reference(q, frame=i) @ robot.pre_post(i)[0]
        if i in robot.locked and robot.joints[i].type == "prismatic":
            body = body @ trans(z=robot.locked[i])
        origin = body[:, :3, 3]
        fixed = float(np.ptp(origin, axis=0).max()) < 1e-9
        if fixed and abs(float(origin[0, 2])) < link_geometry(robot, i).housing[0] + 1e-9:
            out.append(f"link{i + 1}")
    return out


def build_spec(robot: Robot) -> mujoco.MjSpec:
    """The robot as an :class:`mujoco.MjSpec` (the values :func:`build_mjcf` writes)."""
    spec = _spec_without_actuators(robot)
    servos = _servos(robot, spec)
    for k, (row, servo) in enumerate(zip(robot.free, servos, strict=True)):
        joint = spec.joint(f"joint{row + 1}")
        joint.armature = servo.armature
        lo, hi = robot.limits[k]
        act = spec.add_actuator(
            default=spec.find_default(robot.name), name=f"actuator{row + 1}", target=f"joint{row + 1}"
        )
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=servo.kp, kv=servo.kd)
        act.ctrlrange = [lo, hi]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        if servo.effort is not None:
            act.forcerange = [-servo.effort, servo.effort]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    spec.add_key(name="home", qpos=robot.home, ctrl=robot.home)
    return spec


def _spec_without_actuators(robot: Robot) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    main = spec.add_default(robot.name, spec.default)
    main.joint.axis = [0.0, 0.0, 1.0]
    main.site.size = [0.005, 0.005, 0.005]
    main.site.group = 5
    main.site.rgba = [1.0, 0.3, 0.1, 1.0]
    visual = spec.add_default("visual", main)
    visual.geom.contype = 0
    visual.geom.conaffinity = 0
    visual.geom.group = 2
    collision = spec.add_default("collision", main)
    collision.geom.group = 3

    base = spec.worldbody.add_body(name="base", childclass=robot.name)
    base_inertial, inertials = link_inertials(robot)
    _set_inertial(base, *base_inertial)
    _add_solids(spec, base, _base_geoms(robot), 0)
    base.add_site(name="frame0", pos=robot.base[:3, 3], quat=matrix_to_quat(robot.base[:3, :3]))

    parent = base
    for i, joint in enumerate(robot.joints):
        T = _body_pose(robot, i)
        body = parent.add_body(name=f"link{i + 1}", pos=T[:3, 3], quat=matrix_to_quat(T[:3, :3]))
        _set_inertial(body, *inertials[i])
        if i not in robot.locked:
            kind = mujoco.mjtJoint.mjJNT_HINGE if joint.type == "revolute" else mujoco.mjtJoint.mjJNT_SLIDE
            body.add_joint(name=f"joint{i + 1}", type=kind, range=list(joint.limits))
        _add_solids(spec, body, _geoms_of(robot, i), i + 1)
        _, post = robot.pre_post(i)
        body.add_site(name=f"frame{i + 1}", pos=post[:3, 3], quat=matrix_to_quat(post[:3, :3]))
        if i == robot.n_joints - 1:
            tip = post @ robot.tool
            body.add_site(name="attachment_site", pos=tip[:3, 3], quat=matrix_to_quat(tip[:3, :3]))
        parent = body
    for a, b in _excluded_pairs(robot):
        spec.add_exclude(bodyname1=a, bodyname2=b)
    return spec


def _set_inertial(body: mujoco.MjsBody, mass: float, com: ArrayF, inertia: ArrayF) -> None:
    body.explicitinertial = True
    body.mass = mass
    body.ipos = com
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]


def _add_solids(
    spec: mujoco.MjSpec, body: mujoco.MjsBody, geoms: list[tuple[str, list[float], list[float]]], index: int
) -> None:
    colour = _VISUAL_RGBA[index % 2]
    for kind, size, where in geoms:
        for cls in ("visual", "collision"):
            g = _shape(body.add_geom(default=spec.find_default(cls)), kind, size, where)
            if cls == "visual":
                g.rgba = _HOUSING_RGBA if kind == "cylinder" else colour


def _exact_values(robot: Robot) -> dict[tuple[str, str], dict[str, str | None]]:
    """Full-precision attributes keyed by (tag, name)."""
    vals: dict[tuple[str, str], dict[str, str | None]] = {("site", "frame0"): _pose_attrs(robot.base)}
    for i, joint in enumerate(robot.joints):
        _, post = robot.pre_post(i)
        vals[("body", f"link{i + 1}")] = _pose_attrs(_body_pose(robot, i))
        vals[("site", f"frame{i + 1}")] = _pose_attrs(post)
        if i not in robot.locked:
            vals[("joint", f"joint{i + 1}")] = {"range": _fmts(joint.limits)}
            vals[("general", f"actuator{i + 1}")] = {"ctrlrange": _fmts(joint.limits)}
    _, post = robot.pre_post(robot.n_joints - 1)
    vals[("site", "attachment_site")] = _pose_attrs(post @ robot.tool)
    vals[("key", "home")] = {"qpos": _fmts(robot.home), "ctrl": _fmts(robot.home)}
    return vals


def _rewrite_inertials(root: ET.Element, robot: Robot) -> None:
    """Writes every link's inertial as pos + mass + fullinertia at full precision."""
    values = dict(zip((f"link{i + 1}" for i in range(robot.n_joints)), link_inertials(robot)[1], strict=True))
    for body in root.iter("body"):
        name = body.get("name", "")
        inertial = body.find("inertial")
        if name not in values or inertial is None:
            continue
        mass, com, inertia = values[name]
        inertial.attrib.clear()
        full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        # 15 significant digits: exact to ~1e-16 relative, without float noise such as 0.0006599999999999925.
        inertial.set("pos", " ".join(f"{v:.15g}" for v in com))
        inertial.set("mass", f"{mass:.15g}")
        inertial.set("fullinertia", " ".join(f"{v:.15g}" for v in full))


def _rewrite_exact(xml: str, robot: Robot) -> str:
    root = ET.fromstring(xml)
    _rewrite_inertials(root, robot)
    compiler = root.find("compiler")
    if compiler is not None:  # to_xml leaves out defaults; Menagerie states both
        compiler.set("angle", "radian")
        compiler.set("autolimits", "true")
    vals = _exact_values(robot)
    seen = set()
    for el in root.iter():
        key = (el.tag, el.get("name", ""))
        if key in vals:
            seen.add(key)
            for attr, value in vals[key].items():
                if value is None:
                    el.attrib.pop(attr, None)
                else:
                    el.set(attr, value)
    missing = set(vals) - seen
    if missing:  # a programming error in this module, not a user error
        raise RuntimeError(f"MJCF writer lost elements: {sorted(missing)}")
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def build_mjcf(robot: Robot) -> str:
    """The robot-only MJCF (``<name>.xml``): kinematic attributes exact to float64.

    Args:
        robot: Any valid robot.

    Returns:
        The XML text.
    """
    header = f"<!-- {robot.name}: generated by mjws from {robot.name}.toml; do not edit. -->\n"
    return header + _rewrite_exact(build_spec(robot).to_xml(), robot)


# ---- scene ------------------------------------------------------------------------

#: The study's four views: the direction from the target to the camera, and the image's x axis.
VIEWS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "iso": (
        (
            math.cos(math.radians(30)) * math.sin(math.radians(-37.5)),
            -math.cos(math.radians(30)) * math.cos(math.radians(-37.5)),
            math.sin(math.radians(30)),
        ),
        (math.cos(math.radians(-37.5)), math.sin(math.radians(-37.5)), 0.0),
    ),  # MATLAB's view(3): azimuth -37.5°, elevation 30°
    "top": ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)),  # X-Y, x right, y up
    "side_xz": ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0)),  # X-Z, seen from -y
    "side_yz": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),  # Y-Z, seen from +x (MATLAB view([1 0 0]))
}


def view_frame(view: str) -> tuple[ArrayF, ArrayF, ArrayF]:
    """Unit vectors ``(x_image, y_image, toward_camera)`` of one of :data:`VIEWS`."""
    d, x = (np.asarray(v, dtype=np.float64) for v in VIEWS[view])
    d /= np.linalg.norm(d)
    x = x - d * (x @ d)
    x /= np.linalg.norm(x)
    return x, np.cross(d, x), d


def scene_extent(robot: Robot) -> tuple[ArrayF, float]:
    """Centre (DH frame 0's origin, mounting frame) and radius [m] of a ball holding the workspace."""
    return robot.base[:3, 3].copy(), robot.reach_bound()


def build_scene(robot: Robot, robot_file: str | None = None) -> str:
    """``scene.xml``: includes the robot file, floor at the mount, lights, the four named cameras.

    Cameras ``iso``, ``top``, ``side_xz``, ``side_yz`` are orthographic, like MATLAB's
    views, and frame the ball of :func:`scene_extent` with a 15 % margin.
    """
    center, radius = scene_extent(robot)
    spec = mujoco.MjSpec()
    spec.modelname = f"{robot.name} scene"
    spec.compiler.degree = False
    spec.visual.global_.offwidth = 1600
    spec.visual.global_.offheight = 1600
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    spec.stat.center = center
    spec.stat.extent = 2.0 * radius
    spec.add_texture(
        name="skybox", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.3, 0.5, 0.7], rgb2=[0.0, 0.0, 0.0], width=512, height=3072,
    )  # fmt: skip
    spec.add_texture(
        name="groundplane", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        mark=mujoco.mjtMark.mjMARK_EDGE, rgb1=[0.2, 0.3, 0.4], rgb2=[0.1, 0.2, 0.3], markrgb=[0.8, 0.8, 0.8],
        width=300, height=300,
    )  # fmt: skip
    spec.add_material(
        name="groundplane", textures=["", "groundplane"], texuniform=True, texrepeat=[5, 5], reflectance=0.2
    )
    world = spec.worldbody
    world.add_light(
        name="top",
        pos=[center[0], center[1], center[2] + 3 * radius],
        dir=[0, 0, -1],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
    )
    size = round(1.5 * radius, 3)
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[size, size, 0.05], material="groundplane")
    for name in VIEWS:
        x, y, d = view_frame(name)
        cam = world.add_camera(name=name, pos=center + 3.0 * radius * d, fovy=2.3 * radius)
        cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
        cam.alt.xyaxes = [*x, *y]
        cam.proj = mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC
    xml = spec.to_xml()
    root = ET.fromstring(xml)
    floor_links = floor_excluded(robot)
    if floor_links:  # these links sit on the mount: their contact with the floor is structural
        contact = ET.SubElement(root, "contact")
        for link in floor_links:
            ET.SubElement(contact, "exclude", body1="world", body2=link)
    include = ET.Element("include", file=robot_file or f"{robot.name}.xml")
    root.insert(0, include)
    ET.indent(root, space="  ")
    header = f"<!-- {robot.name} scene: generated by mjws; do not edit. -->\n"
    return header + ET.tostring(root, encoding="unicode") + "\n"


def compile_model(robot: Robot, *, scene: bool = True) -> mujoco.MjModel:
    """Compiles the XML that :func:`build_mjcf` (and :func:`build_scene`) write — the files, not the spec."""
    robot_xml = build_mjcf(robot)
    if not scene:
        return mujoco.MjModel.from_xml_string(robot_xml)
    return mujoco.MjModel.from_xml_string(build_scene(robot), assets={f"{robot.name}.xml": robot_xml.encode()})


def _model_readme(robot: Robot) -> str:
    """A README for a generated model folder of a user's spec (bundled robots keep their own)."""
    from mjws.cli import format_table

    return (
        f"# {robot.name}\n\nGenerated by mjws {__import__('mjws').__version__} with MuJoCo {mujoco.__version__} "
        f"from `{Path(robot.path).name if robot.path else robot.name + '.toml'}`.\n\n"
        f"- `{robot.name}.xml`: the robot (joints `joint<i>`, actuators `actuator<i>`, "
        f"sites `frame0…frame{robot.n_joints}` and `attachment_site`, keyframe `home`).\n"
        "- `scene.xml`: floor, lights and the cameras `iso`, `top`, `side_xz`, `side_yz`.\n\n"
        "Open it with `python -m mujoco.viewer --mjcf scene.xml`.\n\n```\n" + format_table(robot) + "\n```\n"
    )


def write_model_folder(robot: Robot, out_dir: str | Path) -> list[Path]:
    """Writes ``<name>.xml`` and ``scene.xml`` (and, where absent, the spec, a README and a CHANGELOG).

    Every file is written atomically; an existing README or CHANGELOG is kept.
    """
    from datetime import date

    from mjws.io import atomic_write_text

    out = Path(out_dir)
    written = [
        atomic_write_text(out / f"{robot.name}.xml", build_mjcf(robot)),
        atomic_write_text(out / "scene.xml", build_scene(robot)),
    ]
    if robot.path and not (out / f"{robot.name}.toml").exists() and Path(robot.path).suffix == ".toml":
        written.append(atomic_write_text(out / f"{robot.name}.toml", Path(robot.path).read_text()))
    if not (out / "README.md").exists():
        written.append(atomic_write_text(out / "README.md", _model_readme(robot)))
    if not (out / "CHANGELOG.md").exists():
        written.append(
            atomic_write_text(
                out / "CHANGELOG.md", f"# {robot.name} changelog\n\n## {date.today().isoformat()}\n- Generated.\n"
            )
        )
    return written
