"""The whole arm's swept volume: the space its collision geometry can occupy, an outer bound by construction.

Every collision geom of the generated MJCF (group 3: the links' capsules and joint-housing cylinders,
the base's and the tool's included) is placed by MuJoCo's kinematics (:class:`mujoco.batch.Batch`) at
configurations of the robot's uniform stream (:func:`mjws.jit.streams.draw_configurations`: the same
seed, the same configurations and bits at any thread count). A voxel is marked when its centre lies within
``√3·h/2`` of a geom — the exact distance to a capsule (segment distance minus the radius) or a solid
cylinder (radial and axial excess) — so every point of every geom at a drawn configuration lies in a
marked voxel (it is within ``√3·h/2`` of its voxel's centre). The configurations double from
:data:`FIRST` until the marked volume's estimated remaining growth (:mod:`mjws.workspace.convergence`) is
below ``tol`` or ``max_configs`` are drawn; the cover is then meshed as an outer bound
(:func:`mjws.workspace.bounds.bound_surface`) grown by the margin ``m = ΔV / A`` of the volume still
missing spread over the surface, as for the tool point (:mod:`mjws.workspace.bounds`). The kernel also keeps
each voxel centre's exact distance to the nearest geom out to :data:`CAP_VOXELS` voxels; the outer field
takes at each half-voxel node the larger of two lower bounds of the distance to the geoms — the distance
to the cover, and the nearest centres' distance less theirs to the node (1-Lipschitz) — so the guarantee
is the same and the surface about 20 % of the slack closer (a 5 cm capsule's sweep at 2 cm: +68 % instead
of +85 % over the exact solid).
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from typing import TYPE_CHECKING

import numpy as np

from mjws._types import ArrayF, ArrayU32
from mjws.core.limits import check_count, check_memory, check_positive, check_seed
from mjws.errors import ArgumentError
from mjws.jit.runtime import num_threads
from mjws.jit.vectors import numba
from mjws.workspace.convergence import chao1_missing, remaining_growth

if TYPE_CHECKING:
    import mujoco

    from mjws.kinematics.robot import Robot
    from mjws.workspace.envelope import Envelope

__all__ = ["CAP_VOXELS", "FIRST", "arm_envelope", "collision_geoms", "mark_geoms"]

#: Configurations of the first round; each round doubles them.
FIRST = 1 << 12
#: The geoms' exact distance is kept out to this many voxels from them (the outer field's tighter lower bound).
CAP_VOXELS = 1.5
_CAPSULE, _CYLINDER = 0, 1
_CHUNK = 1 << 12


@numba.njit(cache=True, nogil=True, boundscheck=False)
def mark_geoms(counts, near, origin, h, pos, axis, kind, radius, half, delta, cap):  # pragma: no cover
    """Adds 1 to ``counts`` (``(nx, ny, nz)`` uint32, voxel ``(0, 0, 0)``'s corner at ``origin`` [m], edge ``h``)
    in each voxel whose centre is within ``delta`` of a geom (once per geom and configuration), and keeps in
    ``near`` (float32, the same shape, ``cap`` where nothing came closer) the least distance of the centre from
    a geom, for the centres within ``cap`` (``≥ delta``) of one.

    ``pos``, ``axis``: ``(N, G, 3)`` centres and unit z axes; ``kind`` ``(G,)`` (0 capsule, 1 cylinder),
    ``radius``, ``half`` ``(G,)``: radius and half-length [m].

    Each geom's box of voxels is visited row by row along z, and only the part of a row within ``R = r + cap``
    (grown by a relative 1e-6 and two voxels) of the geom's axis line: a centre farther from it is farther than
    ``cap`` from the geom (a capsule's or cylinder's distance is at least the axis distance less the radius), so it
    would change nothing (``near`` starts at float32 ``cap``, rounding is monotone). The row's part is where the
    quadratic ``|d|² − (d·a)²`` is below ``R²`` (its roots in the stable form). Voxels are addressed by unsigned
    flat indices (no negative-index wrap: the row vectorises; the kind's test is the same for the whole row, and
    LLVM takes it out of the loop: two row loops written out were no faster), and the nearest distance is stored
    times a ``1.0`` LLVM cannot see (a plain store: a conditional one is a slow masked store on AVX2 AMD cores,
    :func:`mjws.jit.vectors.slow_masked_stores`). Each visited centre's distance is computed with the same
    operations as a whole-box visit: the same bits (tested against that definition)."""
    nx, ny, nz = counts.shape
    dims = (nx, ny, nz)
    cflat = counts.reshape(-1)
    nflat = near.reshape(-1)
    ih = 1.0 / h
    one = np.float32(0.0 * h + 1.0)
    lo = np.empty(3, np.int64)
    hi = np.empty(3, np.int64)
    for n in range(pos.shape[0]):
        for g in range(pos.shape[1]):
            r, hl = radius[g], half[g]
            for a in range(3):
                ext = abs(axis[n, g, a]) * hl + r + cap
                lo[a] = max(math.floor((pos[n, g, a] - ext - origin[a]) / h), 0)
                hi[a] = min(math.floor((pos[n, g, a] + ext - origin[a]) / h), dims[a] - 1)
            if hi[2] < lo[2]:
                continue
            px, py, pz, o2 = pos[n, g, 0], pos[n, g, 1], pos[n, g, 2], origin[2]
            ax, ay, az = axis[n, g, 0], axis[n, g, 1], axis[n, g, 2]
            cylinder = kind[g] != 0
            r2 = (r + cap) * (r + cap) * (1.0 + 1e-6) + 1e-12
            qa = ax * ax + ay * ay  # the quadratic's dz² coefficient (1 − az² for a unit axis)
            # the row's part, as fractional voxel indices before the floor, clamped to the box: no overflow
            kmin, kmax = float(lo[2] - 3), float(hi[2] + 3)
            for i in range(lo[0], hi[0] + 1):
                dx = origin[0] + (i + 0.5) * h - px
                for j in range(lo[1], hi[1] + 1):
                    dy = origin[1] + (j + 0.5) * h - py
                    pxy = dx * ax + dy * ay
                    sxy = dx * dx + dy * dy
                    qc = sxy - pxy * pxy - r2
                    ka, kb = lo[2], hi[2]
                    if qa == 0.0:  # the axis along z: the same distance from it all along the row
                        if qc > 0.0:
                            continue
                    else:
                        qb = -az * pxy  # half the dz coefficient
                        disc = qb * qb - qa * qc
                        if disc < 0.0:
                            continue
                        s = -qb - math.copysign(math.sqrt(disc), qb)
                        z1 = s / qa
                        z2 = qc / s if s != 0.0 else z1
                        za, zb = min(z1, z2), max(z1, z2)
                        xa = min(max((za + pz - o2) * ih, kmin), kmax)
                        xb = min(max((zb + pz - o2) * ih, kmin), kmax)
                        ka = max(ka, math.floor(xa) - 2)
                        kb = min(kb, math.floor(xb) + 2)
                        if kb < ka:
                            continue
                    row = np.uint64((i * ny + j) * nz + ka)
                    count = np.uint64(kb - ka + 1)
                    for kk in range(count):
                        dz = o2 + (float(ka) + float(kk) + 0.5) * h - pz
                        t = dx * ax + dy * ay + dz * az
                        rho2 = max(dx * dx + dy * dy + dz * dz - t * t, 0.0)
                        if cylinder:
                            er = max(math.sqrt(rho2) - r, 0.0)
                            ea = max(abs(t) - hl, 0.0)
                            dist = math.sqrt(er * er + ea * ea)
                        else:
                            tc = min(max(t, -hl), hl)
                            dist = max(math.sqrt(rho2 + (t - tc) * (t - tc)) - r, 0.0)
                        v = row + kk
                        nflat[v] = min(nflat[v], np.float32(dist)) * one
                        cflat[v] += np.uint32(dist <= delta)


def _mark_split(
    pool: ThreadPoolExecutor,
    grids: list[np.ndarray],
    nears: list[np.ndarray],
    origin: ArrayF,
    h: float,
    pos: ArrayF,
    axis: ArrayF,
    geoms: tuple[np.ndarray, ArrayF, ArrayF],
    delta: float,
    cap: float,
) -> None:
    """:func:`mark_geoms` over ``len(grids)`` contiguous parts of the configurations, one grid per thread."""
    cuts = np.linspace(0, len(pos), len(grids) + 1).astype(np.int64)

    def part(t: int) -> None:
        a, b = int(cuts[t]), int(cuts[t + 1])
        mark_geoms(grids[t], nears[t], origin, h, pos[a:b], axis[a:b], *geoms, delta, cap)

    list(pool.map(part, range(len(grids))))


def collision_geoms(model: mujoco.MjModel) -> tuple[np.ndarray, ArrayF, ArrayF, np.ndarray]:
    """The collision geoms (group 3) of ``model``: ids, radii, half-lengths [m] and kinds (0 capsule, 1 cylinder).

    Raises:
        ArgumentError: A collision geom of another type (the generated models have none).
    """
    import mujoco

    ids = [g for g in range(model.ngeom) if model.geom_group[g] == 3]
    kinds = []
    for g in ids:
        t = int(model.geom_type[g])
        if t not in (int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER)):
            raise ArgumentError(f"collision geom {g} is of type {mujoco.mjtGeom(t).name}: only capsules and cylinders")
        kinds.append(_CAPSULE if t == int(mujoco.mjtGeom.mjGEOM_CAPSULE) else _CYLINDER)
    idx = np.asarray(ids, dtype=np.int64)
    return idx, model.geom_size[idx, 0].copy(), model.geom_size[idx, 1].copy(), np.asarray(kinds, dtype=np.int64)


def arm_envelope(
    robot: Robot,
    *,
    seed: int = 0,
    voxel: float = 0.02,
    tol: float = 0.01,
    max_configs: int = 1 << 17,
    min_component: float = 1e-3,
) -> Envelope:
    """The swept volume of the arm's collision geometry, as an outer-bound :class:`Envelope` ``of="arm"``.

    Args:
        robot: The robot.
        seed: Seed of the configurations (the uniform stream).
        voxel: Voxel edge [m].
        tol: Stop when the estimated remaining relative growth is below this.
        max_configs: At most this many configurations.
        min_component: Shells enclosing less than this share of the total volume are dropped.
    """
    import mujoco
    import mujoco.batch

    from mjws.formats.mjcf.scene import compile_model
    from mjws.jit.streams import draw_configurations
    from mjws.workspace.bounds import OuterDistances, bound_surface, outer_pad
    from mjws.workspace.envelope import mesh_envelope
    from mjws.workspace.surface import clean_shells

    seed = check_seed(seed)
    h = check_positive(voxel, "voxel", unit="length in metres")
    max_configs = check_count(max_configs, "max_configs", low=FIRST)
    model = compile_model(robot, scene=False)
    gids, radius, half, kind = collision_geoms(model)
    qadr = [int(model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)]) for n in robot.joint_names]
    # Every geom point lies within the reach bound of DH frame 0 plus the mount and the largest geom.
    extent = robot.reach_bound() + float(np.linalg.norm(robot.base[:3, 3])) + float(np.max(np.hypot(radius, half)))
    nvox = 2 * (math.ceil(extent / h) + 2)
    threads = num_threads()
    check_memory(8 * threads * nvox**3, f"the arm's voxel grids ({threads} × {nvox}^3 × 8 B)", "use a larger voxel")
    origin = robot.base[:3, 3] - (nvox // 2) * h
    # One grid per thread, summed at the end: the counts do not depend on the thread count.
    grids = [np.zeros((nvox,) * 3, dtype=np.uint32) for _ in range(threads)]
    nears = [np.full((nvox,) * 3, CAP_VOXELS * h, dtype=np.float32) for _ in range(threads)]
    batch = mujoco.batch.Batch(model, nsim=_CHUNK)
    qpos, xpos, xmat = batch.bind("qpos"), batch.bind("geom_xpos"), batch.bind("geom_xmat")
    delta = math.sqrt(3.0) * h / 2.0
    history: list[tuple[int, float]] = []
    drawn, target, est = 0, FIRST, None
    pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="mjws-arm")
    while True:
        for c0 in range(drawn, target, _CHUNK):
            q = draw_configurations(robot, seed, c0, min(target, c0 + _CHUNK))
            n = len(q)
            qpos[:n, qadr] = q
            batch.forward(np.arange(n), stage=mujoco.mjtStage.mjSTAGE_POS)
            pos = np.ascontiguousarray(np.asarray(xpos[:n]).reshape(n, -1, 3)[:, gids])
            zaxis = np.asarray(xmat[:n]).reshape(n, -1, 3, 3)[:, gids][..., 2]  # a geom's axis: its frame's z
            axis = np.ascontiguousarray(zaxis)
            _mark_split(pool, grids, nears, origin, h, pos, axis, (kind, radius, half), delta, CAP_VOXELS * h)
        drawn = target
        occupied = np.logical_or.reduce([g > 0 for g in grids])
        history.append((drawn, float(np.count_nonzero(occupied)) * h**3))
        est = remaining_growth(history)
        if (est is not None and est < tol) or drawn >= max_configs:
            break
        target = min(2 * drawn, max_configs)
    pool.shutdown()
    counts: ArrayU32 = np.sum(grids, axis=0, dtype=np.uint32)
    near = np.minimum.reduce(nears)
    del grids, nears
    rho = est if est is not None else (history[-1][1] - history[-2][1]) / history[-1][1] if len(history) > 1 else 0.0
    missing = max(max(rho, 0.0) * history[-1][1], chao1_missing(counts, h))
    # The margin spreads the missing volume over the cover's outer surface (smooth: its area is not inflated by
    # the lattice-scale bumps of the tighter field); the mesh is the tighter field's.
    # The node distances are made once for both meshes, in a box two voxels wider than the first needs: margins up
    # to 2.1 voxels fit in it (measured: the UR5e 0.66 at 4 cm and 1.16 at 2 cm, the Panda 0.58 at 3 cm), a larger one
    # makes its own.
    distances = OuterDistances(counts, outer_pad(0.0, h) + 2)
    area = float(bound_surface(counts, origin, h, "outer", distances=distances).area)
    margin = missing / area if area > 0 else 0.0
    mesh = bound_surface(counts, origin, h, "outer", margin, near=near, distances=distances)
    del distances
    mesh, shells = clean_shells(mesh, min_component)
    if not mesh.is_watertight:  # pragma: no cover
        raise ArgumentError(f"{robot.name}: the arm's swept volume did not close")
    what = (f"contains every collision geom at {drawn:,} configurations grown by {margin:.4g} m (the unsampled "
            f"boundary's estimate; remaining growth {rho:.2g})")  # fmt: skip
    return mesh_envelope(robot.name, mesh, shells, h, bound="outer", margin_m=margin, of="arm", guarantee=what)
