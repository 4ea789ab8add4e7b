"""Run every benchmark against its anchors in one process and write one table of ratios.

    python bench/run.py --out out/bench [--size full|quick] [--only profiles,belt_sim,...]

Writes OUT/bench.json (machine, date, every row) and OUT/bench.md, and prints the table.
Timing ratios are speed-ups, anchor time / servotraj time, measured in this same run.
"""
from __future__ import annotations

import argparse
import datetime
import importlib
import json
import os
import platform
import sys
import time
import traceback
from pathlib import Path
from typing import Dict, List

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from common import ROW_KEYS, SIZES, missing  # noqa: E402

#: The measurement modules, in the order of issue 5's parts 1-6, the whole programs (issue 12) and the
#: command users run on them end to end, the NLP references of issues 13 and 14, then issue 14's
#: placement sweep.
MODULES = ("profiles", "belt_sim", "path_timing", "vibration", "scaling", "memory", "program", "cli", "split",
           "jerk_vs_nlp", "coop_vs_nlp", "coop_sweep")


def machine() -> Dict[str, object]:
    """What the figures were measured on."""
    cpu = "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    from importlib import metadata
    for dist in ("servotraj", "ruckig", "toppra", "scipy", "control", "casadi", "numpy"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    return {"nproc": os.cpu_count(), "cpu": cpu, "python": platform.python_version(),
            "platform": platform.platform(), "date_utc": datetime.datetime.now(datetime.timezone.utc)
            .strftime("%Y-%m-%d %H:%M UTC"), "versions": versions}


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        if v == 0:
            return "0"
        a = abs(v)
        if a >= 1e5 or a < 1e-3:
            return f"{v:.3g}"
        if a >= 100:
            return f"{v:.1f}"
        return f"{v:.6g}"
    return str(v)


COLUMNS = (("section", "section"), ("case", "case"), ("quantity", "quantity"), ("unit", "unit"),
           ("servotraj", "servotraj"), ("anchor", "anchor"), ("anchor_value", "anchor value"),
           ("ratio", "ratio"), ("status", "status"), ("note", "note"))


def markdown(rows: List[Dict[str, object]], info: Dict[str, object]) -> str:
    """The table as markdown, with the machine on top."""
    lines = [f"# servotraj benchmarks ({info['date_utc']})", "",
             f"Machine: {info['nproc']} cores, {info['cpu']}, Python {info['python']}. "
             f"Size: {info.get('size')}. Timing ratios are speed-ups (anchor time / servotraj time, "
             "> 1: servotraj faster), measured in the same run.", "",
             "| " + " | ".join(h for _, h in COLUMNS) + " |",
             "|" + "---|" * len(COLUMNS)]
    for r in rows:
        cells = [_fmt(r[k]).replace("|", "\\|") for k, _ in COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def text_table(rows: List[Dict[str, object]]) -> str:
    """The table for the terminal: section and case as headings, then one line per quantity."""
    out = []
    keys = (("quantity", 64), ("unit", 10), ("servotraj", 11), ("anchor_value", 12), ("ratio", 9), ("anchor", 15))
    head = "  ".join(f"{('anchor value' if k == 'anchor_value' else k):<{w}}" for k, w in keys) + "  status / note"
    last = (None, None)
    for r in rows:
        if (r["section"], r["case"]) != last:
            if r["section"] != last[0]:
                out.append("")
                out.append(f"== {r['section']}")
                out.append(head)
            out.append(f"-- {r['case']}")
            last = (r["section"], r["case"])
        cells = []
        for k, w in keys:
            s = _fmt(r[k])
            cells.append(f"{s[:w]:<{w}}")
        tail = r["status"] if r["status"] != "measured" else ""
        if r["note"]:
            tail = (tail + ": " if tail else "") + r["note"]
        out.append("  ".join(cells) + "  " + tail)
    return "\n".join(out)


def main(argv=None) -> int:
    """Entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/bench", help="output folder (default out/bench)")
    ap.add_argument("--size", default="full", choices=SIZES, help="full (default), quick, or tiny (smoke test)")
    ap.add_argument("--only", default="", help="comma-separated subset of " + ", ".join(MODULES))
    args = ap.parse_args(argv)
    chosen = [m.strip() for m in args.only.split(",") if m.strip()] or list(MODULES)
    unknown = [m for m in chosen if m not in MODULES]
    if unknown:
        print(f"bench: unknown module(s) {', '.join(unknown)}; choose from {', '.join(MODULES)}", file=sys.stderr)
        return 2

    info = machine()
    info["size"] = args.size
    rows: List[Dict[str, object]] = []
    seconds = {}
    for name in chosen:
        t0 = time.perf_counter()
        print(f"bench: {name} ...", file=sys.stderr, flush=True)
        try:
            mod = importlib.import_module(name)
            got = mod.run(args.size)
        except Exception as e:  # one broken module must not hide the others' figures
            traceback.print_exc()
            got = [missing(name, "all", "whole module", f"failed: {type(e).__name__}: {e}")]
        for r in got:
            assert tuple(r) == ROW_KEYS, r
        rows.extend(got)
        seconds[name] = round(time.perf_counter() - t0, 2)
    info["module_seconds"] = seconds

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tmp_json, tmp_md = out / ".bench.json.tmp", out / ".bench.md.tmp"
    tmp_json.write_text(json.dumps({"machine": info, "rows": rows}, indent=2, allow_nan=False) + "\n")
    tmp_md.write_text(markdown(rows, info))
    os.replace(tmp_json, out / "bench.json")
    os.replace(tmp_md, out / "bench.md")
    print(f"servotraj benchmarks, {info['date_utc']}, {info['nproc']} cores, {info['cpu']}")
    print("ratio column: speed-up = anchor time / servotraj time (> 1: servotraj faster), "
          "unless the note says otherwise")
    print(text_table(rows))
    if "path_timing" in chosen:  # the mintime call against toppra, per locus, from the rows above
        print("\nminimum time along a path: servotraj's call against toppra, same run")
        print(importlib.import_module("path_timing").ratio_table(rows))
    print(f"\nwrote {out / 'bench.json'} and {out / 'bench.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
