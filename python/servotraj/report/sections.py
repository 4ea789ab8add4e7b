"""The report's sections: the thesis tables beside servotraj's figures, limits and gaps, the figures,
verification, assumptions and the plan folders. Each takes the collected data and returns HTML."""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple

from .. import thesis_tables as tt
from ..assumptions import ASSUMPTIONS
from . import coop_answer
from .collect import Plan, ReportData, coop_pair, mintime_case
from .figures import (
    FIGURES,
    GENERIC,
    UNREPRODUCED_FIGURES,
    case_label,
    figure_facts,
    match_figures,
)
from .html import Raw, data_uri, esc, missing_notice, same_mark, status_cell, table
from .numbers import belt_limit_s, fmt, num, percent, seconds

__all__ = ["section_glance", "section_tables", "section_limits", "section_figures", "section_verification",
           "section_assumptions", "section_plans", "card_source"]


def section_tables(data: ReportData) -> str:
    """The thesis tables with servotraj's figures beside them."""
    parts = ["<h2 id=\"tables\">Thesis tables, side by side</h2>",
             "<p>Each table is transcribed from the thesis (values as printed, then in SI units) with the figure "
             "servotraj used or obtained beside it. Where servotraj's figure differs, the last column says so; "
             "the reasons are under <a href=\"#assumptions\">Assumptions</a>.</p>"]
    parts.append(_table_2_1(data))
    parts.append(_table_3_1(data))
    parts.append(_table_3_2(data))
    parts.append(_table_4_1(data))
    parts.append(_table_4_2(data))
    parts.append(_table_4_3(data))
    return "\n".join(parts)


def _cite(table: tt.Table) -> str:
    return f'<p class="cite">Source: {esc(table.cite())}.</p>'


