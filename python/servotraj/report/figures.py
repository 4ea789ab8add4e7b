"""The thesis figures servotraj reproduces, which plot of which plan answers each, and what to look at."""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import List, Mapping, Tuple

from .collect import PLANNERS, Plan, ReportData, coop_pair, mintime_case
from .numbers import fmt, num, seconds

__all__ = ["FigureSpec", "FIGURES", "UNREPRODUCED_FIGURES", "figure_facts", "match_figures", "plans_for", "case_label",
           "GENERIC"]


@dataclass(frozen=True)
class FigureSpec:
    """A thesis figure that a servotraj plot reproduces, and what the reader should look at."""

    number: str  #: thesis figure number, e.g. "2.10", or several: "3.9, 3.10"
    planner: str  #: which planner's folder holds the plot
    case: str  #: for mintime, "<locus><robots>" (e.g. "s2"); "" otherwise
    keywords: Tuple[str, ...]  #: a plot whose file name contains one of these (or the number) matches
    title: str  #: the thesis's caption
    look_at: str  #: the caption servotraj adds: what to look at

    @property
    def numbers(self) -> Tuple[str, ...]:
        """Each thesis figure number this plot stands for."""
        return tuple(n.strip() for n in self.number.split(","))

    @property
    def chapter(self) -> str:
        """The thesis chapter, "2", "3" or "4"."""
        return self.numbers[0].split(".")[0]


