"""Plans in the forms a drive or controller takes: per-axis tables, PVT tables and encoder pulses.

:func:`export_plan` reads a plan folder (belt, mintime or coop) and writes one of three formats:

* ``csv``: ``axes.csv``, per axis position, velocity and acceleration (and jerk where the plan has a
  jerk limit), the units in the header (``xa[m]``, ``xa_v[m/s]``...);
* ``pvt``: one position-velocity-time table per axis, ``<axis>.pvt.csv``;
* ``pulses``: ``pulses.csv``, integer encoder counts per axis (absolute, and per period), from
  ``counts_per_rev``, ``gear_ratio`` (motor revolutions per joint or screw revolution) and, for a
  linear axis, ``lead_m`` (travel per screw revolution). Counts are the rounded absolute position,
  so each period's step carries the previous rounding remainder and no count is ever lost.

The motion between samples. At the plan's own period, ``csv`` and ``pulses`` give the samples as
planned (velocity: central difference; acceleration: second difference, at rest before and after).
Resampled (``--period``) and in ``pvt``, the motion is the continuous one whose velocity is linear
between the sample midpoints, ``w_j = (p_j - p_{j-1}) / T`` at ``t = j T``: its acceleration on
``[j T, (j+1) T)`` is the plan's second difference at sample ``j``, so it never exceeds a limit the
samples meet; it passes through the midpoints ``(p_{j-1} + p_j) / 2`` at ``t = j T`` and within
``max|a| T^2 / 8`` of every sample, starts and ends at rest where the plan does, and lasts one period
longer (the plan's motion delayed by half a sample). A PVT table of those points is exact for a
drive's cubic (Hermite) interpolation, since the motion is quadratic between them.

Every export is read back and checked before it is kept: positions against the plan within the
format's resolution, and every axis against the plan's limits (:class:`~servotraj.verify.Check`).

A ``program`` plan (``servotraj program``, a whole G-code program) exports as a mintime plan does,
its axes xa, ya, xb, yb each held to its own robot's and axis's vmax and amax. Memory does not grow
with the plan: trajectory.csv is read a few MB at a time (up to io.MAX_STREAMED_PLAN_BYTES) and
the axes it needs are kept in a temporary file (:class:`~servotraj.spill.Spill`); the export is
written, read back and checked :data:`WINDOW_ROWS` rows at a time, each window with the few rows
either side that its differences need. Every figure is the one the whole columns give (the
same elementwise operations on the same doubles; maxima and sums of whole counts do not depend on
the order), so the files are the same bytes as a whole read's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .config import Key, Schema
from .errors import InputError, NoSolutionError
from .io import CsvWriter, atomic_output, read_csv_chunks, read_plan_summary, record_written, write_json
from .spill import Spill
from .verify import Check, verify_dir, within

__all__ = ["SCHEMA", "FORMATS", "Axis", "plan_axes", "continuous", "export_plan", "check_export",
           "APP_C_COUNTS_PER_REV", "APP_C_GEAR_RATIOS"]

FORMATS = ("csv", "pvt", "pulses")
#: Thesis App. C: encoder pulses per motor revolution of the arms.
APP_C_COUNTS_PER_REV = 8192
#: Thesis App. C: gear ratios of the arms' joints 1, 2, 3 (the planar arms move joints 2 and 3).
APP_C_GEAR_RATIOS = (120.0, 160.0, 160.0)
#: Significant digits of the exported positions.
PRECISION = 17
#: Most rows an export may have: a resampled export of about a whole program's samples (64 GiB of
#: trajectory.csv); the plan's own period has no bound of its own.
MAX_ROWS = 500_000_000
#: Rows written, read back and checked at a time.
WINDOW_ROWS = 1 << 16
#: Largest export file read back for its checks (bytes): the plan's own bound is what limits it.
_READ_BACK_BYTES = 1 << 50
#: The columns each planner's axes are read from.
_AXIS_COLUMNS = {"belt": ("u",), "mintime": ("xa", "ya", "xb", "yb"), "program": ("xa", "ya", "xb", "yb"),
                 "coop": ("alpha_a", "beta_a", "alpha_b", "beta_b")}

SCHEMA = Schema({"": [
    Key("format", "str", "csv", help="csv (position, velocity, acceleration), pvt (a table per axis) or pulses",
        choices=FORMATS, flag="--format"),
    Key("period", "float", None, "s", "the drive's period (default: the plan's own sample time)", positive=True,
        flag="--period"),
    Key("counts_per_rev", "float", None, "counts/rev", "encoder counts per motor revolution (default 8192, "
        "App. C)", positive=True, flag="--counts-per-rev"),
    Key("gear_ratio", "floats", None, "", "motor revolutions per joint (or screw) revolution: one for all axes "
        "or one per axis (default: coop 160 for every joint, App. C; else 1)", flag="--gear-ratio",
        check=lambda v: None if all(x > 0 for x in v) else "gear ratios must be > 0"),
    Key("lead_m", "float", None, "m", "travel per screw revolution of a linear axis (mintime, program; needed for "
        "pulses)", positive=True, flag="--lead-m"),
    Key("pulley_radius", "float", None, "m", "belt: export the load as a linear axis of this pulley radius "
        "(m instead of rad)", positive=True, flag="--pulley-radius"),
]})


@dataclass
class Axis:
    """One exported axis: its name, positions at the plan's samples, unit and limits."""

    name: str  #: column name in the plan, e.g. "xa" or "alpha_a"
    position: Any  #: at the plan's samples: an array, or anything read back by range (``[lo:hi]``, ``size``)
    unit: str  #: "m" or "rad"
    vmax: Optional[float]  #: velocity limit (unit/s), None: none stated
    amax: Optional[float]  #: acceleration limit (unit/s^2), None: none stated
    jerk: Optional[float]  #: jerk limit (unit/s^3), None: none stated
    rotary: bool  #: a revolving joint (counts from gear_ratio) rather than a screw (counts from lead_m)


