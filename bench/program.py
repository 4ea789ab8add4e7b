"""Whole G-code programs of ../shared/realworld/gcode: planned or refused, cycle time, limit, gap,
planning and verification time, one row per file.

    .venv/bin/python bench/program.py [--folder DIR] [--only NAME ...] [--json FILE] [key=value ...]

``key=value`` overrides a top-level program setting (``corner_tolerance=0``, ``amax=2``).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Dict, List

from servotraj import program
from servotraj.errors import InputError, NoSolutionError
from servotraj.io import jsonable
from servotraj.verify import verify_plan

FOLDER = Path(__file__).resolve().parents[1].parent / "shared" / "realworld" / "gcode"


def measure(path: Path, overrides: Dict[str, Any]) -> Dict[str, Any]:
    """One program: planned (and verified) or refused, with its figures."""
    row: Dict[str, Any] = {"file": path.name}
    settings = program.SCHEMA.load(overrides={"": {"program": str(path), **overrides}})
    start = time.perf_counter()
    try:
        p = program.plan(settings)
    except InputError as e:
        row.update(result="refused", message=str(e).split(": ", 1)[-1][:90], line=str(e).split(":")[1])
        return row
    except NoSolutionError as e:
        row.update(result="no plan", message=str(e)[:120], planning_s=time.perf_counter() - start)
        return row
    row["planning_s"] = time.perf_counter() - start
    start = time.perf_counter()
    summary = jsonable(p.summary())
    report = verify_plan(p.columns(), summary)
    row["verify_s"] = time.perf_counter() - start
    row.update(result="planned" if report.ok else "FAILS VERIFY", cycle_s=p.duration_s, limit_s=p.limit_s,
               gap=p.optimality_gap, samples=int(p.t.size), blocks=len(p.blocks),
               feed_utilisation=summary.get("feed_utilisation"), warnings=len(p.warnings))
    if not report.ok:
        row["message"] = "; ".join(c.line() for c in report.failures())[:160]
    return row


def main(argv: List[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--folder", type=Path, default=FOLDER)
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("overrides", nargs="*", help="key=value program settings")
    args = ap.parse_args(argv)
    if not args.folder.is_dir():
        print(f"bench program: no programs at {args.folder}: skipped")
        return 0
    overrides = {}
    for kv in args.overrides:
        k, v = kv.split("=", 1)
        overrides[k] = float(v) if v.replace(".", "", 1).replace("e-", "", 1).isdigit() else v
    rows = []
    print("| file | result | cycle (s) | limit (s) | gap | planning (s) | verify (s) | note |")
    print("|---|---|---|---|---|---|---|---|")
    for path in sorted(args.folder.iterdir()):
        if args.only and path.name not in args.only:
            continue
        r = measure(path, overrides)
        rows.append(r)
        gap = "" if r.get("gap") is None else f"{100 * r['gap']:+.2f}%"

        def fmt(k: str, f: str, r: Dict[str, Any] = r) -> str:
            return f.format(r[k]) if r.get(k) is not None else ""
        print(f"| {r['file']} | {r['result']} | {fmt('cycle_s', '{:.3f}')} | {fmt('limit_s', '{:.3f}')} | {gap} | "
              f"{fmt('planning_s', '{:.2f}')} | {fmt('verify_s', '{:.2f}')} | {r.get('message', '')} |")
        sys.stdout.flush()
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
