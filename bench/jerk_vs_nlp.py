"""Issue 13's goals table: servotraj's jerk-limited minimum time beside the independent NLP
(bench/nlp_jerk.py, CasADi + IPOPT) and TOPP-RA's acceleration-only time, in one run.

Rows per case: the minimum time of servotraj and of the NLP (ratio = servotraj / NLP, goal within
1%), TOPP-RA's and servotraj's acceleration-only times of the same path for scale, and the planning
times (ratio = NLP / servotraj, goal >= 100x). Times are CPU times of this process (the machine is
shared; wall times are in the notes). servotraj's side is the call users make,
``mintime.plan_along`` with its certificate; while this build has no jerk planner its rows say
"unavailable" and the NLP figures still print.
"""
from __future__ import annotations

from functools import partial
from typing import Dict, List, Optional

import adapters
from common import (UNAVAILABLE, Unavailable, anchor_label, best_wall_and_cpu, casadi_missing, check_size,
                    import_anchor, missing, row)

SECTION = "jerk-limited minimum time (issue 13) vs NLP"
#: Intervals per phase of the NLP ladder (Richardson from the last three when they double). Full: the
#: grids issue 13 computed its reference optima on (nlp_jerk.ISSUE_GRIDS); the planning-time goal is
#: against that reference's finest solve, and the note gives the cold coarsest solve's ratio too.
GRIDS = {"full": (400, 800, 1600, 3200), "quick": (100,), "tiny": (30,)}
REPEATS = {"full": 3, "quick": 2, "tiny": 1}
SAMPLE_TIME_S = 0.002
GOAL_TIME = 0.01
GOAL_SPEEDUP = 100.0


def _servotraj_locus(name: str):
    import servotraj as st
    return st.make_circle([0.0, 0.0], 0.02) if name.startswith("circle") else st.make_s_locus(0.01)


def _nlp_label() -> str:
    return f"NLP ({anchor_label('casadi')}, IPOPT)"


def _nlp_note(ref, issue_s: float) -> str:
    grids = ", ".join(f"N={s.n}: {s.time_s:.5f}" for s in ref.solves)
    ex = "" if ref.extrapolated_s is None else f"; extrapolated {ref.extrapolated_s:.5f} (order {ref.order:.2f})"
    bad = [s for s in ref.solves if not s.ok]
    warn = "" if not bad else "; IPOPT did not converge on " + ", ".join(f"N={s.n} ({s.status})" for s in bad)
    return f"NLP {grids}{ex}{warn}; issue's reference {issue_s:g} s (NLP {100 * (ref.best_s / issue_s - 1):+.2f}%)"


def _toppra_row(case_label: str, locus, box: float, nlp_accel: Optional[float]) -> Optional[Dict[str, object]]:
    try:
        import_anchor("toppra")
        from path_timing import HEADLINE_GRID, toppra_solve
    except Unavailable as e:
        return missing(SECTION, case_label, "TOPP-RA acceleration-only time", str(e), anchor="toppra",
                       status=UNAVAILABLE)
    dur, _ = toppra_solve(locus, box, HEADLINE_GRID)
    return row(SECTION, case_label, "TOPP-RA acceleration-only time (no jerk limit)", unit="s", servotraj=None,
               anchor=anchor_label("toppra"), anchor_value=dur,
               ratio=None if dur is None or nlp_accel is None else dur / nlp_accel,
               note=f"{HEADLINE_GRID} gridpoints; ratio = TOPP-RA / NLP acceleration-only optimum")