def _table_2_1(data: ReportData) -> str:
    t = tt.TABLE_2_1
    plan = data.first("belt")
    out = [f"<h3>Table {t.number}: {esc(t.title)}</h3>", _cite(t)]
    params = (plan.get("params", default={}) if plan else {}) or {}
    rows = []
    for r in t.rows:
        ours = num(params.get(r.key))
        if r.key == "gamma" and ours is not None:
            # servotraj configures the pole location by its magnitude: poles at s = -gamma.
            same = abs(abs(ours) - abs(r.value)) < 1e-9
            verdict = "same (poles at s = -130)" if same else same_mark(abs(r.value), abs(ours))
        else:
            verdict = same_mark(r.value, ours)
        rows.append([f"{r.label} ({r.symbol})", r.printed, fmt(r.value, r.unit), fmt(ours, r.unit), verdict])
    for key, unit, label in (("JM", "kg m^2", "Motor inertia"), ("JL", "kg m^2", "Load inertia"),
                             ("sample_time", "s", "Servo sampling time")):
        if key in params:
            given = "125 us (text, section 2.5)" if key == "sample_time" else "not given"
            rows.append([(("sub"), f"{label} ({key})"), given, "-", fmt(params.get(key), unit), "servotraj's choice"
                         if key != "sample_time" else same_mark(125e-6, num(params.get(key)))])
    out.append(table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    if plan is None:
        out.append(missing_notice(data, "belt", "belt-drive"))
    return "\n".join(out)


def _coop_robot(plan: Optional[Plan], name: str) -> Dict[str, Any]:
    if plan is None:
        return {}
    robots = plan.summary.get("robots")
    if isinstance(robots, Mapping) and isinstance(robots.get(name), Mapping):
        return dict(robots[name])
    return {}


def _table_3_1(data: ReportData) -> str:
    t = tt.TABLE_3_1
    plan = data.first("coop")
    out = [f"<h3>Table {t.number}: {esc(t.title)}</h3>", _cite(t)]
    radius = num(plan.get("radius", "radius_m")) if plan else None
    if plan is not None and radius is None and str(plan.get("locus", default="")).lower() == "s":
        radius = num(_locus_geometry("s").get("radius"))  # the built-in S, measured
    ra, rb = _coop_robot(plan, "a"), _coop_robot(plan, "b")
    vmax = num(plan.get("vmax", "vmax_m_s")) if plan else None
    amax = num(plan.get("amax", "amax_m_s2")) if plan else None
    rows = []
    for r in t.rows:
        ours: Optional[float] = None
        shown = "-"
        if r.key == "radius":
            ours = radius
            shown = fmt(ours, "m")
        elif r.key in ("vmax", "amax"):
            lin = vmax if r.key == "vmax" else amax
            unit = "m/s" if r.key == "vmax" else "m/s^2"
            if lin is not None:
                r_eff = radius if radius is not None else None
                ours = lin / r_eff if r_eff else None
                at = f" = {fmt(ours, r.unit)} at r = {fmt(r_eff, 'm')}" if ours is not None else ""
                shown = fmt(lin, unit) + at
        elif r.key == "joint_accel_limit":
            fa, fb = num(ra.get("joint_accel_limit")), num(rb.get("joint_accel_limit"))
            ours = fa if fa is not None and (fb is None or fa == fb) else None
            shown = fmt(fa, r.unit) if fa == fb else f"A {fmt(fa, r.unit)}, B {fmt(fb, r.unit)}"
        elif r.key in ("segment_time", "sample_time"):
            ours = num(plan.get(r.key, f"{r.key}_s")) if plan else None
            shown = fmt(ours, "s")
        elif r.key.startswith("links_"):
            robot = ra if r.key[6] == "a" else rb
            links = robot.get("links")
            i = 0 if r.key.endswith("l2") else 1
            if isinstance(links, (list, tuple)) and len(links) == 2:
                ours = num(links[i])
            shown = fmt(ours, "m")
        rows.append([f"{r.label} ({r.symbol})", r.printed, fmt(r.value, r.unit), shown, same_mark(r.value, ours)])
    out.append(table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    if plan is None:
        out.append(missing_notice(data, "coop", "two-arm (coop)"))
    return "\n".join(out)


def _table_3_2(data: ReportData) -> str:
    t = tt.TABLE_3_2
    plan = data.first("coop")
    out = [f"<h3>Table {t.number}: {esc(t.title)}</h3>", _cite(t)]
    rows = []
    criteria = (("Task completion time", "mono_duration_s", "duration_s", "duration_gain", "s", 1.0),
                ("Maximum error in X", "mono_max_err_x_m", "max_err_x_m", "err_x_gain", "mm", 1e3),
                ("Maximum error in Y", "mono_max_err_y_m", "max_err_y_m", "err_y_gain", "mm", 1e3))
    for label, k_mono, k_coop, k_gain, unit, scale in criteria:
        th_mono, th_coop, th_gain = t.row(k_mono), t.row(k_coop), t.row(k_gain)
        if plan is None:
            mono = coop = None
        elif k_coop == "duration_s":
            mono, coop = num(plan.get("mono_duration_s")), num(plan.get("duration_s"))
        else:
            mono, coop = coop_pair(plan, k_coop)
        gain = (mono - coop) if (mono is not None and coop is not None) else None
        rel = (gain / mono) if (gain is not None and mono) else None
        rows.append([label, th_mono.printed, th_coop.printed, th_gain.printed,
                     fmt(mono * scale if mono is not None else None, unit),
                     fmt(coop * scale if coop is not None else None, unit),
                     (fmt(gain * scale, unit) + (f" ({100 * rel:.1f}%)" if rel is not None else ""))
                     if gain is not None else "-"])
    out.append(table(["Criterion", "Thesis: mono-robot", "Thesis: cooperative", "Thesis: improvement",
                       "servotraj: one arm", "servotraj: two arms", "servotraj: improvement"], rows))
    if plan is not None:
        rule = plan.get("mono_duration_rule", "mono_rule")
        extra = []
        if rule:
            extra.append(f"Single-arm rule: {esc(rule)}.")
        alt = plan.get("mono_duration_sampled_rule_s", "mono_duration_sampled_s")
        if num(alt) is not None:
            extra.append(f"At the same true bound on the samples (3f) one arm needs {fmt(alt, 's')}.")
        extra.append("The errors are for trajectories of equal duration, simulated through the saturating servo "
                     "model; the thesis measured its robots. Its 2.38 s cannot follow from Table 3.1's limits "
                     "(the trapezoid alone lasts 2.6815 s).")
        out.append("<p>" + " ".join(extra) + "</p>")
    else:
        out.append(missing_notice(data, "coop", "two-arm (coop)"))
    return "\n".join(out)


def _locus_geometry(kind: str) -> Dict[str, float]:
    """Measured on servotraj's built-in locus: arc radius (S); leg, fillet and angle between legs (V)."""
    try:
        from .. import _core
    except ImportError:  # pragma: no cover - the package needs its extension
        return {}
    if kind == "s":
        loc = _core.make_s_locus()
        radii = {round(s.radius_m, 12) for s in loc.segments if s.kind == _core.SegmentKind.Arc}
        return {"radius": radii.pop()} if len(radii) == 1 else {}
    loc = _core.make_v_locus()
    lines = [s for s in loc.segments if s.kind == _core.SegmentKind.Line]
    arcs = [s for s in loc.segments if s.kind == _core.SegmentKind.Arc]
    out: Dict[str, float] = {}
    if len(lines) == 2 and len(arcs) == 1:
        out["leg_m"] = lines[0].length_m
        out["fillet_m"] = arcs[0].radius_m
        out["angle_rad"] = math.pi - abs(arcs[0].sweep_rad)
    return out


def _table_4_1(data: ReportData) -> str:
    t = tt.TABLE_4_1
    plan = data.mintime("s", 2)
    geo = _locus_geometry("s")
    out = [f"<h3>Table {t.number}: {esc(t.title)}</h3>", _cite(t)]
    rows = []
    for r in t.rows:
        if r.key == "radius":
            ours = num(geo.get("radius"))
        else:
            ours = num(plan.get(r.key)) if plan else None
        rows.append([f"{r.label} ({r.symbol})", r.printed, fmt(r.value, r.unit), fmt(ours, r.unit),
                     same_mark(r.value, ours)])
    out.append(table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    out.append("<p>servotraj reads the maximum cooperative acceleration as each robot's per-axis limit, and the "
               "2 ms 'segmentation time' as the sample time. The radius is measured on the built-in S locus.</p>")
    if plan is None:
        out.append(missing_notice(data, "mintime", "two-robot S (mintime)"))
    return "\n".join(out)


def _table_4_2(data: ReportData) -> str:
    t = tt.TABLE_4_2
    plan = data.mintime("v", 2)
    geo = _locus_geometry("v")
    out = [f"<h3>Table {t.number}: {esc(t.title)}</h3>", _cite(t)]
    rows = []
    for r in t.rows:
        ours = num(geo.get(r.key)) if r.key in ("leg_m", "fillet_m", "angle_rad") else (
            num(plan.get(r.key)) if plan else None)
        verdict = same_mark(r.value, ours)
        if r.key == "leg_m" and ours is not None and verdict != "same":
            verdict = "straight part after filleting" if ours < r.value else verdict
        rows.append([r.label, r.printed, fmt(r.value, r.unit), fmt(ours, r.unit), verdict])
    out.append(table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    out.append("<p>Leg, fillet and angle are measured on the built-in V locus.</p>")
    if plan is None:
        out.append(missing_notice(data, "mintime", "two-robot V (mintime)",
                            "servotraj mintime --locus v --amax 0.5 --robots 2 --out DIR/mintime/v2"))
    return "\n".join(out)


def _table_4_3(data: ReportData) -> str:
    t = tt.TABLE_4_3
    out = [f"<h3>Table {t.number}: {esc(t.title)}</h3>", _cite(t)]
    rows = []
    any_plan = False
    for r in t.rows:
        locus, robots = r.key[0], int(r.key[1])
        amax = 1.0 if locus == "s" else 0.5
        limit = tt.limit_for(locus, robots, amax)
        plan, literal = data.mintime(locus, robots), data.mintime(locus, robots, thesis_variant=True)
        any_plan = any_plan or plan is not None
        ours = num(plan.get("duration_s")) if plan else None
        lit = num(literal.get("duration_s")) if literal else None
        rows.append([r.label, f"{r.printed} s", fmt(limit, "s", 5),
                     f"{r.value / limit:.4f}" if limit else "-",
                     seconds(ours), f"{ours / limit:.4f}" if (ours and limit) else "-",
                     seconds(lit), f"{lit / limit:.4f}" if (lit and limit) else "-",
                     status_cell(plan)])
    out.append(table(["Case", "Thesis", "Physical limit", "Thesis / limit", "servotraj", "servotraj / limit",
                       "thesis rules (literal)", "literal / limit", "servotraj plan"], rows))
    out.append("<p>A ratio below 1 means faster than physically possible under the stated limits: the thesis's S "
               "figures (0.97) cannot have met them on the sampled trajectory. servotraj meets its limits on every "
               "sample (checked independently); ratios just below 1 are expected, because the sampled problem is "
               "about one sample shorter than the continuous one.</p>")
    if not any_plan:
        out.append(missing_notice(data, "mintime", "Cartesian (mintime)"))
    return "\n".join(out)


def section_limits(data: ReportData) -> str:
    """Each plan's duration against its physical limit, and the gap."""
    out = ["<h2 id=\"limits\">Physical limits and optimality gaps</h2>",
           "<p>The physical limit is the shortest time any planner could take under the same limits while following "
           "the path exactly (docs/assumptions.md gives those of Chapter 4, measured by two independent methods). "
           "The gap is how much longer servotraj's plan is.</p>"]
    rows = []
    belt = data.first("belt")
    if belt is not None:
        params = belt.get("params", default={}) or {}
        d = num(belt.get("distance", "distance_rad"))
        vmax, amax = num(params.get("vmax")), num(params.get("amax"))
        dur = num(belt.get("duration_s"))
        lim = belt_limit_s(d, vmax, amax) if None not in (d, vmax, amax) else None
        gap = (dur / lim - 1) if (dur is not None and lim) else None
        rows.append(["Belt: rest-to-rest move" + (f" of {fmt(d, 'rad')}" if d is not None else ""),
                     "closed-form trapezoid / triangle", fmt(dur, "s", 6), fmt(lim, "s", 6), percent(gap),
                     status_cell(belt)])
    coop = data.first("coop")
    if coop is not None:
        dur, mono = num(coop.get("duration_s")), num(coop.get("mono_duration_s"))
        law = num(coop.get("time_law_s", "trapezoid_duration_s"))
        rows.append(["Two arms: cooperative task (a lead-in segment, then whole segments of T)",
                     "the trapezoidal time law" if law else "-", fmt(dur, "s"),
                     fmt(law, "s"), percent((dur / law - 1) if (dur and law) else None), status_cell(coop)])
        rows.append([("sub", "One arm alone, knot-level f with the same quartic"), "single-arm baseline",
                     fmt(mono, "s"), "-", "-", ""])
        sampled = num(coop.get("mono_duration_sampled_rule_s"))
        if sampled is not None:
            rows.append([("sub", "One arm alone, 3f on the samples"), "forward and backward passes",
                         fmt(sampled, "s"), "-", "-", ""])
    for p in data.plans.get("mintime", []):
        locus, robots, variant = mintime_case(p)
        dur = num(p.get("duration_s"))
        amax = num(p.get("amax"))
        lim = num(p.get("limit_s"))
        if lim is None and amax is not None:
            lim = tt.limit_for(locus, robots, amax)
        gap = num(p.get("optimality_gap"))
        if gap is None and dur is not None and lim:
            gap = dur / lim - 1
        label = f"Cartesian: {locus.upper()}, {robots} robot{'s' if robots != 1 else ''}" + (
            ", thesis rules" if variant == "thesis" else "") + (f", amax {fmt(amax, 'm/s^2')}" if amax else "")
        source = "exact time-optimal solver (certificate)" if num(p.get("limit_s")) is not None else \
            "docs/assumptions.md reference"
        rows.append([label, f"{source}, per-axis box {'2 amax' if robots == 2 else 'amax'}", seconds(dur),
                     fmt(lim, "s", 5),
                     percent(gap), status_cell(p)])
    if rows:
        out.append(table(["Case", "Limit from", "servotraj", "Physical limit", "Gap", "Verification"], rows))
    else:
        out.append('<div class="notice">No plans found, so there is nothing to compare with the limits.</div>')
    return "\n".join(out)


def card_source(data: ReportData, plan: Plan, tag: str = "p") -> str:
    """The line naming the folder a summary card's figures come from, below the report's source folder
    (every card has one: a card of a new planner should too)."""
    try:
        rel = plan.path.resolve().relative_to(data.source.resolve()).as_posix()
    except ValueError:
        rel = str(plan.path)
    return f'<{tag} class="file">from {esc(rel or ".")}/</{tag}>'


def section_glance(data: ReportData) -> str:
    """The page's summary: what was planned and how it compares, in a few lines."""
    out = ["<h2 id=\"glance\">At a glance</h2>", '<div class="cards">']
    belt = data.first("belt")
    if belt is None:
        out.append('<div class="card"><h3>Belt drive (Ch. 2)</h3><p class="na">no plan found</p></div>')
    else:
        comp, unc = belt.get("compensated", default={}) or {}, belt.get("uncompensated", default={}) or {}
        vib_key = next((k for k in comp if "vibration" in k), None)
        settle_key = next((k for k in comp if "settl" in k), None)
        d = belt.get("distance_rad", "distance")
        lines = [f'<div class="big">{esc(fmt(belt.get("duration_s"), "s"))}</div><p>minimum-time move'
                 f'{" of " + esc(fmt(d, "rad")) if num(d) is not None else ""}, compensated for the belt</p>']
        if vib_key:
            lines.append(f"<p>residual vibration (peak to peak): {esc(fmt(comp.get(vib_key), 'rad', 2))} compensated, "
                         f"{esc(fmt(unc.get(vib_key), 'rad', 2))} without</p>")
        if settle_key:
            ms = lambda v: "not settled" if num(v) is None else fmt(num(v) * 1e3, "ms")  # noqa: E731
            lines.append(f"<p>settling after the reference ends: {esc(ms(comp.get(settle_key)))} compensated, "
                         f"{esc(ms(unc.get(settle_key)))} without</p>")
        out.append(f'<div class="card"><h3>Belt drive (Ch. 2)</h3>{"".join(lines)}<p>{status_cell(belt)}</p>'
                   f'{card_source(data, belt)}</div>')
    coop = data.first("coop")
    answer = coop_answer.glance_card(data, coop)
    if answer is not None:  # the min-time answer first, the thesis's time-law reading inside it
        out.append(answer)
    elif coop is None:
        out.append('<div class="card"><h3>Two arms (Ch. 3)</h3><p class="na">no plan found</p></div>')
    else:
        dur, mono = num(coop.get("duration_s")), num(coop.get("mono_duration_s"))
        gain = f" ({100 * (mono - dur) / mono:.1f}% faster)" if (dur and mono) else ""
        sampled = num(coop.get("mono_duration_sampled_rule_s"))
        rule2 = (f"<p>Held to the true bound 3f on the samples instead, one arm needs {esc(fmt(sampled, 's'))}"
                 f"{' (faster than the pair: the gain depends on the rule)' if sampled and dur and sampled < dur else ''}"  # noqa: E501
                 f".</p>") if sampled else ""
        ex = coop_pair(coop, "max_err_x_m")
        err = (f"<p>Equal-time path error in X: {esc(fmt(ex[1] * 1e3, 'mm'))} with two arms, "
               f"{esc(fmt(ex[0] * 1e3, 'mm'))} with one.</p>") if None not in ex else ""
        out.append(f'<div class="card"><h3>Two arms (Ch. 3)</h3><div class="big">{esc(fmt(dur, "s"))}</div>'
                   f"<p>cooperative, against {esc(fmt(mono, 's'))} for one arm alone at the same knot-level bound"
                   f"{esc(gain)}.</p>{rule2}{err}<p>{status_cell(coop)}</p>{card_source(data, coop)}</div>")
    mt = data.plans.get("mintime", [])
    if not mt:
        out.append('<div class="card"><h3>Two Cartesian robots (Ch. 4)</h3><p class="na">no plan found</p></div>')
    else:
        lines = []
        for p in mt:
            locus, robots, variant = mintime_case(p)
            if variant == "thesis":
                continue
            dur = num(p.get("duration_s"))
            lim = num(p.get("limit_s")) or (tt.limit_for(locus, robots, num(p.get("amax")) or -1))
            ratio = f", {dur / lim:.4f} of the limit" if (dur and lim) else ""
            lines.append(f"<p>{esc(locus.upper())}, {robots} robot{'s' if robots != 1 else ''}: "
                         f"<b>{esc(seconds(dur))}</b>{esc(ratio)} {status_cell(p)}<br>"
                         f"{card_source(data, p, 'span')}</p>")
        out.append(f'<div class="card"><h3>Cartesian robots (Ch. 4)</h3>{"".join(lines)}</div>')
    out.append("</div>")
    out.append(coop_answer.section(data))
    if data.problems:
        out.append('<div class="notice">Some folders could not be read: ' + "; ".join(esc(p) for p in data.problems)
                   + "</div>")
    return "\n".join(out)


def _img(path: Path, alt: str, embed: bool, rel_to: Optional[Path], files: Optional[Dict[Path, str]] = None) -> str:
    """An image: the copy beside the page when there is one, else a data URI (``embed``) or a relative path."""
    if files and Path(path) in files:
        src = esc(files[Path(path)])
    elif embed:
        src = data_uri(path)
    else:
        src = esc(Path(path).resolve().relative_to(rel_to.resolve()).as_posix() if rel_to else Path(path).as_posix())
    return f'<img src="{src}" alt="{esc(alt)}" loading="eager">'


def section_figures(data: ReportData, embed: bool, rel_to: Optional[Path]) -> str:
    """The plots, each beside the thesis figure it answers and captioned with what to look at."""
    matched, leftover = match_figures(data)
    by_chapter: Dict[str, List[str]] = {"2": [], "3": [], "4": []}
    for spec, plan, img in matched:
        figs = "Figs." if len(spec.numbers) > 1 else "Fig."
        by_chapter[spec.chapter].append(
            f"<figure>{_img(img, f'{figs} {spec.number}', embed, rel_to, data.files)}<figcaption><b>Like thesis {figs} "
            f"{esc(spec.number)}: {esc(spec.title)}.</b> {esc(spec.look_at)} {esc(figure_facts(spec, plan))} "
            f'<span class="file">{esc(plan.path.name)}/{esc(img.name)}</span></figcaption></figure>')
    anims: Dict[str, List[str]] = {"3": [], "4": []}
    for folder, gif in data.animations.items():
        plan = next((p for ps in data.plans.values() for p in ps if str(p.path) == folder), None)
        if plan is None:
            continue
        if plan.planner == "coop":
            cap = ("<b>Animation: the two arms drawing the S.</b> Robot A (blue) and robot B (red, mirrored) move "
                   "their end effectors so that the relative motion (green, right) traces the locus. Look at how "
                   "the work is shared: neither arm draws the S alone.")
            ch = "3"
        else:
            locus, robots, _ = mintime_case(plan)
            cap = (f"<b>Animation: {robots} Cartesian robot{'s' if robots != 1 else ''} drawing the "
                   f"{esc(locus.upper())}.</b> Robot A carries the tool (triangle), robot B the workpiece (plate); "
                   "the ink on the plate is the relative path (right, in the locus frame). Look at the plate moving "
                   "against the tool: each robot covers about half of the path.")
            ch = "4"
        anims[ch].append(f"<figure>{_img(gif, 'animation', embed, rel_to, data.files)}<figcaption>{cap} "
                         f'<span class="file">{esc(gif.name)}</span></figcaption></figure>')
    out = ["<h2 id=\"figures\">Figures</h2>",
           "<p>Each plot is servotraj's counterpart of a thesis figure, with a caption saying what to look at. "
           "servotraj has no hardware: where the thesis shows an experiment, servotraj shows its simulation. "
           "Positions are in metres in every plot and animation (path errors in mm).</p>"]
    titles = {"2": ("belt", "Belt drive (Ch. 2): Figs. 2.10-2.12", "belt-drive"),
              "3": ("coop", "Two articulated arms (Ch. 3): Figs. 3.9-3.15", "two-arm (coop)"),
              "4": ("mintime", "Two Cartesian robots (Ch. 4): Figs. 4.7-4.14", "Cartesian (mintime)")}
    for ch, (planner, title, what) in titles.items():
        out.append(f"<h3>{esc(title)}</h3>")
        if not data.plans.get(planner):
            out.append(missing_notice(data, planner, what))
            continue
        wanted = sorted({n for s in FIGURES if s.chapter == ch for n in s.numbers},
                        key=lambda n: int(n.split(".")[1]))
        found = {n for s, _, _ in matched for n in s.numbers}
        absent = [n for n in wanted if n not in found]
        out.extend(anims.get(ch, []))
        out.extend(by_chapter[ch])
        if ch == "4":
            out.extend(_jerk_figures(data, embed, rel_to))
        notes = [f"Fig. {n}: {esc(why)}" for n, why in UNREPRODUCED_FIGURES if n.startswith(ch + ".")]
        if absent:
            notes.append("No plot was found for Fig. " + ", ".join(absent) + " in the plan folders.")
        if notes:
            out.append('<p class="cite">' + " ".join(notes) + "</p>")
    if leftover:
        # Plots of the other cases (single-robot views, the thesis's literal variant...): all there, folded.
        out.append("<h3>Every other plot</h3>")
        by_plan: Dict[str, List[Tuple[Plan, Path]]] = {}
        for plan, img in leftover:
            by_plan.setdefault(str(plan.path), []).append((plan, img))
        for items in by_plan.values():
            plan = items[0][0]
            out.append(f"<details><summary>{esc(plan.planner)}: {esc(case_label(plan))} ({len(items)} plot"
                       f"{'s' if len(items) != 1 else ''})</summary>")
            for _, img in items:
                out.append(f"<figure>{_img(img, img.stem, embed, rel_to, data.files)}<figcaption><b>"
                           f"{esc(img.stem.replace('_', ' '))}</b> {esc(figure_facts(GENERIC[plan.planner], plan))} "
                           f"<span class=\"file\">{esc(plan.path.name)}/{esc(img.name)}</span></figcaption></figure>")
            out.append("</details>")
    return "\n".join(out)


def _jerk_figures(data: ReportData, embed: bool, rel_to: Optional[Path]) -> List[str]:
    """The acceleration-and-jerk figures (issue 13, the thesis's future work 5.3.3 (1)), beside Figs. 4.7-4.14."""
    out = []
    for png, unlimited, limited in data.jerk_figures:
        lim = limited.summary.get("limits", {})
        out.append(
            f"<figure>{_img(png, 'acceleration and jerk', embed, rel_to, data.files)}<figcaption><b>Acceleration and "
            f"jerk against time, without and with a jerk limit</b> (the thesis's future work 5.3.3 (1)). Without "
            f"the limit ({esc(unlimited.path.name)}) the bang-bang acceleration flips within one sample, so the "
            f"jerk shows as needles of about 2 amax / T; with {esc(str(lim.get('jerk')))} m/s^3 per axis "
            f"({esc(limited.path.name)}) it ramps, and the plan takes "
            f"{fmt(num(limited.summary.get('duration_s')), 's')} against "
            f"{fmt(num(unlimited.summary.get('duration_s')), 's')}. Acceleration and jerk are the samples' "
            f"second and third differences, as verify checks them.</figcaption></figure>")
    return out


def section_verification(data: ReportData) -> str:
    """Every plan's independent checks."""
    out = ["<h2 id=\"verification\">Independent verification</h2>",
           "<p>Every plan is re-read from its folder and checked against the limits recorded with it, by code that "
           "shares nothing with the planners (<code>servotraj verify DIR</code>). A servo runs the sampled plan, so "
           "the limits are checked on the samples.</p>"]
    plans = [p for ps in data.plans.values() for p in ps]
    if not plans:
        out.append('<div class="notice">No plans found.</div>')
    for p in plans:
        # Folded when every check holds; a plan that fails (or could not be checked) is shown open.
        label = esc(case_label(p)) if p.planner == "mintime" else esc(p.path.name)
        out.append(f"<details{'' if p.verified else ' open'}><summary><b>{esc(p.planner)}</b>: {label} "
                   f"{status_cell(p)}</summary><p class=\"file\">{esc(p.path)}</p>")
        if p.verify_error:
            out.append(f'<p class="cite">Verification could not run: {esc(p.verify_error)}</p>')
        if p.checks:
            out.append(table(["Check", "Measured", "Bound", "Holds"],
                              [[c.name, f"{c.value:.6g}", f"{c.bound:.6g}",
                                Raw('<span class="ok">yes</span>' if c.ok else '<span class="bad">NO</span>')]
                               for c in p.checks]))
        out.append("</details>")
    return "\n".join(out)


def _plan_values(data: ReportData) -> Dict[str, str]:
    """The values each decision took in this run, for the assumptions table."""
    vals: Dict[str, str] = {}
    belt = data.first("belt")
    if belt:
        params = belt.get("params", default={}) or {}
        vals["Belt inertias JM, JL"] = f"JM = {fmt(params.get('JM'), 'kg m^2')}, JL = {fmt(params.get('JL'), 'kg m^2')}"
        vals["Compensator filter H(s)"] = f"gamma = {fmt(params.get('gamma'))}"
        d = belt.get("distance", "distance_rad")
        if d is not None:
            vals["Belt demo move"] = f"distance {fmt(d, 'rad')}"
    coop = data.first("coop")
    if coop:
        kp, kv = coop.get("kp", "Kp"), coop.get("kv", "Kv")
        if kp is not None or kv is not None:
            vals["Arm servo gains"] = f"kp = {fmt(kp)}, kv = {fmt(kv)}"
        ra, rb = _coop_robot(coop, "a"), _coop_robot(coop, "b")
        if ra or rb:
            vals["Placement of the arms"] = (f"A base {fmt(ra.get('base'), 'm')}, B base {fmt(rb.get('base'), 'm')}"
                                             f"{' (mirrored)' if rb.get('mirrored') else ''}; start "
                                             f"{fmt(coop.get('start'), 'm')}")
        shortlisting = coop.get("shortlisting", "allowance")
        if shortlisting is not None:
            vals["Shortlisting (3.16)"] = fmt(shortlisting)
    for p in data.plans.get("mintime", []):
        v = p.summary.get("variant")
        if v:
            vals.setdefault("Minimum-time planner (Ch. 4)", "")
            vals["Minimum-time planner (Ch. 4)"] = ", ".join(sorted(set(
                filter(None, vals["Minimum-time planner (Ch. 4)"].split(", ") + [f"variant {v}"]))))
    return vals


def section_assumptions(data: ReportData) -> str:
    """servotraj's decisions where the thesis is silent, with the values this run used."""
    vals = _plan_values(data)
    out = ["<h2 id=\"assumptions\">Assumptions: servotraj's decisions where the thesis is silent</h2>",
           "<p>From docs/assumptions.md: parameters the thesis does not give, places where its text is ambiguous or "
           "damaged, and what prototypes measured. The last column shows the value this run used, where a plan "
           "records it.</p>"]
    rows = [[f"Ch. {a.chapter}", a.topic, a.thesis, a.decision, vals.get(a.topic, "")] for a in ASSUMPTIONS]
    out.append(table(["Chapter", "Topic", "The thesis", "servotraj's decision", "This run"], rows, numeric_from=99))
    return "\n".join(out)


def section_plans(data: ReportData) -> str:
    """The plan folders read, with their files."""
    out = ["<h2 id=\"plans\">Plan folders</h2>",
           f"<p>Read from <code>{esc(data.source.resolve())}</code>. Each folder holds trajectory.csv (the sampled "
           "plan), summary.json (shown below) and the plots.</p>"]
    for p in (p for ps in data.plans.values() for p in ps):
        out.append(f"<details><summary>{esc(p.planner)}: {esc(p.path)}</summary><pre>"
                   f"{esc(json.dumps(p.summary, indent=2))}</pre></details>")
    return "\n".join(out)
