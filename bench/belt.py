"""Belt-drive benchmark: prints figures for later comparison (not a test; absolute times are noisy).

    .venv/bin/python bench/belt.py [--samples N] [--problems M]

- C++ 4th-order simulation throughput (exact ZOH recursion) through the Python API, in samples/s;
- compensator throughput (u = F r), in samples/s;
- profile computation: one call from Python (duration only, and the full plan), and the vectorised
  batch trapezoid_durations, in microseconds per profile.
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
    if args.json:
        print(json.dumps(figures, indent=2))
        return
    print(f"belt 4th-order simulation (C++, exact ZOH, {args.samples} samples): {figures['belt_simulation_samples_per_s']:.3g} samples/s")
    print(f"compensator u = F r ({args.samples} samples):                   {figures['compensator_samples_per_s']:.3g} samples/s")
    print(f"trapezoid duration, single call from Python:  {figures['profile_duration_single_call_us']:.3g} us")
    print(f"trapezoid plan (segments), single call:        {figures['profile_plan_single_call_us']:.3g} us")
    print(f"trapezoid durations, batch of {args.problems}:          {figures['profile_duration_batch_us_per_profile']:.3g} us per profile")


if __name__ == "__main__":
    main()