#: The thesis figures servotraj reproduces, in the thesis's order.
FIGURES: Tuple[FigureSpec, ...] = (
    FigureSpec("2.10", "belt", "", ("motor",), "Simulation and experiment results of belt driven machine",
               "Motor angle, velocity and acceleration, compensated and uncompensated, against the reference. "
               "Look at the velocity: compensated, the motor reaches vmax and stops soon after the reference "
               "ends; uncompensated, the slow position loop lags and never reaches vmax. The velocity spike at "
               "the acceleration switches (the 'spiky phenomenon' of section 2.3) is too small to see at this "
               "scale with these parameters; the summary measures it."),
    FigureSpec("2.11", "belt", "", ("load_error", "error"), "Comparison of load position error",
               "Load angle minus target from just before the reference ends (dashed), on a symmetric log scale, "
               "with the settling tolerance dotted. Look at how it reaches zero: compensated it settles quickly, "
               "uncompensated it creeps in; neither overshoots nor rings."),
    FigureSpec("2.12", "belt", "", ("tracking", "load"), "Simulation results of load tracking",
               "Top: the reference, the compensated input u (it runs ahead of the reference: the inverse of the "
               "belt dynamics) and the load with and without compensation. Bottom: load minus reference. Look "
               "at the lag: compensated it is the constant lag of H(s) = 130^4/(s+130)^4, 4 vmax/gamma; "
               "uncompensated it is larger and lasts longer."),
    FigureSpec("3.9, 3.10", "coop", "", ("joints",), "Coarse level input trajectory prior to interpolation; fine "
               "level input trajectory after interpolation",
               "Joint angles of both arms at segment level (T = 0.1 s, the knots the state-tree search chose) and "
               "after the quartic interpolation (3.17-3.25) at Ts = 2 ms. Look at the sharing: both arms move, "
               "with similar peak joint speeds (objective 3.8), and every joint starts and ends at rest."),
    FigureSpec("3.9", "coop", "", ("coarse", "knot"), "Coarse level input trajectory prior to interpolation",
               "Joint trajectories of both arms at segment level (T = 0.1 s), as the state-tree search chose "
               "them. Look at the sharing: both arms move, with similar peak joint speeds (objective 3.8)."),
    FigureSpec("3.10", "coop", "", ("fine", "input"), "Fine level input trajectory after interpolation",
               "The same after the quartic interpolation (3.17-3.25) at Ts = 2 ms. Look at the joint "
               "accelerations: they stay within 3f, the bound the quartic guarantees."),
    FigureSpec("3.12", "coop", "", ("accel", "servo", "simulat", "output"), "Simulation results with two robot output "
               "trajectories",
               "Sampled joint accelerations of both arms' input at Ts, with the knot-level bound f dotted and 3f "
               "dashed (the thesis plots the simulated servo output against its limit). Look at the peaks: they "
               "reach 3f, the bound the quartic guarantees, and never pass it."),
    FigureSpec("3.13", "coop", "", ("locus", "cooperative", "objective", "relative"), "Objective and cooperative "
               "trajectories of simulation and experiment",
               "Left and middle: the relative position of the two end effectors, simulated through the servo "
               "model, against the objective S, in time and in the work space. Right: one arm alone on the same "
               "time law. Look at how closely the pair follows the S, and how far one arm strays."),
    FigureSpec("3.14", "coop", "", ("mono", "single"), "Minimum time mono robot trajectory",
               "One arm (robot A) alone along the same locus at minimum time, under three rules: knot-level f "
               "with the same quartic as the cooperative plan (the thesis's discipline), 3f on the samples "
               "(forward and backward passes), and Appendix E taken literally. Look at the bottom row: the "
               "literal Appendix E spikes far above 3f at the arc junction; the other two stay within it."),
    FigureSpec("3.15", "coop", "", ("err",), "Comparison of simulation error in workspace",
               "Simulated path error in X and Y, one arm against two, for trajectories of the same duration "
               "through a servo that saturates at f. Look at the size: one arm saturates and leaves the path by "
               "centimetres; the cooperating pair stays within a few millimetres (Table 3.2)."),
    FigureSpec("4.7", "mintime", "s2", ("trajectories", "pva", "axes", "accel"), "Minimum time input cooperative "
               "trajectory of two Cartesian robots for S-shaped locus",
               "Position, velocity and acceleration of each robot's X and Y axes. Look at the acceleration "
               "row: bang-bang, with an axis at its bound of 1 m/s^2 almost everywhere and never beyond it."),
    FigureSpec("4.8", "mintime", "v2", ("trajectories", "pva", "axes", "accel"), "Minimum time input joint space "
               "trajectory of two Cartesian robots for V-shaped locus",
               "The same for the V at 0.5 m/s^2 per axis. Look at the corner: both robots brake for the 0.5 cm "
               "fillet and accelerate out of it."),
    FigureSpec("4.9", "mintime", "s1", ("trajectories", "pva", "axes", "accel"), "Minimum time input trajectory of "
               "single Cartesian robot for S-shaped locus",
               "One robot alone (robot B held still). Look at the same bang-bang accelerations stretched "
               "over a longer time: about sqrt(2) times the two-robot time."),
    FigureSpec("4.10", "mintime", "v1", ("trajectories", "pva", "axes", "accel"), "Minimum time input trajectory "
               "of single Cartesian robot for V-shaped locus",
               "One robot alone along the V. Look at the time against Fig. 4.8's, and at the stop "
               "at the end (rest to rest)."),
    FigureSpec("4.11", "mintime", "s2", ("contribution",), "Cumulative contribution of robot A in cooperative "
               "control of two Cartesian robots for S-shaped locus",
               "Robot A's share of the relative motion so far, against the contribution bounds 0.35-0.65 (4.15), "
               "from the thesis's literal split, which moves within them. The default variant splits every step "
               "50/50 along the chord, so its share is 0.5 throughout and it draws no such plot."),
    FigureSpec("4.12", "mintime", "s2", ("tangential", "velocity", "speed"), "Tangential cooperative velocity "
               "profile for S-shaped locus",
               "Speed along the S (chord per sample). Look at the plateau: along the arcs the speed is held at "
               "the curvature limit that the axis box allows, rippling as the direction of the acceleration "
               "turns; it falls to rest only at the ends."),
    FigureSpec("4.13", "mintime", "v2", ("tangential", "velocity", "speed"), "Tangential and cooperative velocity "
               "profiles for V-shaped locus",
               "Speed along the V (chord per sample). Look at the corner: the speed falls to what the 0.5 cm "
               "fillet allows under the axis limits, then rises again along the second leg."),
    FigureSpec("4.14", "mintime", "v2", ("workspace", "locus", "path"), "V-shaped locus in work space",
               "Robot A's and robot B's end-effector paths in the common frame, and the relative motion they "
               "produce (dashed, drawn from B's start). Look at the sharing: each robot draws half of the V, "
               "and together they draw the whole V with its fillet."),
)

