"""The reach statistics' lines of the fused workspace kernel (:mod:`mjws.workspace.kernel`): the points it carries
back besides the sampled one (the shoulder, the wrist centre; :mod:`mjws.kinematics.references`) and their
squared distances, per sample."""

from __future__ import annotations

from typing import TYPE_CHECKING

from mjws.kinematics.references import references

if TYPE_CHECKING:
    from mjws.jit.codegen import Lin
    from mjws.kinematics.robot import Robot


def _reach_points(robot: Robot, frame: int | None) -> list[tuple[int | None, list[float]]]:
    """The points the kernel carries back to the mounting frame: the sampled frame's origin, then the
    shoulder and the wrist centre (:mod:`mjws.kinematics.references`) where they come before the sampled frame."""
    ref = references(robot)
    last = robot.n_joints if frame is None else frame
    out: list[tuple[int | None, list[float]]] = [(frame, [0.0, 0.0, 0.0])]
    if ref.shoulder_frame <= last:
        out.append((ref.shoulder_frame, [float(v) for v in ref.shoulder_local]))
    if ref.wrist_frame is not None and ref.wrist_local is not None and ref.wrist_frame <= last:
        out.append((ref.wrist_frame, [float(v) for v in ref.wrist_local]))
    return out


def _reach_lines(robot: Robot, frame: int | None, points: list[list[Lin]]) -> list[str]:
    """Per-sample squared distances ``rr_s2`` (shoulder), ``rr_h2`` (axis 1), ``rr_w2``, ``rr_wh2`` (wrist
    centre), and ``rr_z``, the height along axis 1, from the points of :func:`_reach_points` (the sampled
    one as ``rr_p0 … rr_p2``). The ``rr_`` prefix keeps clear of the chain's names."""
    ref = references(robot)
    last = robot.n_joints if frame is None else frame
    c1, a1 = ref.axis_point, ref.axis_dir
    lines = [f"rr_p{r} = {points[0][r].expr()}" for r in range(3)]
    rest = iter(points[1:])

    def horizontal(p: str, out: str, along: str) -> list[str]:
        d = [f"({p}{r} - {c1[r]!r})" for r in range(3)]
        return [
            f"{along} = " + " + ".join(f"{d[r]} * {a1[r]!r}" for r in range(3)),
            f"{out} = " + " + ".join(f"{d[r]} * {d[r]}" for r in range(3)) + f" - {along} * {along}",
        ]

    lines += horizontal("rr_p", "rr_h2", "rr_z")
    if ref.shoulder_frame <= last:
        sh = next(rest)
        lines += [f"rr_sh{r} = {sh[r].expr()}" for r in range(3)]
        lines.append("rr_s2 = " + " + ".join(f"(rr_p{r} - rr_sh{r}) * (rr_p{r} - rr_sh{r})" for r in range(3)))
    else:
        lines += ["rr_s2 = -1.0", "rr_sh0 = rr_sh1 = rr_sh2 = 0.0"]
    if ref.wrist_frame is not None and ref.wrist_local is not None and ref.wrist_frame <= last:
        wc = next(rest)
        lines += [f"rr_wc{r} = {wc[r].expr()}" for r in range(3)]
        lines.append("rr_w2 = " + " + ".join(f"(rr_wc{r} - rr_sh{r}) * (rr_wc{r} - rr_sh{r})" for r in range(3)))
        lines += horizontal("rr_wc", "rr_wh2", "rr_wz")
    else:
        lines += ["rr_w2 = -1.0", "rr_wh2 = -1.0"]
    return lines
