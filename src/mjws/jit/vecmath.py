"""Branch-free ``atan2`` as generated source lines, so the loops that bin orientations vectorise.

numba calls libm's ``atan2`` one lane at a time, and three of them per sample were most of the
dexterity kernel's time. This is Cephes's ``atan`` (Moshier: a rational approximation on
``[0, 0.66]``, relative error ~1e-16, with the reduction ``atan t = π/4 + atan((t − 1)/(t + 1))`` above
it) written with selects instead of branches, plus the octant folding of ``atan2``. Its results are
within a few ulp of numpy's ``arctan2`` (``tests/test_transforms.py``), so a bin computed from it
differs from numpy's only for an angle within ~1e-15 rad of a bin edge.
"""

from __future__ import annotations

__all__ = ["ATAN_CONSTANTS", "EIG_RATIOS", "atan2_lines", "index_line", "pseudo_angle_lines"]

ATAN_CONSTANTS = {
    "AT_P0": -8.750608600031904122785e-01,
    "AT_P1": -1.615753718733365076637e01,
    "AT_P2": -7.500855792314704667340e01,
    "AT_P3": -1.228866684490136173410e02,
    "AT_P4": -6.485021904942025371773e01,
    "AT_Q0": 2.485846490142306297962e01,
    "AT_Q1": 1.650270098316988542046e02,
    "AT_Q2": 4.328810604912902668951e02,
    "AT_Q3": 4.853903996359136964868e02,
    "AT_Q4": 1.945506571482613964425e02,
    "AT_MOREBITS": 6.123233995736765886130e-17,  # π/2 − float(π/2)
    "AT_PI": 3.141592653589793,
    "AT_PIO2": 1.5707963267948966,
    "AT_PIO4": 0.7853981633974483,
}


def atan2_lines(y: str, x: str, out: str) -> list[str]:
    """Lines setting ``out`` to ``atan2(y, x)`` in ``[-π, π]`` (0 for ``(0, 0)``); names ending ``_a`` are scratch."""
    return [
        f"ax_a = abs({x})",
        f"ay_a = abs({y})",
        "hi_a = max(ax_a, ay_a)",
        "lo_a = min(ax_a, ay_a)",
        # t = lo/hi in [0, 1]; above 0.66 the reduced argument (t − 1)/(t + 1) = (lo − hi)/(lo + hi): one
        # division either way
        "big_a = lo_a > 0.66 * hi_a",
        "t_a = (lo_a - hi_a if big_a else lo_a) / ((lo_a + hi_a if big_a else hi_a) if hi_a > 0.0 else 1.0)",
        "z_a = t_a * t_a",
        "p_a = (((AT_P0 * z_a + AT_P1) * z_a + AT_P2) * z_a + AT_P3) * z_a + AT_P4",
        "q_a = ((((z_a + AT_Q0) * z_a + AT_Q1) * z_a + AT_Q2) * z_a + AT_Q3) * z_a + AT_Q4",
        "r_a = t_a + t_a * z_a * p_a / q_a",
        "r_a = (AT_PIO4 + (r_a + 0.5 * AT_MOREBITS)) if big_a else r_a",
        "r_a = ((AT_PIO2 - r_a) + AT_MOREBITS) if ay_a > ax_a else r_a",
        f"r_a = (AT_PI - r_a) if {x} < 0.0 else r_a",
        f"{out} = -r_a if {y} < 0.0 else r_a",
    ]


def pseudo_angle_lines(x: str, y: str, out: str) -> list[str]:
    """Lines setting ``out`` to the diamond angle of ``(x, y)`` in ``[0, 4)``: the quadrant (0 … 3, counter-
    clockwise from +x) plus, within it, the turned vector's ``y / (|x| + |y|)`` — strictly increasing with the
    angle ``atan2(y, x)`` taken in ``[0, 2π)``, so extremes of it are the angle's extremes (its inverse:
    :func:`mjws.workspace.continuum.angle_of_pseudo`), for one division and no polynomial. Names ending ``_d`` are
    scratch."""
    return [
        f"up_d = {y} >= 0.0",
        f"right_d = {x} >= 0.0",
        f"den_d = abs({x}) + abs({y})",
        f"num_d = ({y} if right_d else -{x}) if up_d else ({x} if right_d else -{y})",
        "base_d = (0.0 if right_d else 1.0) if up_d else (3.0 if right_d else 2.0)",
        f"{out} = base_d + num_d / (den_d if den_d > 0.0 else 1.0)",
    ]