def _num(value: Any) -> Optional[float]:
    return None if value is None or isinstance(value, bool) else float(value)


def plan_axes(summary: Mapping[str, Any], columns: Mapping[str, np.ndarray],
              pulley_radius_m: Optional[float] = None) -> Tuple[float, List[Axis], List[str]]:
    """(sample time, axes, warnings) of a plan read back with :func:`~servotraj.io.read_plan`."""
    planner = summary.get("planner") if isinstance(summary, Mapping) else None
    lim = summary.get("limits") if isinstance(summary, Mapping) else None
    if not isinstance(lim, Mapping):
        raise InputError("summary.json: no limits; is this a servotraj plan?")
    warnings: List[str] = []
    if pulley_radius_m is not None and planner != "belt":
        raise InputError(f"pulley_radius: applies to belt plans, not to a {planner} plan")

    def col(name: str) -> Any:
        if name not in columns:
            raise InputError(f"trajectory.csv: no column {name!r}")
        c = columns[name]
        return np.asarray(c, float) if isinstance(c, (np.ndarray, list, tuple)) else c

    if planner == "belt":
        T = float(lim["sample_time"])
        r = 1.0 if pulley_radius_m is None else float(pulley_radius_m)
        unit = "rad" if pulley_radius_m is None else "m"
        checked = bool(lim.get("u_within_limits"))
        if not checked:
            warnings.append("the belt's compensated command u is not held to vmax and amax (the plan's "
                            "u_within_limits is false); it is exported as planned, and checked against them only "
                            "when the plan says it meets them (see `servotraj belt --fit-command`)")
        scale = lambda v: None if v is None or not checked else r * float(v)  # noqa: E731
        # The command's own limits (the motor's) when recorded; a fitted reference is slower than them.
        u = col("u")
        axes = [Axis("u", r * u if isinstance(u, np.ndarray) else _Scaled(u, r), unit,
                     scale(lim.get("u_vmax", lim["vmax"])),
                     scale(lim.get("u_amax", lim["amax"])), scale(_num(lim.get("u_jerk", lim.get("jerk")))),
                     pulley_radius_m is None)]
    elif planner == "mintime":
        T = float(lim["sample_time_s"])
        a = float(lim["amax"])
        axes = [Axis(n, col(n), "m", None, a, None, False) for n in ("xa", "ya", "xb", "yb")]
    elif planner == "program":
        T = float(lim["sample_time_s"])
        axes = []
        for robot, names in (("robot_a", ("xa", "ya")), ("robot_b", ("xb", "yb"))):
            r = lim[robot]
            for i, n in enumerate(names):
                jerk = r.get("jerk_m_s3") or [None, None]
                axes.append(Axis(n, col(n), "m", float(r["vmax_m_s"][i]), float(r["amax_m_s2"][i]),
                                 _num(jerk[i]), False))
    elif planner == "coop":
        T = float(lim["sample_time"])
        axes = [Axis(n, col(n), "rad", None, float(lim[f"joint_accel_{n[-1]}"]), None, True)
                for n in ("alpha_a", "beta_a", "alpha_b", "beta_b")]
    else:
        raise InputError(f"summary.json: export knows belt, mintime, coop and program plans, got planner {planner!r}")
    if not (math.isfinite(T) and T > 0):
        raise InputError(f"summary.json: sample time must be > 0, got {T!r}")
    return T, axes, warnings


