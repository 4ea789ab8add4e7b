"""The whole page, and writing it (with the animations) into the report folder atomically."""
from __future__ import annotations

import datetime as _dt
from pathlib import Path
from typing import List, Optional

from ..errors import ServotrajError
from ..io import atomic_output
from .collect import REPORT_FILE, Plan, ReportData, collect, jerk_pairs, mintime_case
from .html import CSS, esc
from .sections import (
    section_assumptions,
    section_figures,
    section_glance,
    section_limits,
    section_plans,
    section_tables,
    section_verification,
)

__all__ = ["render_html", "write_report", "animation_targets", "PLOTS_DIR"]

#: Folder of the report that holds the copies of the plots.
PLOTS_DIR = "plots"


def render_html(data: ReportData, embed: bool = True, rel_to: Optional[Path] = None) -> str:
    """The whole page as a string; images are data URIs when ``embed``, else paths relative to ``rel_to``."""
    from .. import __version__

    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    counts = ", ".join(f"{len(v)} {k}" for k, v in data.plans.items())
    body = "\n".join([
        section_glance(data), section_tables(data), section_limits(data), section_figures(data, embed, rel_to),
        section_verification(data), section_assumptions(data), section_plans(data)])
    nav = "".join(f'<a href="#{a}">{t}</a>' for a, t in (
        ("glance", "At a glance"), ("tables", "Thesis tables"), ("limits", "Limits and gaps"), ("figures", "Figures"),
        ("verification", "Verification"), ("assumptions", "Assumptions"), ("plans", "Plan folders")))
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>servotraj report</title><style>{CSS}</style></head><body>\n"
            f"<header><h1>servotraj report</h1><p>Offline trajectory plans for servo-driven machines, set beside the "
            f"thesis they implement.</p><p>servotraj {esc(__version__)} &middot; generated {esc(now)} &middot; plans "
            f"from <code>{esc(data.source)}</code> ({esc(counts)})</p></header>\n<nav>{nav}</nav>\n<main>\n{body}\n"
            f"</main></body></html>\n")


def _copy_name(data: ReportData, plan_path: Path, image: Path) -> str:
    """Where a plot goes inside the report folder: plots/<plan folder below the source>/<file>."""
    try:
        rel = plan_path.resolve().relative_to(data.source.resolve())
    except ValueError:
        rel = Path(plan_path.name)
    slug = "_".join(rel.parts) or "plan"
    return f"{PLOTS_DIR}/{slug}/{image.name}"


def write_report(source: Path | str, out_dir: Path | str, animations: bool = True, quiet: bool = True,
                 fps: Optional[int] = None, max_frames: Optional[int] = None) -> ReportData:
    """Read the plans below ``source`` and write ``out_dir/report.html``, its plots and its GIFs.

    Returns what was read, with ``page`` set to the written page and ``animations`` to the GIFs.

    The page links its images, which sit beside it: the plots (copied) under ``plots/``, the
    animations as ``animation_*.gif``; the folder stands alone and the HTML stays small (the page
    of the demo's folders weighs well under 3 MB). Animations are made for the coop plan and the
    two-robot mintime plans (default variant) when ``animations`` is True, one per case. The folder
    is written atomically: a failure leaves the old report in place.
    """
    import shutil

    from ..animate import DEFAULT_FPS, DEFAULT_MAX_FRAMES, animate_dir

    data = collect(source)
    out_dir = Path(out_dir)
    with atomic_output(out_dir) as stage:
        for plans in data.plans.values():
            for plan in plans:
                for img in plan.images:
                    name = _copy_name(data, plan.path, img)
                    (stage / name).parent.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(img, stage / name)
                    data.files[img] = name
        for unlimited, limited in jerk_pairs(data):
            from ..io import read_plan
            from .jerk_figure import jerk_figure

            name = f"{PLOTS_DIR}/jerk/{limited.path.name}.png"
            (stage / name).parent.mkdir(parents=True, exist_ok=True)
            try:
                png = jerk_figure(read_plan(unlimited.path), read_plan(limited.path), stage / name)
            except ServotrajError as e:
                data.problems.append(f"acceleration and jerk figure of {limited.path}: {e}")
                continue
            data.jerk_figures.append((png, unlimited, limited))
            data.files[png] = name
        if animations:
            for plan in animation_targets(data):
                name = f"animation_{plan.planner}_{plan.path.name}.gif"
                if (stage / name).exists():  # two folders of the same name: keep both
                    name = f"animation_{plan.planner}_{_copy_name(data, plan.path, Path('x')).split('/')[1]}.gif"
                try:
                    gif = animate_dir(plan.path, stage / name, fps=fps or DEFAULT_FPS,
                                      max_frames=max_frames or DEFAULT_MAX_FRAMES, quiet=quiet)
                except ServotrajError as e:
                    data.problems.append(f"animation of {plan.path}: {e}")
                    continue
                data.animations[str(plan.path)] = gif
                data.files[gif] = gif.name
        page = render_html(data, embed=False, rel_to=stage)
        (stage / REPORT_FILE).write_text(page, encoding="utf-8")
        data.animations = {k: out_dir / v.name for k, v in data.animations.items()}
    data.page = out_dir / REPORT_FILE
    return data


def animation_targets(data: ReportData) -> List[Plan]:
    """The plans the report animates: the first coop plan, and the first two-robot mintime plan
    (default variant) of each locus. Over many folders the report then makes a few GIFs, not one a
    folder: each takes seconds, and the same case drawn twice tells nothing new."""
    targets: List[Plan] = list(data.plans.get("coop", []))[:1]
    seen = set()
    for p in data.plans.get("mintime", []):
        locus, robots, variant = mintime_case(p)
        if robots == 2 and variant != "thesis" and locus not in seen:
            seen.add(locus)
            targets.append(p)
    return targets
