"""Issue 14's table: servotraj's minimum-time cooperation (the pair, A alone, B alone; with and without
the cooperative speed cap) beside the independent NLP (bench/nlp_coop.py, CasADi + IPOPT), in one run.

Rows per case: the minimum time of servotraj and of the NLP (ratio = servotraj / NLP; goals: the
pair within 1%, a single arm within 0.5%) and the planning times (ratio = NLP / servotraj, goal
>= 100x). Times are CPU times of this process (the machine is shared; wall times in the notes).
servotraj's side is ``coop_mintime.plan_pair``, the call ``servotraj coop`` makes with
``objective = "min-time"`` (the pair), and the same C++ call it makes for each arm alone.
"""
from __future__ import annotations

from functools import partial
from typing import Dict, List

from common import Unavailable, anchor_label, best_wall_and_cpu, casadi_missing, check_size, row

SECTION = "minimum-time cooperation (issue 14) vs NLP"
#: Intervals per phase of the NLP ladder (two phases: the S's arcs). A single arm converges at about
#: first order from below (B alone: 2.3575, 2.3633, 2.3670, 2.3691 s on 100-800), so it needs the
#: finer ladder; the pair is converged to 1e-5 s by 200.
GRIDS = {"full": {"pair": (100, 200, 400), "A alone": (200, 400, 800), "B alone": (200, 400, 800)},
         "quick": {m: (100,) for m in ("pair", "A alone", "B alone")},
         "tiny": {m: (20,) for m in ("pair", "A alone", "B alone")}}
REPEATS = {"full": 3, "quick": 2, "tiny": 1}
GOAL = {"pair": 0.01, "A alone": 0.005, "B alone": 0.005}
GOAL_SPEEDUP = 100.0


def _servotraj_side(movers: str, cap: float):
    """(duration s, planning call) of servotraj for one case; Unavailable without the planner."""
    try:
        from servotraj import _core
        from servotraj.coop_mintime import plan_pair
    except ImportError as e:
        raise Unavailable(f"servotraj's min-time coop planner is not in this build ({e})") from None
    if movers == "pair":
        call = partial(plan_pair, _core.make_s_locus(), vmax_m_s=cap, singles=False)
        return float(call().duration_s), call
    # the C++ call plan_pair makes for a single arm, with the inputs plan_pair builds
    inputs = plan_pair(_core.make_s_locus(), vmax_m_s=cap, singles=False).inputs
    which = _core.CoopMovers.OnlyA if movers == "A alone" else _core.CoopMovers.OnlyB
    call = partial(_core.plan_coop_min_time, _core.make_s_locus(), inputs, which)
    return float(call().duration_s), call


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of issue 14's table."""
    check_size(size)
    absent = casadi_missing(SECTION)
    if absent:
        return absent
    import nlp_coop
    grids, reps = GRIDS[size], REPEATS[size]
    label = f"NLP ({anchor_label('casadi')}, IPOPT)"
    rows: List[Dict[str, object]] = []
    chosen = [(m, cap) for cap in (0.0, 0.035) for m in nlp_coop.MOVERS]
    if size == "tiny":
        chosen = [("A alone", 0.0)]
    for movers, cap in chosen:
        case = f"{movers}, " + (f"relative speed cap {cap:g} m/s" if cap else "no speed cap")
        issue = nlp_coop.ISSUE.get((movers, cap))
        ref = nlp_coop.reference(movers, cap, grids[movers])
        grids_txt = ", ".join(f"N={s.n}: {s.time_s:.5f}" for s in ref.solves)
        ex = "" if ref.extrapolated_s is None else f"; extrapolated {ref.extrapolated_s:.5f} (order {ref.order:.2f})"
        bad = [s for s in ref.solves if not s.ok]
        warn = "" if not bad else "; IPOPT stopped early on " + ", ".join(f"N={s.n} ({s.status})" for s in bad)
        vs = "" if issue is None else f"; issue's reference {issue:g} s (NLP {100 * (ref.best_s / issue - 1):+.2f}%)"
        nlp_note = f"NLP per phase {grids_txt}{ex}{warn}{vs}; NLP max |q'| {ref.max_joint_vel_rad_s:.3f} rad/s"
        try:
            dur, call = _servotraj_side(movers, cap)
            wall, cpu = best_wall_and_cpu(call, reps)
            ratio = dur / ref.best_s
            met = "met" if abs(ratio - 1) <= GOAL[movers] else "NOT met"
            rows.append(row(SECTION, case, "minimum time", unit="s", servotraj=dur, anchor=label,
                            anchor_value=ref.best_s, ratio=ratio,
                            note=f"ratio = servotraj / NLP ({met}: goal within {GOAL[movers]:.1%}); {nlp_note}"))
            sp = ref.cpu_s / cpu
            rows.append(row(SECTION, case, "planning time (CPU)", unit="ms", servotraj=cpu * 1e3, anchor=label,
                            anchor_value=ref.cpu_s * 1e3, ratio=sp,
                            note=f"speed-up = NLP / servotraj ({'met' if sp >= GOAL_SPEEDUP else 'NOT met'}: goal >= "
                            f"{GOAL_SPEEDUP:g}x); NLP: the N={ref.finest_n} solve, "
                            f"{ref.converged[-1].iterations} IPOPT iterations; wall {wall * 1e3:.1f} ms vs "
                            f"{ref.solve_s * 1e3:.0f} ms"))
        except Unavailable as e:
            rows.append(row(SECTION, case, "minimum time", unit="s", anchor=label, anchor_value=ref.best_s,
                            note=f"servotraj unavailable: {e}; {nlp_note}"))
        except Exception as e:  # a refused plan is a figure of its own
            rows.append(row(SECTION, case, "minimum time", unit="s", anchor=label, anchor_value=ref.best_s,
                            note=f"servotraj refused: {type(e).__name__}: {e}; {nlp_note}"))
    return rows


def main(argv=None) -> int:
    """Print issue 14's table: servotraj beside the NLP, one line per case and quantity."""
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="quick", choices=("full", "quick", "tiny"))
    args = ap.parse_args(argv)
    print(f"{'case':<44}{'quantity':<22}{'servotraj':>11}{'NLP':>11}{'ratio':>8}  note")
    for r in run(args.size):
        def fmt(v):
            return f"{v:.4f}" if isinstance(v, float) else ("" if v is None else str(v))
        print(f"{r.get('case', ''):<44}{r.get('quantity', ''):<22}{fmt(r.get('servotraj')):>11}"
              f"{fmt(r.get('anchor_value')):>11}{fmt(r.get('ratio')):>8}  {r.get('note', '')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
