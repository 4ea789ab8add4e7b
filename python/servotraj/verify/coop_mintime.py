"""Independent checks of a minimum-time cooperative plan: numpy on the written samples, own FK,
the locus rebuilt from its spec with plain point-to-segment geometry.

- every joint's sampled acceleration (second differences, rest before and after) within joint_accel_max;
- every joint's sampled speed (first differences) within joint_vel_max;
- own FK of the written joint angles reproduces xa, ya, xb, yb within ``fk_tolerance_m``;
- (xc, yc) is the relative motion x0 + (pa - pa(0)) - (pb - pb(0)) of own FK;
- the relative motion stays within ``path_tolerance_m`` of the locus and ends at its end;
- the relative speed within vmax when a cap is set;
- both arms at rest at both ends.
"""
from __future__ import annotations

from typing import Any, List, Mapping

import numpy as np

from . import Check, within
from .coop import fk_checks
from .mintime import distance_to_segments

__all__ = ["checks", "COLUMNS", "POSITIVE_LIMITS"]

#: Trajectory columns the checks read, and the numbers of summary["limits"] that must be > 0.
COLUMNS = ("t", "alpha_a", "beta_a", "alpha_b", "beta_b", "xa", "ya", "xb", "yb", "xc", "yc")
POSITIVE_LIMITS = ("sample_time", "path_tolerance_m", "fk_tolerance_m")
#: Relative rounding allowed on a bound.
ROUNDING = 1e-9


def checks(columns: Mapping[str, np.ndarray], summary: Mapping[str, Any]) -> List[Check]:
    """The checks of one min-time cooperative plan."""
    lim = summary["limits"]
    ts = float(lim["sample_time"])
    t = np.asarray(columns["t"], float)
    out: List[Check] = []
    out.append(within("sample spacing vs sample_time (s)", np.abs(np.diff(t) - ts).max() if len(t) > 1 else 0.0,
                      1e-9))
    q = {"a": np.column_stack([columns["alpha_a"], columns["beta_a"]]),
         "b": np.column_stack([columns["alpha_b"], columns["beta_b"]])}
    for r in ("a", "b"):
        amax = np.asarray(lim[f"joint_accel_max_{r}"], float)
        vmax = np.asarray(lim[f"joint_vel_max_{r}"], float)
        padded = np.concatenate([q[r][:1], q[r], q[r][-1:]])
        acc = np.abs(np.diff(padded, 2, axis=0)).max(axis=0) / ts ** 2
        vel = np.abs(np.diff(q[r], axis=0)).max(axis=0) / ts if len(t) > 1 else np.zeros(2)
        for j, name in enumerate(("alpha", "beta")):
            out.append(within(f"robot {r} max |{name}''| on the samples (rad/s^2)", acc[j], amax[j] * (1 + ROUNDING)))
            out.append(within(f"robot {r} max |{name}'| on the samples (rad/s)", vel[j], vmax[j] * (1 + ROUNDING)))
        # From rest, a joint moves at most amax Ts^2 in the first and the last sample step.
        out.append(within(f"robot {r} speed at the start (rad/s)", np.abs(q[r][1] - q[r][0]).max() / ts,
                          float(amax.max()) * ts * (1 + ROUNDING)))
        out.append(within(f"robot {r} speed at the end (rad/s)", np.abs(q[r][-1] - q[r][-2]).max() / ts,
                          float(amax.max()) * ts * (1 + ROUNDING)))
    pa, pb, pc = fk_checks(columns, lim, q["a"], q["b"], out)
    tol = float(lim["fk_tolerance_m"])
    start = np.asarray(lim["start"], float)
    out.append(within("both end effectors at the common start (m)",
                      max(np.linalg.norm(pa[0] - start), np.linalg.norm(pb[0] - start)), tol))
    from ..loci import load_locus

    spec = summary.get("locus_spec")
    if isinstance(spec, Mapping):  # the locus as planned: a CSV's fillet and units too
        locus = load_locus(str(spec["locus"]), float(spec.get("fillet_m", 0.0)), units=spec.get("units"))
    else:
        locus = load_locus(str(lim["locus"]))
    path_tol = float(lim["path_tolerance_m"])
    out.append(within("relative motion vs the locus, all samples (m)",
                      distance_to_segments(pc, list(locus.segments)).max(), path_tol))
    out.append(within("relative motion ends at the locus end (m)",
                      np.linalg.norm(pc[-1] - np.asarray(locus.end, float)), path_tol))
    vcap = float(lim["vmax"])
    if vcap > 0 and len(t) > 1:
        out.append(within("relative speed on the samples (m/s)",
                          np.linalg.norm(np.diff(pc, axis=0), axis=1).max() / ts, vcap * (1 + ROUNDING)))
    out.append(within("duration_s vs the last sample time (s)", abs(float(summary["duration_s"]) - float(t[-1])), 1e-9))
    return out
