"""The HTML report: what servotraj planned, beside the thesis, and how far from the physical limit.

:func:`write_report` reads the plan folders that ``servotraj demo`` writes (``DIR/belt``,
``DIR/mintime/...``, ``DIR/coop``; any folder below DIR holding a summary.json with a known
``planner`` is found) and writes one self-contained page, ``OUT/report.html``: every image is
embedded as a data URI, so the page can be mailed or archived alone. The animations are also
written beside it as GIF files.

The page holds the thesis tables that servotraj reproduces (2.1, 3.1, 3.2, 4.1-4.3, transcribed
in :mod:`servotraj.thesis_tables`) with servotraj's figures beside them, the physical limits and
optimality gaps, the independent verification of each plan, the decisions servotraj took where the
thesis is silent (:data:`ASSUMPTIONS`), and the plots, each captioned with what to look at. A
planner whose folder is missing gets a notice in its place; the report never fails for that.
"""
from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from .errors import InputError, ServotrajError
from .io import atomic_output, read_json
from . import thesis_tables as tt

__all__ = ["Plan", "ReportData", "FigureSpec", "FIGURES", "UNREPRODUCED_FIGURES", "Assumption", "ASSUMPTIONS", "collect",
           "find_key", "match_figures", "figure_facts", "fmt",
           "render_html", "write_report", "REPORT_FILE", "belt_limit_s", "mintime_case"]

#: File name of the page inside the report folder.
REPORT_FILE = "report.html"

_PLANNERS = ("belt", "coop", "mintime")
_MAX_DEPTH = 3


# ---------------------------------------------------------------------------------------------
# Reading the plan folders


@dataclass
class Plan:
    """One plan folder: where it is, its summary, its plots and the result of re-verifying it."""

    path: Path  #: the folder
    planner: str  #: "belt", "coop" or "mintime"
    summary: Dict[str, Any]  #: summary.json as written
    images: List[Path] = field(default_factory=list)  #: PNG plots in the folder, sorted by name
    verified: Optional[bool] = None  #: True/False after verification; None when it could not run
    checks: List[Any] = field(default_factory=list)  #: the verification checks (servotraj.verify.Check)
    verify_error: str = ""  #: why verification could not run, if it could not

    @property
    def case(self) -> str:
        """A short name: the folder's path below the demo folder."""
        return self.path.name

    def get(self, *names: str, default: Any = None) -> Any:
        """The first of ``names`` found in the summary, searched breadth first through nested tables."""
        return find_key(self.summary, names, default)


def find_key(data: Any, names: Sequence[str], default: Any = None) -> Any:
    """Breadth-first search of nested dicts for the first key in ``names``; ``default`` if absent."""
    queue = [data]
    while queue:
        level, queue = queue, []
        for d in level:
            if not isinstance(d, Mapping):
                continue
            for n in names:
                if n in d:
                    return d[n]
            queue.extend(v for v in d.values() if isinstance(v, Mapping))
    return default


def mintime_case(plan: Plan) -> Tuple[str, int, str]:
    """(locus, robots, variant) of a mintime plan: locus "s", "v" or the file name, variant as recorded."""
    locus = plan.summary.get("locus", "")
    if isinstance(locus, Mapping):  # mintime records loci.locus_spec: {"locus": ..., "fillet_m": ...}
        locus = locus.get("locus", "")
    locus = str(locus or "").strip()
    name = Path(locus).name.lower() if locus else ""
    if name not in ("s", "v"):
        folder = plan.path.name.lower()
        m = re.match(r"^([sv])(?:[_\-]|\d|$)", folder)
        name = m.group(1) if (m and not locus) else (name or folder)
    robots = int(plan.summary.get("robots", 0) or 0)
    variant = str(plan.summary.get("variant", "default"))
    return name, robots, variant


def _walk(root: Path, depth: int) -> Iterable[Path]:
    if depth > _MAX_DEPTH:
        return
    try:
        entries = sorted(root.iterdir())
    except OSError:
        return
    if (root / "summary.json").is_file():
        yield root
    for e in entries:
        if e.is_dir() and not e.name.startswith("."):
            yield from _walk(e, depth + 1)


def _verify(plan: Plan) -> None:
    from .verify import verify_dir

    try:
        report = verify_dir(plan.path)
    except ServotrajError as e:
        plan.verify_error = str(e)
        return
    except ImportError as e:
        plan.verify_error = f"no checker for {plan.planner}: {e}"
        return
    except Exception as e:  # noqa: BLE001 - a checker that crashes must not take the report down
        plan.verify_error = f"the checker failed: {type(e).__name__}: {e}"
        return
    plan.checks = list(report.checks)
    plan.verified = report.ok


@dataclass
class ReportData:
    """Everything the page shows, read from a demo folder."""

    source: Path  #: the folder the plans were read from
    plans: Dict[str, List[Plan]]  #: planner -> its plans, in path order
    problems: List[str] = field(default_factory=list)  #: folders that could not be read, and why
    animations: Dict[str, Path] = field(default_factory=dict)  #: plan folder -> GIF written for it
    page: Optional[Path] = None  #: the written page, once :func:`write_report` wrote it

    def first(self, planner: str) -> Optional[Plan]:
        """The first plan of ``planner``, or None."""
        plans = self.plans.get(planner) or []
        return plans[0] if plans else None

    def mintime(self, locus: str, robots: int, thesis_variant: bool = False) -> Optional[Plan]:
        """The mintime plan for this case: the default variant, or the thesis's literal one."""
        for p in self.plans.get("mintime", []):
            name, n, variant = mintime_case(p)
            if name == locus and n == robots and (variant == "thesis") == thesis_variant:
                return p
        return None


def collect(source: Path | str, verify: bool = True) -> ReportData:
    """Find and read every plan folder below ``source`` (and re-verify each unless ``verify`` is False)."""
    source = Path(source)
    if not source.is_dir():
        raise InputError(f"--from {source}: not a folder (run `servotraj demo --out {source}` first)")
    data = ReportData(source, {p: [] for p in _PLANNERS})
    for folder in _walk(source, 0):
        try:
            summary = read_json(folder / "summary.json")
        except (OSError, ValueError) as e:
            data.problems.append(f"{folder / 'summary.json'}: unreadable ({e})")
            continue
        planner = summary.get("planner") if isinstance(summary, dict) else None
        if planner not in _PLANNERS:
            continue
        plan = Plan(folder, planner, summary, sorted(folder.glob("*.png")))
        if verify:
            _verify(plan)
        data.plans[planner].append(plan)
    return data