def index_line(name: str, x: str, n: str, floats: bool, clamp_low: bool = True) -> str:
    """A line setting ``name`` to ``int(x)`` clamped to ``[0, n - 1]`` (the integer code clamps below 0 only if
    ``clamp_low``: ``x`` is never negative otherwise). With ``floats``, the same integer as a float, always clamped
    below too (the identity where ``x`` is never negative), for every finite ``x`` below 2^63 in magnitude (exact
    below 2^53, and so are the flat indices made of them; ``{n}_top`` must hold ``float(n - 1)``): a vectorised
    loop then needs no conversion to 64-bit integers, nor their multiplies and extremes, which AVX2 has not in
    vectors (LLVM converts each lane alone); a scalar loop converts the flat index, once. A NaN gives 0 on the float
    path (``max(0.0, nan)`` is 0.0). The workspace kernel uses floats where
    :func:`mjws.workspace.kernel.default_floats` says (with AVX-512DQ the integer code is as fast or faster, and so it
    was on a Zen 3 with plain stores)."""
    if floats:
        return f"{name} = np.floor(min({n}_top, max(0.0, {x})))"
    return f"{name} = min(max(int({x}), 0), {n} - 1)" if clamp_low else f"{name} = min(int({x}), {n} - 1)"


# The inverse condition number sqrt(λmin / λmax) of many symmetric n × n matrices (n ≤ 6) at once:
# cyclic Jacobi, lane l's entry e at a[e·stride + l], so each step is a loop over the lanes that LLVM
# vectorises — one matrix at a time, the rotations' divisions and square roots wait on each other. Each lane
# runs exactly the scalar algorithm: it stops rotating at the start of the sweep where its off-diagonal
# part is below 1e-15 of its diagonal's (a flag, not a branch: "live"), skips a zero entry, and a skipped
# rotation (c = 1, s = t = 0) leaves its entries as they are; no fastmath (error_model="numpy" only drops
# the zero checks of divisors that are never zero), so the arithmetic is the
# scalar code's, bit for bit (``tests/test_dexterity.py`` compares), and a lane's result never depends
# on the matrices beside it.
EIG_RATIOS = """
@numba.njit(nogil=True, cache=True, boundscheck=False, error_model="numpy")
def _eig_ratios(a, nb, n, stride, out, cs, ss, ts, live):
    for l in range(nb):
        live[l] = 1.0
    for sweep in range(50):
        busy = False
        for l in range(nb):
            off = 0.0
            diag = 0.0
            for p in range(n):
                d = a[(p * n + p) * stride + l]
                diag += d * d
                for q in range(p + 1, n):
                    o = a[(p * n + q) * stride + l]
                    off += o * o
            if off <= 1e-30 * diag:
                live[l] = 0.0
            busy = busy or live[l] != 0.0
        if not busy:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                pp = (p * n + p) * stride
                qq = (q * n + q) * stride
                pq = (p * n + q) * stride
                qp = (q * n + p) * stride
                for l in range(nb):
                    apq = a[pq + l]
                    rot = (live[l] != 0.0) & (apq != 0.0)
                    theta = (a[qq + l] - a[pp + l]) / (2.0 * apq if rot else 1.0)
                    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                    t = (-t if theta < 0.0 else t) if rot else 0.0
                    c = 1.0 / math.sqrt(t * t + 1.0)
                    cs[l] = c
                    ss[l] = t * c
                    ts[l] = t * apq
                for k in range(n):
                    if k != p and k != q:
                        kp = (k * n + p) * stride
                        kq = (k * n + q) * stride
                        pk = (p * n + k) * stride
                        qk = (q * n + k) * stride
                        for l in range(nb):
                            akp = a[kp + l]
                            akq = a[kq + l]
                            rp = cs[l] * akp - ss[l] * akq
                            rq = ss[l] * akp + cs[l] * akq
                            a[kp + l] = rp
                            a[pk + l] = rp
                            a[kq + l] = rq
                            a[qk + l] = rq
                for l in range(nb):
                    a[pp + l] -= ts[l]
                    a[qq + l] += ts[l]
                    z = 0.0 if (live[l] != 0.0) & (a[pq + l] != 0.0) else a[pq + l]
                    a[pq + l] = z
                    a[qp + l] = z
    for l in range(nb):
        lmin = a[l]
        lmax = a[l]
        for p in range(1, n):
            lmin = min(lmin, a[(p * n + p) * stride + l])
            lmax = max(lmax, a[(p * n + p) * stride + l])
        out[l] = 0.0 if lmax <= 0.0 else math.sqrt(max(lmin, 0.0) / lmax)
"""
