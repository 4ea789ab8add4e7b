"""Reading the plan folders below a demo folder, and re-verifying each one."""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

from ..errors import InputError, ServotrajError
from ..io import read_json
from .numbers import num

__all__ = ["Plan", "ReportData", "collect", "find_key", "mintime_case", "REPORT_FILE", "PLANNERS", "coop_pair"]


#: File name of the page inside the report folder.
REPORT_FILE = "report.html"

PLANNERS = ("belt", "coop", "mintime", "coop_mintime")
_MAX_DEPTH = 3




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


def find_key(data: Any, names: Sequence[str], default: Any = None, skip_none: bool = False) -> Any:
    """Breadth-first search of nested dicts for the first key in ``names``; ``default`` if absent
    (with ``skip_none``, a key whose value is None counts as absent)."""
    queue = [data]
    while queue:
        level, queue = queue, []
        for d in level:
            if not isinstance(d, Mapping):
                continue
            for n in names:
                if n in d and not (skip_none and d[n] is None):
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
    from ..verify import verify_dir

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
    #: image file -> its path inside the report folder (relative), once :func:`write_report` copied it there
    files: Dict[Path, str] = field(default_factory=dict)
    page: Optional[Path] = None  #: the written page, once :func:`write_report` wrote it
    #: acceleration-and-jerk figures written beside the page: (PNG, plan without, plan with a jerk limit)
    jerk_figures: List[Tuple[Path, "Plan", "Plan"]] = field(default_factory=list)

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
    data = ReportData(source, {p: [] for p in PLANNERS})
    for folder in _walk(source, 0):
        try:
            summary = read_json(folder / "summary.json")
        except (OSError, ValueError) as e:
            data.problems.append(f"{folder / 'summary.json'}: unreadable ({e})")
            continue
        planner = summary.get("planner") if isinstance(summary, dict) else None
        if planner not in PLANNERS:
            continue
        plan = Plan(folder, planner, summary, sorted(folder.glob("*.png")))
        if verify:
            _verify(plan)
        data.plans[planner].append(plan)
    return data


def coop_pair(plan: Plan, key: str) -> Tuple[Optional[float], Optional[float]]:
    """(mono, cooperative) for an error key that a coop summary may record as a table or as two keys."""
    v = plan.get(key)
    if isinstance(v, Mapping):
        coop = num(find_key(v, ("cooperative", "coop", "dual")))
        mono = num(find_key(v, ("mono", "single", "single_arm")))
        return mono, coop
    return num(plan.get(f"mono_{key}")), num(v)


def jerk_limited(plan: Plan) -> bool:
    """True for a mintime plan planned under a jerk limit."""
    lim = plan.summary.get("limits")
    return plan.planner == "mintime" and isinstance(lim, Mapping) and lim.get("relative_jerk_m_s3") is not None


def jerk_pairs(data: ReportData) -> List[Tuple[Plan, Plan]]:
    """(without, with a jerk limit) for every jerk-limited mintime plan that has a plan of the same
    locus and robots without one (the improved variant), for the acceleration-and-jerk figure."""
    plans = data.plans.get("mintime") or []
    out = []
    for limited in (p for p in plans if jerk_limited(p)):
        locus, robots, _ = mintime_case(limited)
        base = next((p for p in plans if not jerk_limited(p) and mintime_case(p)[:2] == (locus, robots)
                     and str(p.summary.get("variant", "improved")) == "improved"), None)
        if base is not None:
            out.append((base, limited))
    return out
