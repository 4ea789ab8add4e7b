"""Why real programs plan above their certificate: each motion block's gap split by cause, on a list
of G-code files (real programs kept out of the repository, e.g. /tmp/wild/accepted.txt).

    .venv/bin/python bench/wild_gaps.py LIST_OR_FILES... [--gaps SWEEP.jsonl [--above 0.005]] [--json FILE]
        [--set KEY=VALUE ...]

Every file is planned as ``servotraj program FILE`` plans it (default machine unless ``--set``), and
every motion block whose plan is more than a period above its sampled certificate is planned again
along the same locus with the same caps, twice: without the curvature speed cap (``speed_cap=False``,
the braking guide on) and without the braking guide (``braking_guide=False``, which takes no speed
cap either). A block's excess over its certificate (plan - sampled certificate) is then split into

- ``speed cap``: plan - plan without the speed cap (where lower). The planner holds each step within
  the continuous curvature speed limit over it (``speed_cap``, on by default; verify checks it on
  ``servotraj mintime`` plans, not on programs); the sampled certificate lets a step cross an arc
  shorter than a step or two (the blends of a few um at near reversals and at CAM's out-and-back
  spikes) faster than that, so there the certificate counts steps the capped plan may not take;
- ``guide``: plan without the speed cap - plan without the guide, down to the certificate.
  Progressive steps are held 2% above the continuous braking guide (``capped``), and the guide's
  linear v^2 between its nodes crawls from rest (``guide_speed``), where the sampled problem allows
  more. A plan without the guide has no chord bound either (``chord_tolerance`` needs the guide),
  which verify holds programs to, so it may beat the certificate: nothing beyond it is counted;
- ``certificate``: what is left, plan without the guide - sampled certificate (where above): the
  certificate's widening (caps relaxed at changes of F, the acceleration box's diagonal along a
  line) or a fold-back that is not optimal for the samples; ``above continuous`` (plan - continuous
  limit, every block) tells the two apart.

Prints one row per program (gap, the three parts in seconds, the continuous limit's excess) and the
totals by the part that dominates. Takes about 3x the CPU of the plans themselves.
"""
from __future__ import annotations

import argparse
import functools
import json
import sys
import time
from pathlib import Path
from typing import Any, Dict, List

from servotraj import mintime, program
from servotraj.gcode import read_program

GOAL = program.GAP_GOAL
CAUSES = ("speed cap", "guide", "certificate")


def _files(args: List[str]) -> List[str]:
    """Each argument is a G-code file or a text file listing one per line."""
    out: List[str] = []
    for a in args:
        p = Path(a)
        if p.suffix == ".txt":
            out += [ln.strip() for ln in p.read_text().splitlines() if ln.strip()]
        else:
            out.append(a)
    return out


def _variant(planner: Any, locus: Any, kw: Dict[str, Any], fallback_s: float, **extra: Any) -> float:
    """The block's duration planned with ``extra`` keywords; ``fallback_s`` (no gain) if that runs out of its budget."""
    try:
        return float(planner(locus, **dict(kw, **extra)).duration_s)
    except Exception:
        return fallback_s