def run(size: str = "full") -> List[Dict[str, object]]:
    """Rows of issue 13's table."""
    check_size(size)
    absent = casadi_missing(SECTION)
    if absent:
        return absent
    import nlp_jerk
    grids, reps = GRIDS[size], REPEATS[size]
    label = _nlp_label()
    rows: List[Dict[str, object]] = []
    all_cases = nlp_jerk.cases()
    chosen = all_cases if size != "tiny" else [all_cases[1], all_cases[-3]]
    for c in chosen:
        locus = _servotraj_locus(c.name)
        per_robot_amax = c.limits.amax / c.robots
        ref = nlp_jerk.reference(c.name, c.arcs, c.limits, grids)
        rows.append(row(SECTION, c.name, "NLP solve (CPU)", unit="ms", anchor=label, anchor_value=ref.cpu_s * 1e3,
                        note=f"CPU of the N={ref.finest_n} solve (wall {ref.solve_s:.2f} s; all grids "
                        f"{ref.total_solve_s:.2f} s wall); {ref.converged[-1].iterations} IPOPT iterations"))
        if c.limits.jerk is not None:
            # servotraj's jerk-limited plan
            st_dur = st_cpu = st_wall = None
            try:
                call = partial(adapters.mintime_jerk_plan, locus, per_robot_amax, c.limits.jerk / c.robots, c.robots,
                               SAMPLE_TIME_S)
                st_dur, plan = call()
                st_wall, st_cpu = best_wall_and_cpu(call, reps)
                jl = getattr(plan, "jerk_limit_s", None)
                extra = "" if jl is None else f"; its jerk_limit_s {jl:.5f} s"
                why = f"ratio = servotraj / NLP, goal within {GOAL_TIME:.0%}{extra}"
            except Unavailable as e:
                why = f"servotraj unavailable: {e}"
            except Exception as e:  # a refused plan is a figure of its own
                why = f"servotraj refused: {type(e).__name__}: {e}"
            ratio = None if st_dur is None else st_dur / ref.best_s
            met = "" if ratio is None else (" met" if abs(ratio - 1) <= GOAL_TIME else " NOT met") + ";"
            rows.append(row(SECTION, c.name, "minimum time", unit="s", servotraj=st_dur, anchor=label,
                            anchor_value=ref.best_s, ratio=ratio,
                            note=f"{why};{met} {_nlp_note(ref, c.issue_s)}"))
            # the same path without the jerk limit, for scale
            try:
                call = partial(adapters.mintime_plan, locus, per_robot_amax, c.robots, SAMPLE_TIME_S, certificate=True)
                d_acc, _ = call()
                a_wall, a_cpu = best_wall_and_cpu(call, reps)
                rows.append(row(SECTION, c.name, "servotraj acceleration-only time (no jerk limit)", unit="s",
                                servotraj=d_acc, note=f"planned in {a_cpu * 1e3:.1f} ms CPU; jerk planning time "
                                + ("unavailable" if st_cpu is None else f"{st_cpu / a_cpu:.1f}x of it (goal <= 10x)")))
            except Unavailable as e:
                rows.append(missing(SECTION, c.name, "servotraj acceleration-only time", str(e)))
            tp = _toppra_row(c.name, locus, c.limits.amax, None)
            if tp is not None:
                rows.append(tp)
            if st_cpu is not None:
                sp = ref.cpu_s / st_cpu
                first = ref.solves[0]
                rows.append(row(SECTION, c.name, "planning time (CPU)", unit="ms", servotraj=st_cpu * 1e3,
                                anchor=label, anchor_value=ref.cpu_s * 1e3, ratio=sp,
                                note=f"speed-up = NLP / servotraj ({'met' if sp >= GOAL_SPEEDUP else 'NOT met'}: "
                                f"goal >= {GOAL_SPEEDUP:g}x) against the NLP's N={ref.finest_n} solve; wall "
                                f"{st_wall * 1e3:.1f} ms vs {ref.solve_s * 1e3:.0f} ms; the cold N={first.n} solve "
                                f"alone ({first.time_s:.5f} s, {first.iterations} it) {first.cpu_s / st_cpu:.0f}x"))
            else:
                rows.append(missing(SECTION, c.name, "planning time (CPU)", "servotraj's jerk planner unavailable",
                                    anchor=label, status=UNAVAILABLE))
        else:
            try:
                call = partial(adapters.mintime_plan, locus, per_robot_amax, c.robots, SAMPLE_TIME_S, certificate=True)
                d_acc, plan = call()
                a_wall, a_cpu = best_wall_and_cpu(call, reps)
                lim = plan.limit_s
                rows.append(row(SECTION, c.name, "minimum time", unit="s", servotraj=d_acc, anchor=label,
                                anchor_value=ref.best_s, ratio=d_acc / ref.best_s,
                                note=f"ratio = servotraj / NLP; servotraj at T = {SAMPLE_TIME_S * 1e3:g} ms, its exact "
                                f"limit_s {lim:.5f} s (NLP {100 * (ref.best_s / lim - 1):+.3f}%); "
                                + _nlp_note(ref, c.issue_s)))
                sp = ref.cpu_s / a_cpu
                rows.append(row(SECTION, c.name, "planning time (CPU)", unit="ms", servotraj=a_cpu * 1e3,
                                anchor=label, anchor_value=ref.cpu_s * 1e3, ratio=sp,
                                note=f"speed-up = NLP / servotraj; servotraj: plan_along with its certificate; "
                                f"wall {a_wall * 1e3:.1f} ms vs {ref.solve_s * 1e3:.0f} ms"))
            except Unavailable as e:
                rows.append(missing(SECTION, c.name, "servotraj minimum time", str(e), anchor=label))
            tp = _toppra_row(c.name, locus, c.limits.amax, ref.best_s)
            if tp is not None:
                rows.append(tp)
    return rows
