"""Pictures of a dexterity map: the cross-section through joint 1's axis coloured by reachability index
and by manipulability (the usual red-to-blue), the arm at home drawn in.

For a map with rotational symmetry the (ρ, ζ) cells are the cross-section itself, mirrored to −ρ; for
a plain map it is the voxel layer through DH frame 0's origin at ``y = y0``. Figures are drawn on
:class:`matplotlib.figure.Figure` objects (no pyplot, no backend switch).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from mjws._types import ArrayF
from mjws.core.io import atomic_write_bytes
from mjws.pictures.plots import figure_png, skeleton

if TYPE_CHECKING:
    from mjws.dexterity.map import DexterityMap
    from mjws.kinematics.robot import Robot

__all__ = ["FILES", "plot_dexterity", "section"]

FILES = ("dexterity_index.png", "dexterity_manipulability.png", "dexterity_condition.png")  # what plot_dexterity writes


def section(m: DexterityMap, values: ArrayF) -> tuple[ArrayF, tuple[float, float, float, float]]:
    """The cross-section of per-cell ``values`` (``m.cell_shape``) as an image (rows: height) and its extent
    ``(h0, h1, v0, v1)`` [m]: horizontal along joint 1's normal ``e1`` (or x), vertical along its axis (or z)."""
    v = m.voxel_m
    if m.symmetry == "revolution":
        ring = values  # (nρ, nζ)
        image = np.concatenate([ring[::-1], ring], axis=0).T  # ρ mirrored to the left
        nrho, nzeta = ring.shape
        z0 = m.grid_origin_m[2]
        ax = np.asarray(m.axis)
        h_centre = float(ax[:3] @ ax[6:9])  # the axis point's coordinate along e1
        v_base = float(ax[:3] @ ax[3:6])
        return image, (h_centre - nrho * v, h_centre + nrho * v, v_base + z0, v_base + z0 + nzeta * v)
    nx, ny, nz = m.shape
    iy = ny // 2  # the grid is centred on DH frame 0's origin
    image = values[:, iy, :].T
    x0, _, z0 = m.grid_origin_m
    return image, (x0, x0 + nx * v, z0, z0 + nz * v)


_SYMMETRY = {
    "revolution": "rotational symmetry",
    "sector": "joint 1's partial turn folded in",
    "none": "plain voxel map",
}


def plot_dexterity(robot: Robot, m: DexterityMap, out_dir: str | Path, *, size_px: int = 900) -> list[Path]:
    """Writes ``dexterity_index.png``, ``dexterity_manipulability.png`` and ``dexterity_condition.png`` (the
    inverse condition number) into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    reached = m.hits.reshape(m.cell_shape) > 0
    layers = [("index", m.index(), "reachability index (fraction of direction × roll cells reached)", (0.0, 1.0))]
    if m.manip_max is not None:
        wmax = m.manip_max.reshape(m.cell_shape)
        top = float(wmax.max()) if wmax.size else 1.0
        layers.append(("manipulability", wmax, f"max manipulability (Yoshikawa, L = {m.length_m:.3f} m)", (0.0, top)))
    if m.cond_max is not None:
        kmax = m.cond_max.reshape(m.cell_shape)
        top = float(kmax.max()) if kmax.size else 1.0
        layers.append(("condition", kmax, "max inverse condition number σmin/σmax (L-scaled Jacobian)", (0.0, top)))
    arm = skeleton(robot)
    written = []
    for name, values, label, (lo, hi) in layers:
        image, extent = section(m, np.where(reached, values, np.nan))
        inches = size_px / 100
        fig = Figure(figsize=(inches, inches * 0.85), layout="constrained")
        ax = fig.subplots()
        im = ax.imshow(np.ma.masked_invalid(image), origin="lower", extent=extent, cmap="RdYlBu_r",
                       vmin=lo, vmax=max(hi, 1e-12), interpolation="nearest")  # fmt: skip
        if m.symmetry != "revolution":
            ax.plot(arm[:, 0], arm[:, 2], "-o", color="black", lw=2, ms=3, label="arm at home")
            ax.legend(loc="upper right", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("distance along joint 1's normal (m)" if m.symmetry == "revolution" else "x (m)")
        ax.set_ylabel("height along joint 1's axis (m)" if m.symmetry == "revolution" else "z (m)")
        fig.colorbar(im, ax=ax, shrink=0.7, label=label)
        dex = m.dexterous_volume_m3()
        ax.set_title(
            f"{m.robot}: {label.split(' (')[0]} in the plane through joint 1's axis "
            f"({_SYMMETRY[m.symmetry]})\n"
            f"{m.samples:.3g} samples, {m.voxel_m * 100:g} cm cells, {m.directions} directions × {m.rolls} rolls; "
            f"dexterous volume {dex[0.5]:.3f} m³ (index ≥ 0.5), {dex[0.9]:.3f} m³ (≥ 0.9)",
            fontsize=10,
        )
        written.append(atomic_write_bytes(out / f"dexterity_{name}.png", figure_png(fig)))
    return written