# ---------------------------------------------------------------------------------------------
# Figures and what to look at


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
               "Robot A's share of the relative motion so far, against the contribution bound 0.35-0.65 (4.15). "
               "Look at the line: the default variant splits every step 50/50 along the chord, so it is flat at "
               "0.5; the thesis's literal split (under 'Every other plot') moves within the bound."),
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
_GENERIC = {p: FigureSpec("0.0", p, "", (), "", "") for p in _PLANNERS}

#: Thesis figures with no servotraj counterpart, and why.
UNREPRODUCED_FIGURES = (
    ("3.11", "Experiment results of two robot trajectories: servotraj has no robots to run on; Fig. 3.12 "
             "(simulation) stands in."),
)


def _merit(plan: Plan, key: str, unit: str, scale: float = 1.0) -> str:
    comp, unc = plan.summary.get("compensated") or {}, plan.summary.get("uncompensated") or {}
    a, b = _num(comp.get(key)), _num(unc.get(key))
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
                if _num(lit.get("max_ratio_to_limit")) is not None:
                    parts.append(f"Appendix E literally: {fmt(lit.get('duration_s'), 's')}, "
                                 f"{100 * float(lit.get('fraction_above_limit') or 0):.1f}% of samples above 3f, up to "
                                 f"{fmt(lit.get('max_ratio_to_limit'), '', 3)}x")
        elif n in ("3.13", "3.15"):
            ex, ey = _pair(plan, "max_err_x_m"), _pair(plan, "max_err_y_m")
            if None not in ex + ey:
                parts.append(f"largest simulated error: X {fmt(ex[1] * 1e3, 'mm')} with two arms against "
                             f"{fmt(ex[0] * 1e3, 'mm')} with one, Y {fmt(ey[1] * 1e3, 'mm')} against "
                             f"{fmt(ey[0] * 1e3, 'mm')}")
    elif spec.planner == "mintime":
        dur, lim = _num(plan.get("duration_s")), _num(plan.get("limit_s"))
        if dur is not None:
            parts.append(f"duration {_sec(dur)}" + (f", {dur / lim:.4f} of the physical limit {fmt(lim, 's', 5)}"
                                                          if lim else ""))
        acc = plan.get("max_abs_accel")
        if isinstance(acc, Mapping):
            vals = [_num(v) for d in acc.values() for v in (d.values() if isinstance(d, Mapping) else [d])]
            vals = [v for v in vals if v is not None]
            if vals:
                parts.append(f"largest sampled axis acceleration {fmt(max(vals), 'm/s^2', 6)} against amax "
                             f"{fmt(plan.get('amax'), 'm/s^2')}")
        if n == "4.11":
            lo, hi = _num(plan.get("contribution_min")), _num(plan.get("contribution_max"))
            if lo is not None and hi is not None:
                parts.append(f"robot A's contribution stays within {lo:.3f}-{hi:.3f}")
    text = "; ".join(p for p in parts if p)
    return f"In this run: {text}." if text else ""


def _case_label(plan: Plan) -> str:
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
        candidates = _plans_for(data, spec)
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


def _plans_for(data: ReportData, spec: FigureSpec) -> List[Plan]:
    if spec.planner != "mintime":
        return list(data.plans.get(spec.planner, []))
    locus, robots = spec.case[0], int(spec.case[1])
    plan = data.mintime(locus, robots)
    return [plan] if plan else []


# ---------------------------------------------------------------------------------------------
# Assumptions: servotraj's decisions where the thesis is silent or ambiguous (THESIS-NOTES.md)


@dataclass(frozen=True)
class Assumption:
    """A point where the thesis is silent or ambiguous, and what servotraj decided."""

    topic: str  #: what it is about
    chapter: str  #: "2", "3" or "4"
    thesis: str  #: what the thesis gives (or does not)
    decision: str  #: servotraj's choice, and why


