"""Published figures to set beside the computed ones, and the paper's errata, per bundled robot.

Data only: the study report (:mod:`mjws.study.report`) reads it.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CLAIMS", "ERRATA", "PAPER_FRAME", "REACHES", "Claim"]


@dataclass(frozen=True)
class Claim:
    """A published figure to set beside the computed one.

    Attributes:
        who: The source.
        text: What it says, quoted.
        value_m: The figure [m].
        compare: The ``metrics.json`` key measured the same way, or ``None`` where the source
            says no reference point (then the report shows every candidate, never a guess).
        definition: How the source measures, or that it publishes no definition.
    """

    who: str
    text: str
    value_m: float
    compare: str | None
    definition: str


_NONE = "no published definition of the reference point found"
_BARRETT = Claim(
    "Barrett, WAM User's Manual FAQ",
    "workspace “approx a sphere 1 meter in diameter centered between the WAM's shoulders” (radius 0.5 m)",
    0.5,
    "shoulder_reach_m",
    "a sphere centred at the shoulders: a radius from the shoulder",
)
CLAIMS: dict[str, Claim] = {
    "smokie": Claim("the paper, Section II.A", "“a reach of 85 cm” (the UR5 CB3 catalogue figure)", 0.85, None, _NONE),
    "wam7": _BARRETT,
    "wam7_barrett": _BARRETT,
    "wam6": _BARRETT,
    "ur5e": Claim("Universal Robots, UR5e data sheet", "“reach 850 mm”", 0.85, None, _NONE),
    "ur10e": Claim("Universal Robots, UR10e data sheet", "“reach 1300 mm”", 1.3, None, _NONE),
    "panda": Claim("Franka Emika, Panda data sheet", "“reach 855 mm”", 0.855, None, _NONE),
    "iiwa14": Claim(
        "KUKA, LBR iiwa 14 R820 specification",
        "“reach 820 mm”",
        0.82,
        None,
        _NONE + " for the iiwa (KUKA's industrial-arm manuals: “the distance between axis 1 and the "
        "intersection of axes 4 and 5”, i.e. the wrist point from axis 1)",
    ),
    "gen3": Claim("Kinova, Gen3 user guide", "“reach 902 mm”", 0.902, None, _NONE),
}

#: Every reach mjws measures, with its reference, in the order the report lists candidates.
REACHES = {
    "max_reach_m": "flange from DH frame 0's origin",
    "shoulder_reach_m": "flange from the shoulder",
    "horizontal_reach_m": "flange from joint 1's axis",
    "wrist_centre_reach_m": "wrist centre from the shoulder",
    "wrist_centre_horizontal_reach_m": "wrist centre from joint 1's axis",
}

_WAM_ERRATA = [
    "The printed transform's third row `[0, −sin α, cos α, d]` is a reflection for α = ±π/2, not a rotation; "
    "the MATLAB `TransMat` (and mjws) use standard DH, `+sin α`.",
    "The MATLAB table is not Table 2: a3 = −0.045 and a4 = +0.045 (signs swapped), α1…α4 negated, d1 = 0.0345 "
    "instead of 0; its limits use t2 ±1.9 (Table 3: ±2.0) and t4 max 3.14 (Table 3: 3.1).",
    "`t1_min`/`t1_max` are used but never defined (the code sets `t1 = 0`): that is `wam6`, joint 1 locked.",
    "The plotted `T = A1⋯A5` is DH frame 5, the wrist centre, not the flange (0.06 m further out): "
    "`mjws workspace wam6 --frame 5` reproduces the paper's cloud; reach 0.8552 m instead of 0.9152 m.",
]
ERRATA: dict[str, tuple[str, list[str]]] = {
    "wam7": ("models/wam7/README.md", _WAM_ERRATA),
    "wam6": ("models/wam7/README.md", _WAM_ERRATA),
    "wam7_barrett": ("models/wam7/README.md", _WAM_ERRATA),
    "smokie": (
        "models/smokie/README.md",
        [
            "“A reach of 85 cm” is the UR5 (CB3) catalogue figure; the paper's own Table 1 reaches 0.9597 m "
            "from the shoulder (DH frame 0's origin: joints 1 and 2 intersect there).",
            "The printed transform's sign typo (third row) applies here too; mjws uses standard DH.",
        ],
    ),
}


#: Robots whose paper figure shows another DH frame than the flange: the MATLAB code plots A1⋯A5.
PAPER_FRAME = {"wam6": 5}
