"""Benchmark of minimum-time cooperation (issue 14): the pair and each arm alone on the default task,
with and without the cooperative speed cap, beside the independent direct-transcription references
of issue 14, and the planning times.

Run: .venv/bin/python bench/coop_mintime.py [--reps N]. Prints figures; asserts nothing.
"""
from __future__ import annotations

import argparse
import time

from servotraj import _core
from servotraj.coop_mintime import plan_pair

#: Direct-transcription references (issue 14): (cap m/s, pair, A alone, B alone) in s, None: not given.
REFERENCES = ((0.0, 1.1097, 1.9946, 2.3713), (0.035, 2.293, 2.351, None))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args()
    for cap, ref_pair, ref_a, ref_b in REFERENCES:
        walls, cpus = [], []
        for _ in range(args.reps):
            w0, c0 = time.perf_counter(), time.process_time()
            plan = plan_pair(_core.make_s_locus(), vmax_m_s=cap, singles=False)
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
        full = plan_pair(_core.make_s_locus(), vmax_m_s=cap)
        t = full.single_arm_min_s()
        print(f"vmax {cap or 'none'}: pair {plan.duration_s:.4f} s (reference {ref_pair}, "
              f"{100 * (plan.duration_s / ref_pair - 1):+.2f} %), planned in {min(walls) * 1e3:.0f} ms wall / "
              f"{min(cpus) * 1e3:.0f} ms CPU (best of {args.reps}), {plan.pair.evaluations} inner solves")
        for key, ref in (("a", ref_a), ("b", ref_b)):
            rel = f", {100 * (t[key] / ref - 1):+.2f} %" if ref else ""
            print(f"  {key.upper()} alone {t[key]:.4f} s (reference {ref}{rel}), "
                  f"planned in {full.single[key].planning_time_s * 1e3:.0f} ms")
        print(f"  speed-up vs the best single arm: {full.speedup_vs_best_single():.3f}")


if __name__ == "__main__":
    main()