# For the facts under plots that match no thesis figure.
GENERIC = {p: FigureSpec("0.0", p, "", (), "", "") for p in PLANNERS}

#: Thesis figures with no servotraj counterpart, and why.
UNREPRODUCED_FIGURES = (
    ("3.11", "Experiment results of two robot trajectories: servotraj has no robots to run on; Fig. 3.12 "
             "(simulation) stands in."),
)


def _merit(plan: Plan, key: str, unit: str, scale: float = 1.0) -> str:
    comp, unc = plan.summary.get("compensated") or {}, plan.summary.get("uncompensated") or {}
    a, b = num(comp.get(key)), num(unc.get(key))
    if a is None and b is None:
        return ""
    show = lambda v: "not settled" if v is None else fmt(v * scale, unit)  # noqa: E731
    return f"{show(a)} compensated, {show(b)} uncompensated"


def figure_facts(spec: FigureSpec, plan: Plan) -> str:
    """One sentence of this run's numbers to read the plot against (empty when the summary lacks them)."""
    n = spec.numbers[0]
    parts: List[str] = []
    if spec.planner == "belt":
        if n == "2.10":
            spike = _merit(plan, "motor_velocity_spike_rad_s", "rad/s")
            parts.append(f"motor-velocity spike {spike}" if spike else "")
        elif n == "2.11":
            settle = _merit(plan, "settling_time_s", "ms", 1e3)
            vib = _merit(plan, "residual_vibration_rad", "rad")
            parts += [f"settling after the reference ends: {settle}" if settle else "",
                      f"residual vibration (peak to peak): {vib}" if vib else ""]
        elif n == "2.12":
            err = _merit(plan, "max_tracking_error_rad", "rad")
            parts.append(f"largest |load - reference|: {err}" if err else "")
    elif spec.planner == "coop":
        if n in ("3.9", "3.12"):
            acc = plan.get("max_joint_accel")
            if isinstance(acc, Mapping):
                flat = [f"{r}.{j} {fmt(v, 'rad/s^2', 3)}" for r, d in acc.items() if isinstance(d, Mapping)
                        for j, v in d.items()]
                parts.append("largest sampled joint accelerations: " + ", ".join(flat))
        elif n == "3.14":
            single = plan.get("single_arm")
            if isinstance(single, Mapping) and isinstance(single.get("a"), Mapping):
                a = single["a"]
                lit = single.get("thesis_bisection_a") or {}
                parts.append(f"robot A alone needs {fmt(a.get('knot_rule_s'), 's')} at knot-level f and "
                             f"{fmt(a.get('sampled_rule_s'), 's')} at 3f on the samples, against "
                             f"{fmt(plan.get('duration_s'), 's')} for the pair")
                if num(lit.get("max_ratio_to_limit")) is not None:
                    parts.append(f"Appendix E literally: {fmt(lit.get('duration_s'), 's')}, "
                                 f"{100 * float(lit.get('fraction_above_limit') or 0):.1f}% of samples above 3f, up to "
                                 f"{fmt(lit.get('max_ratio_to_limit'), '', 3)}x")
        elif n in ("3.13", "3.15"):
            ex, ey = coop_pair(plan, "max_err_x_m"), coop_pair(plan, "max_err_y_m")
            if None not in ex + ey:
                parts.append(f"largest simulated error: X {fmt(ex[1] * 1e3, 'mm')} with two arms against "
                             f"{fmt(ex[0] * 1e3, 'mm')} with one, Y {fmt(ey[1] * 1e3, 'mm')} against "
                             f"{fmt(ey[0] * 1e3, 'mm')}")
    elif spec.planner == "mintime":
        dur, lim = num(plan.get("duration_s")), num(plan.get("limit_s"))
        if dur is not None:
            parts.append(f"duration {seconds(dur)}" + (f", {dur / lim:.4f} of the physical limit {fmt(lim, 's', 5)}"
                                                          if lim else ""))
        acc = plan.get("max_abs_accel")
        if isinstance(acc, Mapping):
            vals = [num(v) for d in acc.values() for v in (d.values() if isinstance(d, Mapping) else [d])]
            vals = [v for v in vals if v is not None]
            if vals:
                parts.append(f"largest sampled axis acceleration {fmt(max(vals), 'm/s^2', 6)} against amax "
                             f"{fmt(plan.get('amax'), 'm/s^2')}")
        if n == "4.11":
            lo, hi = num(plan.get("contribution_min")), num(plan.get("contribution_max"))
            if lo is not None and hi is not None:
                parts.append(f"robot A's contribution stays within {lo:.3f}-{hi:.3f}")
    text = "; ".join(p for p in parts if p)
    return f"In this run: {text}." if text else ""


