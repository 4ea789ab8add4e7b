"""Part 4: vibration restraint on the belt model, each method tuned to the nominal belt mode.

The move is the belt planner's default (pi rad under Table 2.1's vmax and amax, T = 125 us). Every
command is planned for the nominal model and then run on the nominal belt and on belts whose KL is
20% lower and 20% higher (robustness: the plan does not know the belt changed):
- compensator: u = F r, F = H/G_L with gamma = 130 rad/s (2.13, 2.14);
- ZV, ZVD, EI (5% tolerance) input shapers on the trapezoid, tuned to the belt mode's frequency and
  damping (servotraj's make_shaper, the standard definitions);
- the plain trapezoid (the servo gets r itself);
- a jerk-limited S-curve whose jerk phase lasts one damped period of the belt mode
  (jmax = amax f_d), which nulls that mode's residual for an undamped oscillator.
Figures come from servotraj.belt.figures_of_merit with the modes of the belt actually simulated:
move time (the command's reference ends, shaper included), residual vibration (peak-to-peak of the
belt-mode oscillation of the load after that), settling time to the belt planner's tolerance counted
from the move's end, and "move + settle", the time from the start until the load has settled, which
is what a user waits for. The ratio column is each figure over the plain trapezoid's on the same belt.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional

import numpy as np

from common import MEASURED, NOT_MEASURED, Unavailable, check_size, missing, row

SECTION = "vibration restraint"
KL_SCALES = {"full": (1.0, 0.8, 1.2), "quick": (1.0, 0.8, 1.2), "tiny": (1.0,)}
METHODS = ("trapezoid", "compensator", "zv", "zvd", "ei", "scurve")
LABELS = {"trapezoid": "plain trapezoid", "compensator": "compensator F = H/G_L", "zv": "ZV shaper",
          "zvd": "ZVD shaper", "ei": "EI shaper (5%)", "scurve": "S-curve, jerk time = belt period"}


def _belt():
    try:
        from servotraj import _core, belt
    except ImportError as e:
        raise Unavailable(f"the belt planner (servotraj.belt) is not in this servotraj build ({e})") from None
    return belt, _core


def commands(settings=None) -> Dict[str, object]:
    """The nominal plan: every method's command u, its move time and what figures_of_merit needs."""
    belt, core = _belt()
    s = settings if settings is not None else belt.SCHEMA.defaults()
    mv, comp, sim = s["move"], s["compensator"], s["simulation"]
    params = belt.params_from_settings(s)
    T, gamma = sim["sample_time"], comp["gamma"]
    modes = belt.belt_modes(params)
    f_hz, zeta = modes["belt_mode_hz"], modes["belt_mode_damping"]
    f_d = f_hz * math.sqrt(1.0 - zeta ** 2)
    trap = belt.plan_reference(mv["start"], mv["distance"], mv["vmax"], mv["amax"])
    jerk = mv["amax"] * f_d
    scurve = belt.plan_reference(mv["start"], mv["distance"], mv["vmax"], mv["amax"], jerk)
    shapers = {n: core.make_shaper(n, f_hz, zeta, comp["ei_tolerance"]) for n in ("zv", "zvd", "ei")}
    longest = max([trap.duration_s + max(sh.duration_s() for sh in shapers.values()), scurve.duration_s])
    n = int(math.ceil((longest + sim["settle_window"]) / T)) + 1
    r = belt.sample_reference(trap, T, n - int(math.ceil(trap.duration_s / T)) - 1)[:n]
    rs = belt.sample_reference(scurve, T, n - int(math.ceil(scurve.duration_s / T)) - 1)[:n]
    out = {
        "trapezoid": (r, r, trap.duration_s, None),
        "compensator": (r, belt.compensate(params, gamma, r, T), trap.duration_s, gamma),
        "scurve": (rs, rs, scurve.duration_s, None),
    }
    for name, sh in shapers.items():
        out[name] = (r, belt.shaped_reference(trap, sh, T, r.size), trap.duration_s + sh.duration_s(), None)
    return {"settings": s, "params": params, "T": T, "inputs": out, "jerk": jerk, "mode_hz": f_hz, "zeta": zeta,
            "target": mv["start"] + mv["distance"], "distance": mv["distance"], "start": mv["start"],
            "tolerance": sim["tolerance"]}


def evaluate(plan: Dict[str, object], method: str, KL_scale: float) -> Dict[str, Optional[float]]:
    """Figures of one method's nominal command on a belt with KL scaled by KL_scale."""
    belt, core = _belt()
    nominal = plan["params"]
    p = core.BeltParams(Kp=nominal.Kp, Kv=nominal.Kv, KL=nominal.KL * KL_scale, DL=nominal.DL, JM=nominal.JM,
                        JL=nominal.JL)
    r, u, t_end, gamma = plan["inputs"][method]
    T = plan["T"]
    sim = belt.simulate_belt(p, u, T, plan["start"])
    t = np.arange(u.size) * T
    fm = belt.figures_of_merit(t, r, u, sim, plan["target"], plan["distance"], t_end, plan["tolerance"],
                               belt.belt_modes(p), gamma, T)
    settle = fm["settling_time_s"]
    return {"move_time_s": t_end, "residual_vibration_rad": fm["residual_vibration_rad"],
            "settling_time_s": settle, "move_and_settle_s": None if settle is None else t_end + settle,
            "overshoot_rad": fm["overshoot_rad"]}


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of part 4."""
    check_size(size)
    try:
        belt, _ = _belt()
        s = belt.SCHEMA.defaults()
        if size == "tiny":
            s["move"]["distance"] = 0.05
            s["simulation"]["settle_window"] = 0.05
        plan = commands(s)
    except Unavailable as e:
        return [missing(SECTION, "all", "all of part 4 (needs servotraj.belt)", str(e))]
    rows: List[Dict[str, object]] = []
    head = (f"move {plan['distance']:g} rad, belt mode {plan['mode_hz']:.1f} Hz, zeta {plan['zeta']:.3f}; "
            f"S-curve jerk {plan['jerk']:.3g} rad/s^3; tolerance {plan['tolerance']:g} rad")
    methods = METHODS if size != "tiny" else ("trapezoid", "compensator", "zv")
    for scale in KL_SCALES[size]:
        kl = "nominal KL" if scale == 1.0 else f"KL {(scale - 1) * 100:+.0f}%"
        figs = {m: evaluate(plan, m, scale) for m in methods}
        base = figs["trapezoid"]
        for m in methods:
            f = figs[m]
            case = f"{LABELS[m]}, {kl}"
            quantities = [("residual vibration (peak-to-peak)", "rad", "residual_vibration_rad"),
                          ("settling time after the move", "s", "settling_time_s"),
                          ("move + settle", "s", "move_and_settle_s")]
            if scale == 1.0:
                quantities.insert(0, ("move time", "s", "move_time_s"))
            for q, unit, key in quantities:
                v, b = f[key], base[key]
                ratio = None if v is None or b is None or b == 0 else v / b
                note = "ratio column = value / plain trapezoid's on the same belt"
                if v is None:
                    note = "did not settle within the simulated window"
                if m == "trapezoid" and scale == 1.0 and q == "move time":
                    note = head
                rows.append(row(SECTION, case, q, unit=unit, servotraj=v, ratio=ratio, note=note,
                                status=MEASURED if v is not None else NOT_MEASURED))
    return rows
