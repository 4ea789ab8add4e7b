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
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .config import Key, Schema
from .errors import InputError, NoSolutionError
from .io import atomic_output, read_csv, read_plan, record_written, write_csv, write_json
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
#: Most rows an export may have.
MAX_ROWS = 20_000_000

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
    Key("lead_m", "float", None, "m", "travel per screw revolution of a linear axis (mintime; needed for "
        "pulses)", positive=True, flag="--lead-m"),
    Key("pulley_radius", "float", None, "m", "belt: export the load as a linear axis of this pulley radius "
        "(m instead of rad)", positive=True, flag="--pulley-radius"),
]})


@dataclass
class Axis:
    """One exported axis: its name, positions at the plan's samples, unit and limits."""

    name: str  #: column name in the plan, e.g. "xa" or "alpha_a"
    position: np.ndarray  #: at the plan's samples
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

    def col(name: str) -> np.ndarray:
        if name not in columns:
            raise InputError(f"trajectory.csv: no column {name!r}")
        return np.asarray(columns[name], float)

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
        axes = [Axis("u", r * col("u"), unit, scale(lim.get("u_vmax", lim["vmax"])),
                     scale(lim.get("u_amax", lim["amax"])), scale(_num(lim.get("u_jerk", lim.get("jerk")))),
                     pulley_radius_m is None)]
    elif planner == "mintime":
        T = float(lim["sample_time_s"])
        a = float(lim["amax"])
        axes = [Axis(n, col(n), "m", None, a, None, False) for n in ("xa", "ya", "xb", "yb")]
    elif planner == "coop":
        T = float(lim["sample_time"])
        axes = [Axis(n, col(n), "rad", None, float(lim[f"joint_accel_{n[-1]}"]), None, True)
                for n in ("alpha_a", "beta_a", "alpha_b", "beta_b")]
    else:
        raise InputError(f"summary.json: export knows belt, mintime and coop plans, got planner {planner!r}")
    if not (math.isfinite(T) and T > 0):
        raise InputError(f"summary.json: sample time must be > 0, got {T!r}")
    return T, axes, warnings


