"""The two arms' answer, stated fairly (issue 14 item 3): the pair's minimum time against each arm alone
under the same true bounds on the samples, before the thesis's own knot-level reading, and the placement
study's heat map when a ``servotraj coop-sweep`` folder is among the inputs."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, Optional

from ..io import read_json
from .collect import Plan, ReportData, _walk
from .html import data_uri, esc, status_cell, table
from .numbers import fmt, num

__all__ = ["answer_plans", "glance_card", "time_law_lines", "section", "find_sweeps", "REFERENCES", "THESIS_READING"]

#: Issue 14's direct-transcription references on the default task: vmax cap -> (pair, A alone, B alone) s.
REFERENCES = {0.0: (1.1097, 1.9946, 2.3713), 0.035: (2.293, 2.351, None)}
#: How the time-law case is labelled beside the answer.
THESIS_READING = "the thesis's reading: 2.80 s against 3.60 s at knot level"


def answer_plans(data: ReportData) -> List[Plan]:
    """The min-time coop plans, the uncapped ones first (then by folder)."""
    plans = list(data.plans.get("coop_mintime", []))
    return sorted(plans, key=lambda p: (_cap(p) != 0, str(p.path)))


def _cap(plan: Plan) -> float:
    limits = plan.summary.get("limits") or {}
    return num(limits.get("vmax")) or 0.0


def _alone(plan: Plan) -> Dict[str, Optional[float]]:
    single = plan.summary.get("single_arm_min_s") or {}
    return {k: num(single.get(k)) for k in ("a", "b")}


def _bounds(plan: Plan) -> str:
    lim = plan.summary.get("limits") or {}
    acc = sorted({round(x, 9) for r in ("a", "b") for x in (lim.get(f"joint_accel_max_{r}") or [])})
    vel = sorted({round(x, 9) for r in ("a", "b") for x in (lim.get(f"joint_vel_max_{r}") or [])})
    cap = _cap(plan)
    parts = []
    if acc:
        parts.append("|q''| <= " + "/".join(f"{a:g}" for a in acc) + " rad/s^2")
    if vel:
        parts.append("|q'| <= " + "/".join(f"{v:g}" for v in vel) + " rad/s")
    parts.append("the relative speed <= " + f"{cap:g} m/s" if cap else "")
    return ", ".join(p for p in parts if p) + " on every sample" + ("" if cap else "; no speed cap")


def _speedup_text(plan: Plan) -> str:
    su = num(plan.summary.get("speedup_vs_best_single"))
    if su is None:
        return "no single arm can draw the locus alone"
    if su > 1:
        return f"the pair is {su:.2f} x as fast as the better arm alone ({100 * (1 - 1 / su):.0f}% less time)"
    return f"the better arm alone is faster (speed-up {su:.3f})"


def time_law_lines(coop: Plan) -> str:
    """The time-law plan's figures as the answer card quotes them (the thesis's reading)."""
    dur, mono = num(coop.get("duration_s")), num(coop.get("mono_duration_s"))
    sampled = num(coop.get("mono_duration_sampled_rule_s"))
    text = (f"<p>servotraj: {esc(fmt(dur, 's'))} for the pair against {esc(fmt(mono, 's'))} for one arm at the "
            f"knot-level bound")
    if sampled is not None:
        text += f"; {esc(fmt(sampled, 's'))} for one arm held to 3f on the samples"
    return text + f". {status_cell(coop)}</p>"


def glance_card(data: ReportData, time_law: Optional[Plan]) -> Optional[str]:
    """The "Two arms (Ch. 3)" card, the answer first: the pair's minimum time against A alone and B alone,
    then the capped case, then the thesis's reading from the ``time_law`` plan (when given). None when
    there is no min-time plan (the caller keeps its own card then)."""
    plans = answer_plans(data)
    if not plans:
        return None
    head = plans[0]
    a = _alone(head)
    alone = ", ".join(f"{k.upper()} alone {esc(fmt(v, 's'))}" if v is not None else f"{k.upper()} alone cannot"
                      for k, v in a.items())
    lines = [f'<div class="big">{esc(fmt(num(head.get("duration_s")), "s"))}</div>',
             f"<p>the two arms together at minimum time, against {alone}: <b>{esc(_speedup_text(head))}</b>.</p>",
             f"<p>Same true bounds for all three: {esc(_bounds(head))}.</p>"]
    for p in plans[1:]:
        pa = _alone(p)
        best = min((v for v in pa.values() if v is not None), default=None)
        lines.append(f"<p>With {esc('no speed cap' if _cap(p) == 0 else f'the speed cap {_cap(p):g} m/s')}: pair "
                     f"{esc(fmt(num(p.get('duration_s')), 's'))} against {esc(fmt(best, 's'))} for the better arm "
                     f"alone; {esc(_speedup_text(p))}.</p>")
    lines.append(f"<p>{status_cell(head)}</p>")
    if time_law is not None:
        lines.append(f'<p class="cite">Fixed time law, {esc(THESIS_READING)} (Table 3.2):</p>'
                     f"{time_law_lines(time_law)}")
    return f'<div class="card"><h3>Two arms (Ch. 3): do two arms beat one?</h3>{"".join(lines)}</div>'


def find_sweeps(source: Path) -> List[Path]:
    """Folders below ``source`` written by ``servotraj coop-sweep`` (summary.json planner "coop_sweep")."""
    found = []
    for folder in _walk(Path(source), 0):
        try:
            s = read_json(folder / "summary.json")
        except (OSError, ValueError):
            continue
        if isinstance(s, dict) and s.get("planner") == "coop_sweep":
            found.append(folder)
    return found


def _reference(cap: float, i: int) -> Optional[float]:
    for c, ref in REFERENCES.items():
        if abs(c - cap) < 1e-12:
            return ref[i]
    return None


def _shown(value, reference, default_task: bool) -> str:
    """A time, with the NLP reference beside it on the default task."""
    return f"{fmt(value, 's')}" + (f" (ref. {reference:g})" if (reference and default_task) else "")


def section(data: ReportData) -> str:
    """The answer as a table (each min-time plan beside issue 14's independent references) and the
    sweep's heat map for every coop-sweep folder found; empty when there is neither."""
    plans, sweeps = answer_plans(data), find_sweeps(data.source)
    if not plans and not sweeps:
        return ""
    out = ['<h3 id="coop-answer">Two arms against one, at minimum time</h3>',
           "<p>Each row plans the fastest rest-to-rest motion along the locus three ways under the same true "
           "bounds on the samples: the two arms together (split and time law chosen together), arm A alone while "
           "B holds the workpiece still, and arm B alone. The reference is issue 14's independent "
           "direct-transcription solve of the default task (blank where it gives none).</p>"]
    rows = []
    for p in plans:
        a, cap = _alone(p), _cap(p)
        su = num(p.get("speedup_vs_best_single"))
        ref = [_reference(cap, i) for i in range(3)]
        default_task = ((p.summary.get("limits") or {}).get("base_b") == [0.5, 0.0]
                        and (p.summary.get("limits") or {}).get("locus") == "s")
        rows.append([p.path.name, "none" if cap == 0 else f"{cap:g} m/s",
                     _shown(num(p.get("duration_s")), ref[0], default_task), _shown(a["a"], ref[1], default_task),
                     _shown(a["b"], ref[2], default_task), "-" if su is None else f"{su:.3f}", status_cell(p)])
    if rows:
        out.append(table(["Plan", "Speed cap", "Pair", "A alone", "B alone", "Speed-up (best single / pair)",
                          "Verification"], rows))
    for folder in sweeps:
        out.append(_sweep_block(folder))
    out.append(f'<p class="cite">The thesis compares knot-level plans on a fixed time law instead '
               f"({esc(THESIS_READING)}); Table 3.2 below keeps that comparison.</p>")
    return "\n".join(out)


def _sweep_block(folder: Path) -> str:
    try:
        s: Dict[str, Any] = read_json(folder / "summary.json")
    except (OSError, ValueError) as e:
        return f'<div class="notice">{esc(folder)}: unreadable summary.json ({esc(e)})</div>'
    grid = s.get("grid") or {}
    nx, ny = len(grid.get("base_x_m") or []), len(grid.get("base_y_m") or []) or 1
    best, ref = s.get("best_speedup") or {}, s.get("reference") or {}
    text = (f"<p><b>Placement study</b> (<code>{esc(folder.name)}</code>): {nx} x {ny} positions of B's base"
            f"{'' if len(grid.get('start_m') or []) <= 1 else ', ' + str(len(grid['start_m'])) + ' start points'}; "
            f"{s.get('planned')} of {s.get('cells')} cells planned, {s.get('verified')} verified in every plan, the "
            f"pair faster than the better arm alone in {s.get('pair_faster')}.")
    if best:
        text += (f" Best speed-up {num(best.get('speedup_vs_best_single')):.3f} with B's base at "
                 f"({num(best.get('base_b_x_m')):.3f}, {num(best.get('base_b_y_m')):.3f}) m.")
    if ref and num(ref.get("pair_s")) is not None and num(ref.get("speedup_vs_best_single")) is not None:
        text += (f" At the reference placement: pair {num(ref.get('pair_s')):.4f} s, speed-up "
                 f"{num(ref.get('speedup_vs_best_single')):.3f}.")
    text += f" {esc(fmt(num(s.get('wall_time_s')), 's'))} on {esc(s.get('executor'))}.</p>"
    png = folder / "heatmap.png"
    if png.is_file():
        text += (f'<figure><img src="{data_uri(png)}" alt="coop-sweep heat map" loading="eager"><figcaption><b>Where '
                 "two arms beat one.</b> Left: the speed-up (best single arm / pair; green: the pair faster) over "
                 "robot B's base; right: the pair's minimum time. Grey cells with an x have no pair plan (the "
                 "reason is in sweep.csv), a red square marks a plan that failed its check; the star is the "
                 "reference placement. "
                 f'<span class="file">{esc(folder.name)}/heatmap.png</span></figcaption></figure>')
    return text