#: servotraj's decisions, summarised from THESIS-NOTES.md ("Parameters the thesis does not give",
#: "Known ambiguities" and the prototypes' findings). The report adds the values each plan used.
ASSUMPTIONS: Tuple[Assumption, ...] = (
    Assumption("Belt inertias JM, JL", "2", "Not in Table 2.1.",
               "JM = 1.0e-5 kg m^2 and JL = 2.0e-5 kg m^2: they give the pole structure the analytic solution "
               "(2.16, 2.17) assumes, two real poles (about -79.8 and -14.4 rad/s) and one lightly damped pair "
               "(about 441 Hz, zeta about 0.03)."),
    Assumption("Compensator filter H(s)", "2", "(2.14) writes H = gamma^4/(s - gamma)^4 with gamma = -130.",
               "Four coincident poles at s = -130 rad/s: H(s) = 130^4/(s + 130)^4, configured by gamma = 130."),
    Assumption("Belt demo move", "2", "The move distance is not given.",
               "A rest-to-rest move under Table 2.1's vmax and amax; the distance used is in the belt summary."),
    Assumption("Arm servo gains", "3", "The gains of the second-order model (3.9) are not given.",
               "servotraj chooses Kp and Kv (recorded in the coop summary) and saturates each joint at its "
               "acceleration limit, the thesis's 'limited torque conditions'."),
    Assumption("Placement of the arms", "3", "Base positions, the start point and elbow configuration are not "
               "given.", "Robot B's base 0.50 m from A's, mirrored and facing it; both end effectors start at "
               "(0.25, 0.30) m; both elbows with beta > 0. There one arm alone cannot follow the S within f, two can."),
    Assumption("Cooperative task time", "3", "Table 3.2 reports 2.38 s.",
               "Table 3.1's limits fix the trapezoid at L/vmax + vmax/amax = 2.6815 s, so 2.38 s cannot be "
               "reproduced from them. The search ends when both arms are back at rest within f, allowing a "
               "few extra hold segments."),
    Assumption("Fairness objective (3.8)", "3", "Written Max{Z}; the text means making the two arms' maximum "
               "joint speeds equal.", "Minimise the difference of the two arms' maximum joint speeds, with a "
               "small tie-break on their speeds so that the arms do not drift together and come to rest."),
    Assumption("Shortlisting (3.16)", "3", "d_a = m_a + allowance, not said against what.",
               "A dual-robot candidate stays in the refined space when each joint acceleration is within the "
               "single-robot acceleration at that segment plus the allowance; the allowance is a parameter and "
               "node counts are reported with and without it."),
    Assumption("Start from rest (3.25)", "3", "The quartic makes a segment's start velocity equal its Euler "
               "velocity.", "A lead-in segment with zero net displacement starts the plan from rest."),
    Assumption("Kinematics (3.13, 3.14)", "3", "(3.13) lost a sign in the text; (3.14) uses asin.",
               "P_B(t+1) = P_B(t) + dP_A - dQ in the common frame; the inverse kinematics uses atan2, valid "
               "over the whole workspace."),
    Assumption("Single-arm baseline (App. E)", "3", "The bisection of Appendix E breaks its limits "
               "(no look-ahead).", "A time-optimal forward and backward pass along the path, verified on its "
               "samples; Appendix E's literal method is kept as the thesis variant. Two fair bounds are "
               "reported: knot-level f with the same quartic as the cooperative plan, and the same true bound "
               "on the samples."),
    Assumption("Equal-time single arm (Table 3.2)", "3", "Which arm, and on what trajectory, is not said.",
               "Robot A on the same knots and quartic as the cooperative plan, both simulated through the same "
               "saturating servo."),
    Assumption("Start of the Cartesian robots", "4", "Not given.",
               "Both end effectors start at (0.15, 0.30) m in the common frame, where Fig. 4.7 shows robot A."),
    Assumption("Minimum-time planner (Ch. 4)", "4", "Steps a-w, taken literally, end 2.6-16% above the limit.",
               "By default, when no increment works, step back k samples (k by doubling, then bisection) and "
               "bisect there for the largest increment from which maximum deceleration still gets past the "
               "failure point, guided by the braking curve of an exact time-optimal solver (same durations, far "
               "fewer fold-backs); `--variant thesis` keeps the literal rules."),
    Assumption("Literal steps p), r), u)-w) (Ch. 4)", "4", "Ambiguous in the text.",
               "Step p) counts from the sample where the fold-back pointer was set; r) means q); the stoppage "
               "velocity is amax T per axis (cpp/src/mintime.cpp)."),
    Assumption("Sharing between two Cartesian robots", "4", "A goes to its furthest point, B takes the rest.",
               "Every step is split 50/50 along the chord, so the pair is exactly one robot at 2 amax; "
               "the contribution bound (4.15) then never binds."),
    Assumption("Between samples (Ch. 4)", "4", "Constrains the samples only (4.13).",
               "With the braking guide (default), every step's path speed also stays within the continuous "
               "curvature speed limit over the step (`speed_cap`): a step straddling a line-arc joint may not "
               "enter the arc faster than it allows (the rounded rectangle otherwise ends 0.5-0.6% below the "
               "continuous limit); and every chord stays within 10 um of the path (`chord_tolerance`)."),
    Assumption("Discretisation (4.17)", "4", "Writes the displacement as v T + a T^2.",
               "The constraint is imposed on the sampled second difference, which is what the servo sees, "
               "planned at amax T^2 (1 - 1e-10) so rounding cannot break it."),
    Assumption("No-solution test (4.23, 4.24)", "4", "Wrong as written (a chord is missing).",
               "Test whether the two acceleration ranges overlap, working with the scalar displacement along "
               "the chord direction."),
)


# ---------------------------------------------------------------------------------------------
# Numbers


def belt_limit_s(distance: float, vmax: float, amax: float) -> float:
    """Minimum rest-to-rest time under vmax and amax: triangle 2 sqrt(d/a), else trapezoid d/v + v/a."""
    d = abs(float(distance))
    if d <= vmax * vmax / amax:
        return 2.0 * math.sqrt(d / amax)
    return d / vmax + vmax / amax


def _num(x: Any) -> Optional[float]:
    if isinstance(x, bool) or x is None:
        return None
    if isinstance(x, (int, float)):
        return float(x) if math.isfinite(float(x)) else None
    return None


def fmt(x: Any, unit: str = "", digits: int = 4) -> str:
    """A number for the page: ``digits`` significant figures and its unit; "-" when missing."""
    v = _num(x)
    if v is None:
        if isinstance(x, (list, tuple)) and x and all(_num(e) is not None for e in x):
            return "(" + ", ".join(f"{float(e):.{digits}g}" for e in x) + ")" + (f" {unit}" if unit else "")
        if isinstance(x, str):
            return x
        return "-"
    s = f"{v:.{digits}g}"
    return f"{s} {unit}".strip()


def _sec(x: Any) -> str:
    """A duration to the sample (four decimals, as the plans are sampled at 2 ms or finer)."""
    v = _num(x)
    return "-" if v is None else f"{v:.4f} s"


def _pct(x: Optional[float]) -> str:
    return "-" if x is None else f"{100 * x:+.2f}%"


# ---------------------------------------------------------------------------------------------
# HTML


def _e(text: Any) -> str:
    return html.escape(str(text), quote=True)


