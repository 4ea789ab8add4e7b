"""The thesis's tables that servotraj reproduces, transcribed as data.

Source: the thesis text (``000_1cc2eeb06d912920.txt``; docs/assumptions.md says what servotraj
takes from it). Each table cites the line of the text where its caption stands. ``printed`` keeps
the value exactly as printed; ``value`` is the same quantity in the SI unit servotraj uses
(``unit``), so the report can set the thesis's numbers beside servotraj's without converting again.

The reference limits in :data:`LIMITS` are not from the thesis: they are the minimum rest-to-rest
times measured independently by two methods that agree within 0.05% (docs/assumptions.md,
"Physical limits, and the thesis's results beside them").
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Optional, Tuple

__all__ = ["Row", "Table", "TABLES", "TABLE_2_1", "TABLE_3_1", "TABLE_3_2", "TABLE_4_1", "TABLE_4_2",
           "TABLE_4_3", "Limit", "LIMITS", "limit_for", "THESIS_FILE"]

#: The thesis text the tables were transcribed from (its line numbers are cited below).
THESIS_FILE = "000_1cc2eeb06d912920.txt"


@dataclass(frozen=True)
class Row:
    """One entry of a thesis table."""

    key: str  #: servotraj's name for the quantity (a summary.json key where there is one)
    label: str  #: the thesis's description of the entry
    symbol: str  #: the thesis's symbol, as plain text ("" when it gives none)
    printed: str  #: the value with its unit, exactly as the thesis prints it
    value: float  #: the same quantity in ``unit``
    unit: str  #: servotraj's SI unit for ``value``


@dataclass(frozen=True)
class Table:
    """A thesis table: its number, caption, source line and rows."""

    number: str  #: e.g. "2.1"
    title: str  #: the caption as printed
    line: int  #: line of the caption in the thesis text
    rows: Tuple[Row, ...]  #: in the thesis's order

    def row(self, key: str) -> Row:
        """The row with servotraj name ``key`` (KeyError if the table has none)."""
        for r in self.rows:
            if r.key == key:
                return r
        raise KeyError(f"Table {self.number} has no row {key!r}")

    def cite(self) -> str:
        """Where the table is, as a reader would look it up."""
        return f"thesis Table {self.number}, \"{self.title}\" ({THESIS_FILE}, line {self.line})"


#: Table 2.1: belt drive parameters (Ch. 2). KL is printed in kN/rad; servotraj uses N m/rad.
TABLE_2_1 = Table("2.1", "Parameter Values of Belt Driven Machine", 1240, (
    Row("Kp", "Position loop gain", "Kp", "15 [1/s]", 15.0, "1/s"),
    Row("Kv", "Servo amplifier velocity gain constant", "Kv", "0.0023 [kgm2/s]", 0.0023, "kg m^2/s"),
    Row("KL", "Angular spring constant of belt", "KL", "0.0513 [kN/rad]", 51.3, "N m/rad"),
    Row("DL", "Viscous damping coefficient of load", "DL", "5.24X10-4 [Ns/rad]", 5.24e-4, "N m s/rad"),
    Row("gamma", "Location of poles", "gamma", "-130", -130.0, "rad/s"),
    Row("vmax", "Maximum velocity", "r'max", "24 [rad/s]", 24.0, "rad/s"),
    Row("amax", "Maximum acceleration", "r''max", "4314 [rad/s2]", 4314.0, "rad/s^2"),
))

#: Table 3.1: two articulated arms (Ch. 3). The cooperative limits are in the locus parameter
#: lambda; at the 1 cm radius they are 0.035 m/s and 0.08 m/s^2 along the path.
TABLE_3_1 = Table("3.1", "Parameter Values of Cooperative Control of Two Articulated Robots", 2385, (
    Row("radius", "Curvature of S-shaped locus", "c", "1 [cm]", 0.01, "m"),
    Row("vmax", "Maximum cooperative velocity", "vmax/r", "3.5 [rad/s]", 3.5, "rad/s"),
    Row("amax", "Maximum cooperative acceleration", "amax/r", "8.0 [rad/s2]", 8.0, "rad/s^2"),
    Row("joint_accel_limit", "Apparent numerical acceleration", "f", "0.3 [rad/s2]", 0.3, "rad/s^2"),
    Row("segment_time", "Segmentation time", "T", "0.1 [s]", 0.1, "s"),
    Row("sample_time", "Sampling time", "Ts", "2 [ms]", 0.002, "s"),
    Row("links_a_l2", "Link lengths of robot A (Performer Mark 2), l2", "lA2", "0.27 [m]", 0.27, "m"),
    Row("links_a_l3", "Link lengths of robot A (Performer Mark 2), l3", "lA3", "0.23 [m]", 0.23, "m"),
    Row("links_b_l2", "Link lengths of robot B (Performer Mark 3), l2", "lB2", "0.25 [m]", 0.25, "m"),
    Row("links_b_l3", "Link lengths of robot B (Performer Mark 3), l3", "lB3", "0.215 [m]", 0.215, "m"),
))

#: Table 3.2: mono-robot against cooperative (Ch. 3). The improvements are printed as given.
TABLE_3_2 = Table("3.2", "Comparison of Results in Terms of Accuracy and Task Completion Time", 2453, (
    Row("mono_duration_s", "Minimum time trajectories: task completion time, mono-robot", "",
        "2.67 [s]", 2.67, "s"),
    Row("duration_s", "Minimum time trajectories: task completion time, cooperative control", "",
        "2.38 [s]", 2.38, "s"),
    Row("duration_gain", "Task completion time, improvement", "", "0.29 [s] (11.0%)", 0.29, "s"),
    Row("mono_max_err_x_m", "Equal time trajectories: maximum error in X, mono-robot", "",
        "6.1 [mm]", 6.1e-3, "m"),
    Row("max_err_x_m", "Equal time trajectories: maximum error in X, cooperative control", "",
        "2.7 [mm]", 2.7e-3, "m"),
    Row("err_x_gain", "Maximum error in X, improvement", "", "3.4 [mm] (55.7%)", 3.4e-3, "m"),
    Row("mono_max_err_y_m", "Equal time trajectories: maximum error in Y, mono-robot", "",
        "5.6 [mm]", 5.6e-3, "m"),
    Row("max_err_y_m", "Equal time trajectories: maximum error in Y, cooperative control", "",
        "1.3 [mm]", 1.3e-3, "m"),
    Row("err_y_gain", "Maximum error in Y, improvement", "", "4.3 [mm] (76.8%)", 4.3e-3, "m"),
))

#: Table 4.1: S locus for two Cartesian robots (Ch. 4). "Segmentation time" here is the sample time.
TABLE_4_1 = Table("4.1", "Path and Cooperative Trajectory Specification for S-Shaped Locus", 3641, (
    Row("radius", "Curvature of S-shaped locus", "c", "1 [cm]", 0.01, "m"),
    Row("amax", "Maximum cooperative acceleration", "camax", "1.0 [m/s2]", 1.0, "m/s^2"),
    Row("sample_time_s", "Segmentation time", "T", "2 [ms]", 0.002, "s"),
))

#: Table 4.2: V locus for two Cartesian robots (Ch. 4).
TABLE_4_2 = Table("4.2", "Path and Cooperative Trajectory Specification for V-Shaped Locus", 3654, (
    Row("leg_m", "Length of straight line segment of V shape", "", "5 [cm]", 0.05, "m"),
    Row("fillet_m", "Curvature of the corner", "", "0.5 [cm]", 0.005, "m"),
    Row("angle_rad", "Intended angle between two line segments", "", "pi/3", 1.0471975511965976, "rad"),
    Row("sample_time_s", "Sampling time", "", "2 [ms]", 0.002, "s"),
    Row("amax", "Maximum acceleration of each joint", "", "0.5 [m/s2]", 0.5, "m/s^2"),
))

#: Table 4.3: task completion time, one robot against two (Ch. 4). Keys are "<locus><robots>".
TABLE_4_3 = Table("4.3", "Comparison of Two Robot Cooperative Trajectory with Single Robot Trajectory "
                         "in Task Completion Time for Both Loci", 3676, (
    Row("s1", "Single Robot, S-shape", "", "0.828", 0.828, "s"),
    Row("v1", "Single Robot, V-shape", "", "1.226", 1.226, "s"),
    Row("s2", "Two robot, S-shape", "", "0.584", 0.584, "s"),
    Row("v2", "Two robot, V-shape", "", "0.880", 0.880, "s"),
))

#: Every reproduced table by number, in the thesis's order.
TABLES: Dict[str, Table] = {t.number: t for t in (TABLE_2_1, TABLE_3_1, TABLE_3_2, TABLE_4_1, TABLE_4_2, TABLE_4_3)}


@dataclass(frozen=True)
class Limit:
    """The physical minimum time of a rest-to-rest move along a locus under a per-axis box limit."""

    locus: str  #: "s" or "v"
    robots: int  #: 1 or 2 (two robots each limited to amax give their relative motion 2 amax)
    amax: float  #: per-axis acceleration limit of each robot, m/s^2
    limit_s: float  #: the minimum time, s


#: The physical limits of Table 4.3's cases, measured independently (docs/assumptions.md,
#: "Physical limits, and the thesis's results beside them").
LIMITS: Tuple[Limit, ...] = (
    Limit("s", 1, 1.0, 0.85397),
    Limit("s", 2, 1.0, 0.60385),
    Limit("v", 1, 0.5, 1.2106),
    Limit("v", 2, 0.5, 0.85605),
)


def limit_for(locus: str, robots: int, amax: float) -> Optional[float]:
    """The reference limit for this case, or None when docs/assumptions.md gives none for it."""
    for lim in LIMITS:
        if lim.locus == locus and lim.robots == robots and abs(lim.amax - amax) <= 1e-9 * max(1.0, amax):
            return lim.limit_s
    return None