def plan_file(path: str, overrides: Dict[str, Any], budget_s: float) -> Dict[str, Any]:
    """Plan one program, keeping each motion block's locus and planner keywords, and split the
    excess of every block more than a period above its certificate by cause."""
    calls: List[tuple] = []
    planner = mintime.plan_along

    @functools.wraps(planner)  # keeps the signature that program.py inspects for its keywords
    def recorded(locus: Any, **kw: Any) -> Any:
        p = planner(locus, **kw)
        calls.append((locus, kw, float(p.duration_s), float(p.limit_s or 0.0),
                      float(getattr(p, "sampled_limit_s", None) or 0.0)))
        return p

    saved = program._planner
    program._planner = lambda: recorded
    t0 = time.process_time()
    try:
        pp = program.plan_program(read_program(path), program.SCHEMA.load(overrides={"": dict(overrides,
                                                                                               program=path)}))
    finally:
        program._planner = saved
    T = pp.machine.sample_time_s
    parts = dict.fromkeys(CAUSES, 0.0)
    above_continuous = 0.0
    far = []
    for locus, kw, dur, lim, slim in calls:
        above_continuous += max(0.0, dur - lim)
        if dur <= slim + T + 1e-9:
            continue
        kw = {k: v for k, v in kw.items() if k != "sample_columns"}
        kw["time_budget"] = budget_s
        no_cap = min(dur, _variant(planner, locus, kw, dur, speed_cap=False))
        # Without the guide there is no chord bound either (chord_tolerance needs the guide), which
        # verify holds programs to: such a plan may beat the certificate, so its gain is counted down
        # to the certificate only.
        no_guide = min(no_cap, _variant(planner, locus, kw, dur, braking_guide=False))
        parts["speed cap"] += dur - no_cap
        parts["guide"] += no_cap - max(no_guide, slim) if no_cap > slim else 0.0
        parts["certificate"] += max(0.0, no_guide - slim)
        far.append([dur, lim, slim, no_cap, no_guide, locus.segment_count])
    return {"file": path, "duration_s": pp.duration_s, "limit_s": pp.limit_s, "gap": pp.optimality_gap,
            "T": T, "blocks": len(calls), "above_continuous_s": above_continuous, "parts_s": parts, "far_blocks": far,
            "cpu_s": time.process_time() - t0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help="G-code files, or .txt lists of them")
    ap.add_argument("--above", type=float, default=GOAL, help="only programs whose gap exceeds this (from a "
                    "--gaps sweep file), default the 0.5%% goal")
    ap.add_argument("--gaps", type=Path, help="a sweep's JSON lines (run.sh: file and gap, or "
                    "summary.optimality_gap) to pick the programs above --above from")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a top-level setting")
    ap.add_argument("--json", type=Path, help="append each program's figures here, one JSON line each")
    ap.add_argument("--time-budget", type=float, default=120.0, help="wall s per variant plan")
    a = ap.parse_args(argv)
    files = _files(a.files)
    if a.gaps:
        gap = {}
        for ln in a.gaps.read_text().splitlines():
            r = json.loads(ln)
            gap[r["file"]] = r["gap"] if "gap" in r else (r.get("summary") or {}).get("optimality_gap")
        files = [f for f in files if (gap.get(f) or 0.0) > a.above]
    overrides: Dict[str, Any] = {}
    for kv in a.set:
        k, v = kv.split("=", 1)
        overrides[k] = json.loads(v) if v[:1] in "0123456789-[{tf" else v
    rows = []
    for f in files:
        try:
            r = plan_file(f, overrides, a.time_budget)
        except Exception as e:  # a valid program must plan: report it, keep going
            r = {"file": f, "error": f"{type(e).__name__}: {e}"[:300]}
        rows.append(r)
        if a.json:
            with a.json.open("a") as fh:
                fh.write(json.dumps(r) + "\n")
        if "error" in r:
            print(f"ERROR {f}: {r['error']}", flush=True)
            continue
        p = r["parts_s"]
        print(f"{100 * r['gap']:6.2f}%  speed cap {p['speed cap']:7.3f}  guide {p['guide']:7.3f}  "
              f"certificate {p['certificate']:7.3f}  above continuous {r['above_continuous_s']:7.3f} s  "
              f"{Path(f).name}", flush=True)
    ok = [r for r in rows if "error" not in r]
    above = [r for r in ok if (r["gap"] or 0.0) > GOAL]
    print(f"\n{len(ok)} programs planned ({len(rows) - len(ok)} errors), {len(above)} above {100 * GOAL:g}%")
    print("| cause that dominates | programs above the goal | their excess (s) | all programs' excess from it (s) |")
    print("|---|---|---|---|")
    for c in CAUSES:
        mine = [r for r in above if max(CAUSES, key=lambda k: r["parts_s"][k]) == c]
        print(f"| {c} | {len(mine)} | {sum(r['duration_s'] - r['limit_s'] for r in mine):.3f} | "
              f"{sum(r['parts_s'][c] for r in ok):.3f} |")
    fixed = {c: sum(1 for r in above if r["duration_s"] - r["parts_s"][c] <= r["limit_s"] * (1 + GOAL))
             for c in CAUSES}
    print("below the goal if that part alone were gone: " + ", ".join(f"{c} {n}" for c, n in fixed.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
