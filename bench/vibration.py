"""Part 4: vibration restraint on the belt model, each method tuned to the nominal belt mode.

The move is the belt planner's default (pi rad under Table 2.1's vmax and amax, T = 125 us). Every
command is planned for the nominal model and then run on the nominal belt and on belts whose KL is
20% lower and 20% higher (robustness: the plan does not know the belt changed):
- compensator: u = F r, F = H/G_L with gamma = 130 rad/s (2.13, 2.14);
- ZV, ZVD, EI (5% tolerance) input shapers on the trapezoid, tuned to the belt mode's frequency and
  damping (servotraj's make_shaper, the standard definitions);
- the plain trapezoid (the servo gets r itself);
- a jerk-limited S-curve whose jerk phase lasts one period of the belt mode (jmax = amax f_belt,
  as in the belt helper's bench/belt.py), which nulls that mode's residual for an undamped
  oscillator; and the same S-curve through the compensator.
Every figure comes from ``servotraj.belt.plan(settings, plant=...)``, whose figures of merit use
the modes of the belt actually simulated:
move time (the command's reference ends, shaper included), residual vibration (peak-to-peak of the
belt-mode oscillation of the load after that), settling time to the belt planner's tolerance counted
from the move's end, and "move + settle", the time from the start until the load has settled, which
is what a user waits for. The ratio column is each figure over the plain trapezoid's on the same belt.
"""
from __future__ import annotations

import copy
import inspect
from typing import Dict, List, Optional

from common import MEASURED, NOT_MEASURED, Unavailable, check_size, missing, row

SECTION = "vibration restraint"
KL_SCALES = {"full": (1.0, 0.8, 1.2), "quick": (1.0, 0.8, 1.2), "tiny": (1.0,)}
METHODS = ("trapezoid", "compensator", "zv", "zvd", "ei", "scurve", "scurve+F")
LABELS = {"trapezoid": "plain trapezoid", "compensator": "compensator F = H/G_L", "zv": "ZV shaper",
          "zvd": "ZVD shaper", "ei": "EI shaper (5%)", "scurve": "S-curve, jerk time = belt period",
          "scurve+F": "S-curve + compensator"}


def _belt():
    try:
        from servotraj import _core, belt
    except ImportError as e:
        raise Unavailable(f"the belt planner (servotraj.belt) is not in this servotraj build ({e})") from None
    if "plant" not in inspect.signature(belt.plan).parameters:
        raise Unavailable("servotraj.belt.plan has no plant= argument in this build (robustness runs)")
    return belt, _core


def method_settings(belt, base, method: str, jerk: float):
    """Settings for one method, and which figures of belt.plan's summary belong to it."""
    s = copy.deepcopy(base)
    if method in ("zv", "zvd", "ei"):
        s["compensator"]["shaper"] = method
        return s, "shaped"
    if method in ("scurve", "scurve+F"):
        s["move"]["jerk"] = jerk
    return s, ("compensated" if method in ("compensator", "scurve+F") else "uncompensated")


def evaluate(belt, core, base, method: str, KL_scale: float, jerk: float) -> Dict[str, Optional[float]]:
    """Figures of one method, designed on the nominal model, on a belt with KL scaled by KL_scale."""
    s, key = method_settings(belt, base, method, jerk)
    m = s["model"]
    plant = core.BeltParams(Kp=m["Kp"], Kv=m["Kv"], KL=m["KL"] * KL_scale, DL=m["DL"], JM=m["JM"], JL=m["JL"])
    f = belt.plan(s, plant=plant).summary()[key]
    settle = f["settling_time_s"]
    return {"move_time_s": f["duration_s"], "residual_vibration_rad": f["residual_vibration_rad"],
            "settling_time_s": settle, "move_and_settle_s": None if settle is None else f["duration_s"] + settle}


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of part 4."""
    check_size(size)
    try:
        belt, core = _belt()
    except Unavailable as e:
        return [missing(SECTION, "all", "all of part 4 (needs servotraj.belt)", str(e))]
    base = belt.SCHEMA.defaults()
    if size == "tiny":
        base["move"]["distance"] = 0.05
        base["simulation"]["settle_window"] = 0.3  # enough for the compensated command to settle
    modes = belt.belt_modes(belt.params_from_settings(base))
    jerk = base["move"]["amax"] * modes["belt_mode_hz"]
    rows: List[Dict[str, object]] = []
    head = (f"move {base['move']['distance']:g} rad, belt mode {modes['belt_mode_hz']:.1f} Hz, "
            f"zeta {modes['belt_mode_damping']:.3f}; S-curve jerk {jerk:.3g} rad/s^3; "
            f"tolerance {base['simulation']['tolerance']:g} rad")
    methods = METHODS if size != "tiny" else ("trapezoid", "compensator", "zv")
    for scale in KL_SCALES[size]:
        kl = "nominal KL" if scale == 1.0 else f"KL {(scale - 1) * 100:+.0f}%"
        figs = {m: evaluate(belt, core, base, m, scale, jerk) for m in methods}
        ref = figs["trapezoid"]
        for m in methods:
            f = figs[m]
            case = f"{LABELS[m]}, {kl}"
            quantities = [("residual vibration (peak-to-peak)", "rad", "residual_vibration_rad"),
                          ("settling time after the move", "s", "settling_time_s"),
                          ("move + settle", "s", "move_and_settle_s")]
            if scale == 1.0:
                quantities.insert(0, ("move time", "s", "move_time_s"))
            for q, unit, key in quantities:
                v, b = f[key], ref[key]
                ratio = None if v is None or b is None or b == 0 else v / b
                note = "ratio column = value / plain trapezoid's on the same belt"
                if v is None:
                    note = "did not settle within the simulated window"
                if m == "trapezoid" and scale == 1.0 and q == "move time":
                    note = head
                rows.append(row(SECTION, case, q, unit=unit, servotraj=v, ratio=ratio, note=note,
                                status=MEASURED if v is not None else NOT_MEASURED))
    return rows