def continuous(p: np.ndarray, T: float, t: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration at times ``t`` (0 .. n T) of the continuous motion of the
    samples ``p`` (the module's docstring): velocity linear between ``w_j = (p_j - p_{j-1}) / T`` at
    ``j T``, at rest before sample 0 and after the last."""
    p = np.asarray(p, float)
    n = p.size
    padded = np.concatenate([p[:1], p, p[-1:]])
    w = np.diff(padded) / T  # w_j at j T, j = 0..n (w_0 = w_n = 0)
    m = 0.5 * (padded[:-1] + padded[1:])  # positions at j T
    acc = np.diff(w) / T  # on [j T, (j+1) T), j = 0..n-1
    t = np.asarray(t, float)
    j = np.clip(np.floor(t / T).astype(int), 0, n - 1)
    tau = np.clip(t - j * T, 0.0, T)
    a = acc[j]
    pos = m[j] + w[j] * tau + 0.5 * a * tau ** 2
    vel = w[j] + a * tau
    end = t >= n * T  # the end, at rest
    pos = np.where(end, m[n], pos)
    vel = np.where(end, 0.0, vel)
    a = np.where(end, 0.0, a)
    return pos, vel, a


def _sampled_derivatives(p: np.ndarray, T: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    padded = np.concatenate([p[:1], p[:1], p, p[-1:], p[-1:]])
    vel = (padded[3:-1] - padded[1:-3]) / (2 * T)
    acc = np.diff(padded, 2)[1:-1] / T ** 2
    jerk = np.diff(padded, 3)[1:] / T ** 3  # (p[k+1] - 3 p[k] + 3 p[k-1] - p[k-2]) / T^3
    return vel, acc, jerk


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
    summary, columns = read_plan(plan_dir)
    T, axes, warnings = plan_axes(summary, columns, cfg["pulley_radius"])
    period = T if cfg["period"] is None else float(cfg["period"])
    resampled = cfg["period"] is not None and abs(period - T) > 1e-12 * T
    if fmt == "pvt" and cfg["period"] is not None and resampled:
        raise InputError("period (--period): a PVT table holds the motion's own breakpoints (one per plan sample); "
                         "a drive interpolates between them")
    if resampled and any(a.jerk for a in axes):
        raise InputError("period (--period): a jerk-limited plan is exported at its own period (resampling "
                         "between samples would break the jerk limit)")
    n = axes[0].position.size
    if fmt == "pvt":
        t = np.arange(n + 1) * T  # the breakpoints of the continuous motion
    elif resampled:
        steps = int(math.ceil(n * T / period - 1e-9)) + 1  # through the end, at rest
        if steps > MAX_ROWS:
            raise InputError(f"period (--period): {period:g} s gives {steps} rows, more than {MAX_ROWS}")
        t = np.arange(steps) * period
    else:
        t = np.arange(n) * T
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
    with atomic_output(out) as stage:
        data: Dict[str, Dict[str, np.ndarray]] = {}
        for axis in axes:
            if resampled or fmt == "pvt":
                pos, vel, acc = continuous(axis.position, T, t)
                jerk = None
            else:
                pos = axis.position
                vel, acc, jerk = _sampled_derivatives(pos, T)
            data[axis.name] = {"p": pos, "v": vel, "a": acc, "j": jerk}
        u = {a.name: a.unit for a in axes}
        if fmt == "csv":
            header, cols = ["t[s]"], [t]
            for name, d in data.items():
                header += [f"{name}[{u[name]}]", f"{name}_v[{u[name]}/s]", f"{name}_a[{u[name]}/s^2]"]
                cols += [d["p"], d["v"], d["a"]]
                if meta["axes"][name]["jerk"] and d["j"] is not None:
                    header.append(f"{name}_j[{u[name]}/s^3]")
                    cols.append(d["j"])
            write_csv(stage / "axes.csv", header, cols, precision=PRECISION)
            meta["files"] = ["axes.csv"]
        elif fmt == "pvt":
            meta["files"] = []
            for name, d in data.items():
                write_csv(stage / f"{name}.pvt.csv", ["t[s]", f"{name}[{u[name]}]", f"{name}_v[{u[name]}/s]"],
                          [t, d["p"], d["v"]], precision=PRECISION)
                meta["files"].append(f"{name}.pvt.csv")
        else:
            header, cols = ["t[s]"], [t]
            for name, d in data.items():
                scale = meta["axes"][name]["counts_per_unit"]
                counts = np.rint(d["p"] * scale)
                if np.max(np.abs(counts)) > 2 ** 53:
                    raise InputError(f"{name}: more than 2^53 counts; fewer counts per revolution")
                step = np.diff(counts, prepend=counts[0])  # carries the remainder: sums to the rounded end
                header += [f"{name}_count", f"{name}_step"]
                cols += [counts, step]
            write_csv(stage / "pulses.csv", header, cols, precision=PRECISION)
            meta["files"] = ["pulses.csv"]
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


def _limit_checks(name: str, p: np.ndarray, dt: float, axis: Axis, res: float, scale_unit: str) -> List[Check]:
    out: List[Check] = []
    padded = np.concatenate([p[:1], p, p[-1:]])
    if axis.vmax is not None and p.size >= 2:
        out.append(within(f"{name}: max |first difference|/period ({scale_unit}/s)", np.max(np.abs(np.diff(p))) / dt,
                          axis.vmax * (1 + 1e-9) + 2 * res / dt))
    if axis.amax is not None:
        out.append(within(f"{name}: max |second difference|/period^2 ({scale_unit}/s^2)",
                          np.max(np.abs(np.diff(padded, 2))) / dt ** 2, axis.amax * (1 + 1e-9) + 4 * res / dt ** 2))
    if axis.jerk is not None and p.size >= 4:
        out.append(within(f"{name}: max |third difference|/period^3 ({scale_unit}/s^3)",
                          np.max(np.abs(np.diff(p, 3))) / dt ** 3, axis.jerk * (1 + 1e-9) + 8 * res / dt ** 3))
    return out


def _hermite_acc(t: np.ndarray, p: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Accelerations at both ends of every segment of the cubic Hermite through (t, p, v) (a cubic's
    acceleration is linear, so these are its extremes)."""
    h = np.diff(t)
    dp = np.diff(p)
    a0 = (6 * dp - h * (4 * v[:-1] + 2 * v[1:])) / h ** 2
    a1 = (-6 * dp + h * (2 * v[:-1] + 4 * v[1:])) / h ** 2
    return np.concatenate([a0, a1])


def check_export(folder: Path | str, meta: Mapping[str, Any], axes: Mapping[str, Axis], T: float) -> List[Check]:
    """Read an export back and check it: against the plan's samples within the format's resolution,
    and against the plan's limits. The plan's axes are given (positions at its samples)."""
    folder = Path(folder)
    fmt = meta["format"]
    out: List[Check] = []
    continuous_motion = meta["motion"].startswith("continuous")
    for name, axis in axes.items():
        u = axis.unit
        p_plan = axis.position
        scale_pos = max(1.0, float(np.max(np.abs(p_plan))))
        res = 64 * np.finfo(float).eps * scale_pos  # 17 digits: a few ulps of rounding
        if fmt == "pvt":
            cols = read_csv(folder / f"{name}.pvt.csv")
            t, p, v = cols["t[s]"], cols[f"{name}[{u}]"], cols[f"{name}_v[{u}/s]"]
        elif fmt == "csv":
            cols = read_csv(folder / "axes.csv")
            t, p, v = cols["t[s]"], cols[f"{name}[{u}]"], cols[f"{name}_v[{u}/s]"]
        else:
            cols = read_csv(folder / "pulses.csv")
            k = float(meta["axes"][name]["counts_per_unit"])
            t = cols["t[s]"]
            counts, step = cols[f"{name}_count"], cols[f"{name}_step"]
            out.append(within(f"{name}: counts are whole numbers",
                              float(np.max(np.abs(counts - np.rint(counts)))), 0.0))
            out.append(within(f"{name}: steps sum to the last count, no count lost",
                              abs(float(np.sum(step)) - float(counts[-1] - counts[0])), 0.0))
            p = counts / k
            res = max(res, 0.5 / k)  # half a count
            v = None
        dt = float(meta["period_s"])
        if t.size > 1:
            out.append(within(f"{name}: period deviation (s)", float(np.max(np.abs(np.diff(t) - dt))), 1e-9 * dt))
        if continuous_motion:
            # The motion's samples at (k + 1/2) T lie within max|a| T^2 / 8 of the plan's (module docstring).
            padded = np.concatenate([p_plan[:1], p_plan, p_plan[-1:]])
            amax_plan = float(np.max(np.abs(np.diff(padded, 2)))) / T ** 2
            if fmt == "pvt":
                mid = 0.5 * (np.concatenate([p_plan[:1], p_plan]) + np.concatenate([p_plan, p_plan[-1:]]))
                out.append(within(f"{name}: PVT positions at the sample midpoints ({u})",
                                  float(np.max(np.abs(p - mid))), res))
                if axis.amax is not None:
                    out.append(within(f"{name}: max |acceleration| of the drive's cubic interpolation ({u}/s^2)",
                                      float(np.max(np.abs(_hermite_acc(t, p, v)))),
                                      axis.amax * (1 + 1e-9) + 8 * res / T ** 2))
                if axis.vmax is not None:
                    out.append(within(f"{name}: max |velocity| ({u}/s)", float(np.max(np.abs(v))),
                                      axis.vmax * (1 + 1e-9) + 2 * res / T))
            else:
                at = (np.arange(p_plan.size) + 0.5) * T
                back = np.interp(at, t, p)
                out.append(within(f"{name}: within max|a| T^2/8 of the plan's samples ({u})",
                                  float(np.max(np.abs(back - p_plan))),
                                  amax_plan * T ** 2 / 8 + amax_plan * dt ** 2 / 8 + 2 * res))
                out += _limit_checks(name, p, dt, axis, res, u)
        else:
            out.append(within(f"{name}: positions vs the plan's samples ({u})", float(np.max(np.abs(p - p_plan))), res))
            out += _limit_checks(name, p, dt, axis, res, u)
    return out
