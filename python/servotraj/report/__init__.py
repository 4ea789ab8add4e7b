"""The HTML report: what servotraj planned, beside the thesis, and how far from the physical limit.

:func:`write_report` reads the plan folders that ``servotraj demo`` writes (``DIR/belt``,
``DIR/mintime/...``, ``DIR/coop``; any folder below DIR holding a summary.json with a known
``planner`` is found) and writes a folder that stands alone: the page ``OUT/report.html``, the
plots it shows (copied under ``OUT/plots/``) and the animations (``OUT/animation_*.gif``), linked
from the page rather than inlined, so the HTML stays small (the demo's page weighs well under
3 MB) however many folders it covers. Positions are in metres in every plot and animation.

The page holds the thesis tables that servotraj reproduces (2.1, 3.1, 3.2, 4.1-4.3, transcribed
in :mod:`servotraj.thesis_tables`) with servotraj's figures beside them, the physical limits and
optimality gaps, the independent verification of each plan, the decisions servotraj took where the
thesis is silent (:data:`servotraj.assumptions.ASSUMPTIONS`), and the plots, each captioned with what to look at. A
planner whose folder is missing gets a notice in its place; the report never fails for that.

The package's rooms: :mod:`.collect` reads and re-verifies the plan folders, :mod:`.figures` knows
the thesis figures and what to look at in each plot, :mod:`.numbers` prints numbers, :mod:`.html`
holds the page's building blocks, :mod:`.sections` makes each section, :mod:`.page` puts the page
together and writes the folder.
"""
from .collect import REPORT_FILE, Plan, ReportData, collect, find_key, mintime_case
from .figures import FIGURES, UNREPRODUCED_FIGURES, FigureSpec, figure_facts, match_figures
from .numbers import belt_limit_s, fmt
from .page import PLOTS_DIR, animation_targets, render_html, write_report

__all__ = ["Plan", "ReportData", "FigureSpec", "FIGURES", "UNREPRODUCED_FIGURES", "collect", "find_key",
           "match_figures", "figure_facts", "fmt", "render_html", "write_report", "REPORT_FILE", "belt_limit_s",
           "mintime_case", "animation_targets", "PLOTS_DIR"]