_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0;color:#1d2330;background:#f6f7f9;line-height:1.45}
header{background:#1d2b45;color:#fff;padding:22px 36px}
header h1{margin:0 0 4px;font-size:26px} header p{margin:2px 0;color:#c9d3e6;font-size:14px}
nav{background:#fff;border-bottom:1px solid #dde1e7;padding:8px 36px;position:sticky;top:0;z-index:2;font-size:14px}
nav a{margin-right:18px;color:#1d5fbf;text-decoration:none} nav a:hover{text-decoration:underline}
main{max-width:1180px;margin:0 auto;padding:10px 36px 60px}
h2{border-bottom:2px solid #1d2b45;padding-bottom:4px;margin-top:38px} h3{margin-top:26px}
table{border-collapse:collapse;margin:10px 0 6px;background:#fff;font-size:14px;min-width:60%;max-width:100%}
th,td{border:1px solid #d5dae2;padding:5px 9px;text-align:left;vertical-align:top}
th{background:#eef1f5} td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tr.sub td{background:#fafbfc;color:#555}
.cite{font-size:12.5px;color:#5a6372;margin:2px 0 14px}
.cards{display:flex;flex-wrap:wrap;gap:14px;margin-top:14px}
.card{background:#fff;border:1px solid #d5dae2;border-radius:8px;padding:12px 16px;flex:1 1 300px}
.card h3{margin:0 0 6px;font-size:16px} .card .big{font-size:22px;font-weight:600}
.ok{color:#17803d;font-weight:600} .bad{color:#b3261e;font-weight:600} .na{color:#8a6d00;font-weight:600}
.notice{background:#fff7d6;border:1px solid #e9cf6b;border-radius:6px;padding:10px 14px;margin:12px 0}
figure{background:#fff;border:1px solid #d5dae2;border-radius:8px;margin:18px 0;padding:12px}
figure img{max-width:100%;height:auto;display:block;margin:0 auto}
figcaption{font-size:14px;margin-top:8px} figcaption b{color:#1d2b45}
.file{font-family:ui-monospace,Menlo,monospace;font-size:12px;color:#5a6372}
details{margin:8px 0} summary{cursor:pointer;color:#1d5fbf}
pre{background:#fff;border:1px solid #d5dae2;padding:10px;overflow:auto;font-size:12px;max-height:420px}
code{font-family:ui-monospace,Menlo,monospace;font-size:13px}
"""


def _data_uri(path: Path) -> str:
    kind = {".png": "image/png", ".gif": "image/gif", ".jpg": "image/jpeg", ".svg": "image/svg+xml"}.get(
        path.suffix.lower(), "application/octet-stream")
    return f"data:{kind};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def _table(head: Sequence[str], rows: Iterable[Sequence[Any]], numeric_from: int = 1) -> str:
    out = ["<table><thead><tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for row in rows:
        cls = ""
        if row and isinstance(row[0], tuple):  # ("sub", first cell)
            cls, row = ' class="sub"', [row[0][1], *row[1:]]
        cells = []
        for i, c in enumerate(row):
            raw = isinstance(c, _Raw)
            text = str(c) if raw else _e(c)
            numeric = i >= numeric_from and not raw and _NUMERIC.match(str(c))
            cells.append(f"<td class=\"num\">{text}</td>" if numeric else f"<td>{text}</td>")
        out.append(f"<tr{cls}>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


class _Raw(str):
    """HTML that is already safe."""


_NUMERIC = re.compile(r"^[-+(]?[0-9.]")


def _status(plan: Optional[Plan]) -> _Raw:
    if plan is None:
        return _Raw('<span class="na">no plan</span>')
    if plan.verified is True:
        return _Raw(f'<span class="ok">verified ({len(plan.checks)} checks)</span>')
    if plan.verified is False:
        return _Raw(f'<span class="bad">VIOLATES ITS LIMITS ({len(plan.checks) - sum(c.ok for c in plan.checks)}'
                    f' of {len(plan.checks)} checks fail)</span>')
    return _Raw(f'<span class="na" title="{_e(plan.verify_error)}">not verified</span>')


def _missing(data: ReportData, planner: str, what: str, cmd: str = "") -> str:
    cmd = cmd or {"belt": "servotraj belt --out DIR/belt", "coop": "servotraj coop --out DIR/coop",
                  "mintime": "servotraj mintime --locus s --robots 2 --out DIR/mintime/s2"}[planner]
    return (f'<div class="notice">No {_e(what)} plan was found in <code>{_e(data.source)}</code>, so this part '
            f'is empty. Run <code>servotraj demo --out {_e(data.source)}</code> (or <code>{_e(cmd)}</code>) and '
            f'then <code>servotraj report</code> again.</div>')


def _same(a: Optional[float], b: Optional[float]) -> str:
    if a is None or b is None:
        return "-"
    return "same" if abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300) else f"differs ({b / a:.4g}x)" if a else "differs"


def _section_tables(data: ReportData) -> str:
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
    return f'<p class="cite">Source: {_e(table.cite())}.</p>'


def _table_2_1(data: ReportData) -> str:
    t = tt.TABLE_2_1
    plan = data.first("belt")
    out = [f"<h3>Table {t.number}: {_e(t.title)}</h3>", _cite(t)]
    params = (plan.get("params", default={}) if plan else {}) or {}
    rows = []
    for r in t.rows:
        ours = _num(params.get(r.key))
        if r.key == "gamma" and ours is not None:
            # servotraj configures the pole location by its magnitude: poles at s = -gamma.
            verdict = "same (poles at s = -130)" if abs(abs(ours) - abs(r.value)) < 1e-9 else _same(abs(r.value), abs(ours))
        else:
            verdict = _same(r.value, ours)
        rows.append([f"{r.label} ({r.symbol})", r.printed, fmt(r.value, r.unit), fmt(ours, r.unit), verdict])
    for key, unit, label in (("JM", "kg m^2", "Motor inertia"), ("JL", "kg m^2", "Load inertia"),
                             ("sample_time", "s", "Servo sampling time")):
        if key in params:
            given = "125 us (text, section 2.5)" if key == "sample_time" else "not given"
            rows.append([(("sub"), f"{label} ({key})"), given, "-", fmt(params.get(key), unit), "servotraj's choice"
                         if key != "sample_time" else _same(125e-6, _num(params.get(key)))])
    out.append(_table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    if plan is None:
        out.append(_missing(data, "belt", "belt-drive"))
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
    out = [f"<h3>Table {t.number}: {_e(t.title)}</h3>", _cite(t)]
    radius = _num(plan.get("radius", "radius_m")) if plan else None
    if plan is not None and radius is None and str(plan.get("locus", default="")).lower() == "s":
        radius = _num(_locus_geometry("s").get("radius"))  # the built-in S, measured
    ra, rb = _coop_robot(plan, "a"), _coop_robot(plan, "b")
    vmax = _num(plan.get("vmax", "vmax_m_s")) if plan else None
    amax = _num(plan.get("amax", "amax_m_s2")) if plan else None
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
                shown = fmt(lin, unit) + (f" = {fmt(ours, r.unit)} at r = {fmt(r_eff, 'm')}" if ours is not None else "")
        elif r.key == "joint_accel_limit":
            fa, fb = _num(ra.get("joint_accel_limit")), _num(rb.get("joint_accel_limit"))
            ours = fa if fa is not None and (fb is None or fa == fb) else None
            shown = fmt(fa, r.unit) if fa == fb else f"A {fmt(fa, r.unit)}, B {fmt(fb, r.unit)}"
        elif r.key in ("segment_time", "sample_time"):
            ours = _num(plan.get(r.key, f"{r.key}_s")) if plan else None
            shown = fmt(ours, "s")
        elif r.key.startswith("links_"):
            robot = ra if r.key[6] == "a" else rb
            links = robot.get("links")
            i = 0 if r.key.endswith("l2") else 1
            if isinstance(links, (list, tuple)) and len(links) == 2:
                ours = _num(links[i])
            shown = fmt(ours, "m")
        rows.append([f"{r.label} ({r.symbol})", r.printed, fmt(r.value, r.unit), shown, _same(r.value, ours)])
    out.append(_table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    if plan is None:
        out.append(_missing(data, "coop", "two-arm (coop)"))
    return "\n".join(out)


def _pair(plan: Plan, key: str) -> Tuple[Optional[float], Optional[float]]:
    """(mono, cooperative) for an error key that a coop summary may record as a table or as two keys."""
    v = plan.get(key)
    if isinstance(v, Mapping):
        coop = _num(find_key(v, ("cooperative", "coop", "dual")))
        mono = _num(find_key(v, ("mono", "single", "single_arm")))
        return mono, coop
    return _num(plan.get(f"mono_{key}")), _num(v)


def _table_3_2(data: ReportData) -> str:
    t = tt.TABLE_3_2
    plan = data.first("coop")
    out = [f"<h3>Table {t.number}: {_e(t.title)}</h3>", _cite(t)]
    rows = []
    criteria = (("Task completion time", "mono_duration_s", "duration_s", "duration_gain", "s", 1.0),
                ("Maximum error in X", "mono_max_err_x_m", "max_err_x_m", "err_x_gain", "mm", 1e3),
                ("Maximum error in Y", "mono_max_err_y_m", "max_err_y_m", "err_y_gain", "mm", 1e3))
    for label, k_mono, k_coop, k_gain, unit, scale in criteria:
        th_mono, th_coop, th_gain = t.row(k_mono), t.row(k_coop), t.row(k_gain)
        if plan is None:
            mono = coop = None
        elif k_coop == "duration_s":
            mono, coop = _num(plan.get("mono_duration_s")), _num(plan.get("duration_s"))
        else:
            mono, coop = _pair(plan, k_coop)
        gain = (mono - coop) if (mono is not None and coop is not None) else None
        rel = (gain / mono) if (gain is not None and mono) else None
        rows.append([label, th_mono.printed, th_coop.printed, th_gain.printed,
                     fmt(mono * scale if mono is not None else None, unit),
                     fmt(coop * scale if coop is not None else None, unit),
                     (fmt(gain * scale, unit) + (f" ({100 * rel:.1f}%)" if rel is not None else "")) if gain is not None else "-"])
    out.append(_table(["Criterion", "Thesis: mono-robot", "Thesis: cooperative", "Thesis: improvement",
                       "servotraj: one arm", "servotraj: two arms", "servotraj: improvement"], rows))
    if plan is not None:
        rule = plan.get("mono_duration_rule", "mono_rule")
        extra = []
        if rule:
            extra.append(f"Single-arm rule: {_e(rule)}.")
        alt = plan.get("mono_duration_sampled_rule_s", "mono_duration_sampled_s")
        if _num(alt) is not None:
            extra.append(f"At the same true bound on the samples (3f) one arm needs {fmt(alt, 's')}.")
        extra.append("The errors are for trajectories of equal duration, simulated through the saturating servo "
                     "model; the thesis measured its robots. Its 2.38 s cannot follow from Table 3.1's limits "
                     "(the trapezoid alone lasts 2.6815 s).")
        out.append("<p>" + " ".join(extra) + "</p>")
    else:
        out.append(_missing(data, "coop", "two-arm (coop)"))
    return "\n".join(out)


def _locus_geometry(kind: str) -> Dict[str, float]:
    """Measured on servotraj's built-in locus: arc radius (S); leg, fillet and angle between legs (V)."""
    try:
        from . import _core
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
    out = [f"<h3>Table {t.number}: {_e(t.title)}</h3>", _cite(t)]
    rows = []
    for r in t.rows:
        if r.key == "radius":
            ours = _num(geo.get("radius"))
        else:
            ours = _num(plan.get(r.key)) if plan else None
        rows.append([f"{r.label} ({r.symbol})", r.printed, fmt(r.value, r.unit), fmt(ours, r.unit), _same(r.value, ours)])
    out.append(_table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    out.append("<p>servotraj reads the maximum cooperative acceleration as each robot's per-axis limit, and the "
               "2 ms 'segmentation time' as the sample time. The radius is measured on the built-in S locus.</p>")
    if plan is None:
        out.append(_missing(data, "mintime", "two-robot S (mintime)"))
    return "\n".join(out)


def _table_4_2(data: ReportData) -> str:
    t = tt.TABLE_4_2
    plan = data.mintime("v", 2)
    geo = _locus_geometry("v")
    out = [f"<h3>Table {t.number}: {_e(t.title)}</h3>", _cite(t)]
    rows = []
    for r in t.rows:
        ours = _num(geo.get(r.key)) if r.key in ("leg_m", "fillet_m", "angle_rad") else (
            _num(plan.get(r.key)) if plan else None)
        verdict = _same(r.value, ours)
        if r.key == "leg_m" and ours is not None and verdict != "same":
            verdict = "straight part after filleting" if ours < r.value else verdict
        rows.append([r.label, r.printed, fmt(r.value, r.unit), fmt(ours, r.unit), verdict])
    out.append(_table(["Parameter", "Thesis (printed)", "Thesis (SI)", "servotraj", "Comparison"], rows))
    out.append("<p>Leg, fillet and angle are measured on the built-in V locus.</p>")
    if plan is None:
        out.append(_missing(data, "mintime", "two-robot V (mintime)",
                            "servotraj mintime --locus v --amax 0.5 --robots 2 --out DIR/mintime/v2"))
    return "\n".join(out)


def _table_4_3(data: ReportData) -> str:
    t = tt.TABLE_4_3
    out = [f"<h3>Table {t.number}: {_e(t.title)}</h3>", _cite(t)]
    rows = []
    any_plan = False
    for r in t.rows:
        locus, robots = r.key[0], int(r.key[1])
        amax = 1.0 if locus == "s" else 0.5
        limit = tt.limit_for(locus, robots, amax)
        plan, literal = data.mintime(locus, robots), data.mintime(locus, robots, thesis_variant=True)
        any_plan = any_plan or plan is not None
        ours = _num(plan.get("duration_s")) if plan else None
        lit = _num(literal.get("duration_s")) if literal else None
        rows.append([r.label, f"{r.printed} s", fmt(limit, "s", 5),
                     f"{r.value / limit:.4f}" if limit else "-",
                     _sec(ours), f"{ours / limit:.4f}" if (ours and limit) else "-",
                     _sec(lit), f"{lit / limit:.4f}" if (lit and limit) else "-",
                     _status(plan)])
    out.append(_table(["Case", "Thesis", "Physical limit", "Thesis / limit", "servotraj", "servotraj / limit",
                       "thesis rules (literal)", "literal / limit", "servotraj plan"], rows))
    out.append("<p>A ratio below 1 means faster than physically possible under the stated limits: the thesis's S "
               "figures (0.97) cannot have met them on the sampled trajectory. servotraj meets its limits on every "
               "sample (checked independently); ratios just below 1 are expected, because the sampled problem is "
               "about one sample shorter than the continuous one.</p>")
    if not any_plan:
        out.append(_missing(data, "mintime", "Cartesian (mintime)"))
    return "\n".join(out)


def _section_limits(data: ReportData) -> str:
    out = ["<h2 id=\"limits\">Physical limits and optimality gaps</h2>",
           "<p>The physical limit is the shortest time any planner could take under the same limits while following "
           "the path exactly (THESIS-NOTES.md measured those of Chapter 4 by two independent methods). "
           "The gap is how much longer servotraj's plan is.</p>"]
    rows = []
    belt = data.first("belt")
    if belt is not None:
        params = belt.get("params", default={}) or {}
        d = _num(belt.get("distance", "distance_rad"))
        vmax, amax = _num(params.get("vmax")), _num(params.get("amax"))
        dur = _num(belt.get("duration_s"))
        lim = belt_limit_s(d, vmax, amax) if None not in (d, vmax, amax) else None
        gap = (dur / lim - 1) if (dur is not None and lim) else None
        rows.append(["Belt: rest-to-rest move" + (f" of {fmt(d, 'rad')}" if d is not None else ""),
                     "closed-form trapezoid / triangle", fmt(dur, "s", 6), fmt(lim, "s", 6), _pct(gap), _status(belt)])
    coop = data.first("coop")
    if coop is not None:
        dur, mono = _num(coop.get("duration_s")), _num(coop.get("mono_duration_s"))
        law = _num(coop.get("time_law_s", "trapezoid_duration_s"))
        rows.append(["Two arms: cooperative task (a lead-in segment, then whole segments of T)",
                     "the trapezoidal time law" if law else "-", fmt(dur, "s"),
                     fmt(law, "s"), _pct((dur / law - 1) if (dur and law) else None), _status(coop)])
        rows.append([("sub", "One arm alone, knot-level f with the same quartic"), "single-arm baseline",
                     fmt(mono, "s"), "-", "-", ""])
        sampled = _num(coop.get("mono_duration_sampled_rule_s"))
        if sampled is not None:
            rows.append([("sub", "One arm alone, 3f on the samples"), "forward and backward passes",
                         fmt(sampled, "s"), "-", "-", ""])
    for p in data.plans.get("mintime", []):
        locus, robots, variant = mintime_case(p)
        dur = _num(p.get("duration_s"))
        amax = _num(p.get("amax"))
        lim = _num(p.get("limit_s"))
        if lim is None and amax is not None:
            lim = tt.limit_for(locus, robots, amax)
        gap = _num(p.get("optimality_gap"))
        if gap is None and dur is not None and lim:
            gap = dur / lim - 1
        label = f"Cartesian: {locus.upper()}, {robots} robot{'s' if robots != 1 else ''}" + (
            ", thesis rules" if variant == "thesis" else "") + (f", amax {fmt(amax, 'm/s^2')}" if amax else "")
        source = "exact time-optimal solver (certificate)" if _num(p.get("limit_s")) is not None else \
            "THESIS-NOTES.md reference"
        rows.append([label, f"{source}, per-axis box {'2 amax' if robots == 2 else 'amax'}", _sec(dur),
                     fmt(lim, "s", 5),
                     _pct(gap), _status(p)])
    if rows:
        out.append(_table(["Case", "Limit from", "servotraj", "Physical limit", "Gap", "Verification"], rows))
    else:
        out.append('<div class="notice">No plans found, so there is nothing to compare with the limits.</div>')
    return "\n".join(out)


def _section_glance(data: ReportData) -> str:
    out = ["<h2 id=\"glance\">At a glance</h2>", '<div class="cards">']
    belt = data.first("belt")
    if belt is None:
        out.append('<div class="card"><h3>Belt drive (Ch. 2)</h3><p class="na">no plan found</p></div>')
    else:
        comp, unc = belt.get("compensated", default={}) or {}, belt.get("uncompensated", default={}) or {}
        vib_key = next((k for k in comp if "vibration" in k), None)
        settle_key = next((k for k in comp if "settl" in k), None)
        d = belt.get("distance_rad", "distance")
        lines = [f'<div class="big">{_e(fmt(belt.get("duration_s"), "s"))}</div><p>minimum-time move'
                 f'{" of " + _e(fmt(d, "rad")) if _num(d) is not None else ""}, compensated for the belt</p>']
        if vib_key:
            lines.append(f"<p>residual vibration (peak to peak): {_e(fmt(comp.get(vib_key), 'rad', 2))} compensated, "
                         f"{_e(fmt(unc.get(vib_key), 'rad', 2))} without</p>")
        if settle_key:
            ms = lambda v: "not settled" if _num(v) is None else fmt(_num(v) * 1e3, "ms")  # noqa: E731
            lines.append(f"<p>settling after the reference ends: {_e(ms(comp.get(settle_key)))} compensated, "
                         f"{_e(ms(unc.get(settle_key)))} without</p>")
        out.append(f'<div class="card"><h3>Belt drive (Ch. 2)</h3>{"".join(lines)}<p>{_status(belt)}</p></div>')
    coop = data.first("coop")
    if coop is None:
        out.append('<div class="card"><h3>Two arms (Ch. 3)</h3><p class="na">no plan found</p></div>')
    else:
        dur, mono = _num(coop.get("duration_s")), _num(coop.get("mono_duration_s"))
        gain = f" ({100 * (mono - dur) / mono:.1f}% faster)" if (dur and mono) else ""
        sampled = _num(coop.get("mono_duration_sampled_rule_s"))
        rule2 = (f"<p>Held to the true bound 3f on the samples instead, one arm needs {_e(fmt(sampled, 's'))}"
                 f"{' (faster than the pair: the gain depends on the rule)' if sampled and dur and sampled < dur else ''}"
                 f".</p>") if sampled else ""
        ex = _pair(coop, "max_err_x_m")
        err = (f"<p>Equal-time path error in X: {_e(fmt(ex[1] * 1e3, 'mm'))} with two arms, "
               f"{_e(fmt(ex[0] * 1e3, 'mm'))} with one.</p>") if None not in ex else ""
        out.append(f'<div class="card"><h3>Two arms (Ch. 3)</h3><div class="big">{_e(fmt(dur, "s"))}</div>'
                   f"<p>cooperative, against {_e(fmt(mono, 's'))} for one arm alone at the same knot-level bound"
                   f"{_e(gain)}.</p>{rule2}{err}<p>{_status(coop)}</p></div>")
    mt = data.plans.get("mintime", [])
    if not mt:
        out.append('<div class="card"><h3>Two Cartesian robots (Ch. 4)</h3><p class="na">no plan found</p></div>')
    else:
        lines = []
        for p in mt:
            locus, robots, variant = mintime_case(p)
            if variant == "thesis":
                continue
            dur = _num(p.get("duration_s"))
            lim = _num(p.get("limit_s")) or (tt.limit_for(locus, robots, _num(p.get("amax")) or -1))
            ratio = f", {dur / lim:.4f} of the limit" if (dur and lim) else ""
            lines.append(f"<p>{_e(locus.upper())}, {robots} robot{'s' if robots != 1 else ''}: "
                         f"<b>{_e(_sec(dur))}</b>{_e(ratio)} {_status(p)}</p>")
        out.append(f'<div class="card"><h3>Cartesian robots (Ch. 4)</h3>{"".join(lines)}</div>')
    out.append("</div>")
    if data.problems:
        out.append('<div class="notice">Some folders could not be read: ' + "; ".join(_e(p) for p in data.problems)
                   + "</div>")
    return "\n".join(out)


def _img(path: Path, alt: str, embed: bool, rel_to: Optional[Path]) -> str:
    src = _data_uri(path) if embed else (Path(path).resolve().relative_to(rel_to.resolve()).as_posix()
                                         if rel_to else path.as_posix())
    return f'<img src="{src}" alt="{_e(alt)}" loading="eager">'


def _section_figures(data: ReportData, embed: bool, rel_to: Optional[Path]) -> str:
    matched, leftover = match_figures(data)
    by_chapter: Dict[str, List[str]] = {"2": [], "3": [], "4": []}
    for spec, plan, img in matched:
        figs = "Figs." if len(spec.numbers) > 1 else "Fig."
        by_chapter[spec.chapter].append(
            f"<figure>{_img(img, f'{figs} {spec.number}', embed, rel_to)}<figcaption><b>Like thesis {figs} "
            f"{_e(spec.number)}: {_e(spec.title)}.</b> {_e(spec.look_at)} {_e(figure_facts(spec, plan))} "
            f'<span class="file">{_e(plan.path.name)}/{_e(img.name)}</span></figcaption></figure>')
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
                   f"{_e(locus.upper())}.</b> Robot A carries the tool (triangle), robot B the workpiece (plate); "
                   "the ink on the plate is the relative path (right, in the locus frame). Look at the plate moving "
                   "against the tool: each robot covers about half of the path.")
            ch = "4"
        anims[ch].append(f"<figure>{_img(gif, 'animation', embed, rel_to)}<figcaption>{cap} "
                         f'<span class="file">{_e(gif.name)}</span></figcaption></figure>')
    out = ["<h2 id=\"figures\">Figures</h2>",
           "<p>Each plot is servotraj's counterpart of a thesis figure, with a caption saying what to look at. "
           "servotraj has no hardware: where the thesis shows an experiment, servotraj shows its simulation.</p>"]
    titles = {"2": ("belt", "Belt drive (Ch. 2): Figs. 2.10-2.12", "belt-drive"),
              "3": ("coop", "Two articulated arms (Ch. 3): Figs. 3.9-3.15", "two-arm (coop)"),
              "4": ("mintime", "Two Cartesian robots (Ch. 4): Figs. 4.7-4.14", "Cartesian (mintime)")}
    for ch, (planner, title, what) in titles.items():
        out.append(f"<h3>{_e(title)}</h3>")
        if not data.plans.get(planner):
            out.append(_missing(data, planner, what))
            continue
        wanted = sorted({n for s in FIGURES if s.chapter == ch for n in s.numbers},
                        key=lambda n: int(n.split(".")[1]))
        found = {n for s, _, _ in matched for n in s.numbers}
        absent = [n for n in wanted if n not in found]
        out.extend(anims.get(ch, []))
        out.extend(by_chapter[ch])
        notes = [f"Fig. {n}: {_e(why)}" for n, why in UNREPRODUCED_FIGURES if n.startswith(ch + ".")]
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
            out.append(f"<details><summary>{_e(plan.planner)}: {_e(_case_label(plan))} ({len(items)} plot"
                       f"{'s' if len(items) != 1 else ''})</summary>")
            for _, img in items:
                out.append(f"<figure>{_img(img, img.stem, embed, rel_to)}<figcaption><b>"
                           f"{_e(img.stem.replace('_', ' '))}</b> {_e(figure_facts(_GENERIC[plan.planner], plan))} "
                           f"<span class=\"file\">{_e(plan.path.name)}/{_e(img.name)}</span></figcaption></figure>")
            out.append("</details>")
    return "\n".join(out)


def _section_verification(data: ReportData) -> str:
    out = ["<h2 id=\"verification\">Independent verification</h2>",
           "<p>Every plan is re-read from its folder and checked against the limits recorded with it, by code that "
           "shares nothing with the planners (<code>servotraj verify DIR</code>). A servo runs the sampled plan, so "
           "the limits are checked on the samples.</p>"]
    plans = [p for ps in data.plans.values() for p in ps]
    if not plans:
        out.append('<div class="notice">No plans found.</div>')
    for p in plans:
        # Folded when every check holds; a plan that fails (or could not be checked) is shown open.
        label = _e(_case_label(p)) if p.planner == "mintime" else _e(p.path.name)
        out.append(f"<details{'' if p.verified else ' open'}><summary><b>{_e(p.planner)}</b>: {label} "
                   f"{_status(p)}</summary><p class=\"file\">{_e(p.path)}</p>")
        if p.verify_error:
            out.append(f'<p class="cite">Verification could not run: {_e(p.verify_error)}</p>')
        if p.checks:
            out.append(_table(["Check", "Measured", "Bound", "Holds"],
                              [[c.name, f"{c.value:.6g}", f"{c.bound:.6g}",
                                _Raw('<span class="ok">yes</span>' if c.ok else '<span class="bad">NO</span>')]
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


def _section_assumptions(data: ReportData) -> str:
    vals = _plan_values(data)
    out = ["<h2 id=\"assumptions\">Assumptions: servotraj's decisions where the thesis is silent</h2>",
           "<p>From THESIS-NOTES.md: parameters the thesis does not give, places where its text is ambiguous or "
           "damaged, and what prototypes measured. The last column shows the value this run used, where a plan "
           "records it.</p>"]
    rows = [[f"Ch. {a.chapter}", a.topic, a.thesis, a.decision, vals.get(a.topic, "")] for a in ASSUMPTIONS]
    out.append(_table(["Chapter", "Topic", "The thesis", "servotraj's decision", "This run"], rows, numeric_from=99))
    return "\n".join(out)


def _section_plans(data: ReportData) -> str:
    out = ["<h2 id=\"plans\">Plan folders</h2>",
           f"<p>Read from <code>{_e(data.source.resolve())}</code>. Each folder holds trajectory.csv (the sampled "
           "plan), summary.json (shown below) and the plots.</p>"]
    for p in (p for ps in data.plans.values() for p in ps):
        out.append(f"<details><summary>{_e(p.planner)}: {_e(p.path)}</summary><pre>"
                   f"{_e(json.dumps(p.summary, indent=2))}</pre></details>")
    return "\n".join(out)


def render_html(data: ReportData, embed: bool = True, rel_to: Optional[Path] = None) -> str:
    """The whole page as a string; images are data URIs when ``embed``, else paths relative to ``rel_to``."""
    from . import __version__

    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    counts = ", ".join(f"{len(v)} {k}" for k, v in data.plans.items())
    body = "\n".join([
        _section_glance(data), _section_tables(data), _section_limits(data), _section_figures(data, embed, rel_to),
        _section_verification(data), _section_assumptions(data), _section_plans(data)])
    nav = "".join(f'<a href="#{a}">{t}</a>' for a, t in (
        ("glance", "At a glance"), ("tables", "Thesis tables"), ("limits", "Limits and gaps"), ("figures", "Figures"),
        ("verification", "Verification"), ("assumptions", "Assumptions"), ("plans", "Plan folders")))
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>servotraj report</title><style>{_CSS}</style></head><body>\n"
            f"<header><h1>servotraj report</h1><p>Offline trajectory plans for servo-driven machines, set beside the "
            f"thesis they implement.</p><p>servotraj {_e(__version__)} &middot; generated {_e(now)} &middot; plans "
            f"from <code>{_e(data.source)}</code> ({_e(counts)})</p></header>\n<nav>{nav}</nav>\n<main>\n{body}\n"
            f"</main></body></html>\n")


def write_report(source: Path | str, out_dir: Path | str, animations: bool = True, quiet: bool = True,
                 fps: Optional[int] = None, max_frames: Optional[int] = None) -> ReportData:
    """Read the plans below ``source`` and write ``out_dir/report.html`` (and its GIFs).

    Returns what was read, with ``page`` set to the written page and ``animations`` to the GIFs.

    Animations are made for the coop plan and the two-robot mintime plans (default variant) when
    ``animations`` is True. The folder is written atomically: a failure leaves the old report in place.
    """
    from .animate import DEFAULT_FPS, DEFAULT_MAX_FRAMES, animate_dir

    data = collect(source)
    out_dir = Path(out_dir)
    with atomic_output(out_dir) as stage:
        if animations:
            targets = list(data.plans.get("coop", []))
            targets += [p for p in data.plans.get("mintime", [])
                        if mintime_case(p)[1] == 2 and mintime_case(p)[2] != "thesis"]
            for plan in targets:
                name = f"animation_{plan.planner}_{plan.path.name}.gif"
                try:
                    gif = animate_dir(plan.path, stage / name, fps=fps or DEFAULT_FPS,
                                      max_frames=max_frames or DEFAULT_MAX_FRAMES, quiet=quiet)
                except ServotrajError as e:
                    data.problems.append(f"animation of {plan.path}: {e}")
                    continue
                data.animations[str(plan.path)] = gif
        page = render_html(data, embed=True)
        (stage / REPORT_FILE).write_text(page, encoding="utf-8")
        # The page embeds the GIFs; keep the files too, under their final names.
        data.animations = {k: out_dir / v.name for k, v in data.animations.items()}
    data.page = out_dir / REPORT_FILE
    return data
