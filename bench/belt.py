"""Belt-drive benchmark: prints figures for later comparison (not a test; absolute times are noisy).

    .venv/bin/python bench/belt.py [--samples N] [--problems M]

- C++ 4th-order simulation throughput (exact ZOH recursion) through the Python API, in samples/s;
- compensator throughput (u = F r), in samples/s;
- profile computation: one call from Python (duration only, and the full plan), and the vectorised
  batch trapezoid_durations, in microseconds per profile;
- vibration restraint on the belt model (issue 5, point 4): the compensator F = H/G_L, the ZV, ZVD
  and EI shapers, the plain trapezoid and a jerk-limited S-curve whose jerk time is one belt period
  (J = amax f_belt), each designed on the nominal model and simulated with KL at -20%, 0, +20%:
  move time, residual vibration (p-p) and settling time to the default tolerance.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np

import servotraj


def best_of(fn, repeat: int = 5) -> float:
    """Smallest wall time of `repeat` calls, s."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def vibration_table() -> list:
    """Move time, residual vibration and settling of each input, nominal and with KL off by 20%."""
    from servotraj import belt

    nominal = belt.SCHEMA.defaults()
    modes = belt.belt_modes(belt.params_from_settings(nominal))
    jerk = nominal["move"]["amax"] * modes["belt_mode_hz"]
    cases = [("compensator F = H/G_L", {}, "compensated"), ("plain trapezoid", {}, "uncompensated"),
             ("ZV shaper", {"compensator": {"shaper": "zv"}}, "shaped"),
             ("ZVD shaper", {"compensator": {"shaper": "zvd"}}, "shaped"),
             ("EI shaper", {"compensator": {"shaper": "ei"}}, "shaped"),
             (f"S-curve J={jerk:.3g}", {"move": {"jerk": jerk}}, "uncompensated"),
             (f"S-curve J={jerk:.3g} + F", {"move": {"jerk": jerk}}, "compensated")]
    from servotraj.progress import track

    rows = []
    runs = [(scale, case) for scale in (0.8, 1.0, 1.2) for case in cases]
    for scale, (label, over, key) in track(runs, "vibration table", unit="run"):
        s = belt.SCHEMA.defaults()
        for table, values in over.items():
            s[table].update(values)
        m = s["model"]
        plant = servotraj.BeltParams(Kp=m["Kp"], Kv=m["Kv"], KL=m["KL"] * scale, DL=m["DL"], JM=m["JM"], JL=m["JL"])
        f = belt.plan(s, plant=plant).summary()[key]
        rows.append({"input": label, "KL_scale": scale, **{k: f[k] for k in (
            "duration_s", "residual_vibration_rad", "settling_time_s", "overshoot_rad")}})
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1_000_000, help="simulation length (default 1e6)")
    ap.add_argument("--problems", type=int, default=10_000, help="number of profile problems (default 1e4)")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args()

    p = servotraj.BeltParams()
    model = servotraj.belt_model(p)
    T = 125e-6
    disc = servotraj.discretize_zoh(model, T)
    rng = np.random.default_rng(0)
    u = np.cumsum(rng.normal(0, 1e-3, args.samples))
    x0 = np.zeros(4)
    t_sim = best_of(lambda: servotraj.simulate(disc, u, x0))
    t_comp = best_of(lambda: servotraj.compensate(p, 130.0, u, T))

    d = rng.uniform(-5, 5, args.problems)
    vmax, amax = 24.0, 4314.0
    n_single = min(args.problems, 10_000)

    def single_duration():
        for di in d[:n_single]:
            servotraj.trapezoid_duration(float(di), vmax, amax)

    def single_plan():
        for di in d[:n_single]:
            servotraj.plan_trapezoid(0.0, float(di), vmax, amax)

    t_single = best_of(single_duration) / n_single
    t_plan = best_of(single_plan) / n_single
    va, aa = np.array([vmax]), np.array([amax])
    t_batch = best_of(lambda: servotraj.trapezoid_durations(d, va, aa)) / args.problems
    figures = {
        "belt_simulation_samples_per_s": args.samples / t_sim,
        "compensator_samples_per_s": args.samples / t_comp,
        "profile_duration_single_call_us": t_single * 1e6,
        "profile_plan_single_call_us": t_plan * 1e6,
        "profile_duration_batch_us_per_profile": t_batch * 1e6,
        "samples": args.samples,
        "problems": args.problems,
    }
    figures["vibration_restraint"] = vibration_table()
    if args.json:
        print(json.dumps(figures, indent=2))
        return
    print(f"belt 4th-order simulation (C++, exact ZOH, {args.samples} samples): "
          f"{figures['belt_simulation_samples_per_s']:.3g} samples/s")
    print(f"compensator u = F r ({args.samples} samples):                   "
          f"{figures['compensator_samples_per_s']:.3g} samples/s")
    print(f"trapezoid duration, single call from Python:  {figures['profile_duration_single_call_us']:.3g} us")
    print(f"trapezoid plan (segments), single call:        {figures['profile_plan_single_call_us']:.3g} us")
    print(f"trapezoid durations, batch of {args.problems}:          "
          f"{figures['profile_duration_batch_us_per_profile']:.3g} us per profile")
    print()
    print("vibration restraint (designed on the nominal belt; KL of the simulated belt scaled):")
    print(f"  {'input':28s} {'KL':>5s} {'move [ms]':>10s} {'vibration p-p [rad]':>20s} {'settling [ms]':>14s} "
          f"{'overshoot [rad]':>16s}")
    for row in figures["vibration_restraint"]:
        ts = "not settled" if row["settling_time_s"] is None else f"{row['settling_time_s'] * 1e3:.1f}"
        print(f"  {row['input']:28s} {row['KL_scale']:5.2f} {row['duration_s'] * 1e3:10.3f} "
              f"{row['residual_vibration_rad']:20.3g} {ts:>14s} {row['overshoot_rad']:16.3g}")


if __name__ == "__main__":
    main()