class _Scaled:
    """A column read back by range, times a constant."""

    def __init__(self, source: Any, factor: float):
        self._source, self._factor = source, float(factor)
        self.size = int(source.size)

    def __getitem__(self, key: slice) -> np.ndarray:
        return self._factor * np.asarray(self._source[key], float)


def _edge_rows(p: Any, lo: int, hi: int) -> np.ndarray:
    """``p[clip(i, 0, n - 1)]`` for i = lo .. hi - 1: the samples with the first and last repeated
    before and after them (the paddings below), read back by one range."""
    n = int(p.size)
    a = min(max(lo, 0), n - 1)
    b = max(min(hi, n), a + 1)
    part = np.asarray(p[a:b], float)
    return part[np.clip(np.arange(lo, hi), 0, n - 1) - a]


def _continuous_window(p: Any, T: float, t: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`continuous` at the times ``t`` (non-empty), reading only the samples they need."""
    n = int(p.size)
    t = np.asarray(t, float)
    j = np.clip(np.floor(t / T).astype(int), 0, n - 1)
    lo, hi = int(j.min()), int(j.max()) + 1
    padded = _edge_rows(p, lo - 1, hi + 1)  # [p_0, p, p_{n-1}] at lo .. hi + 1
    w = np.diff(padded) / T  # w_j at j T, j = lo .. hi
    m = 0.5 * (padded[:-1] + padded[1:])  # positions at j T
    acc = np.diff(w) / T  # on [j T, (j+1) T), j = lo .. hi - 1
    tau = np.clip(t - j * T, 0.0, T)
    k = j - lo
    a = acc[k]
    pos = m[k] + w[k] * tau + 0.5 * a * tau ** 2
    vel = w[k] + a * tau
    end = t >= n * T  # the end, at rest
    last = _edge_rows(p, n - 1, n + 1)
    pos = np.where(end, 0.5 * (last[0] + last[1]), pos)
    vel = np.where(end, 0.0, vel)
    a = np.where(end, 0.0, a)
    return pos, vel, a


def continuous(p: np.ndarray, T: float, t: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration at times ``t`` (0 .. n T) of the continuous motion of the
    samples ``p`` (the module's docstring): velocity linear between ``w_j = (p_j - p_{j-1}) / T`` at
    ``j T``, at rest before sample 0 and after the last."""
    p = np.asarray(p, float)
    t = np.asarray(t, float)
    if t.size == 0:
        return t.copy(), t.copy(), t.copy()
    return _continuous_window(p, T, t)


def _sampled_derivatives(p: Any, T: float, lo: int = 0, hi: Optional[int] = None
                         ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Velocity (central difference), acceleration and jerk at samples lo .. hi - 1, at rest before
    the first sample and after the last."""
    hi = int(p.size) if hi is None else hi
    padded = _edge_rows(p, lo - 2, hi + 2)  # [p_0, p_0, p, p_{n-1}, p_{n-1}] at lo .. hi + 3
    vel = (padded[3:-1] - padded[1:-3]) / (2 * T)
    acc = np.diff(padded, 2)[1:-1] / T ** 2
    jerk = np.diff(padded, 3)[1:] / T ** 3  # (p[k+1] - 3 p[k] + 3 p[k-1] - p[k-2]) / T^3
    return vel, acc, jerk


class _Table:
    """Named columns of a CSV read a piece at a time (io.read_csv_chunks) into a :class:`Spill`:
    each column then reads back by range (``table[name][lo:hi]``), none held whole in memory."""

    def __init__(self, path: Path, names: Sequence[str], spill: Spill, max_bytes: Optional[int] = None):
        self.names = list(dict.fromkeys(names))
        offset: Optional[int] = None
        rows = 0
        for chunk in read_csv_chunks(path, max_bytes):
            missing = [n for n in self.names if n not in chunk]
            if missing:
                raise InputError(f"{path.name}: no column {missing[0]!r}")
            start = spill.append(np.column_stack([np.asarray(chunk[n], float) for n in self.names]))
            offset = start if offset is None else offset
            rows += next(iter(chunk.values())).size
        self.rows = rows
        self._data = spill.view(offset or 0, (rows, len(self.names)))

    def __contains__(self, name: str) -> bool:
        return name in self.names

    def __getitem__(self, name: str) -> "_TableColumn":
        return _TableColumn(self._data, self.names.index(name), self.rows)


class _TableColumn:
    """One column of a :class:`_Table`, read back by range."""

    def __init__(self, data: Any, index: int, rows: int):
        self._data, self._index, self.size = data, index, rows

    def __getitem__(self, key: slice) -> np.ndarray:
        return self._data[key][:, self._index]


def _windows(n: int, rows: int = 0) -> Iterator[Tuple[int, int]]:
    rows = rows or WINDOW_ROWS
    for lo in range(0, n, rows):
        yield lo, min(lo + rows, n)


def _counts_per_unit(axis: Axis, counts_per_rev: float, gear: float, lead_m: Optional[float],
                     pulley_radius_m: Optional[float]) -> float:
    if axis.rotary:
        return counts_per_rev * gear / (2 * math.pi)
    if pulley_radius_m is not None:
        return counts_per_rev * gear / (2 * math.pi * pulley_radius_m)
    if lead_m is None:
        raise InputError(f"lead_m (--lead-m): pulses for the linear axis {axis.name} need the travel per screw "
                         f"revolution")
    return counts_per_rev * gear / lead_m


def _gear_ratios(value: Optional[Sequence[float]], planner: str, n: int) -> List[float]:
    if value is None:
        return [APP_C_GEAR_RATIOS[1]] * n if planner == "coop" else [1.0] * n
    if len(value) == 1:
        return [float(value[0])] * n
    if len(value) != n:
        raise InputError(f"gear_ratio (--gear-ratio): give one ratio or {n} (one per axis), got {len(value)}")
    return [float(v) for v in value]


def _read_plan_axes(plan_dir: Path, spill: Spill) -> Tuple[Any, _Table]:
    """summary.json, and the columns of trajectory.csv that the planner's axes are read from (in
    ``spill``); every way the folder can fail to be a plan is an InputError naming the file."""
    summary, traj_path = read_plan_summary(plan_dir)
    planner = summary.get("planner") if isinstance(summary, Mapping) else None
    if planner not in _AXIS_COLUMNS:
        return summary, {}  # plan_axes names what is wrong
    return summary, _Table(traj_path, _AXIS_COLUMNS[planner], spill)


def export_plan(plan_dir: Path | str, settings: Mapping[str, Mapping[str, Any]],
                out_dir: Optional[Path | str] = None) -> Dict[str, Any]:
    """Export the plan in ``plan_dir`` (default out: ``plan_dir/export_<format>``); returns export.json.

    The files are read back and checked before the folder is written; NoSolutionError names the
    failed checks (nothing is written then).
    """
    cfg = settings[""]
    fmt = cfg["format"]
    plan_dir = Path(plan_dir)
    plan_report = verify_dir(plan_dir)
    if not plan_report.ok:
        raise NoSolutionError(f"{plan_dir}: the plan fails `servotraj verify`, so it is not exported: "
                              + "; ".join(c.line() for c in plan_report.failures()))
    spill = Spill()
    try:
        return _export(plan_dir, cfg, fmt, out_dir, spill)
    finally:
        spill.close()


def _export(plan_dir: Path, cfg: Mapping[str, Any], fmt: str, out_dir: Optional[Path | str], spill: Spill
            ) -> Dict[str, Any]:
    summary, columns = _read_plan_axes(plan_dir, spill)
    T, axes, warnings = plan_axes(summary, columns, cfg["pulley_radius"])
    period = T if cfg["period"] is None else float(cfg["period"])
    resampled = cfg["period"] is not None and abs(period - T) > 1e-12 * T
    if fmt == "pvt" and cfg["period"] is not None and resampled:
        raise InputError("period (--period): a PVT table holds the motion's own breakpoints (one per plan sample); "
                         "a drive interpolates between them")
    if resampled and any(a.jerk for a in axes):
        raise InputError("period (--period): a jerk-limited plan is exported at its own period (resampling "
                         "between samples would break the jerk limit)")
    n = int(axes[0].position.size)
    if fmt == "pvt":
        rows, step_t = n + 1, T  # the breakpoints of the continuous motion
    elif resampled:
        rows, step_t = int(math.ceil(n * T / period - 1e-9)) + 1, period  # through the end, at rest
        if rows > MAX_ROWS:
            raise InputError(f"period (--period): {period:g} s gives {rows} rows, more than {MAX_ROWS}")
    else:
        rows, step_t = n, T
    planner = str(summary["planner"])
    meta: Dict[str, Any] = {"format": fmt, "plan": str(plan_dir.resolve()), "planner": planner,
                            "plan_sample_time_s": T, "period_s": T if fmt == "pvt" else period,
                            "motion": "continuous (velocity linear between sample midpoints)"
                            if (resampled or fmt == "pvt") else "the plan's samples", "axes": {}, "warnings": warnings}
    ratios = _gear_ratios(cfg["gear_ratio"], planner, len(axes))
    cpr = APP_C_COUNTS_PER_REV if cfg["counts_per_rev"] is None else float(cfg["counts_per_rev"])
    out = plan_dir / f"export_{fmt}" if out_dir is None else Path(out_dir)
    for axis, gear in zip(axes, ratios):  # every setting checked before any output
        info: Dict[str, Any] = {"unit": axis.unit, "vmax": axis.vmax, "amax": axis.amax, "jerk": axis.jerk}
        if fmt == "pulses":
            info.update(counts_per_rev=cpr, gear_ratio=gear, lead_m=None if axis.rotary else cfg["lead_m"],
                        counts_per_unit=_counts_per_unit(axis, cpr, gear, cfg["lead_m"], cfg["pulley_radius"]))
        meta["axes"][axis.name] = info
    u = {a.name: a.unit for a in axes}
    continuous_motion = resampled or fmt == "pvt"
    with atomic_output(out) as stage:
        writers: Dict[str, CsvWriter] = {}
        try:
            if fmt == "csv":
                header = ["t[s]"]
                for a in axes:
                    header += [f"{a.name}[{u[a.name]}]", f"{a.name}_v[{u[a.name]}/s]", f"{a.name}_a[{u[a.name]}/s^2]"]
                    if a.jerk and not continuous_motion:
                        header.append(f"{a.name}_j[{u[a.name]}/s^3]")
                writers["axes.csv"] = CsvWriter(stage / "axes.csv", header, precision=PRECISION)
            elif fmt == "pvt":
                for a in axes:
                    writers[f"{a.name}.pvt.csv"] = CsvWriter(
                        stage / f"{a.name}.pvt.csv", ["t[s]", f"{a.name}[{u[a.name]}]", f"{a.name}_v[{u[a.name]}/s]"],
                        precision=PRECISION)
            else:
                header = ["t[s]"]
                for a in axes:
                    header += [f"{a.name}_count", f"{a.name}_step"]
                writers["pulses.csv"] = CsvWriter(stage / "pulses.csv", header, precision=PRECISION)
            meta["files"] = list(writers)
            last_count: Dict[str, Optional[float]] = {a.name: None for a in axes}
            for lo, hi in _windows(rows):
                t = np.arange(lo, hi) * step_t
                cols: Dict[str, List[np.ndarray]] = {name: [t] for name in writers}
                for axis in axes:
                    if continuous_motion:
                        pos, vel, acc = _continuous_window(axis.position, T, t)
                        jerk = None
                    else:
                        pos = np.asarray(axis.position[lo:hi], float)
                        vel, acc, jerk = _sampled_derivatives(axis.position, T, lo, hi)
                    if fmt == "csv":
                        cols["axes.csv"] += [pos, vel, acc]
                        if meta["axes"][axis.name]["jerk"] and jerk is not None:
                            cols["axes.csv"].append(jerk)
                    elif fmt == "pvt":
                        cols[f"{axis.name}.pvt.csv"] += [pos, vel]
                    else:
                        scale = meta["axes"][axis.name]["counts_per_unit"]
                        counts = np.rint(pos * scale)
                        if np.max(np.abs(counts)) > 2 ** 53:
                            raise InputError(f"{axis.name}: more than 2^53 counts; fewer counts per revolution")
                        before = counts[0] if last_count[axis.name] is None else last_count[axis.name]
                        step = np.diff(counts, prepend=before)  # carries the remainder: sums to the rounded end
                        last_count[axis.name] = counts[-1]
                        cols["pulses.csv"] += [counts, step]
                for name, w in writers.items():
                    w.write(cols[name])
        finally:
            for w in writers.values():
                w.close()
        report = check_export(stage, meta, {a.name: a for a in axes}, T)
        meta["verification"] = [c.__dict__ for c in report]
        failed = [c for c in report if not c.ok]
        if failed:
            raise NoSolutionError("the export fails its checks, nothing written: "
                                  + "; ".join(c.line() for c in failed))
        write_json(stage / "export.json", meta)
    if out.resolve().parent == plan_dir.resolve():
        record_written(plan_dir, out.name)  # the plan folder knows its export is servotraj's
    return meta


def _max_abs(values: Iterator[np.ndarray]) -> float:
    """The largest |value| over pieces (-inf for none; NaN where any is NaN, as np.max gives)."""
    out = -math.inf
    for v in values:
        if v.size and not math.isnan(out):
            m = float(np.max(np.abs(v)))
            out = m if math.isnan(m) else max(out, m)
    return out


def _diffs(p: Any, order: int, padded: bool) -> Iterator[np.ndarray]:
    """np.diff(p, order) (of ``[p_0, p, p_{n-1}]`` with ``padded``) a window at a time."""
    n = int(p.size)
    count = n + (2 if padded else 0) - order
    for lo, hi in _windows(max(count, 0)):
        if padded:
            yield np.diff(_edge_rows(p, lo - 1, hi - 1 + order), order)
        else:
            yield np.diff(np.asarray(p[lo:hi + order], float), order)


def _limit_checks(name: str, p: Any, dt: float, axis: Axis, res: float, scale_unit: str) -> List[Check]:
    out: List[Check] = []
    if axis.vmax is not None and p.size >= 2:
        out.append(within(f"{name}: max |first difference|/period ({scale_unit}/s)", _max_abs(_diffs(p, 1, False)) / dt,
                          axis.vmax * (1 + 1e-9) + 2 * res / dt))
    if axis.amax is not None:
        out.append(within(f"{name}: max |second difference|/period^2 ({scale_unit}/s^2)",
                          _max_abs(_diffs(p, 2, True)) / dt ** 2, axis.amax * (1 + 1e-9) + 4 * res / dt ** 2))
    if axis.jerk is not None and p.size >= 4:
        out.append(within(f"{name}: max |third difference|/period^3 ({scale_unit}/s^3)",
                          _max_abs(_diffs(p, 3, False)) / dt ** 3, axis.jerk * (1 + 1e-9) + 8 * res / dt ** 3))
    return out


def _hermite_acc(t: np.ndarray, p: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Accelerations at both ends of every segment of the cubic Hermite through (t, p, v) (a cubic's
    acceleration is linear, so these are its extremes)."""
    h = np.diff(t)
    dp = np.diff(p)
    a0 = (6 * dp - h * (4 * v[:-1] + 2 * v[1:])) / h ** 2
    a1 = (-6 * dp + h * (2 * v[:-1] + 4 * v[1:])) / h ** 2
    return np.concatenate([a0, a1])


class _Counts:
    """Pulse counts read back as positions (counts / counts_per_unit), by range."""

    def __init__(self, counts: Any, k: float):
        self._counts, self._k, self.size = counts, k, counts.size

    def __getitem__(self, key: slice) -> np.ndarray:
        return self._counts[key] / self._k


def _interp_back(t: Any, p: Any, T: float, dt: float, n_plan: int) -> Iterator[Tuple[int, np.ndarray]]:
    """np.interp((k + 1/2) T, t, p) for the plan's samples k, a window of them at a time with the
    export's rows around them (widened until they bracket the window): (first k, values)."""
    m = int(t.size)
    for lo, hi in _windows(n_plan):
        at = (np.arange(lo, hi) + 0.5) * T
        margin = 2
        while True:
            r0 = max(int(math.floor(at[0] / dt)) - margin, 0)
            r1 = min(int(math.ceil(at[-1] / dt)) + margin + 1, m)
            tt = np.asarray(t[r0:r1], float)
            covered = tt.size and (r0 == 0 or tt[0] < at[0]) and (r1 == m or tt[-1] > at[-1])
            if covered or (r0 == 0 and r1 == m):
                break
            margin *= 4
        yield lo, np.interp(at, tt, np.asarray(p[r0:r1], float))


def _period_check(name: str, t: Any, dt: float) -> Check:
    """max |t[i+1] - t[i] - dt| within 1e-9 dt plus the spacing of doubles at the largest |t|: the
    times are ``i dt`` rounded to a double, so each step of a long plan's time column carries up to
    an ulp of t (at t = 50 000 s, 13.9 h, 7.3e-12 s, above 1e-9 of a 2 ms period)."""
    t_max = _max_abs(np.asarray(t[lo:hi], float) for lo, hi in _windows(int(t.size)))
    bound = 1e-9 * dt + 2 * float(np.spacing(t_max)) if math.isfinite(t_max) else 1e-9 * dt
    return within(f"{name}: period deviation (s)", _max_abs(d - dt for d in _diffs(t, 1, False)), bound)


def check_export(folder: Path | str, meta: Mapping[str, Any], axes: Mapping[str, Axis], T: float) -> List[Check]:
    """Read an export back and check it: against the plan's samples within the format's resolution,
    and against the plan's limits. The plan's axes are given (positions at its samples). The files
    are read a piece at a time and checked a window at a time (the module's docstring)."""
    spill = Spill()
    try:
        return _check_export(Path(folder), meta, axes, T, spill)
    finally:
        spill.close()


def _check_export(folder: Path, meta: Mapping[str, Any], axes: Mapping[str, Axis], T: float,
                  spill: Spill) -> List[Check]:
    fmt = meta["format"]
    out: List[Check] = []
    continuous_motion = meta["motion"].startswith("continuous")
    # Each file read once (a file of any size: the plan's own bound is what limits an export's).
    tables: Dict[str, _Table] = {}
    if fmt == "csv":
        names = ["t[s]"] + [c for n, a in axes.items() for c in (f"{n}[{a.unit}]", f"{n}_v[{a.unit}/s]")]
        tables["axes.csv"] = _Table(folder / "axes.csv", names, spill, _READ_BACK_BYTES)
    elif fmt == "pulses":
        names = ["t[s]"] + [c for n in axes for c in (f"{n}_count", f"{n}_step")]
        tables["pulses.csv"] = _Table(folder / "pulses.csv", names, spill, _READ_BACK_BYTES)
    for name, axis in axes.items():
        u = axis.unit
        p_plan = axis.position
        n_plan = int(p_plan.size)
        scale_pos = max(1.0, _max_abs(np.asarray(p_plan[lo:hi], float) for lo, hi in _windows(n_plan)))
        res = 64 * np.finfo(float).eps * scale_pos  # 17 digits: a few ulps of rounding
        if fmt == "pvt":
            cols = _Table(folder / f"{name}.pvt.csv", ["t[s]", f"{name}[{u}]", f"{name}_v[{u}/s]"], spill,
                          _READ_BACK_BYTES)
            t, p, v = cols["t[s]"], cols[f"{name}[{u}]"], cols[f"{name}_v[{u}/s]"]
        elif fmt == "csv":
            cols = tables["axes.csv"]
            t, p, v = cols["t[s]"], cols[f"{name}[{u}]"], cols[f"{name}_v[{u}/s]"]
        else:
            cols = tables["pulses.csv"]
            k = float(meta["axes"][name]["counts_per_unit"])
            t = cols["t[s]"]
            counts, step = cols[f"{name}_count"], cols[f"{name}_step"]
            whole = _max_abs(c - np.rint(c) for c in (counts[lo:hi] for lo, hi in _windows(counts.size)))
            out.append(within(f"{name}: counts are whole numbers", whole, 0.0))
            # Whole counts below 2^53 add exactly in any order: the sum of the pieces' sums is np.sum's.
            total = sum(float(np.sum(step[lo:hi])) for lo, hi in _windows(step.size))
            out.append(within(f"{name}: steps sum to the last count, no count lost",
                              abs(total - float(counts[counts.size - 1:][0] - counts[0:1][0])), 0.0))
            p = _Counts(counts, k)
            res = max(res, 0.5 / k)  # half a count
            v = None
        dt = float(meta["period_s"])
        if t.size > 1:
            out.append(_period_check(name, t, dt))
        if continuous_motion:
            # The motion's samples at (k + 1/2) T lie within max|a| T^2 / 8 of the plan's (module docstring).
            amax_plan = _max_abs(_diffs(p_plan, 2, True)) / T ** 2
            if fmt == "pvt":
                mid = (0.5 * (_edge_rows(p_plan, lo - 1, hi - 1) + _edge_rows(p_plan, lo, hi)) - p[lo:hi]
                       for lo, hi in _windows(int(p.size)))
                out.append(within(f"{name}: PVT positions at the sample midpoints ({u})", _max_abs(mid), res))
                if axis.amax is not None:
                    hermite = (_hermite_acc(t[lo:hi + 1], p[lo:hi + 1], v[lo:hi + 1])
                               for lo, hi in _windows(max(int(t.size) - 1, 0)))
                    out.append(within(f"{name}: max |acceleration| of the drive's cubic interpolation ({u}/s^2)",
                                      _max_abs(hermite), axis.amax * (1 + 1e-9) + 8 * res / T ** 2))
                if axis.vmax is not None:
                    out.append(within(f"{name}: max |velocity| ({u}/s)",
                                      _max_abs(v[lo:hi] for lo, hi in _windows(int(v.size))),
                                      axis.vmax * (1 + 1e-9) + 2 * res / T))
            else:
                back = (b - np.asarray(p_plan[lo:lo + b.size], float) for lo, b in _interp_back(t, p, T, dt, n_plan))
                out.append(within(f"{name}: within max|a| T^2/8 of the plan's samples ({u})", _max_abs(back),
                                  amax_plan * T ** 2 / 8 + amax_plan * dt ** 2 / 8 + 2 * res))
                out += _limit_checks(name, p, dt, axis, res, u)
        else:
            if int(p.size) != n_plan:
                raise InputError(f"{folder}: the export has {p.size} rows for the plan's {n_plan} samples")
            diff = (np.asarray(p[lo:hi], float) - np.asarray(p_plan[lo:hi], float) for lo, hi in _windows(n_plan))
            out.append(within(f"{name}: positions vs the plan's samples ({u})", _max_abs(diff), res))
            out += _limit_checks(name, p, dt, axis, res, u)
    return out
