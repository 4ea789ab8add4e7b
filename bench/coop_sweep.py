"""Issue 14 item 4: the wall time of ``servotraj coop-sweep`` over a grid of robot B's base positions.

The goal is the 20 x 20 grid (B's base X 0.40-0.60 m, Y -0.10-0.10 m, the default task) in under
one minute on this machine, over all its cores (ProcessPoolExecutor, one job per CPU). Each cell plans
the pair and each arm alone and verifies every plan. quick: 5 x 5; tiny (the smoke test): the default
placement alone.

Run alone: python bench/coop_sweep.py [--size full|quick|tiny]. Prints the rows; asserts nothing.
"""
from __future__ import annotations

import argparse
import os
from typing import Dict, List

from common import check_size, row

SECTION = "coop sweep (issue 14)"
#: B's base X and Y ranges (LO:HI:N) for each size.
GRIDS = {"full": ("0.40:0.60:20", "-0.10:0.10:20"), "quick": ("0.40:0.60:5", "-0.10:0.10:5"), "tiny": ("0.5", "0")}
#: The issue's goal for the full grid (s).
GOAL_S = 60.0


#: [sweep] evaluation_budget of each run for each size (None: the planner's default).
EFFORTS = {"full": (None, 400), "quick": (None, 400), "tiny": (None,)}


def run(size: str) -> List[Dict[str, object]]:
    """Sweep the grid of ``size`` with every core, at the planner's default effort (evaluation_budget 800)
    and (full, quick) at evaluation_budget 400; rows: wall time against the goal, time per cell, the
    reference cell's pair."""
    check_size(size)
    rows: List[Dict[str, object]] = []
    for budget in EFFORTS[size]:
        rows += _run(size, budget)
    return rows


def _run(size: str, budget) -> List[Dict[str, object]]:
    from servotraj import coop_sweep

    settings = coop_sweep.SCHEMA.load(overrides={"sweep": dict(zip(("base_x", "base_y"), GRIDS[size]))})
    settings["sweep"]["evaluation_budget"] = budget
    nx, ny = settings["sweep"]["base_x"].count, settings["sweep"]["base_y"].count
    jobs = os.cpu_count() or 1
    result = coop_sweep.sweep(settings, jobs=jobs)
    s = result.summary()
    cells = s["cells"]
    case = (f"{nx} x {ny} grid of B's base, {jobs} local processes, evaluation_budget "
            f"{'default' if budget is None else budget}")
    goal = GOAL_S * cells / 400  # the goal scaled to this grid's size
    note = (f"{s['planned']} of {cells} cells planned, {s['verified']} verified, pair faster in {s['pair_faster']}; "
            f"goal scaled from 60 s for 400 cells")
    ref = s["reference"] or {}
    return [
        row(SECTION, case, "wall time of the sweep", unit="s", servotraj=result.wall_time_s, anchor="issue 14 goal",
            anchor_value=goal, ratio=goal / result.wall_time_s if result.wall_time_s > 0 else None, note=note),
        row(SECTION, case, "mean time per cell (pair + A alone + B alone, verified)", unit="s",
            servotraj=s["cell_time_s"]["mean"], anchor="issue 14 goal per cell on all cores",
            anchor_value=GOAL_S * jobs / 400,
            note="wall time of one cell in its worker; goal: 60 s x cores / 400 cells"),
        row(SECTION, case, "the pair at the reference placement (B at 0.50 m)", unit="s", servotraj=ref.get("pair_s"),
            anchor="direct transcription (issue 14)", anchor_value=1.1097,
            ratio=(ref["pair_s"] / 1.1097) if ref.get("pair_s") else None, note="ratio: servotraj / reference"),
    ]


def main() -> None:
    """Print the rows of one size."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="full", choices=("full", "quick", "tiny"))
    args = ap.parse_args()
    for r in run(args.size):
        print(f"{r['case']}: {r['quantity']} {r['servotraj']:.3f} {r['unit']} ({r['anchor']}: "
              f"{r['anchor_value']:.4g}); {r['note']}")


if __name__ == "__main__":
    main()
