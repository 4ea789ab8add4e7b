"""The two robots' split decided per block against the best fixed split (issue 12 item 4).

    .venv/bin/python bench/split.py [--grid N] [--gaps DIR] [--json FILE]

bench/split_program.ngc (a long rapid, velocity-bound, and a curvy feed block, acceleration-bound)
under two unequal robots (A: amax 2 m/s^2, vmax 0.1 m/s per axis; B: 0.5 m/s^2, 0.4 m/s), planned
(a) with the split decided per block (the default, servotraj/split.py; a straight block, such as
the rapids, may take it per step) and (b) at every fixed split
[rx, ry] of an N x N grid over [0.2, 0.8]^2 (the speed ratio 0.2 to the acceleration ratio 0.8 on
each axis; outside it both relative limits fall), the same split for every block (the program key
``split_a``). Every plan is verified; the best fixed one is reported with its split. ``--gaps DIR``
also plans the programs with unequal robots that ``bench/program_gaps.py --save DIR`` wrote, with
the split decided and at the proportional split of the acceleration limits (the split before the
decision, ``split_a`` set per program to it), and prints their whole-program gaps to ``limit_s``.

:func:`run` is ``make bench``'s part (bench/run.py): the demonstration only. Times are CPU times.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

from servotraj import program
from servotraj.io import jsonable
from servotraj.verify import verify_plan

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:  # bench/common.py, for run()
    sys.path.insert(0, str(HERE))

PROGRAM = HERE / "split_program.ngc"
ROBOT_A = {"amax": [2.0, 2.0], "vmax": [0.1, 0.1]}
ROBOT_B = {"amax": [0.5, 0.5], "vmax": [0.4, 0.4]}
#: Robot A's share at the speed ratio (0.1 / 0.5) and at the acceleration ratio (2 / 2.5).
SHARE_RANGE = (0.2, 0.8)
SECTION = "split"
GRID = {"full": 21, "quick": 9, "tiny": 3}


def plan_program(path: Path, settings: Dict[str, Dict[str, Any]],
                 split_a: Optional[List[float]] = None) -> Dict[str, Any]:
    """One plan of ``path`` under ``settings`` (tables as program.SCHEMA's), verified, with its figures."""
    overrides = {table: dict(values) for table, values in settings.items()}
    overrides.setdefault("", {})["program"] = str(path)
    overrides[""]["plots"] = False
    if split_a is not None:
        overrides[""]["split_a"] = [float(r) for r in split_a]
    t0 = time.process_time()
    p = program.plan(program.SCHEMA.load(overrides=overrides))
    cpu = time.process_time() - t0
    summary = jsonable(p.summary())
    return {"duration_s": p.duration_s, "limit_s": p.limit_s, "gap": summary["optimality_gap"], "cpu_s": cpu,
            "ok": verify_plan(p.columns(), summary).ok,
            "blocks": [(b.kind, b.first_line, b.duration_s, b.split_a, b.limit_s, getattr(b, "split_a_range", None))
                       for b in p.blocks if getattr(b, "split_a", None) is not None]}


def demonstration(grid: int, contribution: Optional[List[float]] = None) -> Dict[str, Any]:
    """(a) the split decided per block, (b) the best fixed split of a grid x grid search; with
    ``contribution`` = [min, max] both within those (4.15) bounds (the grid clipped to them)."""
    settings: Dict[str, Dict[str, Any]] = {"robot_a": ROBOT_A, "robot_b": ROBOT_B}
    lo, hi = SHARE_RANGE
    if contribution is not None:
        settings[""] = {"contribution_min": float(contribution[0]), "contribution_max": float(contribution[1])}
        lo, hi = max(lo, float(contribution[0])), min(hi, float(contribution[1]))
    decided = plan_program(PROGRAM, settings)
    fixed = []
    for rx in np.linspace(lo, hi, grid):
        for ry in np.linspace(lo, hi, grid):
            fixed.append((plan_program(PROGRAM, settings, [rx, ry]), (float(rx), float(ry))))
    best, share = min(fixed, key=lambda f: f[0]["duration_s"])
    return {"decided": decided, "best_fixed": best, "best_fixed_split_a": share, "grid": grid, "range": (lo, hi),
            "fixed_cpu_s": sum(f[0]["cpu_s"] for f in fixed) / len(fixed),
            "all_verified": decided["ok"] and all(f[0]["ok"] for f in fixed)}


def gaps(folder: Path) -> Dict[str, Any]:
    """The programs with unequal robots of a program_gaps --save folder: gaps decided and proportional."""
    cases = json.loads((folder / "cases.json").read_text())
    out = []
    for case in cases:
        settings = case["settings"]
        if "robot_a" not in settings or int(settings[""].get("robots", 2)) != 2:
            continue
        a = settings["robot_a"].get("amax") or [settings[""]["amax"]] * 2
        b = settings.get("robot_b", {}).get("amax") or [settings[""]["amax"]] * 2
        proportional = [x / (x + y) for x, y in zip(a, b)]
        out.append({"path": case["path"], "decided": plan_program(Path(case["path"]), settings),
                    "proportional": plan_program(Path(case["path"]), settings, proportional)})
    return {"programs": out}


def _percentiles(values: List[float]) -> str:
    v = np.asarray(values)
    return " / ".join(f"{100 * np.percentile(v, q):.2f}%" for q in (50, 90, 100))


def run(size: str = "full") -> List[Dict[str, Any]]:
    """Rows for bench/run.py."""
    from common import check_size, row

    check_size(size)
    d = demonstration(GRID[size])
    a, b = d["decided"], d["best_fixed"]
    margin = 1.0 - a["duration_s"] / b["duration_s"]
    note = "every plan verified" if d["all_verified"] else "A PLAN FAILS VERIFY"
    case = "split_program.ngc, unequal robots"
    return [
        row(SECTION, case, "cycle, split decided per block", unit="s", servotraj=a["duration_s"],
            anchor=f"best fixed split of a {d['grid']}x{d['grid']} grid", anchor_value=b["duration_s"],
            ratio=b["duration_s"] / a["duration_s"],
            note=f"{100 * margin:.1f}% shorter than the best fixed split {d['best_fixed_split_a'][0]:.3f}, "
            f"{d['best_fixed_split_a'][1]:.3f}; limit_s {a['limit_s']:.3f} s; {note}"),
        row(SECTION, case, "planning time, split decided per block, CPU", unit="s", servotraj=a["cpu_s"],
            anchor="one fixed split", anchor_value=d["fixed_cpu_s"], ratio=d["fixed_cpu_s"] / a["cpu_s"],
            note="the search's cost: ratio = fixed-split CPU / decided CPU (< 1: the decision costs more)"),
    ]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=GRID["full"], help="fixed splits per axis of the grid")
    ap.add_argument("--gaps", type=Path, help="also the unequal programs of a program_gaps.py --save folder")
    ap.add_argument("--json", type=Path, help="write the figures here")
    ap.add_argument("--contribution", type=float, nargs=2, metavar=("MIN", "MAX"),
                    help="the (4.15) bounds for every plan (program keys contribution_min/max); default: none")
    args = ap.parse_args(argv)
    d = demonstration(args.grid, args.contribution)
    if args.contribution is not None:
        print(f"(4.15) bounds {args.contribution[0]:g} / {args.contribution[1]:g} on every plan")
    a, b = d["decided"], d["best_fixed"]
    print(f"{PROGRAM.name}: robot A amax {ROBOT_A['amax']} vmax {ROBOT_A['vmax']}, robot B amax {ROBOT_B['amax']} "
          f"vmax {ROBOT_B['vmax']}; every plan verified: {d['all_verified']}")
    print(f"  (a) split decided per block: {a['duration_s']:.3f} s (limit_s {a['limit_s']:.3f} s, gap "
          f"{100 * a['gap']:.2f}%), CPU {a['cpu_s']:.3f} s")
    for kind, line, dur, share, limit, between in a["blocks"]:
        how = (f"per step, robot A's share {between[0]:.3f} to {between[1]:.3f}" if isinstance(share, str) else
               f"split_a [{share[0]:.3f}, {share[1]:.3f}]")
        print(f"      {kind} at line {line}: {dur:.3f} s (limit_s {limit:.3f} s), {how}")
    rapids = [(dur, limit) for kind, _, dur, _, limit, _ in a["blocks"] if kind == "rapid"]
    print(f"      rapids: {sum(r[0] for r in rapids):.3f} s against {sum(r[1] for r in rapids):.3f} s for their "
          f"certificate")
    print(f"  (b) best fixed split of {d['grid']}x{d['grid']} over [{d['range'][0]}, {d['range'][1]}]^2: "
          f"[{d['best_fixed_split_a'][0]:.3f}, {d['best_fixed_split_a'][1]:.3f}], {b['duration_s']:.3f} s "
          f"(gap {100 * b['gap']:.2f}%), CPU {d['fixed_cpu_s']:.3f} s per plan")
    print(f"  (a) is {100 * (1 - a['duration_s'] / b['duration_s']):.1f}% shorter than (b)")
    result: Dict[str, Any] = {"demonstration": d}
    if args.gaps:
        g = gaps(args.gaps)
        progs = g["programs"]
        dec = [p["decided"]["gap"] for p in progs]
        prop = [p["proportional"]["gap"] for p in progs]
        print(f"{len(progs)} programs with unequal robots in {args.gaps}; every plan verified: "
              f"{all(p['decided']['ok'] and p['proportional']['ok'] for p in progs)}")
        print(f"  gap to limit_s, 50 / 90 / 100th percentile: proportional split {_percentiles(prop)}, "
              f"decided {_percentiles(dec)}; above 0.5%: {sum(x > 0.005 for x in prop)} -> "
              f"{sum(x > 0.005 for x in dec)}; shorter: {sum(x < y - 1e-12 for x, y in zip(dec, prop))}, "
              f"longer: {sum(x > y + 1e-12 for x, y in zip(dec, prop))}")
        print(f"  CPU (plan, certificate): proportional {sum(p['proportional']['cpu_s'] for p in progs):.2f} s, "
              f"decided {sum(p['decided']['cpu_s'] for p in progs):.2f} s")
        worst = sorted(progs, key=lambda p: -p["proportional"]["gap"])[:8]
        for p in worst:
            print(f"    {Path(p['path']).name}: {p['proportional']['duration_s']:.3f} s -> "
                  f"{p['decided']['duration_s']:.3f} s (limit_s {p['decided']['limit_s']:.3f} s): "
                  f"{100 * p['proportional']['gap']:.2f}% -> {100 * p['decided']['gap']:.2f}%")
        result["gaps"] = g
    if args.json:
        args.json.write_text(json.dumps(result, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