def case_label(plan: Plan) -> str:
    """The plan's case as a caption names it."""
    if plan.planner != "mintime":
        return plan.path.name
    locus, robots, variant = mintime_case(plan)
    return f"{locus.upper()}, {robots} robot{'s' if robots != 1 else ''}, {variant} ({plan.path.name})"


def _figure_number_re(number: str) -> re.Pattern:
    a, b = number.split(".")
    return re.compile(rf"(?<![0-9]){a}[_\-.]{b}(?![0-9])")


def match_figures(data: ReportData) -> Tuple[List[Tuple[FigureSpec, Plan, Path]], List[Tuple[Plan, Path]]]:
    """Assign plots to thesis figures: by the figure number in the file name, else by keyword.

    Returns (matched figures in thesis order, plots left over). Every plot is shown once.
    """
    used: set = set()
    covered: set = set()
    matched: List[Tuple[FigureSpec, Plan, Path]] = []
    for spec in FIGURES:
        if set(spec.numbers) <= covered:
            continue
        candidates = plans_for(data, spec)
        hit = None
        for plan in candidates:  # the figure number wins over keywords
            for img in plan.images:
                if img not in used and any(_figure_number_re(n).search(img.stem.lower()) for n in spec.numbers):
                    hit = (plan, img)
                    break
            if hit:
                break
        if hit is None:
            for plan in candidates:
                for img in plan.images:
                    stem = img.stem.lower()
                    numbered = re.search(r"(?<![0-9])[234][_\-.][0-9]{1,2}(?![0-9])", stem)
                    if img not in used and not numbered and any(k in stem for k in spec.keywords):
                        hit = (plan, img)
                        break
                if hit:
                    break
        if hit:
            used.add(hit[1])
            covered.update(spec.numbers)
            matched.append((spec, hit[0], hit[1]))
    leftover = [(p, img) for plans in data.plans.values() for p in plans for img in p.images if img not in used]
    return matched, leftover


def plans_for(data: ReportData, spec: FigureSpec) -> List[Plan]:
    """The plans a figure spec draws from, in the order the page shows them."""
    if spec.planner != "mintime":
        return list(data.plans.get(spec.planner, []))
    locus, robots = spec.case[0], int(spec.case[1])
    # The default variant first; the literal one where the default draws no such plot (Fig. 4.11:
    # the default's split is a constant 0.5, not plotted).
    plans = [data.mintime(locus, robots), data.mintime(locus, robots, thesis_variant=True)]
    return [p for p in plans if p is not None]
